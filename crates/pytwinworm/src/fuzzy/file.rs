//! `pytwinworm.fuzzy.load`: fuzzy systems read from files (`twinworm-fuzzy-io`), with any
//! number of inputs and outputs, Mamdani or Takagi–Sugeno.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use twinworm_fuzzy::{And, Defuzzifier};
use twinworm_fuzzy_io::{
    BlockDef, ConclusionDef, Expr, InputDef, LoadError, Model, OutputDef, RuleDef, SNorm, Shape,
    ShapeDef, System, TNorm, TermDef,
};

use super::spec::{SystemSpec, VariableSpec};

use super::class::{contiguous_within, elements, reserve};
use crate::convert::{array, number, shape_of, to_array, value_error};

/// A fuzzy system read from a file (``pytwinworm.fuzzy.load``): several inputs and outputs,
/// Mamdani outputs (exact centroid on piecewise-linear sets, adaptive quadrature on smooth
/// ones; bisector; mean/smallest/largest of maximum) or Takagi–Sugeno outputs (weighted
/// average/sum of constant or linear terms).
///
/// >>> import pathlib, tempfile
/// >>> import numpy as np
/// >>> import pytwinworm as tw
/// >>> folder = pathlib.Path(tempfile.mkdtemp())
/// >>> tw.fuzzy.paper_two_input().save(folder / "paper.fll")
/// >>> s = tw.fuzzy.load(folder / "paper.fll")
/// >>> s.input_names, s.output_names, s.input_ranges
/// (['error', 'velocity'], ['dkp'], [(0.0, 1.0), (-1.0, 1.0)])
/// >>> s.evaluate(0.5, 0.0)
/// (0.5,)
/// >>> s.evaluate_many(np.array([0.5, 1.0]), np.array([0.0, 0.0])).round(6)
/// array([[0.5     ],
///        [0.166667]])
/// >>> s.trace(0.5, 0.0)["outputs"]
/// (0.5,)
/// >>> head, _, _ = s.to_fll().partition("InputVariable: velocity")
/// >>> print(head.strip())
/// Engine: paper
/// InputVariable: error
///   enabled: true
///   range: 0.0 1.0
///   lock-range: true
///   term: small Triangle 0.0 0.0 0.5
///   term: medium Triangle 0.0 0.5 1.0
///   term: large Triangle 0.5 1.0 1.0
/// >>> s.save(folder / "paper.fis")
/// >>> [round(y, 12) for y in tw.fuzzy.load(folder / "paper.fis").evaluate(1.0, 0.0)]
/// [0.166666666667]
#[pyclass(name = "FuzzySystem", module = "pytwinworm.fuzzy", frozen)]
pub struct PyFuzzySystem {
    system: System,
}

