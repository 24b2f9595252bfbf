//! IEC 61131-7 Fuzzy Control Language (`.fcl`), with the common jFuzzyLogic extensions:
//! reader and writer.
//!
//! ```text
//! FUNCTION_BLOCK name
//! VAR_INPUT  x : REAL; END_VAR
//! VAR_OUTPUT y : REAL; END_VAR
//! FUZZIFY x
//!     TERM low := (0, 1) (5, 0);          (* points (x, μ) *)
//!     TERM mid := trian 2 5 8;            (* jFuzzyLogic: trian, trape, gauss, gbell, sigm *)
//!     RANGE := (0 .. 10);                 (* optional; else the points' extent *)
//! END_FUZZIFY
//! DEFUZZIFY y
//!     TERM small := (0, 0) (5, 1) (10, 0);
//!     METHOD : COG;                       (* COG, COGS, COA, LM, RM, MM *)
//!     DEFAULT := 0;                       (* or NC *)
//!     RANGE := (0 .. 10);
//! END_DEFUZZIFY
//! RULEBLOCK rules
//!     AND : MIN;  ACT : MIN;  ACCU : MAX; (* OR: the dual of AND unless given *)
//!     RULE 1 : IF x IS low AND NOT x IS mid THEN y IS small WITH 0.5;
//! END_RULEBLOCK
//! END_FUNCTION_BLOCK
//! ```
//!
//! Keywords are read without regard to case; comments are `(* … *)`, `/* … */` and `//`.
//! A term given as a number is a singleton: outputs of singletons (`METHOD : COGS`, or COG
//! with singletons only) are weighted averages of their positions. Norms: AND `MIN`, `PROD`,
//! `BDIF`; OR `MAX`, `ASUM`, `BSUM`; ACT `MIN`, `PROD`; ACCU `MAX`, `BSUM`, `NSUM`, `ASUM`
//! (`PROBOR`), `SUM`. `DEFAULT := NC` ("no change") needs the previous output, which an
//! evaluation does not have: it reads as "no rule fired". Inputs are clamped into their range.

use twinworm_fuzzy::fis::{Hedge, Method, SNorm, Shape, TNorm};

use crate::model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, TermDef,
};
use std::collections::{HashMap, HashSet};

use crate::check::{MAX_POINTS, MAX_RULES, MAX_TERMS, MAX_VARIABLES, NAME, is_name};
use crate::text::{ParseError, not_a_number, number, number_len};

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Num(f64),
    Sym(&'static str),
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    line: usize,
    column: usize,
}

fn lex(file: &str, text: &str) -> Result<Vec<Token>, ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let mut out = vec![];
    let err = |line, column, expected: &str, found: String| ParseError {
        file: file.to_string(),
        line,
        column,
        expected: expected.to_string(),
        found,
    };
    let at = |k: usize| chars.get(k).copied();
    while let Some(c) = at(i) {
        let (l0, c0) = (line, col);
        let step = |i: &mut usize, line: &mut usize, col: &mut usize| {
            if at(*i) == Some('\n') {
                *line += 1;
                *col = 1;
            } else {
                *col += 1;
            }
            *i += 1;
        };
        if c.is_whitespace() {
            step(&mut i, &mut line, &mut col);
        } else if (c == '(' && at(i + 1) == Some('*')) || (c == '/' && at(i + 1) == Some('*')) {
            let close = if c == '(' { ')' } else { '/' };
            step(&mut i, &mut line, &mut col);
            step(&mut i, &mut line, &mut col);
            loop {
                match at(i) {
                    None => {
                        return Err(err(
                            l0,
                            c0,
                            "the end of the comment",
                            "the end of the file".into(),
                        ));
                    }
                    Some('*') if at(i + 1) == Some(close) => {
                        step(&mut i, &mut line, &mut col);
                        step(&mut i, &mut line, &mut col);
                        break;
                    }
                    _ => step(&mut i, &mut line, &mut col),
                }
            }
        } else if c == '/' && at(i + 1) == Some('/') {
            while at(i).is_some_and(|c| c != '\n') {
                step(&mut i, &mut line, &mut col);
            }
        } else if c.is_ascii_alphabetic() || c == '_' {
            let mut s = String::new();
            while let Some(d) = at(i).filter(|d| d.is_ascii_alphanumeric() || *d == '_') {
                s.push(d);
                step(&mut i, &mut line, &mut col);
            }
            out.push(Token {
                tok: Tok::Ident(s),
                line: l0,
                column: c0,
            });
        } else if let len @ 1.. = number_len(|k| at(i + k).filter(char::is_ascii).map(|c| c as u8))
        {
            let mut s = String::new();
            for _ in 0..len {
                s.extend(at(i));
                step(&mut i, &mut line, &mut col);
            }
            let v = number(&s).ok_or_else(|| err(l0, c0, "a number", not_a_number(&s)))?;
            out.push(Token {
                tok: Tok::Num(v),
                line: l0,
                column: c0,
            });
        } else {
            let two: String = [c, at(i + 1).unwrap_or(' ')].iter().collect();
            let sym = match two.as_str() {
                ":=" => Some(":="),
                ".." => Some(".."),
                _ => None,
            };
            let sym = match sym {
                Some(s) => {
                    step(&mut i, &mut line, &mut col);
                    s
                }
                None => match c {
                    ':' => ":",
                    ';' => ";",
                    '(' => "(",
                    ')' => ")",
                    ',' => ",",
                    _ => {
                        return Err(err(
                            l0,
                            c0,
                            "a name, a number or one of `:= : ; ( ) , ..`",
                            format!("`{c}`"),
                        ));
                    }
                },
            };
            step(&mut i, &mut line, &mut col);
            out.push(Token {
                tok: Tok::Sym(sym),
                line: l0,
                column: c0,
            });
        }
    }
    Ok(out)
}

