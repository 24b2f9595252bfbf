//! The fuzzylite language (FLL): reader and writer.
//!
//! An FLL file is a list of sections, one line each header (`Engine:`, `InputVariable:`,
//! `OutputVariable:`, `RuleBlock:`) followed by indented `key: value` lines; `#` starts a
//! comment. Terms are `term: NAME TYPE PARAMETERS... [HEIGHT]`, rules
//! `rule: if ANTECEDENT then CONCLUSIONS [with WEIGHT]`, where an antecedent is propositions
//! `VARIABLE is [HEDGE...] TERM` joined by `and` (binding tighter) and `or`, with
//! parentheses, and conclusions are propositions joined by `and`.
//!
//! What the reader does not accept, with an error at its position: `Function` and
//! `Activated`/`Aggregated` terms, Tsukamoto defuzzification, `lock-previous: true` (the
//! output would depend on the previous evaluation), activation methods other than
//! `General`, propositions about output variables (chained systems) and disabled variables.
//! Semantics follow fuzzylite: inputs are clamped only with `lock-range: true`; a
//! consequent's hedges modify the rule's degree, and, as fuzzylite applies them in turn to
//! one degree, the hedges of each conclusion include those of the conclusions before it.

use twinworm_fuzzy::fis::{Hedge, Method, SNorm, Shape, TNorm};

use crate::model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, TermDef,
};
use std::collections::{HashMap, HashSet};

use crate::check::{MAX_POINTS, MAX_RULES, MAX_TERMS, MAX_VARIABLES, NAME, is_name};
use crate::text::{Here, ParseError, Word, words};

fn tnorm(name: &str) -> Option<Option<TNorm>> {
    Some(Some(match name {
        "none" => return Some(None),
        "Minimum" => TNorm::Minimum,
        "AlgebraicProduct" => TNorm::Product,
        "BoundedDifference" => TNorm::BoundedDifference,
        "DrasticProduct" => TNorm::DrasticProduct,
        "EinsteinProduct" => TNorm::EinsteinProduct,
        "HamacherProduct" => TNorm::HamacherProduct,
        "NilpotentMinimum" => TNorm::NilpotentMinimum,
        _ => return None,
    }))
}

fn tnorm_name(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "Minimum",
        TNorm::Product => "AlgebraicProduct",
        TNorm::BoundedDifference => "BoundedDifference",
        TNorm::DrasticProduct => "DrasticProduct",
        TNorm::EinsteinProduct => "EinsteinProduct",
        TNorm::HamacherProduct => "HamacherProduct",
        TNorm::NilpotentMinimum => "NilpotentMinimum",
    }
}

fn snorm(name: &str) -> Option<Option<SNorm>> {
    Some(Some(match name {
        "none" => return Some(None),
        "Maximum" => SNorm::Maximum,
        "AlgebraicSum" => SNorm::ProbabilisticSum,
        "BoundedSum" => SNorm::BoundedSum,
        "DrasticSum" => SNorm::DrasticSum,
        "EinsteinSum" => SNorm::EinsteinSum,
        "HamacherSum" => SNorm::HamacherSum,
        "NilpotentMaximum" => SNorm::NilpotentMaximum,
        "NormalizedSum" => SNorm::NormalizedSum,
        "UnboundedSum" => SNorm::UnboundedSum,
        _ => return None,
    }))
}

fn snorm_name(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "Maximum",
        SNorm::ProbabilisticSum => "AlgebraicSum",
        SNorm::BoundedSum => "BoundedSum",
        SNorm::DrasticSum => "DrasticSum",
        SNorm::EinsteinSum => "EinsteinSum",
        SNorm::HamacherSum => "HamacherSum",
        SNorm::NilpotentMaximum => "NilpotentMaximum",
        SNorm::NormalizedSum => "NormalizedSum",
        SNorm::UnboundedSum => "UnboundedSum",
    }
}

fn hedge(name: &str) -> Option<Hedge> {
    Some(match name {
        "not" => Hedge::Not,
        "very" => Hedge::Very,
        "somewhat" => Hedge::Somewhat,
        "extremely" => Hedge::Extremely,
        "seldom" => Hedge::Seldom,
        "any" => Hedge::Any,
        _ => return None,
    })
}

fn hedge_name(h: Hedge) -> &'static str {
    match h {
        Hedge::None => "",
        Hedge::Not => "not",
        Hedge::Very => "very",
        Hedge::Somewhat => "somewhat",
        Hedge::Extremely => "extremely",
        Hedge::Seldom => "seldom",
        Hedge::Any => "any",
    }
}

const TERM_TYPES: &str = "a term type (Triangle, Trapezoid, Rectangle, Ramp, Discrete, Gaussian, \
GaussianProduct, Bell, Sigmoid, SigmoidDifference, SigmoidProduct, SShape, ZShape, PiShape, \
Cosine, Spike, Concave, Binary, SemiEllipse, Arc, Constant, Linear)";

