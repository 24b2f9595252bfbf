//! `pytwinworm.fuzzy.Mamdani`: Mamdani systems from Python, and the paper's two rule bases.

pub mod engine;
pub mod spec;

use std::sync::Arc;

use crate::convert::{
    array, contiguous, number, pairs, sequence, shape_of, string, to_array, tuple_of, type_name,
    value_error,
};
use engine::DynMamdani;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use spec::{RuleSpec, SystemSpec, TermSpec, VariableSpec};
use twinworm_control::schedule::{Schedule1, Schedule2};
use twinworm_fuzzy::{Config, paper};

/// Which code evaluates a system (held once per system, so the size spread does not matter).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Engine {
    /// `paper::one_input::<f64>()` (with the chosen options).
    PaperOneInput(paper::OneInput<f64>),
    /// `paper::two_input::<f64>()` (with the chosen options).
    PaperTwoInput(paper::TwoInput<f64>),
    /// The run-time sized engine of [`engine`].
    Dynamic,
}

/// A ready system: the engine that evaluates it and the run-time sized twin that describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// How it is evaluated.
    pub engine: Engine,
    /// The run-time sized system (evaluates [`Engine::Dynamic`]; describes every kind).
    pub dynamic: Arc<DynMamdani>,
    /// Its description by names.
    pub spec: Arc<SystemSpec>,
}

impl System {
    /// Builds a system from its description.
    pub fn from_spec(spec: SystemSpec) -> Result<Self, String> {
        let dynamic = spec::build(&spec)?;
        Ok(Self {
            engine: Engine::Dynamic,
            dynamic: Arc::new(dynamic),
            spec: Arc::new(spec),
        })
    }

    /// The paper's one-input system with `config`.
    pub fn paper_one_input(config: Config<f64>) -> Result<Self, String> {
        let p = paper::OneInput::with_config(config).map_err(|e| e.to_string())?;
        let mut s = Self::from_spec(spec::paper_one_input(config))?;
        s.engine = Engine::PaperOneInput(p);
        Ok(s)
    }

    /// The paper's two-input system with `config`.
    pub fn paper_two_input(config: Config<f64>) -> Result<Self, String> {
        let p = paper::TwoInput::with_config(config).map_err(|e| e.to_string())?;
        let mut s = Self::from_spec(spec::paper_two_input(config))?;
        s.engine = Engine::PaperTwoInput(p);
        Ok(s)
    }

    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        self.spec.inputs.len()
    }

    /// The crisp output for `x` (one value per input).
    #[inline]
    pub fn evaluate(&self, x: &[f64]) -> Option<f64> {
        match (&self.engine, x) {
            (Engine::PaperTwoInput(p), &[e, v]) => p.evaluate(e, v),
            (Engine::PaperOneInput(p), &[e]) => p.evaluate(e),
            _ => self.dynamic.evaluate(x),
        }
    }

    /// Evaluates every row of `columns` into `out` (NaN where no rule fired, no fallback).
    pub fn evaluate_columns(&self, columns: &[&[f64]], out: &mut [f64]) {
        match (&self.engine, columns) {
            (Engine::PaperTwoInput(p), &[e, v]) => {
                for ((o, &e), &v) in out.iter_mut().zip(e).zip(v) {
                    *o = p.evaluate(e, v).unwrap_or(f64::NAN);
                }
            }
            (Engine::PaperOneInput(p), &[e]) => {
                for (o, &e) in out.iter_mut().zip(e) {
                    *o = p.evaluate(e).unwrap_or(f64::NAN);
                }
            }
            _ => self.dynamic.evaluate_columns(columns, out),
        }
    }

    /// Every intermediate result, from the engine that evaluates the system.
    pub fn trace(&self, x: &[f64]) -> engine::DynTrace {
        match (&self.engine, x) {
            (Engine::PaperTwoInput(p), &[e, v]) => {
                let t = p.trace(e, v);
                // The rules of the description are the table's cells, row-major.
                let mut strengths = Vec::new();
                for (row, srow) in paper::TWO_INPUT_RULES.iter().zip(&t.strengths) {
                    for (cell, &s) in row.iter().zip(srow) {
                        if cell.is_some() {
                            strengths.push(s);
                        }
                    }
                }
                engine::DynTrace {
                    degrees: vec![t.degrees_a.to_vec(), t.degrees_b.to_vec()],
                    strengths,
                    levels: t.levels.to_vec(),
                    output: t.output,
                }
            }
            (Engine::PaperOneInput(p), &[e]) => {
                let t = p.trace(e);
                let strengths = paper::ONE_INPUT_RULES
                    .iter()
                    .zip(&t.strengths)
                    .filter(|(c, _)| c.is_some())
                    .map(|(_, &s)| s)
                    .collect();
                engine::DynTrace {
                    degrees: vec![t.degrees.to_vec()],
                    strengths,
                    levels: t.levels.to_vec(),
                    output: t.output,
                }
            }
            _ => self.dynamic.trace(x),
        }
    }

    /// The paper kind, if any: `"paper_one_input"` or `"paper_two_input"`.
    pub fn paper_kind(&self) -> Option<&'static str> {
        match self.engine {
            Engine::PaperOneInput(_) => Some("paper_one_input"),
            Engine::PaperTwoInput(_) => Some("paper_two_input"),
            Engine::Dynamic => None,
        }
    }
}

