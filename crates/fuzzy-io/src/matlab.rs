//! MATLAB Fuzzy Logic Toolbox files (`.fis`): reader and writer.
//!
//! A `.fis` file has the sections `[System]`, `[Input1]` … `[InputN]`, `[Output1]` …
//! `[OutputM]` and `[Rules]`, each a list of `Key=value` lines (keys are read without regard
//! to case, strings in single or double quotes); `%` and `#` start comments. A membership
//! function is `MFk='name':'type',[params]`, with the types `trimf` (a stray fourth parameter
//! is ignored), `trapmf`, `gaussmf` `[σ c]`, `gauss2mf` `[σ₁ c₁ σ₂ c₂]`, `gbellmf` `[a b c]`,
//! `sigmf` `[a c]`, `dsigmf`/`psigmf` `[a₁ c₁ a₂ c₂]`, `smf`, `zmf`, `pimf`, and for Sugeno
//! outputs `constant` `[k]` and `linear` `[c₁ … cₙ k]`. Terms may reach outside `Range`.
//!
//! A rule line is `i₁ … iₙ, o₁ … oₘ (w) : c`: the term index per input (`0`: the input is not
//! used, negative: NOT that term), per output (`0`: no conclusion, negative: the complement
//! of the term), the weight and the connective (`1` AND, `2` OR); the comma may be missing.
//!
//! Semantics: `AndMethod` `min`/`prod`, `OrMethod` `max`/`probor`, `ImpMethod` `min`/`prod`,
//! `AggMethod` `max`/`sum`/`probor`, `DefuzzMethod` `centroid`/`bisector`/`mom`/`som`/`lom`
//! (Mamdani) or `wtaver`/`wtsum` (Sugeno). Inputs are clamped into their range. Where no rule
//! fires the output is "no rule fired" (`None`), not MATLAB's mid-range value.

use twinworm_fuzzy::fis::{Hedge, Method, SNorm, Shape, TNorm};

use crate::model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, TermDef,
};
use std::collections::{HashMap, HashSet};

use crate::check::{MAX_RULES, MAX_TERMS, NAME, is_name};
use crate::text::{Here, ParseError, Word, words};

#[derive(Default)]
struct Var {
    name: String,
    /// Where `Name=` was (line, column), for the error about a second variable of the name.
    name_at: (usize, usize),
    range: Option<(f64, f64)>,
    terms: Vec<TermDef>,
    term_names: HashSet<String>,
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    for q in ['\'', '"'] {
        if let Some(inner) = s.strip_prefix(q).and_then(|r| r.strip_suffix(q)) {
            return inner;
        }
    }
    s
}

/// Numbers of a `[a b c]` list (commas allowed).
fn list(here: &Here<'_>, text: &str, column: usize) -> Result<Vec<f64>, ParseError> {
    let t = text.trim();
    let inner = t
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .ok_or_else(|| here.error(column, "a list `[...]`", format!("`{t}`")))?;
    let offset = column + (text.len() - text.trim_start().len()) + 1;
    words(&inner.replace(',', " "))
        .into_iter()
        .map(|w| {
            here.number(
                Word {
                    text: w.text,
                    column: offset + w.column - 1,
                },
                "a number",
            )
        })
        .collect()
}

