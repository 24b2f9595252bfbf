//! The description of a Mamdani system by names, as Python writes it, and its checks.
//!
//! Every check names what it rejects the way the Python call spells it (`inputs[1]`,
//! `rules[3]`, the term's name), so that the `ValueError` points at the argument to fix.

use super::engine::{AnyOutput, AnyVariable, DynMamdani, MAX_TERMS};
use twinworm_fuzzy::{And, Config, Defuzzifier, Term, paper};

/// A term: `(a, b, c)` triangle or `(a, b, c, d)` trapezoid.
#[derive(Debug, Clone, PartialEq)]
pub struct TermSpec {
    /// Its name.
    pub name: String,
    /// Three or four parameters.
    pub params: Vec<f64>,
}

/// A linguistic variable.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableSpec {
    /// Its name.
    pub name: String,
    /// Lower end of the universe.
    pub lo: f64,
    /// Upper end of the universe.
    pub hi: f64,
    /// The terms, in order.
    pub terms: Vec<TermSpec>,
}

/// A rule: one antecedent term per input (`None`: the input is not used), the output term and
/// an optional weight.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleSpec {
    /// One per input.
    pub antecedents: Vec<Option<String>>,
    /// The output term.
    pub consequent: String,
    /// Weight in `[0, 1]`.
    pub weight: Option<f64>,
}

/// A whole system.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemSpec {
    /// The inputs, in argument order of `evaluate`.
    pub inputs: Vec<VariableSpec>,
    /// The output.
    pub output: VariableSpec,
    /// The rules.
    pub rules: Vec<RuleSpec>,
    /// AND, defuzzifier and the no-rule fallback.
    pub config: Config<f64>,
}

/// Most sample points a sampled centroid (`"centroid:N"`) may use: one evaluation costs `N`
/// memberships per output term, so larger `N` would make `evaluate` run for minutes.
pub const MAX_SAMPLES: u32 = 1_000_000;

/// Parses `"centroid"`, `"centroid:N"` (`2 <= N <=` [`MAX_SAMPLES`]) or `"weighted_average"`.
pub fn parse_defuzzifier(s: &str) -> Result<Defuzzifier, String> {
    let bad = || {
        format!(
            "defuzzifier: expected \"centroid\", \"centroid:N\" (2 <= N <= {MAX_SAMPLES} \
             samples) or \"weighted_average\", got {s:?}"
        )
    };
    match s {
        "centroid" => Ok(Defuzzifier::Centroid),
        "weighted_average" => Ok(Defuzzifier::WeightedAverage),
        _ => {
            let n = s.strip_prefix("centroid:").ok_or_else(bad)?;
            match n.parse::<u32>() {
                Ok(points)
                    if (2..=MAX_SAMPLES).contains(&points)
                        && n.bytes().all(|b| b.is_ascii_digit()) =>
                {
                    Ok(Defuzzifier::Sampled { points })
                }
                _ => Err(bad()),
            }
        }
    }
}

/// The Python spelling of a defuzzifier.
pub fn defuzzifier_name(d: Defuzzifier) -> String {
    match d {
        Defuzzifier::Centroid => "centroid".into(),
        Defuzzifier::Sampled { points } => format!("centroid:{points}"),
        Defuzzifier::WeightedAverage => "weighted_average".into(),
    }
}

/// Parses `"min"` or `"product"`.
pub fn parse_and(s: &str) -> Result<And, String> {
    match s {
        "min" => Ok(And::Min),
        "product" => Ok(And::Product),
        _ => Err(format!("and_: expected \"min\" or \"product\", got {s:?}")),
    }
}

/// The Python spelling of an AND.
pub fn and_name(a: And) -> &'static str {
    match a {
        And::Min => "min",
        And::Product => "product",
    }
}

/// Checks a fallback value.
pub fn check_no_rule(v: Option<f64>) -> Result<Option<f64>, String> {
    match v {
        Some(x) if !x.is_finite() => {
            Err(format!("no_rule: must be None or a finite number, got {x}"))
        }
        other => Ok(other),
    }
}