/// The controllers' view of a one-input system.
impl Schedule1<f64> for System {
    #[inline]
    fn delta(&self, error: f64) -> Option<f64> {
        match &self.engine {
            Engine::PaperOneInput(p) => p.evaluate(error),
            _ => self.dynamic.evaluate(&[error]),
        }
    }
}

/// The controllers' view of a two-input system.
impl Schedule2<f64> for System {
    #[inline]
    fn delta(&self, error: f64, velocity: f64) -> Option<f64> {
        match &self.engine {
            Engine::PaperTwoInput(p) => p.evaluate(error, velocity),
            _ => self.dynamic.evaluate(&[error, velocity]),
        }
    }
}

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

fn variable_to_py<'py>(py: Python<'py>, v: &VariableSpec) -> PyResult<Bound<'py, PyTuple>> {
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

fn rule_to_py<'py>(py: Python<'py>, r: &RuleSpec) -> PyResult<Bound<'py, PyTuple>> {
    let ante = PyTuple::new(py, &r.antecedents)?.into_any();
    let out = r.consequent.clone().into_pyobject(py)?.into_any();
    match r.weight {
        None => PyTuple::new(py, [ante, out]),
        Some(w) => PyTuple::new(py, [ante, out, w.into_pyobject(py)?.into_any()]),
    }
}

/// A Mamdani fuzzy system (min-AND or product-AND, min implication, max aggregation).
///
/// Args:
///     inputs: ``[(name, (lo, hi), {term: (a, b, c) or (a, b, c, d)}), ...]``: triangles
///         ``a <= b <= c`` and trapezoids ``a <= b <= c <= d``; inputs are clamped into
///         ``[lo, hi]``.
///     output: ``(name, (lo, hi), {term: params})``.
///     rules: ``[((term per input...), out_term), ...]``; a term may be ``None`` (input not
///         used); an optional third item is the rule's weight in ``[0, 1]``.
///     no_rule: ``None`` (``evaluate`` returns ``None``, ``evaluate_many`` NaN, when no rule
///         fires) or the float to return instead.
///     defuzzifier: ``"centroid"`` (exact), ``"centroid:N"`` (sampled at N points, as MATLAB,
///         scikit-fuzzy and fuzzylite do) or ``"weighted_average"``.
///     and_: ``"min"`` or ``"product"``.
///
/// Raises:
///     ValueError: naming the argument, for any malformed or invalid part.
///
/// >>> import pytwinworm as tw
/// >>> m = tw.fuzzy.Mamdani(
/// ...     inputs=[("x", (0.0, 1.0), {"lo": (0, 0, 1), "hi": (0, 1, 1)})],
/// ...     output=("y", (0.0, 1.0), {"lo": (0, 0, 1), "hi": (0, 1, 1)}),
/// ...     rules=[(("lo",), "hi"), (("hi",), "lo")])
/// >>> round(m.evaluate(0.0), 12)
/// 0.666666666667
#[pyclass(frozen, name = "Mamdani", module = "pytwinworm.fuzzy")]
pub struct PyMamdani {
    system: System,
}