fn mf(
    here: &Here<'_>,
    value: &str,
    column: usize,
    sugeno_output: bool,
) -> Result<TermDef, ParseError> {
    // 'name':'type',[params]
    let (name, rest) = value
        .split_once(':')
        .ok_or_else(|| here.error(column, "`'name':'type',[parameters]`", format!("`{value}`")))?;
    let (kind, params) = rest.split_once(',').ok_or_else(|| {
        here.error(
            column + name.len() + 1,
            "`'type',[parameters]`",
            format!("`{rest}`"),
        )
    })?;
    let pcol = column + name.len() + 1 + kind.len() + 1;
    let p = list(here, params, pcol)?;
    let kind = unquote(kind).to_ascii_lowercase();
    let need = |n: usize| -> Result<(), ParseError> {
        if p.len() >= n {
            Ok(())
        } else {
            Err(here.error(
                pcol,
                format!("{n} parameters for {kind}"),
                format!("{}", p.len()),
            ))
        }
    };
    if sugeno_output && !matches!(kind.as_str(), "constant" | "linear") {
        return Err(here.error(
            column + name.len() + 1,
            "constant or linear (the terms of a Sugeno output)",
            format!("`{kind}`"),
        ));
    }
    let fixed = ShapeDef::Fixed;
    let shape = match kind.as_str() {
        "trimf" => {
            need(3)?;
            fixed(Shape::Triangle(p[0], p[1], p[2]))
        }
        "trapmf" => {
            need(4)?;
            fixed(Shape::Trapezoid(p[0], p[1], p[2], p[3]))
        }
        "gaussmf" => {
            need(2)?;
            fixed(Shape::Gaussian(p[1], p[0]))
        }
        "gauss2mf" => {
            need(4)?;
            fixed(Shape::Gaussian2(p[1], p[0], p[3], p[2]))
        }
        "gbellmf" => {
            need(3)?;
            fixed(Shape::Bell(p[2], p[0], p[1]))
        }
        "sigmf" => {
            need(2)?;
            fixed(Shape::Sigmoid(p[1], p[0]))
        }
        "dsigmf" => {
            need(4)?;
            fixed(Shape::SigmoidDifference(p[1], p[0], p[2], p[3]))
        }
        "psigmf" => {
            need(4)?;
            fixed(Shape::SigmoidProduct(p[1], p[0], p[2], p[3]))
        }
        "smf" => {
            need(2)?;
            fixed(Shape::SShape(p[0], p[1]))
        }
        "zmf" => {
            need(2)?;
            fixed(Shape::ZShape(p[0], p[1]))
        }
        "pimf" => {
            need(4)?;
            fixed(Shape::PiShape(p[0], p[1], p[2], p[3]))
        }
        "constant" if sugeno_output => {
            need(1)?;
            fixed(Shape::Constant(p[0]))
        }
        "linear" if sugeno_output => ShapeDef::Linear(p.clone()),
        other => {
            return Err(here.error(
                column + name.len() + 1,
                "a membership type (trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, \
                 psigmf, smf, zmf, pimf; constant or linear for Sugeno outputs)",
                format!("`{other}`"),
            ));
        }
    };
    Ok(TermDef {
        name: unquote(name).to_string(),
        shape,
        height: 1.0,
    })
}

enum Section {
    None,
    System,
    Input(usize),
    Output(usize),
    Rules,
}

use crate::check::MAX_VARIABLES;

