//! Python arguments to a [`SystemSpec`] and back: the inference options, variables and rules
//! as the `Mamdani` constructor takes them and its getters return them.

use crate::convert::{number, pairs, sequence, string, tuple_of, type_name, value_error};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use twinworm_fuzzy::Config;

use super::spec::{self, RuleSpec, SystemSpec, TermSpec, VariableSpec};

/// Parses the inference options of the Python signature into a [`Config`] (`None` for a
/// default).
pub fn options(
    no_rule: Option<&Bound<'_, PyAny>>,
    defuzzifier: Option<&Bound<'_, PyAny>>,
    and_: Option<&Bound<'_, PyAny>>,
) -> PyResult<Config<f64>> {
    let fallback = match no_rule {
        None => None,
        Some(v) if v.is_none() => None,
        Some(v) => Some(number("no_rule", v)?),
    };
    let defuzzifier = match defuzzifier {
        Some(d) if !d.is_none() => string("defuzzifier", d)?,
        _ => "centroid".into(),
    };
    let and_ = match and_ {
        Some(a) if !a.is_none() => string("and_", a)?,
        _ => "min".into(),
    };
    Ok(Config {
        and: spec::parse_and(&and_).map_err(value_error)?,
        defuzzifier: spec::parse_defuzzifier(&defuzzifier).map_err(value_error)?,
        fallback: spec::check_no_rule(fallback).map_err(value_error)?,
    })
}

fn parse_variable(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<VariableSpec> {
    let shape = "(name, (lo, hi), {term: (a, b, c) or (a, b, c, d)})";
    let parts = tuple_of(what, obj, 3, shape)?;
    let name = string(&format!("{what}[0] (name)"), &parts[0])?;
    let universe = tuple_of(
        &format!("{what} ({name:?}) universe"),
        &parts[1],
        2,
        "(lo, hi)",
    )?;
    let lo = number(&format!("{what} ({name:?}) universe lo"), &universe[0])?;
    let hi = number(&format!("{what} ({name:?}) universe hi"), &universe[1])?;
    let mut terms = Vec::new();
    for (k, v) in pairs(&format!("{what} ({name:?}) terms"), &parts[2])? {
        let tname = string(&format!("{what} ({name:?}) term name"), &k)?;
        let twhat = format!("{what} ({name:?}), term {tname:?}");
        let items = sequence(&twhat, &v).map_err(|_| {
            value_error(format!(
                "{twhat}: expected (a, b, c) or (a, b, c, d), got {}",
                type_name(&v)
            ))
        })?;
        let params = items
            .iter()
            .enumerate()
            .map(|(i, p)| number(&format!("{twhat} parameter {i}"), p))
            .collect::<PyResult<Vec<f64>>>()?;
        terms.push(TermSpec {
            name: tname,
            params,
        });
    }
    Ok(VariableSpec {
        name,
        lo,
        hi,
        terms,
    })
}

fn parse_rule(what: &str, obj: &Bound<'_, PyAny>, inputs: usize) -> PyResult<RuleSpec> {
    let items = sequence(what, obj).map_err(|_| {
        value_error(format!(
            "{what}: expected ((term per input...), output_term) or with a weight as a third \
             item, got {}",
            type_name(obj)
        ))
    })?;
    if !(items.len() == 2 || items.len() == 3) {
        return Err(value_error(format!(
            "{what}: expected ((term per input...), output_term[, weight]), got {} items",
            items.len()
        )));
    }
    let antecedent_term = |i: usize, a: &Bound<'_, PyAny>| -> PyResult<Option<String>> {
        if a.is_none() {
            Ok(None)
        } else {
            string(&format!("{what} antecedent {i}"), a).map(Some)
        }
    };
    let antecedents = if items[0].is_instance_of::<PyString>() && inputs == 1 {
        // One input: a bare term name is accepted for the 1-tuple.
        vec![antecedent_term(0, &items[0])?]
    } else {
        sequence(&format!("{what} antecedents"), &items[0])?
            .iter()
            .enumerate()
            .map(|(i, a)| antecedent_term(i, a))
            .collect::<PyResult<_>>()?
    };
    let consequent = string(&format!("{what} output term"), &items[1])?;
    let weight = match items.get(2) {
        Some(w) if !w.is_none() => Some(number(&format!("{what} weight"), w)?),
        _ => None,
    };
    Ok(RuleSpec {
        antecedents,
        consequent,
        weight,
    })
}

/// Reads the whole description from the Python arguments.
pub fn parse_spec(
    inputs: &Bound<'_, PyAny>,
    output: &Bound<'_, PyAny>,
    rules: &Bound<'_, PyAny>,
    config: Config<f64>,
) -> PyResult<SystemSpec> {
    let inputs = sequence("inputs", inputs)?
        .iter()
        .enumerate()
        .map(|(k, v)| parse_variable(&format!("inputs[{k}]"), v))
        .collect::<PyResult<Vec<_>>>()?;
    let output = parse_variable("output", output)?;
    let rules = sequence("rules", rules)?
        .iter()
        .enumerate()
        .map(|(r, v)| parse_rule(&format!("rules[{r}]"), v, inputs.len()))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(SystemSpec {
        inputs,
        output,
        rules,
        config,
    })
}

/// A variable as the `inputs`/`output` getters return it: `(name, (lo, hi), {term: params})`.
pub fn variable_to_py<'py>(py: Python<'py>, v: &VariableSpec) -> PyResult<Bound<'py, PyTuple>> {
    let terms = PyDict::new(py);
    for t in &v.terms {
        terms.set_item(&t.name, PyTuple::new(py, &t.params)?)?;
    }
    PyTuple::new(
        py,
        [
            v.name.clone().into_pyobject(py)?.into_any(),
            (v.lo, v.hi).into_pyobject(py)?.into_any(),
            terms.into_any(),
        ],
    )
}

/// A rule as the `rules` getter returns it: `((terms...), out_term[, weight])`.
pub fn rule_to_py<'py>(py: Python<'py>, r: &RuleSpec) -> PyResult<Bound<'py, PyTuple>> {
    let ante = PyTuple::new(py, &r.antecedents)?.into_any();
    let out = r.consequent.clone().into_pyobject(py)?.into_any();
    match r.weight {
        None => PyTuple::new(py, [ante, out]),
        Some(w) => PyTuple::new(py, [ante, out, w.into_pyobject(py)?.into_any()]),
    }
}