impl PyMamdani {
    /// The Rust system.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Wraps a system.
    pub fn new_from(system: System) -> Self {
        Self { system }
    }

    fn inputs_from(&self, what: &str, args: &Bound<'_, PyTuple>) -> PyResult<Vec<f64>> {
        let n = self.system.input_count();
        if args.len() != n {
            return Err(value_error(format!(
                "{what}: expected {n} input(s) ({}), got {}",
                self.names().join(", "),
                args.len()
            )));
        }
        args.iter()
            .zip(&self.system.spec.inputs)
            .enumerate()
            .map(|(k, (a, v))| number(&format!("{what}: input {k} ({})", v.name), &a))
            .collect()
    }

    fn names(&self) -> Vec<String> {
        self.system
            .spec
            .inputs
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }
}

#[pymethods]
impl PyMamdani {
    #[new]
    #[pyo3(signature = (inputs, output, rules, no_rule=None, defuzzifier=None, and_=None))]
    fn py_new(
        inputs: &Bound<'_, PyAny>,
        output: &Bound<'_, PyAny>,
        rules: &Bound<'_, PyAny>,
        no_rule: Option<&Bound<'_, PyAny>>,
        defuzzifier: Option<&Bound<'_, PyAny>>,
        and_: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let config = options(no_rule, defuzzifier, and_)?;
        let spec = parse_spec(inputs, output, rules, config)?;
        System::from_spec(spec)
            .map(Self::new_from)
            .map_err(value_error)
    }

    /// The crisp output for one value per input, or ``None`` when no rule fires (and
    /// ``no_rule`` is ``None``). Inputs are clamped into their universes; NaN fires no rule.
    #[pyo3(signature = (*inputs))]
    fn evaluate(&self, inputs: &Bound<'_, PyTuple>) -> PyResult<Option<f64>> {
        // The common case first: as many floats as inputs, no allocation.
        if let (Engine::PaperTwoInput(p), 2) = (&self.system.engine, inputs.len())
            && let (Ok(e), Ok(v)) = (inputs.get_item(0), inputs.get_item(1))
            && let (Ok(e), Ok(v)) = (
                e.cast::<pyo3::types::PyFloat>(),
                v.cast::<pyo3::types::PyFloat>(),
            )
        {
            return Ok(p.evaluate(e.value(), v.value()));
        }
        let x = self.inputs_from("evaluate", inputs)?;
        Ok(self.system.evaluate(&x))
    }