struct P<'f> {
    file: &'f str,
    toks: Vec<Token>,
    k: usize,
}

impl P<'_> {
    fn err(&self, expected: impl Into<String>) -> ParseError {
        let (line, column, found) = match self.toks.get(self.k) {
            Some(t) => (
                t.line,
                t.column,
                match &t.tok {
                    Tok::Ident(s) => format!("`{s}`"),
                    Tok::Num(v) => format!("`{v}`"),
                    Tok::Sym(s) => format!("`{s}`"),
                },
            ),
            None => {
                let last = self.toks.last();
                (
                    last.map_or(1, |t| t.line),
                    last.map_or(1, |t| t.column + 1),
                    "the end of the file".to_string(),
                )
            }
        };
        ParseError {
            file: self.file.to_string(),
            line,
            column,
            expected: expected.into(),
            found,
        }
    }
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.k).map(|t| &t.tok)
    }
    fn keyword(&self, kw: &str) -> bool {
        matches!(self.peek(), Some(Tok::Ident(s)) if s.eq_ignore_ascii_case(kw))
    }
    fn eat_kw(&mut self, kw: &str) -> bool {
        let yes = self.keyword(kw);
        if yes {
            self.k += 1;
        }
        yes
    }
    fn expect_kw(&mut self, kw: &str) -> Result<(), ParseError> {
        if self.eat_kw(kw) {
            Ok(())
        } else {
            Err(self.err(format!("`{kw}`")))
        }
    }
    fn eat_sym(&mut self, s: &str) -> bool {
        let yes = matches!(self.peek(), Some(Tok::Sym(x)) if *x == s);
        if yes {
            self.k += 1;
        }
        yes
    }
    fn expect_sym(&mut self, s: &str) -> Result<(), ParseError> {
        if self.eat_sym(s) {
            Ok(())
        } else {
            Err(self.err(format!("`{s}`")))
        }
    }
    fn ident(&mut self, what: &str) -> Result<String, ParseError> {
        match self.peek() {
            Some(Tok::Ident(s)) => {
                let s = s.clone();
                self.k += 1;
                Ok(s)
            }
            _ => Err(self.err(what.to_string())),
        }
    }
    fn num(&mut self, what: &str) -> Result<f64, ParseError> {
        match self.peek() {
            Some(Tok::Num(v)) => {
                let v = *v;
                self.k += 1;
                Ok(v)
            }
            _ => Err(self.err(what.to_string())),
        }
    }
    /// A name (see [`is_name`]): an identifier that is no keyword.
    fn name(&mut self, what: &str) -> Result<String, ParseError> {
        match self.peek() {
            Some(Tok::Ident(s)) if !is_name(s) => Err(self.err(NAME)),
            _ => self.ident(what),
        }
    }
    fn upper(&mut self, what: &str) -> Result<String, ParseError> {
        self.ident(what).map(|s| s.to_ascii_uppercase())
    }
}

struct Var {
    name: String,
    range: Option<(f64, f64)>,
    terms: Vec<TermDef>,
    method: Option<Method>,
    default: Option<f64>,
    accu: Option<SNorm>,
}