/// Reads a `.fis` text (`file` names it in errors).
pub fn parse(file: &str, text: &str) -> Result<Model, ParseError> {
    let mut name = String::new();
    let mut sugeno = false;
    let (mut and, mut or, mut imp, mut agg) = (
        TNorm::Minimum,
        SNorm::Maximum,
        TNorm::Minimum,
        SNorm::Maximum,
    );
    let mut method = Method::Centroid;
    let mut inputs: Vec<Var> = vec![];
    let mut outputs: Vec<Var> = vec![];
    let mut rule_lines: Vec<(Here<'_>, String)> = vec![];
    let mut section = Section::None;
    let mut seen_system = false;
    for (n, raw) in text.lines().enumerate() {
        let here = Here { file, line: n + 1 };
        let line = raw.split(['%', '#']).next().unwrap_or("").trim_end();
        let trimmed = line.trim_start();
        if trimmed.is_empty() {
            continue;
        }
        let indent = line.len() - trimmed.len() + 1;
        if let Some(h) = trimmed.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            let lower = h.to_ascii_lowercase();
            section = if lower == "system" {
                seen_system = true;
                Section::System
            } else if lower == "rules" {
                Section::Rules
            } else if let Some(k) = lower
                .strip_prefix("input")
                .and_then(|k| k.parse::<usize>().ok())
                .filter(|&k| k >= 1)
            {
                // Sections come in order: [InputN] after N − 1 of them.
                if k > inputs.len() + 1 || k > MAX_VARIABLES {
                    return Err(here.error(
                        indent,
                        format!("[Input{}] first", inputs.len() + 1),
                        format!("`{trimmed}`"),
                    ));
                }
                if inputs.len() < k {
                    inputs.push(Var::default());
                }
                Section::Input(k - 1)
            } else if let Some(k) = lower
                .strip_prefix("output")
                .and_then(|k| k.parse::<usize>().ok())
                .filter(|&k| k >= 1)
            {
                // Sections come in order: [OutputN] after N − 1 of them.
                if k > outputs.len() + 1 || k > MAX_VARIABLES {
                    return Err(here.error(
                        indent,
                        format!("[Output{}] first", outputs.len() + 1),
                        format!("`{trimmed}`"),
                    ));
                }
                if outputs.len() < k {
                    outputs.push(Var::default());
                }
                Section::Output(k - 1)
            } else {
                return Err(here.error(
                    indent,
                    "[System], [InputN], [OutputN] or [Rules]",
                    format!("`{trimmed}`"),
                ));
            };
            continue;
        }
        if let Section::Rules = section {
            if rule_lines.len() == MAX_RULES {
                return Err(here.error(indent, format!("at most {MAX_RULES} rules"), "another"));
            }
            rule_lines.push((here, line.to_string()));
            continue;
        }
        let (key, value) = trimmed
            .split_once('=')
            .ok_or_else(|| here.error(indent, "`Key=value`", format!("`{trimmed}`")))?;
        let vcol = indent + key.len() + 1;
        let key = key.trim().to_ascii_lowercase();
        let sval = unquote(value).to_ascii_lowercase();
        let bad = |what: &str| here.error(vcol, what.to_string(), format!("`{}`", value.trim()));
        match section {
            Section::System => match key.as_str() {
                "name" => {
                    name = unquote(value).to_string();
                    if !name.is_empty() && !is_name(&name) {
                        return Err(bad(NAME));
                    }
                }
                "type" => {
                    sugeno = match sval.as_str() {
                        "mamdani" => false,
                        "sugeno" => true,
                        _ => return Err(bad("'mamdani' or 'sugeno'")),
                    }
                }
                "andmethod" => {
                    and = match sval.as_str() {
                        "min" => TNorm::Minimum,
                        "prod" => TNorm::Product,
                        _ => return Err(bad("'min' or 'prod'")),
                    }
                }
                "ormethod" => {
                    or = match sval.as_str() {
                        "max" => SNorm::Maximum,
                        "probor" => SNorm::ProbabilisticSum,
                        _ => return Err(bad("'max' or 'probor'")),
                    }
                }
                "impmethod" => {
                    imp = match sval.as_str() {
                        "min" => TNorm::Minimum,
                        "prod" => TNorm::Product,
                        _ => return Err(bad("'min' or 'prod'")),
                    }
                }
                "aggmethod" => {
                    agg = match sval.as_str() {
                        "max" => SNorm::Maximum,
                        "sum" => SNorm::UnboundedSum,
                        "probor" => SNorm::ProbabilisticSum,
                        _ => return Err(bad("'max', 'sum' or 'probor'")),
                    }
                }
                "defuzzmethod" => {
                    method = match sval.as_str() {
                        "centroid" => Method::Centroid,
                        "bisector" => Method::Bisector,
                        "mom" => Method::MeanOfMaximum,
                        "som" => Method::SmallestOfMaximum,
                        "lom" => Method::LargestOfMaximum,
                        "wtaver" => Method::WeightedAverage,
                        "wtsum" => Method::WeightedSum,
                        _ => {
                            return Err(bad(
                                "'centroid', 'bisector', 'mom', 'som', 'lom', 'wtaver' or 'wtsum'",
                            ));
                        }
                    }
                }
                _ => {} // Version, NumInputs, NumRules, ...: implied by the sections.
            },
            Section::Input(k) | Section::Output(k) => {
                let is_out = matches!(section, Section::Output(_));
                let v = if is_out {
                    &mut outputs[k]
                } else {
                    &mut inputs[k]
                };
                if key == "name" {
                    v.name = unquote(value).to_string();
                    v.name_at = (n + 1, vcol);
                    if !is_name(&v.name) {
                        return Err(bad(NAME));
                    }
                } else if key == "range" {
                    let r = list(&here, value, vcol)?;
                    if r.len() != 2 {
                        return Err(bad("`[lo hi]`"));
                    }
                    v.range = Some((r[0], r[1]));
                } else if let Some(idx) = key
                    .strip_prefix("mf")
                    .and_then(|i| i.parse::<usize>().ok())
                    .filter(|&i| i >= 1)
                {
                    let mcol = vcol + (value.len() - value.trim_start().len());
                    let t = mf(&here, value.trim(), mcol, is_out && sugeno)?;
                    if !is_name(&t.name) {
                        return Err(here.error(mcol, NAME, format!("`{}`", t.name)));
                    }
                    // Membership functions come in order: MFk after k − 1 of them.
                    let order = idx.checked_sub(1).map(|i| i.cmp(&v.terms.len()));
                    if order == Some(std::cmp::Ordering::Equal) && idx > MAX_TERMS {
                        return Err(here.error(
                            indent,
                            format!("at most {MAX_TERMS} terms (MF{MAX_TERMS})"),
                            format!("MF{idx}"),
                        ));
                    }
                    if let Some(std::cmp::Ordering::Less) = order {
                        // MFk again replaces the first one.
                        v.term_names.remove(&v.terms[idx - 1].name);
                    }
                    if matches!(
                        order,
                        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
                    ) && !v.term_names.insert(t.name.clone())
                    {
                        return Err(here.error(
                            mcol,
                            "a term name not used before in this variable",
                            format!("`{}` again", t.name),
                        ));
                    }
                    match order {
                        Some(std::cmp::Ordering::Less) => v.terms[idx - 1] = t,
                        Some(std::cmp::Ordering::Equal) => v.terms.push(t),
                        _ => {
                            return Err(here.error(
                                indent,
                                format!("MF{} first", v.terms.len() + 1),
                                format!("MF{idx}"),
                            ));
                        }
                    }
                }
            }
            _ => {
                return Err(here.error(
                    indent,
                    "a section header before `Key=value`",
                    format!("`{trimmed}`"),
                ));
            }
        }
    }
    let here0 = Here { file, line: 1 };
    if !seen_system {
        return Err(here0.error(1, "a [System] section", "none"));
    }
    if sugeno && !matches!(method, Method::WeightedAverage | Method::WeightedSum) {
        method = Method::WeightedAverage;
    }
    if inputs.is_empty() || outputs.is_empty() {
        return Err(here0.error(
            1,
            "an [Input1] and an [Output1] section (a system)",
            format!("{} inputs and {} outputs", inputs.len(), outputs.len()),
        ));
    }
    if let Some(k) = outputs.iter().position(|v| v.terms.is_empty()) {
        return Err(here0.error(
            1,
            format!(
                "MF1= in [Output{}] (an output with no term has no value)",
                k + 1
            ),
            "none",
        ));
    }
    // One name per variable: a rule of another format names it.
    let mut seen = HashMap::new();
    for v in inputs.iter().chain(&outputs) {
        if v.name.is_empty() {
            return Err(here0.error(1, "Name= in every [InputN] and [OutputN]", "none"));
        }
        if let Some(first) = seen.insert(v.name.as_str(), v.name_at.0) {
            let here = Here {
                file,
                line: v.name_at.0.max(1),
            };
            return Err(here.error(
                v.name_at.1.max(1),
                format!("a variable name not used before (line {first})"),
                format!("`{}` again", v.name),
            ));
        }
    }
    let model_inputs: Vec<InputDef> = inputs
        .into_iter()
        .enumerate()
        .map(|(k, v)| {
            Ok(InputDef {
                name: v.name,
                range: v
                    .range
                    .ok_or_else(|| here0.error(1, format!("Range= in [Input{}]", k + 1), "none"))?,
                clamp: true,
                terms: v.terms,
            })
        })
        .collect::<Result<_, ParseError>>()?;
    let model_outputs: Vec<OutputDef> = outputs
        .into_iter()
        .enumerate()
        .map(|(k, v)| {
            Ok(OutputDef {
                name: v.name,
                range: v.range.ok_or_else(|| {
                    here0.error(1, format!("Range= in [Output{}]", k + 1), "none")
                })?,
                clamp: false,
                aggregation: if sugeno { SNorm::UnboundedSum } else { agg },
                method,
                default: None,
                terms: v.terms,
            })
        })
        .collect::<Result<_, ParseError>>()?;
    let mut rules = vec![];
    for (here, line) in rule_lines {
        rules.push(rule(&here, &line, &model_inputs, &model_outputs)?);
    }
    let model = Model {
        name,
        inputs: model_inputs,
        outputs: model_outputs,
        blocks: vec![BlockDef {
            name: String::new(),
            and,
            or,
            implication: imp,
            rules,
        }],
    };
    crate::check::whole(file, model)
}

