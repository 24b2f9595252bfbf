//! What a [`Model`] may hold, whichever reader or program made it: names that every format
//! writes and reads back, at least one input and one output, and bounds on its size. The
//! readers check each rule where they read it (the error points at the text), [`System::new`]
//! and the writers check the whole model, so no reader accepts what a writer refuses and no
//! writer writes what a reader refuses.
//!
//! [`System::new`]: crate::System::new

use std::collections::HashSet;

use crate::model::{Model, ShapeDef, TermDef};

/// Most inputs, and most outputs, of a system.
pub const MAX_VARIABLES: usize = 256;
/// Most terms of one variable.
pub const MAX_TERMS: usize = 4096;
/// Most points of one point-list term (FLL `Discrete`, FCL `(x, y)` lists).
pub const MAX_POINTS: usize = 65_536;
/// Most rules of a system (all blocks together).
pub const MAX_RULES: usize = 65_536;

/// The words no name may be, in any case: the rule words and hedges of FLL and FCL and the
/// keywords of FCL, which its reader takes for what they mean wherever they stand.
const RESERVED: [&str; 32] = [
    "if",
    "is",
    "and",
    "or",
    "then",
    "with",
    "not",
    "very",
    "somewhat",
    "extremely",
    "seldom",
    "any",
    "function_block",
    "end_function_block",
    "var_input",
    "var_output",
    "end_var",
    "real",
    "fuzzify",
    "end_fuzzify",
    "defuzzify",
    "end_defuzzify",
    "ruleblock",
    "end_ruleblock",
    "term",
    "range",
    "method",
    "default",
    "nc",
    "act",
    "accu",
    "rule",
];

/// What a name must be, as an error's "expected".
pub const NAME: &str = "a name of ASCII letters, digits and `_` that does not start with a \
                        digit and is no keyword (if, is, and, or, then, with, not, hedges, FCL's)";

/// Whether `name` can name a system, variable, term or rule block: an FCL identifier
/// (`[A-Za-z_][A-Za-z0-9_]*`, the narrowest of the three formats) that is no
/// reserved word: a rule word or hedge of FLL and FCL (`if`, `is`, `and`, `or`, `then`,
/// `with`, `not`, `very`, …) or an FCL keyword, in any case. The empty name is not one (a
/// system and a block may be unnamed: their readers and writers handle that apart).
pub fn is_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !RESERVED.iter().any(|r| r.eq_ignore_ascii_case(name))
}

/// An error naming `what` if `name` cannot name one (see [`is_name`]).
pub(crate) fn name(what: &str, name: &str) -> Result<(), String> {
    if is_name(name) {
        Ok(())
    } else {
        Err(format!("{what} `{name}`: expected {NAME}"))
    }
}

/// `model` if it passes [`model`], else an error about the whole file: what a reader returns
/// last, so that no reader accepts what a writer would refuse (each reader checks the rules
/// where it reads them first, with a precise position).
pub(crate) fn whole(file: &str, m: Model) -> Result<Model, crate::ParseError> {
    model(&m).map_err(|e| crate::ParseError {
        file: file.to_string(),
        line: 1,
        column: 1,
        expected: "a system every format writes and reads back".into(),
        found: e,
    })?;
    Ok(m)
}

/// `Err` if the point list of `t` is longer than [`MAX_POINTS`].
fn points(t: &TermDef) -> Result<(), String> {
    match &t.shape {
        ShapeDef::Points(p) if p.len() > MAX_POINTS => Err(format!(
            "term `{}`: {} points, more than the bound of {MAX_POINTS}",
            t.name,
            p.len()
        )),
        _ => Ok(()),
    }
}

/// Checks the whole model: names ([`is_name`], variables and the terms of a variable named
/// apart), at least one input and one output, and the bounds ([`MAX_VARIABLES`],
/// [`MAX_TERMS`], [`MAX_POINTS`], [`MAX_RULES`]); the error names what is wrong.
pub fn model(m: &Model) -> Result<(), String> {
    if !m.name.is_empty() {
        name("system", &m.name)?;
    }
    if m.inputs.is_empty() || m.outputs.is_empty() {
        return Err(format!(
            "a system needs at least one input and one output, this one has {} and {}",
            m.inputs.len(),
            m.outputs.len()
        ));
    }
    for (kind, n) in [("inputs", m.inputs.len()), ("outputs", m.outputs.len())] {
        if n > MAX_VARIABLES {
            return Err(format!(
                "{n} {kind}, more than the bound of {MAX_VARIABLES}"
            ));
        }
    }
    let variables = m
        .inputs
        .iter()
        .map(|v| (&v.name, &v.terms, false))
        .chain(m.outputs.iter().map(|v| (&v.name, &v.terms, true)));
    let mut seen = HashSet::new();
    for (v, terms, output) in variables {
        name("variable", v)?;
        if !seen.insert(v.as_str()) {
            return Err(format!("variable `{v}`: a second variable of that name"));
        }
        if output && terms.is_empty() {
            return Err(format!(
                "output `{v}`: no term (an output with no term has no value)"
            ));
        }
        if terms.len() > MAX_TERMS {
            return Err(format!(
                "variable `{v}`: {} terms, more than the bound of {MAX_TERMS}",
                terms.len()
            ));
        }
        let mut seen = HashSet::new();
        for t in terms {
            name("term", &t.name)?;
            if !seen.insert(t.name.as_str()) {
                return Err(format!(
                    "variable `{v}`: a second term `{}` (rules name terms)",
                    t.name
                ));
            }
            points(t)?;
        }
    }
    for v in &m.outputs {
        let sugeno = |t: &TermDef| {
            matches!(
                t.shape,
                ShapeDef::Linear(_) | ShapeDef::Fixed(twinworm_fuzzy::fis::Shape::Constant(_))
            )
        };
        // Formats tell the kind of an output by its method or by its terms: both must agree.
        if v.terms.iter().any(|t| sugeno(t) != v.method.is_sugeno()) {
            return Err(format!(
                "output `{}`: a weighted-average/sum defuzzifier needs constant or linear terms, \
                 the others membership shapes",
                v.name
            ));
        }
    }
    let rules: usize = m.blocks.iter().map(|b| b.rules.len()).sum();
    if rules > MAX_RULES {
        return Err(format!("{rules} rules, more than the bound of {MAX_RULES}"));
    }
    for b in &m.blocks {
        if !b.name.is_empty() {
            name("rule block", &b.name)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
