//! The laboratory's parameter ranges (`twinworm_lab::limits`) for Python: the same numbers the
//! command line checks, so neither side hard-codes them.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use twinworm_lab::limits;

/// `{name: (min, max, unit)}` for every count and real-valued limit, plus the file-size caps
/// `model_file_bytes` and `log_file_bytes` as `(0, max, "bytes")`.
///
/// >>> import pytwinworm as tw
/// >>> tw.parameter_limits()["targets_per_class"]
/// (1, 100000, '')
/// >>> tw.parameter_limits()["model_file_bytes"]
/// (0, 1048576, 'bytes')
#[pyfunction]
pub fn parameter_limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for l in limits::COUNTS {
        out.set_item(l.name, (l.min, l.max, l.unit))?;
    }
    for l in limits::REALS {
        out.set_item(l.name, (l.min, l.max, l.unit))?;
    }
    out.set_item(
        "model_file_bytes",
        (0u64, limits::MODEL_FILE_BYTES, "bytes"),
    )?;
    out.set_item("log_file_bytes", (0u64, limits::LOG_FILE_BYTES, "bytes"))?;
    Ok(out)
}