fn rule(
    here: &Here<'_>,
    line: &str,
    inputs: &[InputDef],
    outputs: &[OutputDef],
) -> Result<RuleDef, ParseError> {
    let cleaned: String = line
        .chars()
        .map(|c| {
            if matches!(c, ',' | '(' | ')' | ':') {
                ' '
            } else {
                c
            }
        })
        .collect();
    let ws = words(&cleaned);
    let (n, m) = (inputs.len(), outputs.len());
    if ws.len() != n + m + 2 {
        let col = ws.first().map_or(1, |w| w.column);
        return Err(here.error(
            col,
            format!("{n} input indices, {m} output indices, (weight) : connective"),
            format!("{} numbers", ws.len()),
        ));
    }
    let int = |w: Word<'_>, limit: usize, what: &str| -> Result<i64, ParseError> {
        let v = here.number(w, what)?;
        if v.fract() != 0.0 || v.abs() > limit as f64 {
            return Err(here.error(
                w.column,
                format!("{what} (an integer, |index| <= {limit})"),
                format!("`{}`", w.text),
            ));
        }
        Ok(v as i64)
    };
    let mut props = vec![];
    for (k, w) in ws[..n].iter().enumerate() {
        let t = int(*w, inputs[k].terms.len(), "a term index")?;
        if t != 0 {
            props.push(Expr::Is {
                input: k,
                term: (t.unsigned_abs() - 1) as usize,
                hedges: if t < 0 { vec![Hedge::Not] } else { vec![] },
            });
        }
    }
    let mut conclusions = vec![];
    for (k, w) in ws[n..n + m].iter().enumerate() {
        let t = int(*w, outputs[k].terms.len(), "a term index")?;
        if t != 0 {
            conclusions.push(ConclusionDef {
                output: k,
                term: (t.unsigned_abs() - 1) as usize,
                hedges: vec![],
                complement: t < 0,
            });
        }
    }
    let wword = ws[n + m];
    let weight = here.number(wword, "a weight")?;
    if !(0.0..=1.0).contains(&weight) {
        return Err(here.error(
            wword.column,
            "a weight in [0, 1]",
            format!("`{}`", wword.text),
        ));
    }
    let cword = ws[n + m + 1];
    let or = match int(cword, 2, "a connective")? {
        1 => false,
        2 => true,
        _ => {
            return Err(here.error(
                cword.column,
                "1 (AND) or 2 (OR)",
                format!("`{}`", cword.text),
            ));
        }
    };
    let mut it = props.into_iter();
    let first = it.next().ok_or_else(|| {
        here.error(
            ws[0].column,
            "at least one input index that is not 0",
            "none",
        )
    })?;
    let antecedent = it.fold(first, |a, b| {
        if or {
            Expr::Or(Box::new(a), Box::new(b))
        } else {
            Expr::And(Box::new(a), Box::new(b))
        }
    });
    if conclusions.is_empty() {
        return Err(here.error(
            ws[n].column,
            "at least one output index that is not 0",
            "none",
        ));
    }
    Ok(RuleDef {
        antecedent,
        conclusions,
        weight,
    })
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn shape_text(t: &TermDef) -> Result<(&'static str, Vec<f64>), String> {
    Ok(match &t.shape {
        ShapeDef::Linear(c) => ("linear", c.clone()),
        ShapeDef::Points(_) => {
            return Err(format!("term `{}`: .fis has no point-list term", t.name));
        }
        ShapeDef::Fixed(s) => match *s {
            Shape::Triangle(a, b, c) => ("trimf", vec![a, b, c]),
            Shape::Trapezoid(a, b, c, d) => ("trapmf", vec![a, b, c, d]),
            Shape::Gaussian(m, s) => ("gaussmf", vec![s, m]),
            Shape::Gaussian2(m1, s1, m2, s2) => ("gauss2mf", vec![s1, m1, s2, m2]),
            Shape::Bell(c, w, s) => ("gbellmf", vec![w, s, c]),
            Shape::Sigmoid(i, s) => ("sigmf", vec![s, i]),
            Shape::SigmoidDifference(l, r1, r2, r) => ("dsigmf", vec![r1, l, r2, r]),
            Shape::SigmoidProduct(l, r1, r2, r) => ("psigmf", vec![r1, l, r2, r]),
            Shape::SShape(a, b) => ("smf", vec![a, b]),
            Shape::ZShape(a, b) => ("zmf", vec![a, b]),
            Shape::PiShape(a, b, c, d) => ("pimf", vec![a, b, c, d]),
            Shape::Constant(k) => ("constant", vec![k]),
            other => {
                return Err(format!(
                    "term `{}`: .fis has no term like {other:?}",
                    t.name
                ));
            }
        },
    })
}