/// Parses a term's `TYPE PARAMETERS... [HEIGHT]`.
fn term(
    here: &Here<'_>,
    name: &str,
    kind: Word<'_>,
    params: &[Word<'_>],
) -> Result<TermDef, ParseError> {
    const KNOWN: [&str; 22] = [
        "Triangle",
        "Trapezoid",
        "Rectangle",
        "Ramp",
        "Discrete",
        "Gaussian",
        "GaussianProduct",
        "Bell",
        "Sigmoid",
        "SigmoidDifference",
        "SigmoidProduct",
        "SShape",
        "ZShape",
        "PiShape",
        "Cosine",
        "Spike",
        "Concave",
        "Binary",
        "SemiEllipse",
        "Arc",
        "Constant",
        "Linear",
    ];
    if !KNOWN.contains(&kind.text) {
        return Err(here.error(kind.column, TERM_TYPES, format!("`{}`", kind.text)));
    }
    // A Binary term's direction is the one term parameter fuzzylite writes as `inf`/`-inf`.
    let nums = params
        .iter()
        .enumerate()
        .map(|(k, w)| match (kind.text, k, w.text) {
            ("Binary", 1, "inf" | "+inf") => Ok(f64::INFINITY),
            ("Binary", 1, "-inf") => Ok(f64::NEG_INFINITY),
            _ => here.number(*w, "a number"),
        })
        .collect::<Result<Vec<f64>, _>>()?;
    let end_col = params
        .last()
        .map_or(kind.column + kind.text.len(), |w| w.column);
    let arity = |n: usize, height: bool| -> Result<(Vec<f64>, f64), ParseError> {
        if nums.len() == n {
            Ok((nums.clone(), 1.0))
        } else if height && nums.len() == n + 1 {
            Ok((nums[..n].to_vec(), nums[n]))
        } else {
            Err(here.error(
                end_col,
                format!(
                    "{n} parameters{} for {}",
                    if height { " (and a height)" } else { "" },
                    kind.text
                ),
                format!("{}", nums.len()),
            ))
        }
    };
    let fixed = |shape| ShapeDef::Fixed(shape);
    let (shape, height) = match kind.text {
        "Triangle" => {
            let (p, h) = arity(3, true)?;
            (fixed(Shape::Triangle(p[0], p[1], p[2])), h)
        }
        "Trapezoid" => {
            let (p, h) = arity(4, true)?;
            (fixed(Shape::Trapezoid(p[0], p[1], p[2], p[3])), h)
        }
        "Rectangle" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Rectangle(p[0].min(p[1]), p[0].max(p[1]))), h)
        }
        "Ramp" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Ramp(p[0], p[1])), h)
        }
        "Gaussian" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Gaussian(p[0], p[1])), h)
        }
        "GaussianProduct" => {
            let (p, h) = arity(4, true)?;
            (fixed(Shape::Gaussian2(p[0], p[1], p[2], p[3])), h)
        }
        "Bell" => {
            let (p, h) = arity(3, true)?;
            (fixed(Shape::Bell(p[0], p[1], p[2])), h)
        }
        "Sigmoid" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Sigmoid(p[0], p[1])), h)
        }
        "SigmoidDifference" => {
            let (p, h) = arity(4, true)?;
            (fixed(Shape::SigmoidDifference(p[0], p[1], p[2], p[3])), h)
        }
        "SigmoidProduct" => {
            let (p, h) = arity(4, true)?;
            (fixed(Shape::SigmoidProduct(p[0], p[1], p[2], p[3])), h)
        }
        "SShape" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::SShape(p[0], p[1])), h)
        }
        "ZShape" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::ZShape(p[0], p[1])), h)
        }
        "PiShape" => {
            let (p, h) = arity(4, true)?;
            (fixed(Shape::PiShape(p[0], p[1], p[2], p[3])), h)
        }
        "Cosine" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Cosine(p[0], p[1])), h)
        }
        "Spike" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Spike(p[0], p[1])), h)
        }
        "Concave" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Concave(p[0], p[1])), h)
        }
        "SemiEllipse" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::SemiEllipse(p[0].min(p[1]), p[0].max(p[1]))), h)
        }
        "Arc" => {
            let (p, h) = arity(2, true)?;
            (fixed(Shape::Arc(p[0], p[1])), h)
        }
        "Binary" => {
            let (p, h) = arity(2, true)?;
            let rising = p[1] > p[0];
            (
                fixed(Shape::Binary {
                    start: p[0],
                    rising,
                }),
                h,
            )
        }
        "Constant" => {
            let (p, _) = arity(1, false)?;
            (fixed(Shape::Constant(p[0])), 1.0)
        }
        "Linear" => (ShapeDef::Linear(nums.clone()), 1.0),
        "Discrete" => {
            let (pairs, h) = if nums.len() % 2 == 1 {
                (&nums[..nums.len() - 1], nums[nums.len() - 1])
            } else {
                (&nums[..], 1.0)
            };
            if pairs.is_empty() {
                return Err(here.error(end_col, "pairs `x y` for Discrete", "none"));
            }
            if pairs.len() > 2 * MAX_POINTS {
                return Err(here.error(
                    params[2 * MAX_POINTS].column,
                    format!("at most {MAX_POINTS} points in a Discrete term"),
                    format!("{} points", pairs.len() / 2),
                ));
            }
            (
                ShapeDef::Points(
                    pairs
                        .chunks(2)
                        .map(|c| [c[0], c.get(1).copied().unwrap_or(0.0)])
                        .collect(),
                ),
                h,
            )
        }
        other => return Err(here.error(kind.column, TERM_TYPES, format!("`{other}`"))),
    };
    Ok(TermDef {
        name: name.to_string(),
        shape,
        height,
    })
}