fn term_def(p: &mut P<'_>, name: String) -> Result<TermDef, ParseError> {
    let fixed = ShapeDef::Fixed;
    let shape = if matches!(p.peek(), Some(Tok::Sym("("))) {
        let mut pts = vec![];
        while matches!(p.peek(), Some(Tok::Sym("("))) {
            if pts.len() == MAX_POINTS {
                return Err(p.err(format!("at most {MAX_POINTS} points in a term")));
            }
            p.k += 1;
            let x = p.num("a point's x")?;
            p.expect_sym(",")?;
            let y = p.num("a point's membership")?;
            p.expect_sym(")")?;
            pts.push([x, y]);
        }
        ShapeDef::Points(pts)
    } else if let Some(Tok::Num(v)) = p.peek() {
        let v = *v;
        p.k += 1;
        fixed(Shape::Singleton(v))
    } else {
        let kind = p.upper("a point list `(x, y) ...`, a singleton or a function (trian, trape, gauss, gbell, sigm)")?;
        let args = |n: usize, p: &mut P<'_>| {
            (0..n)
                .map(|_| p.num("a parameter"))
                .collect::<Result<Vec<f64>, _>>()
        };
        match kind.as_str() {
            "TRIAN" => {
                let a = args(3, p)?;
                fixed(Shape::Triangle(a[0], a[1], a[2]))
            }
            "TRAPE" => {
                let a = args(4, p)?;
                fixed(Shape::Trapezoid(a[0], a[1], a[2], a[3]))
            }
            "GAUSS" => {
                let a = args(2, p)?;
                fixed(Shape::Gaussian(a[0], a[1]))
            }
            "GBELL" => {
                let a = args(3, p)?;
                fixed(Shape::Bell(a[2], a[0], a[1]))
            }
            "SIGM" => {
                let a = args(2, p)?;
                fixed(Shape::Sigmoid(a[1], a[0]))
            }
            _ => {
                p.k -= 1;
                return Err(p.err("a point list `(x, y) ...`, a singleton or a function (trian, trape, gauss, gbell, sigm)"));
            }
        }
    };
    p.expect_sym(";")?;
    Ok(TermDef {
        name,
        shape,
        height: 1.0,
    })
}

fn range(p: &mut P<'_>) -> Result<(f64, f64), ParseError> {
    p.expect_sym(":=")?;
    p.expect_sym("(")?;
    let lo = p.num("the range's lower end")?;
    p.expect_sym("..")?;
    let hi = p.num("the range's upper end")?;
    p.expect_sym(")")?;
    p.expect_sym(";")?;
    Ok((lo, hi))
}

fn var_block(p: &mut P<'_>, end: &str, output: bool) -> Result<Var, ParseError> {
    let name = p.ident("a variable name")?;
    let mut term_names = HashSet::new();
    let mut v = Var {
        name,
        range: None,
        terms: vec![],
        method: None,
        default: None,
        accu: None,
    };
    loop {
        if p.eat_kw(end) {
            return Ok(v);
        }
        if p.keyword("TERM") && v.terms.len() == MAX_TERMS {
            return Err(p.err(format!("at most {MAX_TERMS} terms in a variable")));
        }
        if p.eat_kw("TERM") {
            let n = p.name("a term name")?;
            // Rules name terms: a second term of the same name would be ambiguous.
            if !term_names.insert(n.clone()) {
                p.k -= 1;
                return Err(p.err("a term name not used before in this variable"));
            }
            p.expect_sym(":=")?;
            v.terms.push(term_def(p, n)?);
        } else if p.eat_kw("RANGE") {
            v.range = Some(range(p)?);
        } else if output && p.eat_kw("METHOD") {
            p.expect_sym(":")?;
            let m = p.upper("a method")?;
            v.method = Some(match m.as_str() {
                "COG" | "COGS" => Method::Centroid,
                "COA" => Method::Bisector,
                "LM" => Method::SmallestOfMaximum,
                "RM" => Method::LargestOfMaximum,
                "MM" => Method::MeanOfMaximum,
                _ => {
                    p.k -= 1;
                    return Err(p.err("COG, COGS, COA, LM, RM or MM"));
                }
            });
            p.expect_sym(";")?;
        } else if output && p.eat_kw("DEFAULT") {
            p.expect_sym(":=")?;
            if p.eat_kw("NC") {
                v.default = None;
            } else {
                v.default = Some(p.num("a number or NC")?);
            }
            p.expect_sym(";")?;
        } else if output && p.eat_kw("ACCU") {
            p.expect_sym(":")?;
            v.accu = Some(accu(p)?);
            p.expect_sym(";")?;
        } else {
            return Err(p.err(format!(
                "TERM, RANGE{} or {end}",
                if output {
                    ", METHOD, DEFAULT, ACCU"
                } else {
                    ""
                }
            )));
        }
    }
}