/// Writes `model` as a `.fis` file; an error names what the format cannot express (several
/// rule blocks, hedges, mixed AND/OR, non-MATLAB norms, heights, ...).
pub fn write(model: &Model) -> Result<String, String> {
    crate::check::model(model)?;
    let [block] = model.blocks.as_slice() else {
        return Err(".fis holds exactly one rule block".into());
    };
    let sugeno = model.outputs.iter().any(|o| o.method.is_sugeno());
    let method = model.outputs.first().map_or(Method::Centroid, |o| o.method);
    if model
        .outputs
        .iter()
        .any(|o| o.method != method || o.default.is_some() || o.clamp)
    {
        return Err(
            ".fis has one defuzzifier for all outputs, no default and no output clamping".into(),
        );
    }
    if model.inputs.iter().any(|v| !v.clamp) {
        return Err(".fis inputs are always clamped".into());
    }
    let agg = model
        .outputs
        .first()
        .map_or(SNorm::Maximum, |o| o.aggregation);
    let name = |t: TNorm| match t {
        TNorm::Minimum => Ok("min"),
        TNorm::Product => Ok("prod"),
        _ => Err(format!("{t:?} is not a .fis method")),
    };
    let sname = |s: SNorm| match s {
        SNorm::Maximum => Ok("max"),
        SNorm::ProbabilisticSum => Ok("probor"),
        SNorm::UnboundedSum => Ok("sum"),
        _ => Err(format!("{s:?} is not a .fis method")),
    };
    let defuzz = match method {
        Method::Centroid => "centroid",
        Method::Bisector => "bisector",
        Method::MeanOfMaximum => "mom",
        Method::SmallestOfMaximum => "som",
        Method::LargestOfMaximum => "lom",
        Method::WeightedAverage => "wtaver",
        Method::WeightedSum => "wtsum",
    };
    let or_name = match block.or {
        SNorm::Maximum => "max",
        SNorm::ProbabilisticSum => "probor",
        s => return Err(format!("{s:?} is not a .fis OR method")),
    };
    let mut o = vec![
        "[System]".to_string(),
        format!("Name='{}'", model.name),
        format!("Type='{}'", if sugeno { "sugeno" } else { "mamdani" }),
        "Version=2.0".into(),
        format!("NumInputs={}", model.inputs.len()),
        format!("NumOutputs={}", model.outputs.len()),
        format!("NumRules={}", block.rules.len()),
        format!("AndMethod='{}'", name(block.and)?),
        format!("OrMethod='{or_name}'"),
        format!("ImpMethod='{}'", name(block.implication)?),
        format!("AggMethod='{}'", if sugeno { "sum" } else { sname(agg)? }),
        format!("DefuzzMethod='{defuzz}'"),
    ];
    let var = |o: &mut Vec<String>,
               header: String,
               name: &str,
               range: (f64, f64),
               terms: &[TermDef]|
     -> Result<(), String> {
        o.push(String::new());
        o.push(header);
        o.push(format!("Name='{name}'"));
        o.push(format!("Range=[{} {}]", num(range.0), num(range.1)));
        o.push(format!("NumMFs={}", terms.len()));
        for (k, t) in terms.iter().enumerate() {
            if t.height != 1.0 {
                return Err(format!("term `{}`: .fis has no term heights", t.name));
            }
            let (kind, p) = shape_text(t)?;
            let p: Vec<String> = p.into_iter().map(num).collect();
            o.push(format!(
                "MF{}='{}':'{kind}',[{}]",
                k + 1,
                t.name,
                p.join(" ")
            ));
        }
        Ok(())
    };
    for (k, v) in model.inputs.iter().enumerate() {
        var(
            &mut o,
            format!("[Input{}]", k + 1),
            &v.name,
            v.range,
            &v.terms,
        )?;
    }
    for (k, v) in model.outputs.iter().enumerate() {
        var(
            &mut o,
            format!("[Output{}]", k + 1),
            &v.name,
            v.range,
            &v.terms,
        )?;
    }
    o.push(String::new());
    o.push("[Rules]".into());
    for r in &block.rules {
        let mut per_input = vec![0i64; model.inputs.len()];
        let mut connective = None;
        flatten(&r.antecedent, &mut per_input, &mut connective)?;
        // The file keeps one proposition per input, in input order: another order or nesting
        // reads back as another antecedent, the same value only under min and max.
        let exact = if connective == Some(true) {
            block.or == SNorm::Maximum
        } else {
            block.and == TNorm::Minimum
        };
        if !exact && canonical(&r.antecedent).as_ref() != Some(&r.antecedent) {
            return Err(
                ".fis orders a rule's propositions by input, which changes this rule's \
                        value under its AND/OR"
                    .into(),
            );
        }
        let mut per_output = vec![0i64; model.outputs.len()];
        for c in &r.conclusions {
            if !c.hedges.is_empty() {
                return Err(".fis conclusions have no hedges".into());
            }
            let slot = per_output.get_mut(c.output).ok_or("output out of range")?;
            if *slot != 0 {
                return Err(".fis concludes each output at most once per rule".into());
            }
            *slot = (c.term as i64 + 1) * if c.complement { -1 } else { 1 };
        }
        let ins: Vec<String> = per_input.iter().map(i64::to_string).collect();
        let outs: Vec<String> = per_output.iter().map(i64::to_string).collect();
        o.push(format!(
            "{}, {} ({}) : {}",
            ins.join(" "),
            outs.join(" "),
            num(r.weight),
            if connective == Some(true) { 2 } else { 1 }
        ));
    }
    o.push(String::new());
    Ok(o.join("\n"))
}

