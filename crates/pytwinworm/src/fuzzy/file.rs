//! `pytwinworm.fuzzy.load`: fuzzy systems read from files (`twinworm-fuzzy-io`), with any
//! number of inputs and outputs, Mamdani or Takagi–Sugeno.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use twinworm_fuzzy_io::{LoadError, System};

use super::class::{contiguous_within, elements, reserve};
use crate::convert::{array, number, shape_of, to_array, value_error};

/// A fuzzy system read from a file (``pytwinworm.fuzzy.load``): several inputs and outputs,
/// Mamdani outputs (exact centroid on piecewise-linear sets, adaptive quadrature on smooth
/// ones; bisector; mean/smallest/largest of maximum) or Takagi–Sugeno outputs (weighted
/// average/sum of constant or linear terms).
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

    /// Writes the system to ``path`` (``.fll``).
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        let text = self.to_fll()?;
        std::fs::write(&path, text)
            .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))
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

/// Reads a fuzzy system from ``path`` (``.fll``). Raises ``ValueError`` naming the file, line
/// and column of what does not parse, ``OSError`` if the file cannot be read.
#[pyfunction]
pub fn load_fuzzy(path: std::path::PathBuf) -> PyResult<PyFuzzySystem> {
    match twinworm_fuzzy_io::load(&path) {
        Ok(system) => Ok(PyFuzzySystem { system }),
        Err(LoadError::Io(p, e)) => Err(PyOSError::new_err(format!("{p}: {e}"))),
        Err(e) => Err(PyValueError::new_err(e.to_string())),
    }
}
