//! A friction profile between Python and Rust: a number (flat) or
//! `(mean, ((order, amplitude, phase), ...))`.

use crate::convert::{integer, number, sequence, type_name, value_error};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use twinworm_plant::{Harmonic, MAX_HARMONICS, Profile};

/// `(mean, ((order, amplitude, phase), ...))` of `p`.
pub fn profile_to_py<'py>(py: Python<'py>, p: &Profile) -> PyResult<Bound<'py, PyTuple>> {
    let h: Vec<(u16, f64, f64)> = p
        .harmonics()
        .iter()
        .map(|h| (h.order, h.amplitude, h.phase))
        .collect();
    PyTuple::new(
        py,
        [
            p.mean().into_pyobject(py)?.into_any(),
            PyTuple::new(py, h)?.into_any(),
        ],
    )
}

/// The profile of a Python value, each part checked and named under `what`.
pub fn profile_from_py(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Profile> {
    if let Ok(x) = number(what, obj) {
        return Ok(Profile::constant(x));
    }
    let parts = sequence(what, obj).map_err(|_| {
        value_error(format!(
            "{what}: expected a number or (mean, ((order, amplitude, phase), ...)), got {}",
            type_name(obj)
        ))
    })?;
    let [mean, harmonics] = parts.as_slice() else {
        return Err(value_error(format!(
            "{what}: expected (mean, ((order, amplitude, phase), ...)), got {} items",
            parts.len()
        )));
    };
    let mean = number(&format!("{what} mean"), mean)?;
    let items = sequence(&format!("{what} harmonics"), harmonics)?;
    if items.len() > MAX_HARMONICS {
        return Err(value_error(format!(
            "{what}: at most {MAX_HARMONICS} harmonics, got {}",
            items.len()
        )));
    }
    let mut hs = Vec::with_capacity(items.len());
    for (i, h) in items.iter().enumerate() {
        let hw = format!("{what} harmonic {i}");
        let t = sequence(&hw, h)?;
        let [order, amplitude, phase] = t.as_slice() else {
            return Err(value_error(format!(
                "{hw}: expected (order, amplitude, phase), got {} items",
                t.len()
            )));
        };
        let order = integer(&format!("{hw} order"), order, 1, i128::from(u16::MAX))?;
        hs.push(Harmonic::new(
            u16::try_from(order).unwrap_or(1),
            number(&format!("{hw} amplitude"), amplitude)?,
            number(&format!("{hw} phase"), phase)?,
        ));
    }
    Profile::from_slice(mean, &hs).map_err(|_| value_error(format!("{what}: too many harmonics")))
}