enum Section {
    None,
    Input(usize),
    Output(usize),
    Block(usize),
}

/// Where each output's `defuzzifier:` line and block's `implication:` line are, to check
/// them once the file is read.
struct Pending<'f> {
    rule_lines: Vec<(usize, usize, String, Here<'f>, usize)>,
    sugeno_none_aggregation: Vec<usize>,
}

/// Reads an FLL text (`file` names it in errors).
pub fn parse(file: &str, text: &str) -> Result<Model, ParseError> {
    let mut model = Model {
        name: String::new(),
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
    };
    let mut section = Section::None;
    let mut pending = Pending {
        rule_lines: vec![],
        sugeno_none_aggregation: vec![],
    };
    // Blocks whose implication/conjunction/disjunction is `none`.
    let mut block_none: Vec<[bool; 3]> = vec![];
    // The variables' names, and the term names of the variable being read.
    let mut variables: HashSet<String> = HashSet::new();
    let mut terms_here: HashSet<String> = HashSet::new();
    // The line of each variable's header (inputs, then outputs), for a missing `range:`.
    let (mut input_lines, mut output_lines) = (vec![], vec![]);
    let mut output_aggregation_none: Vec<bool> = vec![];
    for (n, raw) in text.lines().enumerate() {
        let here = Here { file, line: n + 1 };
        let line = raw.split('#').next().unwrap_or("");
        let ws = words(line);
        let Some(&key) = ws.first() else { continue };
        let rest = &ws[1..];
        let need = |i: usize, what: &str| -> Result<Word<'_>, ParseError> {
            rest.get(i).copied().ok_or_else(|| {
                here.error(
                    line.chars().count() + 1,
                    what.to_string(),
                    "the end of the line",
                )
            })
        };
        // A name (a variable's, a term's: one word) or an optional one (the engine's and a
        // block's: the rest of the line, maybe empty).
        let named = |w: Word<'_>| -> Result<String, ParseError> {
            if is_name(w.text) {
                Ok(w.text.to_string())
            } else {
                Err(here.error(w.column, NAME, format!("`{}`", w.text)))
            }
        };
        let optional_name = || -> Result<String, ParseError> {
            match rest {
                [] => Ok(String::new()),
                [w] => named(*w),
                [_, w, ..] => Err(here.error(
                    w.column,
                    "the end of the line (a name is one word)",
                    format!("`{}`", w.text),
                )),
            }
        };
        let variable = |variables: &mut HashSet<String>| -> Result<String, ParseError> {
            let w = need(0, "a variable name")?;
            let name = named(w)?;
            if let Some(extra) = rest.get(1) {
                return Err(here.error(
                    extra.column,
                    "the end of the line (a name is one word)",
                    format!("`{}`", extra.text),
                ));
            }
            if !variables.insert(name.clone()) {
                return Err(here.error(
                    w.column,
                    "a variable name not used before",
                    format!("`{name}` again"),
                ));
            }
            Ok(name)
        };
        let boolean = |w: Word<'_>| -> Result<bool, ParseError> {
            match w.text {
                "true" => Ok(true),
                "false" => Ok(false),
                t => Err(here.error(w.column, "`true` or `false`", format!("`{t}`"))),
            }
        };
        match key.text {
            "Engine:" => {
                model.name = optional_name()?;
                section = Section::None;
            }
            "InputVariable:" => {
                let name = variable(&mut variables)?;
                if model.inputs.len() == MAX_VARIABLES {
                    return Err(here.error(
                        key.column,
                        format!("at most {MAX_VARIABLES} inputs"),
                        "another",
                    ));
                }
                terms_here.clear();
                input_lines.push(n + 1);
                model.inputs.push(InputDef {
                    name,
                    range: (f64::NAN, f64::NAN),
                    clamp: false,
                    terms: vec![],
                });
                section = Section::Input(model.inputs.len() - 1);
            }
            "OutputVariable:" => {
                let name = variable(&mut variables)?;
                if model.outputs.len() == MAX_VARIABLES {
                    return Err(here.error(
                        key.column,
                        format!("at most {MAX_VARIABLES} outputs"),
                        "another",
                    ));
                }
                terms_here.clear();
                output_lines.push(n + 1);
                model.outputs.push(OutputDef {
                    name,
                    range: (f64::NAN, f64::NAN),
                    clamp: false,
                    aggregation: SNorm::Maximum,
                    method: Method::Centroid,
                    default: None,
                    terms: vec![],
                });
                output_aggregation_none.push(false);
                section = Section::Output(model.outputs.len() - 1);
            }
            "RuleBlock:" => {
                model.blocks.push(BlockDef {
                    name: optional_name()?,
                    and: TNorm::Minimum,
                    or: SNorm::Maximum,
                    implication: TNorm::Minimum,
                    rules: vec![],
                });
                block_none.push([false; 3]);
                section = Section::Block(model.blocks.len() - 1);
            }
            "description:" => {}
            "enabled:" => {
                let w = need(0, "`true` or `false`")?;
                if !boolean(w)? {
                    if let Section::Block(b) = section {
                        // A disabled block contributes nothing: drop its rules as they come.
                        block_none[b] = [true; 3];
                        model.blocks[b].name = format!("\u{0}disabled {}", model.blocks[b].name);
                    } else {
                        return Err(here.error(
                            w.column,
                            "an enabled variable (`true`)",
                            "`false`",
                        ));
                    }
                }
            }
            "range:" => {
                let lo = here.number(need(0, "the range's lower end")?, "a number")?;
                let hi = here.number(need(1, "the range's upper end")?, "a number")?;
                match section {
                    Section::Input(i) => model.inputs[i].range = (lo, hi),
                    Section::Output(o) => model.outputs[o].range = (lo, hi),
                    _ => {
                        return Err(here.error(
                            key.column,
                            "`range:` inside a variable",
                            "`range:`",
                        ));
                    }
                }
            }
            "lock-range:" => {
                let b = boolean(need(0, "`true` or `false`")?)?;
                match section {
                    Section::Input(i) => model.inputs[i].clamp = b,
                    Section::Output(o) => model.outputs[o].clamp = b,
                    _ => {
                        return Err(here.error(
                            key.column,
                            "`lock-range:` inside a variable",
                            "`lock-range:`",
                        ));
                    }
                }
            }
            "lock-previous:" => {
                let w = need(0, "`true` or `false`")?;
                if boolean(w)? {
                    return Err(here.error(
                        w.column,
                        "`false` (an output that holds its previous value is not supported)",
                        "`true`",
                    ));
                }
            }
            "aggregation:" => {
                let w = need(0, "an s-norm or `none`")?;
                let Section::Output(o) = section else {
                    return Err(here.error(
                        key.column,
                        "`aggregation:` inside an output",
                        "`aggregation:`",
                    ));
                };
                match snorm(w.text) {
                    Some(Some(s)) => model.outputs[o].aggregation = s,
                    Some(None) => {
                        model.outputs[o].aggregation = SNorm::UnboundedSum;
                        output_aggregation_none[o] = true;
                        pending.sugeno_none_aggregation.push(o);
                    }
                    None => {
                        return Err(here.error(
                            w.column,
                            "an s-norm (Maximum, AlgebraicSum, ...) or `none`",
                            format!("`{}`", w.text),
                        ));
                    }
                }
            }
            "defuzzifier:" => {
                let w = need(0, "a defuzzifier")?;
                let Section::Output(o) = section else {
                    return Err(here.error(
                        key.column,
                        "`defuzzifier:` inside an output",
                        "`defuzzifier:`",
                    ));
                };
                let method = match w.text {
                    "Centroid" => Method::Centroid,
                    "Bisector" => Method::Bisector,
                    "MeanOfMaximum" => Method::MeanOfMaximum,
                    "SmallestOfMaximum" => Method::SmallestOfMaximum,
                    "LargestOfMaximum" => Method::LargestOfMaximum,
                    "WeightedAverage" | "WeightedSum" => {
                        if let Some(t) = rest.get(1)
                            && !matches!(t.text, "TakagiSugeno" | "Automatic")
                        {
                            return Err(here.error(t.column, "`TakagiSugeno` or `Automatic` (Tsukamoto is not supported)", format!("`{}`", t.text)));
                        }
                        if w.text == "WeightedSum" { Method::WeightedSum } else { Method::WeightedAverage }
                    }
                    t => return Err(here.error(w.column, "a defuzzifier (Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum, WeightedAverage, WeightedSum)", format!("`{t}`"))),
                };
                model.outputs[o].method = method;
            }
            "default:" => {
                // `nan` (fuzzylite's spelling of "no value") is the one word read as a default.
                let w = need(0, "a number or `nan`")?;
                let v = match w.text {
                    "nan" | "NaN" => f64::NAN,
                    _ => here.number(w, "a number or `nan`")?,
                };
                let Section::Output(o) = section else {
                    return Err(here.error(
                        key.column,
                        "`default:` inside an output",
                        "`default:`",
                    ));
                };
                model.outputs[o].default = (!v.is_nan()).then_some(v);
            }
            "term:" => {
                let name = need(0, "a term name")?;
                let kind = need(1, "a term type")?;
                let count = match section {
                    Section::Input(i) => model.inputs[i].terms.len(),
                    Section::Output(o) => model.outputs[o].terms.len(),
                    _ => {
                        return Err(here.error(key.column, "`term:` inside a variable", "`term:`"));
                    }
                };
                if count == MAX_TERMS {
                    return Err(here.error(
                        key.column,
                        format!("at most {MAX_TERMS} terms in a variable"),
                        "another",
                    ));
                }
                named(name)?;
                // Rules name terms: a second term of the same name would be ambiguous.
                if !terms_here.insert(name.text.to_string()) {
                    return Err(here.error(
                        name.column,
                        "a term name not used before in this variable",
                        format!("`{}` again", name.text),
                    ));
                }
                let t = term(&here, name.text, kind, &rest[2..])?;
                match section {
                    Section::Input(i) => model.inputs[i].terms.push(t),
                    Section::Output(o) => model.outputs[o].terms.push(t),
                    _ => {
                        return Err(here.error(key.column, "`term:` inside a variable", "`term:`"));
                    }
                }
            }
            "conjunction:" | "disjunction:" | "implication:" => {
                let w = need(0, "a norm or `none`")?;
                let Section::Block(b) = section else {
                    return Err(here.error(
                        key.column,
                        format!("`{}` inside a rule block", key.text),
                        format!("`{}`", key.text),
                    ));
                };
                let bad = || here.error(w.column, "a norm or `none`", format!("`{}`", w.text));
                let blk = &mut model.blocks[b];
                match key.text {
                    "conjunction:" => match tnorm(w.text).ok_or_else(bad)? {
                        Some(t) => blk.and = t,
                        None => block_none[b][0] = true,
                    },
                    "disjunction:" => match snorm(w.text).ok_or_else(bad)? {
                        Some(s) => blk.or = s,
                        None => block_none[b][1] = true,
                    },
                    _ => match tnorm(w.text).ok_or_else(bad)? {
                        Some(t) => blk.implication = t,
                        None => block_none[b][2] = true,
                    },
                }
            }
            "activation:" => {
                let w = need(0, "an activation method")?;
                if w.text != "General" {
                    return Err(here.error(
                        w.column,
                        "`General` (the only activation method supported)",
                        format!("`{}`", w.text),
                    ));
                }
            }
            "rule:" => {
                let Section::Block(b) = section else {
                    return Err(here.error(key.column, "`rule:` inside a rule block", "`rule:`"));
                };
                let start = rest.first().map_or(key.column, |w| w.column);
                if pending.rule_lines.len() == MAX_RULES {
                    return Err(here.error(
                        key.column,
                        format!("at most {MAX_RULES} rules"),
                        "another",
                    ));
                }
                pending
                    .rule_lines
                    .push((b, start, line.to_string(), here, n));
            }
            other => {
                return Err(here.error(key.column, "a section (Engine:, InputVariable:, OutputVariable:, RuleBlock:) or a known key", format!("`{other}`")));
            }
        }
    }
    if model.inputs.is_empty() || model.outputs.is_empty() {
        let here = Here { file, line: 1 };
        return Err(here.error(
            1,
            "an `InputVariable:` and an `OutputVariable:` (a system)",
            format!(
                "{} inputs and {} outputs",
                model.inputs.len(),
                model.outputs.len()
            ),
        ));
    }
    // fuzzylite's default range is unbounded, which no system here has: `range:` is needed.
    let ranges = model.inputs.iter().map(|v| (&v.name, v.range));
    let ranges = ranges.chain(model.outputs.iter().map(|v| (&v.name, v.range)));
    for ((name, (lo, hi)), line) in ranges.zip(input_lines.iter().chain(&output_lines)) {
        if lo.is_nan() || hi.is_nan() {
            let here = Here { file, line: *line };
            return Err(here.error(1, format!("`range:` in `{name}`"), "none"));
        }
    }
    for (v, line) in model.outputs.iter().zip(&output_lines) {
        if v.terms.is_empty() {
            let here = Here { file, line: *line };
            let what = format!(
                "a `term:` in `{}` (an output with no term has no value)",
                v.name
            );
            return Err(here.error(1, what, "none"));
        }
    }
    let names = (Names::of(&model, true), Names::of(&model, false));
    let mut rules = Vec::with_capacity(pending.rule_lines.len());
    for (b, _start, line, here, _) in std::mem::take(&mut pending.rule_lines) {
        let ws = words(&line);
        let rule = parse_rule(&here, &names, &ws[1..])?;
        let none = block_none[b];
        let disabled = model.blocks[b].name.starts_with('\u{0}');
        if disabled {
            continue;
        }
        let uses = |e: &Expr, and: bool| -> bool { uses_op(e, and) };
        if none[0] && uses(&rule.antecedent, true) {
            return Err(here.error(
                ws[0].column,
                "a conjunction for a rule with `and`",
                "`conjunction: none`",
            ));
        }
        if none[1] && uses(&rule.antecedent, false) {
            return Err(here.error(
                ws[0].column,
                "a disjunction for a rule with `or`",
                "`disjunction: none`",
            ));
        }
        if none[2] {
            for c in &rule.conclusions {
                if !model.outputs[c.output].method.is_sugeno() {
                    return Err(here.error(
                        ws[0].column,
                        "an implication for a rule with a Mamdani output",
                        "`implication: none`",
                    ));
                }
            }
        }
        rules.push((b, rule));
    }
    drop(names);
    for (b, rule) in rules {
        model.blocks[b].rules.push(rule);
    }
    model.blocks.retain(|b| !b.name.starts_with('\u{0}'));
    for (o, out) in model.outputs.iter().enumerate() {
        if output_aggregation_none[o] && !out.method.is_sugeno() {
            return Err(ParseError {
                file: file.to_string(),
                line: 0,
                column: 0,
                expected: format!("an aggregation for the Mamdani output `{}`", out.name),
                found: "`aggregation: none`".into(),
            });
        }
    }
    crate::check::whole(file, model)
}