    /// Evaluates element-wise over arrays of equal shape, one per input; returns a float64
    /// array of that shape with NaN where no rule fires (and ``no_rule`` is ``None``). The GIL
    /// is released during the computation.
    #[pyo3(signature = (*arrays))]
    fn evaluate_many<'py>(
        &self,
        py: Python<'py>,
        arrays: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let n = self.system.input_count();
        let names = self.names();
        if arrays.len() != n {
            return Err(value_error(format!(
                "evaluate_many: expected {n} array(s) ({}), got {}",
                names.join(", "),
                arrays.len()
            )));
        }
        let arrays = arrays
            .iter()
            .enumerate()
            .map(|(k, a)| array(&format!("evaluate_many: input {k} ({})", names[k]), &a))
            .collect::<PyResult<Vec<_>>>()?;
        let shape = shape_of(&arrays[0]);
        for (k, a) in arrays.iter().enumerate().skip(1) {
            let s = shape_of(a);
            if s != shape {
                return Err(value_error(format!(
                    "evaluate_many: arrays of different shapes: input 0 ({}) has {shape:?}, \
                     input {k} ({}) has {s:?}",
                    names[0], names[k]
                )));
            }
        }
        let data: Vec<_> = arrays.iter().map(contiguous).collect();
        let columns: Vec<&[f64]> = data.iter().map(|c| c.as_ref()).collect();
        let len = columns.first().map_or(0, |c| c.len());
        let system = &self.system;
        let out = py.detach(|| {
            let mut out = vec![0.0; len];
            system.evaluate_columns(&columns, &mut out);
            out
        });
        to_array(py, &shape, out)
    }

    /// Every intermediate result of ``evaluate``: a dict with ``inputs``, ``degrees`` (per
    /// input, ``{term: membership}``), ``strengths`` (per rule, in rule order), ``levels``
    /// (``{output term: clip level}``), ``output`` (as ``evaluate``) and ``fired``.
    #[pyo3(signature = (*inputs))]
    fn trace<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = self.inputs_from("trace", inputs)?;
        let t = self.system.trace(&x);
        let spec = &self.system.spec;
        let d = PyDict::new(py);
        let named = PyDict::new(py);
        for (v, &xi) in spec.inputs.iter().zip(&x) {
            named.set_item(&v.name, xi)?;
        }
        d.set_item("inputs", named)?;
        let degrees = PyList::empty(py);
        for (v, deg) in spec.inputs.iter().zip(&t.degrees) {
            let m = PyDict::new(py);
            for (term, &mu) in v.terms.iter().zip(deg) {
                m.set_item(&term.name, mu)?;
            }
            degrees.append(m)?;
        }
        d.set_item("degrees", degrees)?;
        d.set_item("strengths", &t.strengths)?;
        let levels = PyDict::new(py);
        for (term, &h) in spec.output.terms.iter().zip(&t.levels) {
            levels.set_item(&term.name, h)?;
        }
        d.set_item("levels", levels)?;
        d.set_item("output", t.output)?;
        d.set_item("fired", t.levels.iter().any(|&h| h > 0.0))?;
        Ok(d)
    }

    /// The membership of ``x`` (array-like) in ``term`` of ``variable`` (an input or the
    /// output, by name), unclamped: for plotting the sets.
    fn membership<'py>(
        &self,
        py: Python<'py>,
        variable: &str,
        term: &str,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let spec = &self.system.spec;
        let dynamic = &self.system.dynamic;
        let found = spec
            .inputs
            .iter()
            .zip(dynamic.inputs())
            .find(|(v, _)| v.name == variable)
            .map(|(v, d)| (v, d.terms().to_vec()));
        let (v, terms) = match found {
            Some(f) => f,
            None if spec.output.name == variable => {
                let o = &spec.output;
                let terms = o
                    .terms
                    .iter()
                    .map(|t| match *t.params.as_slice() {
                        [a, b, c] => twinworm_fuzzy::Term::triangle(a, b, c),
                        [a, b, c, d] => twinworm_fuzzy::Term::trapezoid(a, b, c, d),
                        _ => twinworm_fuzzy::Term::triangle(0.0, 0.0, 0.0),
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| value_error(e.to_string()))?;
                (o, terms)
            }
            None => {
                return Err(value_error(format!(
                    "variable: unknown variable {variable:?} (inputs: {}; output: {})",
                    self.names().join(", "),
                    spec.output.name
                )));
            }
        };
        let i = v.terms.iter().position(|t| t.name == term).ok_or_else(|| {
            value_error(format!(
                "term: unknown term {term:?} of {variable:?} (its terms: {})",
                v.terms
                    .iter()
                    .map(|t| t.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        let t = terms[i];
        crate::convert::map_array(py, "x", x, move |x| t.membership(x))
    }

    /// The aggregated output set ``max_k min(h_k, μ_k(y))`` at ``y`` (array-like) for the
    /// clip levels of ``trace(...)["levels"]`` (a dict by term name, or a sequence).
    fn output_membership<'py>(
        &self,
        py: Python<'py>,
        levels: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let terms = &self.system.spec.output.terms;
        let h: Vec<f64> = if let Ok(d) = levels.cast::<PyDict>() {
            terms
                .iter()
                .map(|t| match d.get_item(&t.name)? {
                    Some(v) => number(&format!("levels[{:?}]", t.name), &v),
                    None => Ok(0.0),
                })
                .collect::<PyResult<_>>()?
        } else {
            let items = sequence("levels", levels)?;
            if items.len() != terms.len() {
                return Err(value_error(format!(
                    "levels: expected {} clip levels, got {}",
                    terms.len(),
                    items.len()
                )));
            }
            items
                .iter()
                .enumerate()
                .map(|(i, v)| number(&format!("levels[{i}]"), v))
                .collect::<PyResult<_>>()?
        };
        let out = *self.system.dynamic.full_output();
        crate::convert::map_array(py, "y", y, move |y| out.membership(&h, y))
    }

    /// The same rules with other inference options: keywords ``no_rule``, ``defuzzifier``,
    /// ``and_``; an omitted keyword keeps the current option.
    #[pyo3(signature = (**options))]
    fn with_options(&self, options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut config = self.system.spec.config;
        if let Some(kw) = options {
            for (k, v) in kw.iter() {
                let key = string("with_options keyword", &k)?;
                match key.as_str() {
                    "defuzzifier" => {
                        config.defuzzifier = spec::parse_defuzzifier(&string("defuzzifier", &v)?)
                            .map_err(value_error)?;
                    }
                    "and_" => {
                        config.and = spec::parse_and(&string("and_", &v)?).map_err(value_error)?;
                    }
                    "no_rule" => {
                        config.fallback = if v.is_none() {
                            None
                        } else {
                            spec::check_no_rule(Some(number("no_rule", &v)?))
                                .map_err(value_error)?
                        };
                    }
                    other => {
                        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                            "with_options() got an unexpected keyword argument {other:?}"
                        )));
                    }
                }
            }
        }
        let system = match self.system.engine {
            Engine::PaperOneInput(_) => System::paper_one_input(config),
            Engine::PaperTwoInput(_) => System::paper_two_input(config),
            Engine::Dynamic => {
                let mut s = (*self.system.spec).clone();
                s.config = config;
                System::from_spec(s)
            }
        };
        system.map(Self::new_from).map_err(value_error)
    }

    /// The inputs, as given to the constructor (normalised to tuples and dicts).
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for v in &self.system.spec.inputs {
            l.append(variable_to_py(py, v)?)?;
        }
        Ok(l)
    }

    /// The output, as given to the constructor.
    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        variable_to_py(py, &self.system.spec.output)
    }

    /// The rules, as given to the constructor (``((terms...), out_term[, weight])``).
    #[getter]
    fn rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for r in &self.system.spec.rules {
            l.append(rule_to_py(py, r)?)?;
        }
        Ok(l)
    }

    /// The input names, in ``evaluate`` order.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.names()
    }

    /// The value returned when no rule fires (``None``: report it).
    #[getter]
    fn no_rule(&self) -> Option<f64> {
        self.system.spec.config.fallback
    }

    /// The defuzzifier, as a string.
    #[getter]
    fn defuzzifier(&self) -> String {
        spec::defuzzifier_name(self.system.spec.config.defuzzifier)
    }

    /// The fuzzy AND, ``"min"`` or ``"product"``.
    #[getter]
    fn and_(&self) -> &'static str {
        spec::and_name(self.system.spec.config.and)
    }

    /// ``"paper_one_input"`` or ``"paper_two_input"`` for the paper's systems (which run the
    /// Rust ``twinworm_fuzzy::paper`` code), else ``None``.
    #[getter]
    fn paper(&self) -> Option<&'static str> {
        self.system.paper_kind()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyMamdani>()
            .map(|o| {
                let o = o.get();
                o.system.spec == self.system.spec
                    && o.system.paper_kind() == self.system.paper_kind()
            })
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let s = &self.system.spec;
        let kind = self
            .system
            .paper_kind()
            .map(|k| format!("{k}, "))
            .unwrap_or_default();
        format!(
            "Mamdani({kind}inputs=[{}], output={:?}, {} rules, defuzzifier={:?}, and_={:?}, no_rule={})",
            s.inputs
                .iter()
                .map(|v| format!("{:?}", v.name))
                .collect::<Vec<_>>()
                .join(", "),
            s.output.name,
            s.rules.len(),
            spec::defuzzifier_name(s.config.defuzzifier),
            spec::and_name(s.config.and),
            s.config
                .fallback
                .map_or("None".to_string(), |v| format!("{v:?}")),
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let c = self.system.spec.config;
        let opts = (
            c.fallback,
            spec::defuzzifier_name(c.defuzzifier),
            spec::and_name(c.and),
        );
        if let Some(kind) = self.system.paper_kind() {
            // The paper's systems are rebuilt by their constructors, so they keep running the
            // Rust paper code after unpickling.
            let f = py.import("pytwinworm.fuzzy")?.getattr(kind)?;
            return PyTuple::new(py, [f, opts.into_pyobject(py)?.into_any()]);
        }
        let cls = py.get_type::<PyMamdani>().into_any();
        let args = (
            self.inputs(py)?,
            self.output(py)?,
            self.rules(py)?,
            opts.0,
            opts.1,
            opts.2,
        );
        PyTuple::new(py, [cls, args.into_pyobject(py)?.into_any()])
    }
}

