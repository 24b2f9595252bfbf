//! The `Mamdani` pyclass and the paper's constructors.

use crate::convert::{
    array, contiguous, number, sequence, shape_of, string, to_array, value_error,
};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use twinworm_fuzzy::paper;

use super::parse::{options, parse_spec, rule_to_py, variable_to_py};
use super::spec;
use super::system::{Engine, System};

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
///
/// The paper's system, point by point and on arrays, with every step of one evaluation:
///
/// >>> import numpy as np
/// >>> p = tw.fuzzy.paper_two_input()
/// >>> p.evaluate_many(np.array([0.5, 1.0]), np.array([0.0, 0.0])).round(6)
/// array([0.5     , 0.166667])
/// >>> t = p.trace(0.5, 0.0)
/// >>> t["fired"], t["output"], t["levels"]
/// (True, 0.5, {'small': 0.0, 'medium': 1.0, 'large': 0.0})
/// >>> p.membership("error", "medium", [0.25, 0.5])
/// array([0.5, 1. ])
/// >>> p.output_membership({"medium": 1.0}, [0.25, 0.5])
/// array([0.5, 1. ])
/// >>> p.with_options(and_="product").and_
/// 'product'
/// >>> import pathlib, tempfile
/// >>> path = pathlib.Path(tempfile.mkdtemp()) / "paper.fcl"
/// >>> p.save(path)
/// >>> tw.fuzzy.load(path).evaluate(0.5, 0.0)
/// (0.5,)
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
        // Sizes are checked and buffers reserved fallibly before anything is copied: a huge
        // broadcast view (zero strides, no memory of its own) raises MemoryError instead of
        // aborting the interpreter.
        let len = elements(&shape)?;
        let data = arrays
            .iter()
            .map(|a| contiguous_within(a, len))
            .collect::<PyResult<Vec<_>>>()?;
        let columns: Vec<&[f64]> = data.iter().map(|c| c.as_ref()).collect();
        let mut out = reserve(len)?;
        out.resize(len, 0.0);
        let system = &self.system;
        let out = py.detach(|| {
            system.evaluate_columns(&columns, &mut out);
            out
        });
        to_array(py, &shape, out)
    }

    /// Writes the system to ``path`` in the format of its extension (``.fis``, ``.fcl``,
    /// ``.fll``); ``tw.fuzzy.load`` reads it back. Only the exact centroid can be saved
    /// (``ValueError`` otherwise).
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("system")
            .to_string();
        let model = super::file::model_of_spec(&name, &self.system.spec).map_err(value_error)?;
        super::file::save_model(&model, &path)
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
        let out = *self.system.dynamic.output();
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

/// The number of elements of `shape`; `MemoryError` if it (or its size in bytes) overflows.
pub(crate) fn elements(shape: &[usize]) -> PyResult<usize> {
    shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .filter(|n| n.checked_mul(8).is_some_and(|b| b <= isize::MAX as usize))
        .ok_or_else(|| {
            PyMemoryError::new_err(format!("arrays of shape {shape:?} do not fit in memory"))
        })
}

/// An empty vector with room for `len` numbers, reserved fallibly (`MemoryError`).
pub(crate) fn reserve(len: usize) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| PyMemoryError::new_err(format!("cannot allocate {len} float64 values")))?;
    Ok(v)
}

/// The array's values as one slice: borrowed if contiguous, else copied into a buffer
/// reserved fallibly.
pub(crate) fn contiguous_within<'a>(
    a: &'a numpy::PyArrayLikeDyn<'_, f64, numpy::AllowTypeChange>,
    len: usize,
) -> PyResult<std::borrow::Cow<'a, [f64]>> {
    if numpy::PyUntypedArrayMethods::is_c_contiguous(&***a) {
        return Ok(contiguous(a));
    }
    let mut v = reserve(len)?;
    v.extend(a.as_array().iter().copied());
    Ok(std::borrow::Cow::Owned(v))
}