fn uses_op(e: &Expr, and: bool) -> bool {
    match e {
        Expr::Is { .. } => false,
        Expr::And(a, b) => and || uses_op(a, and) || uses_op(b, and),
        Expr::Or(a, b) => !and || uses_op(a, and) || uses_op(b, and),
    }
}

/// The variables of one kind and their terms, by name: what rules look names up in (in
/// constant time, so reading is linear in the rules and terms).
struct Names<'m> {
    variables: HashMap<&'m str, usize>,
    terms: Vec<(&'m str, HashMap<&'m str, usize>)>,
}

impl<'m> Names<'m> {
    fn of(model: &'m Model, inputs: bool) -> Self {
        let vars: Vec<(&str, Vec<&str>)> = if inputs {
            let terms = |v: &'m InputDef| v.terms.iter().map(|t| t.name.as_str()).collect();
            model
                .inputs
                .iter()
                .map(|v| (v.name.as_str(), terms(v)))
                .collect()
        } else {
            let terms = |v: &'m OutputDef| v.terms.iter().map(|t| t.name.as_str()).collect();
            model
                .outputs
                .iter()
                .map(|v| (v.name.as_str(), terms(v)))
                .collect()
        };
        Self {
            variables: vars.iter().enumerate().map(|(k, (n, _))| (*n, k)).collect(),
            terms: vars
                .into_iter()
                .map(|(n, ts)| (n, ts.into_iter().enumerate().map(|(k, t)| (t, k)).collect()))
                .collect(),
        }
    }
}