/// The paper's one-input system (``E`` small/medium/large → δKp large/medium/small), running
/// ``twinworm_fuzzy::paper::one_input::<f64>()``.
#[pyfunction]
#[pyo3(signature = (no_rule=None, defuzzifier=None, and_=None))]
pub fn paper_one_input(
    no_rule: Option<&Bound<'_, PyAny>>,
    defuzzifier: Option<&Bound<'_, PyAny>>,
    and_: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMamdani> {
    let config = options(no_rule, defuzzifier, and_)?;
    System::paper_one_input(config)
        .map(PyMamdani::new_from)
        .map_err(value_error)
}

/// The paper's two-input system (error 3 terms, velocity NL NM S PM PL, 8 rules, no
/// adjustment elsewhere), running ``twinworm_fuzzy::paper::two_input::<f64>()``.
#[pyfunction]
#[pyo3(signature = (no_rule=None, defuzzifier=None, and_=None))]
pub fn paper_two_input(
    no_rule: Option<&Bound<'_, PyAny>>,
    defuzzifier: Option<&Bound<'_, PyAny>>,
    and_: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMamdani> {
    let config = options(no_rule, defuzzifier, and_)?;
    System::paper_two_input(config)
        .map(PyMamdani::new_from)
        .map_err(value_error)
}

/// Test support: the paper's two-input system evaluated directly by
/// ``twinworm_fuzzy::paper::two_input::<f64>()`` (default options), without the binding's
/// dispatch, as a Rust-side reference.
#[pyfunction]
pub fn reference_paper_two_input(error: f64, velocity: f64) -> Option<f64> {
    paper::two_input::<f64>().evaluate(error, velocity)
}

/// Test support: the paper's one-input system evaluated directly by the Rust crate.
#[pyfunction]
pub fn reference_paper_one_input(error: f64) -> Option<f64> {
    paper::one_input::<f64>().evaluate(error)
}