fn accu(p: &mut P<'_>) -> Result<SNorm, ParseError> {
    let s = p.upper("an accumulation method")?;
    Ok(match s.as_str() {
        "MAX" => SNorm::Maximum,
        "BSUM" => SNorm::BoundedSum,
        "NSUM" => SNorm::NormalizedSum,
        "ASUM" | "PROBOR" => SNorm::ProbabilisticSum,
        "SUM" => SNorm::UnboundedSum,
        _ => {
            p.k -= 1;
            return Err(p.err("MAX, BSUM, NSUM, ASUM, PROBOR or SUM"));
        }
    })
}

/// Variables of one kind, by name, with their terms by name: rules look names up in
/// constant time, so reading is linear in the rules and terms.
type Names = HashMap<String, (usize, HashMap<String, usize>)>;

fn names(vs: &[Var]) -> Names {
    vs.iter()
        .enumerate()
        .map(|(k, v)| {
            let terms = v.terms.iter().enumerate();
            let terms = terms.map(|(t, d)| (d.name.clone(), t)).collect();
            (v.name.clone(), (k, terms))
        })
        .collect()
}

fn find(
    p: &mut P<'_>,
    names: &Names,
    var: &str,
    term: &str,
    role: &str,
    back: usize,
) -> Result<(usize, usize), ParseError> {
    let Some((v, terms)) = names.get(var) else {
        p.k -= back;
        return Err(p.err(format!("an {role} variable")));
    };
    let Some(&t) = terms.get(term) else {
        p.k -= 1;
        return Err(p.err(format!("a term of `{var}`")));
    };
    Ok((*v, t))
}

fn prop(p: &mut P<'_>, inputs: &Names) -> Result<Expr, ParseError> {
    let negate = p.eat_kw("NOT");
    if p.eat_sym("(") {
        let e = cond(p, inputs)?;
        p.expect_sym(")")?;
        return match (negate, e) {
            (false, e) => Ok(e),
            (
                true,
                Expr::Is {
                    input,
                    term,
                    mut hedges,
                },
            ) => {
                hedges.push(Hedge::Not);
                Ok(Expr::Is {
                    input,
                    term,
                    hedges,
                })
            }
            (true, _) => Err(p.err("NOT of a single proposition")),
        };
    }
    let var = p.ident("an input variable")?;
    p.expect_kw("IS")?;
    let mut hedges = vec![];
    if p.eat_kw("NOT") {
        hedges.push(Hedge::Not);
    }
    let term = p.ident("a term")?;
    let (input, term) = find(p, inputs, &var, &term, "input", 3 + hedges.len())?;
    if negate {
        hedges.push(Hedge::Not);
    }
    Ok(Expr::Is {
        input,
        term,
        hedges,
    })
}

fn conj(p: &mut P<'_>, inputs: &Names) -> Result<Expr, ParseError> {
    let mut e = prop(p, inputs)?;
    while p.eat_kw("AND") {
        e = Expr::And(Box::new(e), Box::new(prop(p, inputs)?));
    }
    Ok(e)
}

fn cond(p: &mut P<'_>, inputs: &Names) -> Result<Expr, ParseError> {
    let mut e = conj(p, inputs)?;
    while p.eat_kw("OR") {
        e = Expr::Or(Box::new(e), Box::new(conj(p, inputs)?));
    }
    Ok(e)
}

/// Most AND/OR of one rule (each nests the expression tree one level).
const MAX_JOINS: usize = 256;