/// A proposition `VAR is HEDGE* TERM` starting at `ws[*i]`; names are looked up in `vars`.
fn proposition(
    here: &Here<'_>,
    ws: &[Word<'_>],
    i: &mut usize,
    vars: &Names<'_>,
    role: &str,
) -> Result<(usize, usize, Vec<Hedge>), ParseError> {
    let end = ws.last().map_or(1, |w| w.column + w.text.len());
    let at = |i: usize| ws.get(i).copied();
    let v = at(*i)
        .ok_or_else(|| here.error(end, format!("an {role} variable"), "the end of the rule"))?;
    let (var, (var_name, terms)) = vars
        .variables
        .get(v.text)
        .and_then(|&k| Some((k, vars.terms.get(k)?)))
        .ok_or_else(|| {
            here.error(
                v.column,
                format!("an {role} variable"),
                format!("`{}`", v.text),
            )
        })?;
    *i += 1;
    match at(*i) {
        Some(w) if w.text == "is" => *i += 1,
        Some(w) => return Err(here.error(w.column, "`is`", format!("`{}`", w.text))),
        None => return Err(here.error(end, "`is`", "the end of the rule")),
    }
    let mut hedges = vec![];
    loop {
        let w = at(*i).ok_or_else(|| here.error(end, "a term", "the end of the rule"))?;
        if let Some(h) = hedge(w.text)
            && !terms.contains_key(w.text)
        {
            hedges.push(h);
            *i += 1;
            continue;
        }
        let term = *terms.get(w.text).ok_or_else(|| {
            here.error(
                w.column,
                format!("a term of `{var_name}`"),
                format!("`{}`", w.text),
            )
        })?;
        *i += 1;
        // Written outermost first; applied innermost first.
        hedges.reverse();
        return Ok((var, term, hedges));
    }
}

/// `or`-level expression.
fn expr_or(
    here: &Here<'_>,
    ws: &[Word<'_>],
    i: &mut usize,
    vars: &Names<'_>,
) -> Result<Expr, ParseError> {
    let mut left = expr_and(here, ws, i, vars)?;
    while ws.get(*i).is_some_and(|w| w.text == "or") {
        *i += 1;
        let right = expr_and(here, ws, i, vars)?;
        left = Expr::Or(Box::new(left), Box::new(right));
    }
    Ok(left)
}

fn expr_and(
    here: &Here<'_>,
    ws: &[Word<'_>],
    i: &mut usize,
    vars: &Names<'_>,
) -> Result<Expr, ParseError> {
    let mut left = atom(here, ws, i, vars)?;
    while ws.get(*i).is_some_and(|w| w.text == "and") {
        *i += 1;
        let right = atom(here, ws, i, vars)?;
        left = Expr::And(Box::new(left), Box::new(right));
    }
    Ok(left)
}

fn atom(
    here: &Here<'_>,
    ws: &[Word<'_>],
    i: &mut usize,
    vars: &Names<'_>,
) -> Result<Expr, ParseError> {
    if ws.get(*i).is_some_and(|w| w.text == "(") {
        *i += 1;
        let e = expr_or(here, ws, i, vars)?;
        match ws.get(*i) {
            Some(w) if w.text == ")" => {
                *i += 1;
                Ok(e)
            }
            Some(w) => Err(here.error(w.column, "`)`", format!("`{}`", w.text))),
            None => Err(here.error(
                ws.last().map_or(1, |w| w.column + w.text.len()),
                "`)`",
                "the end of the rule",
            )),
        }
    } else {
        let (input, term, hedges) = proposition(here, ws, i, vars, "input")?;
        Ok(Expr::Is {
            input,
            term,
            hedges,
        })
    }
}

/// Splits parentheses off words, keeping columns.
fn tokens<'a>(ws: &[Word<'a>]) -> Vec<Word<'a>> {
    let mut out = vec![];
    for w in ws {
        let mut t = w.text;
        let mut col = w.column;
        while let Some(r) = t.strip_prefix('(') {
            out.push(Word {
                text: "(",
                column: col,
            });
            t = r;
            col += 1;
        }
        let mut closing = 0;
        while let Some(r) = t.strip_suffix(')') {
            t = r;
            closing += 1;
        }
        if !t.is_empty() {
            out.push(Word {
                text: t,
                column: col,
            });
        }
        for k in 0..closing {
            out.push(Word {
                text: ")",
                column: col + t.chars().count() + k,
            });
        }
    }
    out
}

/// Most `and`/`or` of one rule (each nests the expression tree one level).
const MAX_JOINS: usize = 256;

fn parse_rule(
    here: &Here<'_>,
    (inputs, outputs): &(Names<'_>, Names<'_>),
    ws: &[Word<'_>],
) -> Result<RuleDef, ParseError> {
    let ws = tokens(ws);
    let end = ws.last().map_or(1, |w| w.column + w.text.len());
    // The parser recurses per parenthesis: bound the nesting before parsing.
    let (mut depth, mut joins) = (0usize, 0usize);
    for w in &ws {
        match w.text {
            "(" => depth += 1,
            ")" => depth = depth.saturating_sub(1),
            "and" | "or" => joins += 1,
            _ => {}
        }
        if joins > MAX_JOINS {
            return Err(here.error(
                w.column,
                format!("at most {MAX_JOINS} `and`/`or` in a rule"),
                "more",
            ));
        }
        if depth > twinworm_fuzzy::fis::STACK {
            return Err(here.error(w.column, "at most 32 nested parentheses", "more"));
        }
    }
    match ws.first() {
        Some(w) if w.text == "if" => {}
        Some(w) => return Err(here.error(w.column, "`if`", format!("`{}`", w.text))),
        None => return Err(here.error(end, "`if`", "an empty rule")),
    }
    let mut i = 1;
    let antecedent = expr_or(here, &ws, &mut i, inputs)?;
    match ws.get(i) {
        Some(w) if w.text == "then" => i += 1,
        Some(w) => {
            return Err(here.error(w.column, "`and`, `or` or `then`", format!("`{}`", w.text)));
        }
        None => return Err(here.error(end, "`then`", "the end of the rule")),
    }
    let mut conclusions = vec![];
    let mut carried: Vec<Hedge> = vec![];
    loop {
        let (output, term, hedges) = proposition(here, &ws, &mut i, outputs, "output")?;
        carried.extend(hedges);
        conclusions.push(ConclusionDef {
            output,
            term,
            hedges: carried.clone(),
            complement: false,
        });
        match ws.get(i) {
            Some(w) if w.text == "and" => i += 1,
            _ => break,
        }
    }
    let mut weight = 1.0;
    match ws.get(i) {
        Some(w) if w.text == "with" => {
            let v = ws
                .get(i + 1)
                .copied()
                .ok_or_else(|| here.error(end, "a weight", "the end of the rule"))?;
            weight = here.number(v, "a weight in [0, 1]")?;
            if !(0.0..=1.0).contains(&weight) {
                return Err(here.error(v.column, "a weight in [0, 1]", format!("`{}`", v.text)));
            }
            i += 2;
        }
        Some(_) | None => {}
    }
    if let Some(w) = ws.get(i) {
        return Err(here.error(
            w.column,
            "`and`, `with` or the end of the rule",
            format!("`{}`", w.text),
        ));
    }
    Ok(RuleDef {
        antecedent,
        conclusions,
        weight,
    })
}

fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        // Shortest text that reads back as the same bits.
        format!("{x:?}")
    }
}

