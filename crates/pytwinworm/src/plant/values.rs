//! Parameter values between Python and the plant's serde tree: reading one by keyword, and
//! setting keywords, each checked as it is set.

use super::keywords::{Field, Kind, drive_fields, drive_tree, field, fields, node, tree};
use super::profile::{profile_from_py, profile_to_py};
use crate::convert::{integer, number, value_error};
use crate::error::Error;
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use serde_json::Value;
use twinworm_plant::compliant::Drive;
use twinworm_plant::{DacResolution, Params, Profile};

/// A bug of the bindings: a value that the serde tree should hold and does not.
pub fn internal(e: impl core::fmt::Display) -> PyErr {
    Error::Internal(format!("plant parameters: {e}")).into()
}

/// The Python value of parameter `f`, from its node in the serde tree.
pub fn to_py<'py>(py: Python<'py>, f: &Field, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match f.kind {
        Kind::Float => v.as_f64().into_pyobject(py)?.into_any(),
        Kind::Integer => v.as_u64().into_pyobject(py)?.into_any(),
        Kind::Profile => {
            let p: Profile = serde_json::from_value(v.clone()).map_err(internal)?;
            profile_to_py(py, &p)?.into_any()
        }
        Kind::Dac => match serde_json::from_value(v.clone()).map_err(internal)? {
            DacResolution::Bits(n) => n.into_pyobject(py)?.into_any(),
            DacResolution::Continuous => py.None().into_bound(py),
        },
    })
}

/// The serde node of parameter `f` from the Python value `v` (type and shape checked here,
/// widths by deserializing, values by [`Params::validate`] afterwards).
fn from_py(f: &Field, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    let name = f.keyword.as_str();
    let not_finite = || value_error(format!("{name} must be finite"));
    Ok(match f.kind {
        Kind::Float => {
            // JSON has no NaN: refuse it here, as validation would.
            let x = number(name, v)?;
            serde_json::Number::from_f64(x)
                .ok_or_else(not_finite)?
                .into()
        }
        Kind::Integer => integer(name, v, 0, i128::from(u64::MAX))?
            .try_into()
            .map(|n: u64| n.into())
            .map_err(|_| value_error(format!("{name}: out of range")))?,
        Kind::Profile => {
            let p = profile_from_py(name, v)?;
            let finite = p.mean().is_finite()
                && p.harmonics()
                    .iter()
                    .all(|h| h.amplitude.is_finite() && h.phase.is_finite());
            if !finite {
                return Err(not_finite());
            }
            serde_json::to_value(p).map_err(internal)?
        }
        Kind::Dac => {
            let dac = if v.is_none() {
                DacResolution::Continuous
            } else {
                DacResolution::Bits(integer(name, v, 0, 255)? as u8)
            };
            serde_json::to_value(dac).map_err(internal)?
        }
    })
}

/// The value of keyword `name` of `p`.
pub fn get_param<'py>(py: Python<'py>, p: &Params, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let f = field(name)
        .ok_or_else(|| PyAttributeError::new_err(format!("Plant has no parameter {name:?}")))?;
    let t = tree(p);
    to_py(py, f, node(&t, &f.keys).unwrap_or(&Value::Null))
}

/// The TypeError of an unknown keyword, listing the known ones.
fn unknown_keyword(name: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "Plant() got an unexpected keyword argument {name:?} (parameters: model, compliant, {}; \
         with compliant=True also {})",
        fields()
            .iter()
            .map(|f| f.keyword.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        drive_fields()
            .iter()
            .map(|f| f.keyword.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// `value` (serde tree `t`) with the parameters `kw` set, each checked as it is set (its
/// Python type and shape, then its width by deserializing with `from`).
fn set_in<'py, T>(
    mut t: Value,
    value: T,
    kw: impl IntoIterator<Item = (&'static Field, Bound<'py, PyAny>)>,
    from: impl Fn(Value) -> Result<T, serde_json::Error>,
) -> PyResult<T> {
    let mut out = value;
    for (f, v) in kw {
        let value = from_py(f, &v)?;
        let mut slot = &mut t;
        for k in &f.keys {
            slot = slot
                .get_mut(k)
                .ok_or_else(|| internal(format!("no key {:?}", f.path)))?;
        }
        *slot = value;
        // Deserializing checks what the Python value cannot show (an integer's width).
        out = from(t.clone()).map_err(|e| value_error(format!("{}: {e}", f.keyword)))?;
    }
    Ok(out)
}

/// `p` with the keyword parameters `kw` set (each checked as it is set; values by
/// [`Params::validate`] afterwards).
pub fn set_params<'py>(
    p: &Params,
    kw: impl IntoIterator<Item = (String, Bound<'py, PyAny>)>,
) -> PyResult<Params> {
    let kw = kw
        .into_iter()
        .map(|(name, v)| {
            field(&name)
                .map(|f| (f, v))
                .ok_or_else(|| unknown_keyword(&name))
        })
        .collect::<PyResult<Vec<_>>>()?;
    set_in(tree(p), *p, kw, serde_json::from_value)
}

/// `d` with the drive keyword parameters `kw` set (values by
/// `twinworm_plant::compliant::Params::validate` afterwards).
pub fn set_drive<'py>(
    d: &Drive,
    kw: impl IntoIterator<Item = (&'static Field, Bound<'py, PyAny>)>,
) -> PyResult<Drive> {
    set_in(drive_tree(d), *d, kw, serde_json::from_value)
}