/// The validated term of `var` (`what` is how the variable is referred to).
fn term(what: &str, var: &VariableSpec, t: &TermSpec) -> Result<Term<f64>, String> {
    let p = &t.params;
    let r = match *p.as_slice() {
        [a, b, c] => Term::triangle(a, b, c),
        [a, b, c, d] => Term::trapezoid(a, b, c, d),
        _ => {
            return Err(format!(
                "{what} ({:?}), term {:?}: expected 3 (triangle) or 4 (trapezoid) parameters, \
                 got {}",
                var.name,
                t.name,
                p.len()
            ));
        }
    };
    r.map_err(|e| format!("{what} ({:?}), term {:?} {p:?}: {e}", var.name, t.name))
}

fn variable_terms(what: &str, var: &VariableSpec) -> Result<Vec<Term<f64>>, String> {
    if var.name.is_empty() {
        return Err(format!("{what}: the name must not be empty"));
    }
    if var.terms.is_empty() || var.terms.len() > MAX_TERMS {
        return Err(format!(
            "{what} ({:?}): needs 1 to {MAX_TERMS} terms, got {}",
            var.name,
            var.terms.len()
        ));
    }
    for (i, t) in var.terms.iter().enumerate() {
        if t.name.is_empty() {
            return Err(format!(
                "{what} ({:?}): term {i} has an empty name",
                var.name
            ));
        }
        if var.terms[..i].iter().any(|u| u.name == t.name) {
            return Err(format!(
                "{what} ({:?}): term {:?} is defined twice",
                var.name, t.name
            ));
        }
    }
    var.terms.iter().map(|t| term(what, var, t)).collect()
}

/// Builds the engine, checking everything; the error names the argument at fault.
pub fn build(spec: &SystemSpec) -> Result<DynMamdani, String> {
    if spec.inputs.is_empty() {
        return Err("inputs: at least one input is needed".into());
    }
    let mut inputs = Vec::with_capacity(spec.inputs.len());
    for (k, v) in spec.inputs.iter().enumerate() {
        let what = format!("inputs[{k}]");
        if spec.inputs[..k].iter().any(|u| u.name == v.name) {
            return Err(format!("{what}: input name {:?} is used twice", v.name));
        }
        let terms = variable_terms(&what, v)?;
        inputs.push(
            AnyVariable::new(v.lo, v.hi, &terms).map_err(|e| {
                format!("{what} ({:?}), universe ({}, {}): {e}", v.name, v.lo, v.hi)
            })?,
        );
    }
    let o = &spec.output;
    let out_terms = variable_terms("output", o)?;
    let universe_error = |e: super::engine::BuildError| {
        format!("output ({:?}), universe ({}, {}): {e}", o.name, o.lo, o.hi)
    };
    AnyOutput::new(o.lo, o.hi, &out_terms, &[]).map_err(universe_error)?;
    if spec.rules.is_empty() {
        return Err("rules: at least one rule is needed".into());
    }
    let mut rules = Vec::with_capacity(spec.rules.len());
    for (r, rule) in spec.rules.iter().enumerate() {
        let what = format!("rules[{r}]");
        if rule.antecedents.len() != spec.inputs.len() {
            return Err(format!(
                "{what}: expected {} antecedent term(s), one per input ({}), got {}",
                spec.inputs.len(),
                names(&spec.inputs),
                rule.antecedents.len()
            ));
        }
        let mut antecedents = Vec::new();
        for (k, (a, v)) in rule.antecedents.iter().zip(&spec.inputs).enumerate() {
            if let Some(name) = a {
                let t = v
                    .terms
                    .iter()
                    .position(|t| &t.name == name)
                    .ok_or_else(|| {
                        format!(
                            "{what}: unknown term {name:?} for input {:?} (its terms: {})",
                            v.name,
                            term_names(v)
                        )
                    })?;
                antecedents.push((k, t));
            }
        }
        if antecedents.is_empty() {
            return Err(format!("{what}: uses no input (every antecedent is None)"));
        }
        let consequent = o
            .terms
            .iter()
            .position(|t| t.name == rule.consequent)
            .ok_or_else(|| {
                format!(
                    "{what}: unknown output term {:?} (terms of {:?}: {})",
                    rule.consequent,
                    o.name,
                    term_names(o)
                )
            })?;
        if let Some(w) = rule.weight
            && !(0.0..=1.0).contains(&w)
        {
            return Err(format!("{what}: weight must lie in [0, 1], got {w}"));
        }
        rules.push((antecedents, consequent, rule.weight));
    }
    if let Defuzzifier::Sampled { points } = spec.config.defuzzifier
        && points < 2
    {
        return Err(format!(
            "defuzzifier: centroid:{points} needs at least 2 samples"
        ));
    }
    check_no_rule(spec.config.fallback)?;
    DynMamdani::new(inputs, (o.lo, o.hi), &out_terms, rules, spec.config).map_err(universe_error)
}