fn term_text(t: &TermDef) -> Result<String, String> {
    let h = |ps: &[f64]| {
        let mut s: Vec<String> = ps.iter().map(|&p| num(p)).collect();
        if t.height != 1.0 {
            s.push(num(t.height));
        }
        s.join(" ")
    };
    let body = match &t.shape {
        ShapeDef::Points(p) => format!(
            "Discrete {}",
            h(&p.iter().flatten().copied().collect::<Vec<_>>())
        ),
        ShapeDef::Linear(c) => format!(
            "Linear {}",
            c.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" ")
        ),
        ShapeDef::Fixed(s) => match *s {
            Shape::Triangle(a, b, c) => format!("Triangle {}", h(&[a, b, c])),
            Shape::Trapezoid(a, b, c, d) => format!("Trapezoid {}", h(&[a, b, c, d])),
            Shape::Rectangle(a, b) => format!("Rectangle {}", h(&[a, b])),
            Shape::Ramp(a, b) => format!("Ramp {}", h(&[a, b])),
            Shape::Gaussian(a, b) => format!("Gaussian {}", h(&[a, b])),
            Shape::Gaussian2(a, b, c, d) => format!("GaussianProduct {}", h(&[a, b, c, d])),
            Shape::Bell(a, b, c) => format!("Bell {}", h(&[a, b, c])),
            Shape::Sigmoid(a, b) => format!("Sigmoid {}", h(&[a, b])),
            Shape::SigmoidDifference(a, b, c, d) => {
                format!("SigmoidDifference {}", h(&[a, b, c, d]))
            }
            Shape::SigmoidProduct(a, b, c, d) => format!("SigmoidProduct {}", h(&[a, b, c, d])),
            Shape::SShape(a, b) => format!("SShape {}", h(&[a, b])),
            Shape::ZShape(a, b) => format!("ZShape {}", h(&[a, b])),
            Shape::PiShape(a, b, c, d) => format!("PiShape {}", h(&[a, b, c, d])),
            Shape::Cosine(a, b) => format!("Cosine {}", h(&[a, b])),
            Shape::Spike(a, b) => format!("Spike {}", h(&[a, b])),
            Shape::Concave(a, b) => format!("Concave {}", h(&[a, b])),
            Shape::SemiEllipse(a, b) => format!("SemiEllipse {}", h(&[a, b])),
            Shape::Arc(a, b) => format!("Arc {}", h(&[a, b])),
            Shape::Binary { start, rising } => {
                format!(
                    "Binary {}",
                    h(&[
                        start,
                        if rising {
                            f64::INFINITY
                        } else {
                            f64::NEG_INFINITY
                        }
                    ])
                )
            }
            Shape::Constant(k) => format!("Constant {}", num(k)),
            Shape::Singleton(x) => {
                return Err(format!(
                    "term `{}`: FLL has no singleton term (x = {x})",
                    t.name
                ));
            }
            Shape::Points { .. } | Shape::Linear { .. } => {
                return Err(format!("term `{}`: table shape", t.name));
            }
        },
    };
    Ok(format!("  term: {} {}", t.name, body))
}