#[pymethods]
impl PyFuzzySystem {
    /// The values of the outputs, in order, for one value per input: a tuple of floats, with
    /// ``None`` for an output where no rule fired (and the file declares no default).
    #[pyo3(signature = (*inputs))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.system.model().inputs.len();
        if inputs.len() != n {
            return Err(value_error(format!(
                "evaluate: expected {n} input(s), got {}",
                inputs.len()
            )));
        }
        let x = inputs
            .iter()
            .enumerate()
            .map(|(k, v)| number(&format!("evaluate: input {k}"), &v))
            .collect::<PyResult<Vec<f64>>>()?;
        PyTuple::new(py, self.system.evaluate(&x))
    }

    /// ``evaluate`` over arrays of one shape (one per input): an array of that shape with one
    /// more axis, of length the number of outputs, last; NaN where no rule fired.
    #[pyo3(signature = (*arrays))]
    fn evaluate_many<'py>(
        &self,
        py: Python<'py>,
        arrays: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let n = self.system.model().inputs.len();
        let m = self.system.model().outputs.len();
        if arrays.len() != n {
            return Err(value_error(format!(
                "evaluate_many: expected {n} array(s), got {}",
                arrays.len()
            )));
        }
        let arrays = arrays
            .iter()
            .enumerate()
            .map(|(k, a)| array(&format!("evaluate_many: input {k}"), &a))
            .collect::<PyResult<Vec<_>>>()?;
        let shape = arrays.first().map(shape_of).unwrap_or_default();
        if arrays.iter().any(|a| shape_of(a) != shape) {
            return Err(value_error("evaluate_many: arrays of different shapes"));
        }
        let len = elements(&shape)?;
        let total = len
            .checked_mul(m)
            .map_or_else(|| elements(&[usize::MAX, 2]), Ok)?;
        let data = arrays
            .iter()
            .map(|a| contiguous_within(a, len))
            .collect::<PyResult<Vec<_>>>()?;
        let mut out = reserve(total)?;
        out.resize(total, f64::NAN);
        let system = &self.system;
        let out = py.detach(|| {
            let mut scratch = Vec::new();
            let mut x = vec![0.0; n];
            let mut y = vec![None; m];
            for i in 0..len {
                for (xk, col) in x.iter_mut().zip(&data) {
                    *xk = col.get(i).copied().unwrap_or(f64::NAN);
                }
                system.evaluate_into(&x, &mut scratch, &mut y);
                for (k, v) in y.iter().enumerate() {
                    if let Some(slot) = out.get_mut(i * m + k) {
                        *slot = v.unwrap_or(f64::NAN);
                    }
                }
            }
            out
        });
        let mut full = shape.clone();
        full.push(m);
        to_array(py, &full, out)
    }

    /// The input names, in order.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.system
            .model()
            .inputs
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// The output names, in order.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.system
            .model()
            .outputs
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// ``(lo, hi)`` of every input.
    #[getter]
    fn input_ranges(&self) -> Vec<(f64, f64)> {
        self.system.model().inputs.iter().map(|v| v.range).collect()
    }

    /// ``(lo, hi)`` of every output.
    #[getter]
    fn output_ranges(&self) -> Vec<(f64, f64)> {
        self.system
            .model()
            .outputs
            .iter()
            .map(|v| v.range)
            .collect()
    }

    /// The system as FLL text.
    fn to_fll(&self) -> PyResult<String> {
        twinworm_fuzzy_io::fll::write(self.system.model()).map_err(PyValueError::new_err)
    }

    /// Writes the system to ``path`` in the format of its extension (``.fis``, ``.fcl``,
    /// ``.fll``); ``ValueError`` if that format cannot express it.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        save_model(self.system.model(), &path)
    }

    /// Every intermediate result of ``evaluate``: ``inputs``, ``degrees`` (per rule, in
    /// order, a list of ``(output, term, degree)`` for each of its conclusions) and
    /// ``outputs`` (as ``evaluate``).
    #[pyo3(signature = (*inputs))]
    fn trace<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyTuple>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let outputs = self.evaluate(py, inputs)?;
        let values = inputs
            .iter()
            .enumerate()
            .map(|(k, v)| number(&format!("trace: input {k}"), &v))
            .collect::<PyResult<Vec<f64>>>()?;
        let degrees = self.system.conclusion_degrees(&values);
        let m = self.system.model();
        let rules = pyo3::types::PyList::empty(py);
        let mut k = 0usize;
        for b in &m.blocks {
            for r in &b.rules {
                let d = pyo3::types::PyList::empty(py);
                for c in &r.conclusions {
                    let (Some(o), degree) = (m.outputs.get(c.output), degrees.get(k)) else {
                        continue;
                    };
                    let term = o.terms.get(c.term).map_or("", |t| t.name.as_str());
                    d.append((o.name.as_str(), term, degree.copied().unwrap_or(0.0)))?;
                    k += 1;
                }
                rules.append(d)?;
            }
        }
        let out = pyo3::types::PyDict::new(py);
        out.set_item("inputs", values)?;
        out.set_item("degrees", rules)?;
        out.set_item("outputs", outputs)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        let m = self.system.model();
        format!(
            "FuzzySystem({:?}, inputs={:?}, outputs={:?}, rules={})",
            m.name,
            self.input_names(),
            self.output_names(),
            m.blocks.iter().map(|b| b.rules.len()).sum::<usize>()
        )
    }
}