/// Reads an FCL text (`file` names it in errors).
pub fn parse(file: &str, text: &str) -> Result<Model, ParseError> {
    let mut p = P {
        file,
        toks: lex(file, text)?,
        k: 0,
    };
    // The parser recurses per parenthesis: bound the nesting before parsing.
    let (mut depth, mut joins) = (0usize, 0usize);
    for (k, t) in p.toks.iter().enumerate() {
        match &t.tok {
            Tok::Sym("(") => depth += 1,
            Tok::Sym(")") => depth = depth.saturating_sub(1),
            Tok::Sym(";") => joins = 0,
            Tok::Ident(w) if w.eq_ignore_ascii_case("AND") || w.eq_ignore_ascii_case("OR") => {
                joins += 1
            }
            _ => {}
        }
        if joins > MAX_JOINS {
            p.k = k;
            return Err(p.err(format!("at most {MAX_JOINS} AND/OR in a rule")));
        }
        if depth > twinworm_fuzzy::fis::STACK {
            p.k = k;
            return Err(p.err("at most 32 nested parentheses"));
        }
    }
    p.expect_kw("FUNCTION_BLOCK")?;
    let name = if matches!(p.peek(), Some(Tok::Ident(s)) if !s.eq_ignore_ascii_case("VAR_INPUT") && !s.eq_ignore_ascii_case("VAR_OUTPUT"))
    {
        p.name("a name")?
    } else {
        String::new()
    };
    let (mut in_names, mut out_names) = (HashSet::new(), HashSet::new());
    let mut fuzzified = HashSet::new();
    let mut rules = 0;
    let (mut ins, mut outs): (Vec<Var>, Vec<Var>) = (vec![], vec![]);
    let mut blocks = vec![];
    loop {
        if p.eat_kw("END_FUNCTION_BLOCK") {
            break;
        }
        if p.keyword("VAR_INPUT") || p.keyword("VAR_OUTPUT") {
            let output = p.keyword("VAR_OUTPUT");
            p.k += 1;
            while !p.eat_kw("END_VAR") {
                if p.keyword("END_VAR") {
                    continue;
                }
                let n = p.name("a variable name or END_VAR")?;
                if in_names.contains(&n) || out_names.contains(&n) {
                    p.k -= 1;
                    return Err(p.err("a variable name not declared before"));
                }
                let declared = if output {
                    &mut out_names
                } else {
                    &mut in_names
                };
                if declared.len() == MAX_VARIABLES {
                    p.k -= 1;
                    return Err(p.err(format!("at most {MAX_VARIABLES} variables of a kind")));
                }
                declared.insert(n);
                p.expect_sym(":")?;
                p.expect_kw("REAL")?;
                p.expect_sym(";")?;
            }
        } else if p.eat_kw("FUZZIFY") {
            let at = p.k;
            let v = var_block(&mut p, "END_FUZZIFY", false)?;
            if !in_names.contains(&v.name) {
                p.k = at;
                return Err(p.err("a variable declared in VAR_INPUT"));
            }
            if !fuzzified.insert(v.name.clone()) {
                p.k = at;
                return Err(p.err("a variable not fuzzified before"));
            }
            ins.push(v);
        } else if p.eat_kw("DEFUZZIFY") {
            let at = p.k;
            let v = var_block(&mut p, "END_DEFUZZIFY", true)?;
            if !out_names.contains(&v.name) {
                p.k = at;
                return Err(p.err("a variable declared in VAR_OUTPUT"));
            }
            if !fuzzified.insert(v.name.clone()) {
                p.k = at;
                return Err(p.err("a variable not defuzzified before"));
            }
            outs.push(v);
        } else if p.eat_kw("RULEBLOCK") {
            let block = rule_block(&mut p, &ins, &outs, rules)?;
            rules += block.0.rules.len();
            blocks.push(block);
        } else {
            return Err(p.err(
                "VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK",
            ));
        }
    }
    if p.k < p.toks.len() {
        return Err(p.err("the end of the file"));
    }
    if ins.is_empty() || outs.is_empty() {
        return Err(ParseError {
            file: file.into(),
            line: 1,
            column: 1,
            expected: "a FUZZIFY and a DEFUZZIFY block (a system)".into(),
            found: format!("{} inputs and {} outputs", ins.len(), outs.len()),
        });
    }
    let extent = |v: &Var| -> Option<(f64, f64)> {
        let mut xs = vec![];
        for t in &v.terms {
            match &t.shape {
                ShapeDef::Points(pts) => xs.extend(pts.iter().map(|q| q[0])),
                ShapeDef::Fixed(Shape::Singleton(x)) => xs.push(*x),
                ShapeDef::Fixed(Shape::Triangle(a, _, c)) => xs.extend([*a, *c]),
                ShapeDef::Fixed(Shape::Trapezoid(a, _, _, d)) => xs.extend([*a, *d]),
                _ => {}
            }
        }
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo < hi).then_some((lo, hi))
    };
    let end = ParseError {
        file: file.into(),
        line: 0,
        column: 0,
        expected: String::new(),
        found: String::new(),
    };
    let no_range = |v: &Var| ParseError {
        expected: format!(
            "RANGE := (lo .. hi) for `{}` (its terms do not span one)",
            v.name
        ),
        found: "none".into(),
        ..end.clone()
    };
    if let Some(v) = outs.iter().find(|v| v.terms.is_empty()) {
        return Err(ParseError {
            expected: format!(
                "a TERM in `{}` (an output with no term has no value)",
                v.name
            ),
            found: "none".into(),
            ..end
        });
    }
    let mut model = Model {
        name,
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
    };
    for v in &ins {
        model.inputs.push(InputDef {
            name: v.name.clone(),
            range: v.range.or_else(|| extent(v)).ok_or_else(|| no_range(v))?,
            clamp: true,
            terms: v.terms.clone(),
        });
    }
    for v in &outs {
        let singles = v
            .terms
            .iter()
            .filter(|t| matches!(t.shape, ShapeDef::Fixed(Shape::Singleton(_))))
            .count();
        let (method, terms) = if singles > 0 && singles == v.terms.len() {
            let terms = v
                .terms
                .iter()
                .map(|t| match t.shape {
                    ShapeDef::Fixed(Shape::Singleton(x)) => TermDef {
                        name: t.name.clone(),
                        shape: ShapeDef::Fixed(Shape::Constant(x)),
                        height: 1.0,
                    },
                    _ => t.clone(),
                })
                .collect();
            (Method::WeightedAverage, terms)
        } else if singles > 0 {
            return Err(ParseError {
                expected: format!("singletons only, or no singleton, in `{}`", v.name),
                found: "both".into(),
                ..end
            });
        } else {
            (v.method.unwrap_or(Method::Centroid), v.terms.clone())
        };
        let accu = v.accu.or_else(|| {
            blocks
                .iter()
                .find_map(|(_, a): &(BlockDef, Option<SNorm>)| *a)
        });
        model.outputs.push(OutputDef {
            name: v.name.clone(),
            range: v.range.or_else(|| extent(v)).ok_or_else(|| no_range(v))?,
            clamp: false,
            aggregation: if method.is_sugeno() {
                SNorm::UnboundedSum
            } else {
                accu.unwrap_or(SNorm::Maximum)
            },
            method,
            default: v.default,
            terms,
        });
    }
    model.blocks = blocks.into_iter().map(|(b, _)| b).collect();
    crate::check::whole(file, model)
}