fn expr_text(m: &Model, e: &Expr, parent_and: bool) -> String {
    match e {
        Expr::Is {
            input,
            term,
            hedges,
        } => {
            let v = &m.inputs[*input];
            let mut words = vec![v.name.clone(), "is".into()];
            words.extend(hedges.iter().rev().map(|&h| hedge_name(h).to_string()));
            words.push(v.terms[*term].name.clone());
            words.join(" ")
        }
        Expr::And(a, b) => format!("{} and {}", expr_text(m, a, true), expr_text(m, b, true)),
        Expr::Or(a, b) => {
            let s = format!("{} or {}", expr_text(m, a, false), expr_text(m, b, false));
            if parent_and { format!("( {s} )") } else { s }
        }
    }
}

/// Writes `model` as FLL; an error names what FLL cannot express (singletons, negated
/// conclusions, hedges of a conclusion that are not those of the one before plus its own).
pub fn write(model: &Model) -> Result<String, String> {
    crate::check::model(model)?;
    let mut out = vec![format!("Engine: {}", model.name)];
    for v in &model.inputs {
        out.push(format!("InputVariable: {}", v.name));
        out.push("  enabled: true".into());
        out.push(format!("  range: {} {}", num(v.range.0), num(v.range.1)));
        out.push(format!("  lock-range: {}", v.clamp));
        for t in &v.terms {
            out.push(term_text(t)?);
        }
    }
    for v in &model.outputs {
        out.push(format!("OutputVariable: {}", v.name));
        out.push("  enabled: true".into());
        out.push(format!("  range: {} {}", num(v.range.0), num(v.range.1)));
        out.push(format!("  lock-range: {}", v.clamp));
        out.push(format!("  aggregation: {}", snorm_name(v.aggregation)));
        let d = match v.method {
            Method::Centroid => "Centroid",
            Method::Bisector => "Bisector",
            Method::MeanOfMaximum => "MeanOfMaximum",
            Method::SmallestOfMaximum => "SmallestOfMaximum",
            Method::LargestOfMaximum => "LargestOfMaximum",
            Method::WeightedAverage => "WeightedAverage TakagiSugeno",
            Method::WeightedSum => "WeightedSum TakagiSugeno",
        };
        out.push(format!("  defuzzifier: {d}"));
        out.push(format!(
            "  default: {}",
            v.default.map_or("nan".into(), num)
        ));
        out.push("  lock-previous: false".into());
        for t in &v.terms {
            out.push(term_text(t)?);
        }
    }
    for b in &model.blocks {
        out.push(format!("RuleBlock: {}", b.name).trim_end().to_string());
        out.push("  enabled: true".into());
        out.push(format!("  conjunction: {}", tnorm_name(b.and)));
        out.push(format!("  disjunction: {}", snorm_name(b.or)));
        out.push(format!("  implication: {}", tnorm_name(b.implication)));
        out.push("  activation: General".into());
        for r in &b.rules {
            let mut concl = vec![];
            let mut carried: Vec<Hedge> = vec![];
            for c in &r.conclusions {
                if c.complement {
                    return Err("FLL cannot negate a conclusion".into());
                }
                let own = c.hedges.strip_prefix(carried.as_slice()).ok_or("FLL carries the hedges of one conclusion into the next; these cannot be written")?;
                let v = &model.outputs[c.output];
                let mut w = vec![v.name.clone(), "is".into()];
                w.extend(own.iter().rev().map(|&h| hedge_name(h).to_string()));
                w.push(v.terms[c.term].name.clone());
                concl.push(w.join(" "));
                carried = c.hedges.clone();
            }
            let mut line = format!(
                "  rule: if {} then {}",
                expr_text(model, &r.antecedent, false),
                concl.join(" and ")
            );
            if r.weight != 1.0 {
                line.push_str(&format!(" with {}", num(r.weight)));
            }
            out.push(line);
        }
    }
    out.push(String::new());
    Ok(out.join("\n"))
}

#[cfg(test)]
mod tests;