/// Reads a fuzzy system from ``path`` (``.fis``, ``.fcl`` or ``.fll``, by extension). Raises ``ValueError`` naming the file, line
/// and column of what does not parse, or that the file is longer than 1 MiB (checked while
/// reading); ``OSError`` if the file cannot be read.
#[pyfunction]
pub fn load_fuzzy(path: std::path::PathBuf) -> PyResult<PyFuzzySystem> {
    match twinworm_fuzzy_io::load(&path) {
        Ok(system) => Ok(PyFuzzySystem { system }),
        Err(LoadError::Io(p, e)) => Err(PyOSError::new_err(format!("{p}: {e}"))),
        Err(e) => Err(PyValueError::new_err(e.to_string())),
    }
}

/// Writes `model` to `path` in the format of its extension, replacing an existing file only
/// once the new one is complete.
pub fn save_model(model: &Model, path: &std::path::Path) -> PyResult<()> {
    let text = twinworm_fuzzy_io::to_text(model, path).map_err(PyValueError::new_err)?;
    crate::error::write_output(path, text)
}

fn terms_of(v: &VariableSpec) -> Result<Vec<TermDef>, String> {
    v.terms
        .iter()
        .map(|t| {
            let shape = match *t.params.as_slice() {
                [a, b, c] => Shape::Triangle(a, b, c),
                [a, b, c, d] => Shape::Trapezoid(a, b, c, d),
                _ => return Err(format!("term `{}`: expected 3 or 4 parameters", t.name)),
            };
            Ok(TermDef {
                name: t.name.clone(),
                shape: ShapeDef::Fixed(shape),
                height: 1.0,
            })
        })
        .collect()
}