fn rule_block(
    p: &mut P<'_>,
    ins: &[Var],
    outs: &[Var],
    rules_before: usize,
) -> Result<(BlockDef, Option<SNorm>), ParseError> {
    let name = if matches!(p.peek(), Some(Tok::Ident(s)) if !["AND", "OR", "ACT", "ACCU", "RULE", "END_RULEBLOCK"].iter().any(|k| s.eq_ignore_ascii_case(k)))
    {
        p.name("a name")?
    } else {
        String::new()
    };
    let (inputs, outputs) = (names(ins), names(outs));
    let mut b = BlockDef {
        name,
        and: TNorm::Minimum,
        or: SNorm::Maximum,
        implication: TNorm::Minimum,
        rules: vec![],
    };
    let (mut or_given, mut acc) = (false, None);
    loop {
        if p.eat_kw("END_RULEBLOCK") {
            return Ok((b, acc));
        }
        if p.eat_kw("AND") {
            p.expect_sym(":")?;
            let s = p.upper("MIN, PROD or BDIF")?;
            let (t, dual) = match s.as_str() {
                "MIN" => (TNorm::Minimum, SNorm::Maximum),
                "PROD" => (TNorm::Product, SNorm::ProbabilisticSum),
                "BDIF" => (TNorm::BoundedDifference, SNorm::BoundedSum),
                _ => {
                    p.k -= 1;
                    return Err(p.err("MIN, PROD or BDIF"));
                }
            };
            b.and = t;
            if !or_given {
                b.or = dual;
            }
            p.expect_sym(";")?;
        } else if p.eat_kw("OR") {
            p.expect_sym(":")?;
            let s = p.upper("MAX, ASUM or BSUM")?;
            b.or = match s.as_str() {
                "MAX" => SNorm::Maximum,
                "ASUM" | "PROBOR" => SNorm::ProbabilisticSum,
                "BSUM" => SNorm::BoundedSum,
                _ => {
                    p.k -= 1;
                    return Err(p.err("MAX, ASUM or BSUM"));
                }
            };
            or_given = true;
            p.expect_sym(";")?;
        } else if p.eat_kw("ACT") {
            p.expect_sym(":")?;
            let s = p.upper("MIN or PROD")?;
            b.implication = match s.as_str() {
                "MIN" => TNorm::Minimum,
                "PROD" => TNorm::Product,
                _ => {
                    p.k -= 1;
                    return Err(p.err("MIN or PROD"));
                }
            };
            p.expect_sym(";")?;
        } else if p.eat_kw("ACCU") {
            p.expect_sym(":")?;
            acc = Some(accu(p)?);
            p.expect_sym(";")?;
        } else if p.keyword("RULE") && rules_before + b.rules.len() == MAX_RULES {
            return Err(p.err(format!("at most {MAX_RULES} rules")));
        } else if p.eat_kw("RULE") {
            let _ = p
                .num("a rule number")
                .or_else(|_| p.ident("a rule name").map(|_| 0.0))?;
            p.expect_sym(":")?;
            p.expect_kw("IF")?;
            let antecedent = cond(p, &inputs)?;
            p.expect_kw("THEN")?;
            let mut conclusions = vec![];
            loop {
                let var = p.ident("an output variable")?;
                p.expect_kw("IS")?;
                let term = p.ident("a term")?;
                let (output, term) = find(p, &outputs, &var, &term, "output", 3)?;
                conclusions.push(ConclusionDef {
                    output,
                    term,
                    hedges: vec![],
                    complement: false,
                });
                if !p.eat_sym(",") {
                    break;
                }
            }
            let mut weight = 1.0;
            if p.eat_kw("WITH") {
                weight = p.num("a weight")?;
                if !(0.0..=1.0).contains(&weight) {
                    p.k -= 1;
                    return Err(p.err("a weight in [0, 1]"));
                }
            }
            p.expect_sym(";")?;
            b.rules.push(RuleDef {
                antecedent,
                conclusions,
                weight,
            });
        } else {
            return Err(p.err("AND, OR, ACT, ACCU, RULE or END_RULEBLOCK"));
        }
    }
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn expr(m: &Model, e: &Expr, parent_and: bool) -> Result<String, String> {
    Ok(match e {
        Expr::Is {
            input,
            term,
            hedges,
        } => {
            let v = &m.inputs[*input];
            let not = match hedges.as_slice() {
                [] => "",
                [Hedge::Not] => "NOT ",
                _ => return Err("FCL has NOT as its only hedge".into()),
            };
            format!("{} IS {not}{}", v.name, v.terms[*term].name)
        }
        Expr::And(a, b) => format!("{} AND {}", expr(m, a, true)?, expr(m, b, true)?),
        Expr::Or(a, b) => {
            let s = format!("{} OR {}", expr(m, a, false)?, expr(m, b, false)?);
            if parent_and { format!("({s})") } else { s }
        }
    })
}

/// Writes `model` as FCL; an error names what FCL cannot express.
pub fn write(model: &Model) -> Result<String, String> {
    crate::check::model(model)?;
    let mut o = vec![
        format!("FUNCTION_BLOCK {}", model.name)
            .trim_end()
            .to_string(),
        String::new(),
        "VAR_INPUT".to_string(),
    ];
    o.extend(
        model
            .inputs
            .iter()
            .map(|v| format!("    {} : REAL;", v.name)),
    );
    o.push("END_VAR".into());
    o.push("VAR_OUTPUT".into());
    o.extend(
        model
            .outputs
            .iter()
            .map(|v| format!("    {} : REAL;", v.name)),
    );
    o.push("END_VAR".into());
    let term = |t: &TermDef, sugeno: bool| -> Result<String, String> {
        if t.height != 1.0 {
            return Err(format!("term `{}`: FCL has no term heights", t.name));
        }
        let body = match &t.shape {
            ShapeDef::Points(p) => p
                .iter()
                .map(|q| format!("({}, {})", num(q[0]), num(q[1])))
                .collect::<Vec<_>>()
                .join(" "),
            ShapeDef::Linear(_) => {
                return Err(format!("term `{}`: FCL has no linear outputs", t.name));
            }
            ShapeDef::Fixed(s) => match *s {
                Shape::Triangle(a, b, c) => format!("trian {} {} {}", num(a), num(b), num(c)),
                Shape::Trapezoid(a, b, c, d) => {
                    format!("trape {} {} {} {}", num(a), num(b), num(c), num(d))
                }
                Shape::Gaussian(m, s) => format!("gauss {} {}", num(m), num(s)),
                Shape::Bell(c, w, s) => format!("gbell {} {} {}", num(w), num(s), num(c)),
                Shape::Sigmoid(i, s) => format!("sigm {} {}", num(s), num(i)),
                Shape::Singleton(x) => num(x),
                Shape::Constant(x) if sugeno => num(x),
                other => return Err(format!("term `{}`: FCL has no term like {other:?}", t.name)),
            },
        };
        Ok(format!("    TERM {} := {body};", t.name))
    };
    for v in &model.inputs {
        if !v.clamp {
            return Err("FCL inputs are always clamped".into());
        }
        o.push(String::new());
        o.push(format!("FUZZIFY {}", v.name));
        for t in &v.terms {
            o.push(term(t, false)?);
        }
        o.push(format!(
            "    RANGE := ({} .. {});",
            num(v.range.0),
            num(v.range.1)
        ));
        o.push("END_FUZZIFY".into());
    }
    for v in &model.outputs {
        if v.clamp {
            return Err("FCL does not clamp outputs".into());
        }
        o.push(String::new());
        o.push(format!("DEFUZZIFY {}", v.name));
        let sugeno = match v.method {
            Method::WeightedAverage => true,
            Method::WeightedSum => return Err("FCL has no weighted sum".into()),
            _ => false,
        };
        for t in &v.terms {
            o.push(term(t, sugeno)?);
        }
        let m = match v.method {
            Method::Centroid => "COG",
            Method::WeightedAverage => "COGS",
            Method::Bisector => "COA",
            Method::SmallestOfMaximum => "LM",
            Method::LargestOfMaximum => "RM",
            Method::MeanOfMaximum => "MM",
            Method::WeightedSum => "",
        };
        o.push(format!("    METHOD : {m};"));
        if !sugeno {
            let a = match v.aggregation {
                SNorm::Maximum => "MAX",
                SNorm::BoundedSum => "BSUM",
                SNorm::NormalizedSum => "NSUM",
                SNorm::ProbabilisticSum => "ASUM",
                SNorm::UnboundedSum => "SUM",
                other => return Err(format!("FCL has no accumulation {other:?}")),
            };
            o.push(format!("    ACCU : {a};"));
        } else if v.aggregation != SNorm::UnboundedSum {
            return Err("FCL singleton outputs add the degrees of a term".into());
        }
        o.push(format!(
            "    DEFAULT := {};",
            v.default.map_or("NC".into(), num)
        ));
        o.push(format!(
            "    RANGE := ({} .. {});",
            num(v.range.0),
            num(v.range.1)
        ));
        o.push("END_DEFUZZIFY".into());
    }
    for b in &model.blocks {
        o.push(String::new());
        o.push(format!("RULEBLOCK {}", b.name).trim_end().to_string());
        let and = match b.and {
            TNorm::Minimum => "MIN",
            TNorm::Product => "PROD",
            TNorm::BoundedDifference => "BDIF",
            other => return Err(format!("FCL has no AND {other:?}")),
        };
        let or = match b.or {
            SNorm::Maximum => "MAX",
            SNorm::ProbabilisticSum => "ASUM",
            SNorm::BoundedSum => "BSUM",
            other => return Err(format!("FCL has no OR {other:?}")),
        };
        let act = match b.implication {
            TNorm::Minimum => "MIN",
            TNorm::Product => "PROD",
            other => return Err(format!("FCL has no ACT {other:?}")),
        };
        o.push(format!("    AND : {and};"));
        o.push(format!("    OR : {or};"));
        o.push(format!("    ACT : {act};"));
        for (k, r) in b.rules.iter().enumerate() {
            let mut c = vec![];
            for x in &r.conclusions {
                if x.complement || !x.hedges.is_empty() {
                    return Err("FCL conclusions have no hedges and no complement".into());
                }
                let v = &model.outputs[x.output];
                c.push(format!("{} IS {}", v.name, v.terms[x.term].name));
            }
            let w = if r.weight != 1.0 {
                format!(" WITH {}", num(r.weight))
            } else {
                String::new()
            };
            o.push(format!(
                "    RULE {} : IF {} THEN {}{w};",
                k + 1,
                expr(model, &r.antecedent, false)?,
                c.join(", ")
            ));
        }
        o.push("END_RULEBLOCK".into());
    }
    o.push(String::new());
    o.push("END_FUNCTION_BLOCK".into());
    o.push(String::new());
    Ok(o.join("\n"))
}

#[cfg(test)]
mod tests;