/// `model` as the `.fis` reader reads back what [`write`] wrote: its one block unnamed,
/// each rule's conclusions in output order and its propositions in input order, joined left
/// to right (as [`write`] writes them only where that changes no value).
pub(crate) fn as_read(model: &Model) -> Model {
    let mut m = model.clone();
    for b in &mut m.blocks {
        b.name.clear();
        for r in &mut b.rules {
            r.conclusions.sort_by_key(|c| c.output);
            if let Some(e) = canonical(&r.antecedent) {
                r.antecedent = e;
            }
        }
    }
    m
}

/// The antecedent with its propositions in input order, joined left to right by its one
/// connective (what the reader builds); `None` if it has no such form.
fn canonical(e: &Expr) -> Option<Expr> {
    let mut props = vec![];
    let mut or = None;
    fn collect<'e>(e: &'e Expr, props: &mut Vec<&'e Expr>, or: &mut Option<bool>) -> bool {
        match e {
            Expr::Is { .. } => {
                props.push(e);
                true
            }
            Expr::And(a, b) | Expr::Or(a, b) => {
                let this = matches!(e, Expr::Or(..));
                if or.is_some_and(|o| o != this) {
                    return false;
                }
                *or = Some(this);
                collect(a, props, or) && collect(b, props, or)
            }
        }
    }
    if !collect(e, &mut props, &mut or) {
        return None;
    }
    props.sort_by_key(|p| match p {
        Expr::Is { input, .. } => *input,
        _ => usize::MAX,
    });
    let mut it = props.into_iter().cloned();
    let first = it.next()?;
    Some(it.fold(first, |a, b| {
        if or == Some(true) {
            Expr::Or(Box::new(a), Box::new(b))
        } else {
            Expr::And(Box::new(a), Box::new(b))
        }
    }))
}

/// One proposition per input, all joined by the same connective (`Some(true)`: OR).
fn flatten(e: &Expr, per_input: &mut [i64], connective: &mut Option<bool>) -> Result<(), String> {
    match e {
        Expr::Is {
            input,
            term,
            hedges,
        } => {
            let sign = match hedges.as_slice() {
                [] => 1,
                [Hedge::Not] => -1,
                _ => return Err(".fis antecedents have NOT as their only hedge".into()),
            };
            let slot = per_input.get_mut(*input).ok_or("input out of range")?;
            if *slot != 0 {
                return Err(".fis uses each input at most once per rule".into());
            }
            *slot = (*term as i64 + 1) * sign;
            Ok(())
        }
        Expr::And(a, b) | Expr::Or(a, b) => {
            let or = matches!(e, Expr::Or(..));
            if connective.is_some_and(|c| c != or) {
                return Err(".fis rules join all propositions by one connective".into());
            }
            *connective = Some(or);
            flatten(a, per_input, connective)?;
            flatten(b, per_input, connective)
        }
    }
}

#[cfg(test)]
mod tests;