/// A `Mamdani` description as a file model (exact centroid only: the sampled centroid and
/// the weighted average of term centroids have no counterpart in the file formats).
pub fn model_of_spec(name: &str, spec: &SystemSpec) -> Result<Model, String> {
    if spec.config.defuzzifier != Defuzzifier::Centroid {
        return Err(
            "only the exact centroid can be saved (the files' centroid is exact here)".into(),
        );
    }
    let inputs = spec
        .inputs
        .iter()
        .map(|v| {
            Ok(InputDef {
                name: v.name.clone(),
                range: (v.lo, v.hi),
                clamp: true,
                terms: terms_of(v)?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let o = &spec.output;
    let find = |terms: &[TermDef], n: &str| {
        terms
            .iter()
            .position(|t| t.name == n)
            .ok_or_else(|| format!("no term `{n}`"))
    };
    let out_terms = terms_of(o)?;
    let mut rules = vec![];
    for r in &spec.rules {
        let mut props = vec![];
        for (k, a) in r.antecedents.iter().enumerate() {
            if let Some(t) = a {
                props.push(Expr::Is {
                    input: k,
                    term: find(&inputs[k].terms, t)?,
                    hedges: vec![],
                });
            }
        }
        let mut it = props.into_iter();
        let first = it.next().ok_or("a rule uses no input")?;
        let antecedent = it.fold(first, |a, b| Expr::And(Box::new(a), Box::new(b)));
        rules.push(RuleDef {
            antecedent,
            conclusions: vec![ConclusionDef {
                output: 0,
                term: find(&out_terms, &r.consequent)?,
                hedges: vec![],
                complement: false,
            }],
            weight: r.weight.unwrap_or(1.0),
        });
    }
    Ok(Model {
        name: name.to_string(),
        inputs,
        outputs: vec![OutputDef {
            name: o.name.clone(),
            range: (o.lo, o.hi),
            clamp: false,
            aggregation: SNorm::Maximum,
            method: twinworm_fuzzy_io::Method::Centroid,
            default: spec.config.fallback,
            terms: out_terms,
        }],
        blocks: vec![BlockDef {
            name: String::new(),
            and: match spec.config.and {
                And::Min => TNorm::Minimum,
                And::Product => TNorm::Product,
            },
            or: SNorm::Maximum,
            implication: TNorm::Minimum,
            rules,
        }],
    })
}

/// A file model as a `Mamdani` description, when it is one: one output on the exact centroid
/// with maximum aggregation and minimum implication, inputs clamped, triangles and trapezoids
/// of height 1, one rule block whose rules are `AND`-chains of plain `input is term`
/// propositions concluding one output term. This is what a controller's `rules=` runs.
pub fn spec_of_model(model: &Model) -> Result<SystemSpec, String> {
    let ([output], [block]) = (model.outputs.as_slice(), model.blocks.as_slice()) else {
        return Err("expected one output and one rule block".into());
    };
    if output.method != twinworm_fuzzy_io::Method::Centroid
        || output.aggregation != SNorm::Maximum
        || block.implication != TNorm::Minimum
    {
        return Err("expected the centroid, maximum aggregation and minimum implication".into());
    }
    let and = match block.and {
        TNorm::Minimum => And::Min,
        TNorm::Product => And::Product,
        _ => return Err("expected minimum or product AND".into()),
    };
    let variable = |name: &str, range: (f64, f64), terms: &[TermDef]| {
        let terms = terms
            .iter()
            .map(|t| {
                let params = match &t.shape {
                    _ if t.height != 1.0 => vec![],
                    ShapeDef::Fixed(Shape::Triangle(a, b, c)) => vec![*a, *b, *c],
                    ShapeDef::Fixed(Shape::Trapezoid(a, b, c, d)) => vec![*a, *b, *c, *d],
                    _ => vec![],
                };
                if params.is_empty() {
                    return Err(format!(
                        "term `{}` of `{name}`: expected a triangle or trapezoid of height 1",
                        t.name
                    ));
                }
                Ok(super::spec::TermSpec {
                    name: t.name.clone(),
                    params,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok::<_, String>(VariableSpec {
            name: name.to_string(),
            lo: range.0,
            hi: range.1,
            terms,
        })
    };
    let inputs = model
        .inputs
        .iter()
        .map(|v| {
            if v.clamp {
                variable(&v.name, v.range, &v.terms)
            } else {
                Err(format!("input `{}`: expected clamped inputs", v.name))
            }
        })
        .collect::<Result<Vec<_>, String>>()?;
    let out = variable(&output.name, output.range, &output.terms)?;
    let mut rules = Vec::with_capacity(block.rules.len());
    for (k, rule) in block.rules.iter().enumerate() {
        let mut antecedents = vec![None; inputs.len()];
        let mut stack = vec![&rule.antecedent];
        while let Some(e) = stack.pop() {
            match e {
                Expr::And(a, b) => stack.extend([b.as_ref(), a.as_ref()]),
                Expr::Is {
                    input,
                    term,
                    hedges,
                } if hedges.is_empty() => {
                    let slot = antecedents
                        .get_mut(*input)
                        .ok_or_else(|| format!("rule {k}: no input {input}"))?;
                    if slot.is_some() {
                        return Err(format!("rule {k}: input {input} used twice"));
                    }
                    let name = inputs[*input]
                        .terms
                        .get(*term)
                        .ok_or_else(|| format!("rule {k}: no term {term}"))?;
                    *slot = Some(name.name.clone());
                }
                _ => return Err(format!("rule {k}: expected `input is term` joined by AND")),
            }
        }
        let [c] = rule.conclusions.as_slice() else {
            return Err(format!("rule {k}: expected one conclusion"));
        };
        if c.output != 0 || !c.hedges.is_empty() || c.complement {
            return Err(format!("rule {k}: expected a plain `output is term`"));
        }
        let consequent = out
            .terms
            .get(c.term)
            .ok_or_else(|| format!("rule {k}: no output term {}", c.term))?
            .name
            .clone();
        rules.push(super::spec::RuleSpec {
            antecedents,
            consequent,
            weight: (rule.weight != 1.0).then_some(rule.weight),
        });
    }
    Ok(SystemSpec {
        inputs,
        output: out,
        rules,
        config: twinworm_fuzzy::Config {
            and,
            defuzzifier: Defuzzifier::Centroid,
            fallback: output.default,
        },
    })
}

impl PyFuzzySystem {
    /// The file model it evaluates.
    pub fn model(&self) -> &Model {
        self.system.model()
    }
}