fn names(vars: &[VariableSpec]) -> String {
    vars.iter()
        .map(|v| v.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn term_names(v: &VariableSpec) -> String {
    v.terms
        .iter()
        .map(|t| t.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A variable of the fuzzy crate described by names (triangles as 3 parameters).
fn describe(name: &str, lo: f64, hi: f64, terms: &[Term<f64>], names: &[&str]) -> VariableSpec {
    VariableSpec {
        name: name.into(),
        lo,
        hi,
        terms: terms
            .iter()
            .zip(names)
            .map(|(t, n)| TermSpec {
                name: (*n).into(),
                params: if t.b() == t.c() {
                    vec![t.a(), t.b(), t.d()]
                } else {
                    t.vertices().to_vec()
                },
            })
            .collect(),
    }
}

/// Names of the paper's small/medium/large terms.
const SML: [&str; 3] = ["small", "medium", "large"];
/// Names of the paper's velocity terms.
const VELOCITY: [&str; 5] = ["NL", "NM", "S", "PM", "PL"];

fn name_of(names: &[&str], i: u8) -> String {
    names.get(usize::from(i)).copied().unwrap_or("?").into()
}

/// The paper's one-input system, described from the fuzzy crate's own definitions.
pub fn paper_one_input(config: Config<f64>) -> SystemSpec {
    let e = paper::error::<f64>();
    let y = paper::delta_kp::<f64>();
    SystemSpec {
        inputs: vec![describe("error", e.lo(), e.hi(), e.terms(), &SML)],
        output: describe("dkp", y.lo(), y.hi(), y.terms(), &SML),
        rules: paper::ONE_INPUT_RULES
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                c.map(|c| RuleSpec {
                    antecedents: vec![Some(SML[i].into())],
                    consequent: name_of(&SML, c),
                    weight: None,
                })
            })
            .collect(),
        config,
    }
}

/// The paper's two-input system, described from the fuzzy crate's own definitions.
pub fn paper_two_input(config: Config<f64>) -> SystemSpec {
    let e = paper::error::<f64>();
    let v = paper::velocity::<f64>();
    let y = paper::delta_kp::<f64>();
    let mut rules = Vec::new();
    for (i, row) in paper::TWO_INPUT_RULES.iter().enumerate() {
        for (j, cell) in row.iter().enumerate() {
            if let Some(c) = *cell {
                rules.push(RuleSpec {
                    antecedents: vec![Some(SML[i].into()), Some(VELOCITY[j].into())],
                    consequent: name_of(&SML, c),
                    weight: None,
                });
            }
        }
    }
    SystemSpec {
        inputs: vec![
            describe("error", e.lo(), e.hi(), e.terms(), &SML),
            describe("velocity", v.lo(), v.hi(), v.terms(), &VELOCITY),
        ],
        output: describe("dkp", y.lo(), y.hi(), y.terms(), &SML),
        rules,
        config,
    }
}
