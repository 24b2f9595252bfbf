//! Python → Rust conversions that name the argument they fail on, and the error mapping;
//! and the Rust → Python objects of results ([`json_to_py`], [`json_float`]).
//!
//! Every bad argument becomes a `ValueError` whose message starts with the argument's name as
//! the Python call spells it. Only pyo3's own signature checks (a missing or unexpected
//! argument) raise `TypeError`, as any Python function does.

use numpy::ndarray::ArrayD;
use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A `ValueError` with `msg`.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// A real number (int or float, numpy scalars and 0-d arrays included; not bool, not str,
/// and not an array of one or more dimensions, even of one element: numpy deprecates reading
/// those as a number, and a future numpy refuses it).
pub fn number(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(value_error(format!(
            "{what}: expected a number, got {}",
            type_name(obj)
        )));
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>()
        && a.ndim() > 0
    {
        return Err(value_error(format!(
            "{what}: expected a number, got an array of shape {:?}",
            a.shape()
        )));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    obj.extract::<f64>()
        .map_err(|_| value_error(format!("{what}: expected a number, got {}", type_name(obj))))
}

/// A finite real number.
pub fn finite(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x = number(what, obj)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(value_error(format!("{what}: must be finite, got {x}")))
    }
}

/// An integer in `[lo, hi]` (Python int or numpy integer; not bool, not float).
pub fn integer(what: &str, obj: &Bound<'_, PyAny>, lo: i128, hi: i128) -> PyResult<i128> {
    let bad = || {
        value_error(format!(
            "{what}: expected an integer in [{lo}, {hi}], got {}",
            obj.repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| type_name(obj))
        ))
    };
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyFloat>() {
        return Err(bad());
    }
    let v = if obj.is_instance_of::<PyInt>() {
        obj.extract::<i128>().map_err(|_| bad())?
    } else {
        // numpy integers and other objects with __index__.
        obj.call_method0("__index__")
            .and_then(|i| i.extract::<i128>())
            .map_err(|_| bad())?
    };
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(bad())
    }
}

/// A string.
pub fn string(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    obj.cast::<PyString>()
        .map(|s| s.to_string())
        .map_err(|_| value_error(format!("{what}: expected a str, got {}", type_name(obj))))
}

/// The index in `names` of the string option `obj`: how every string option of the Python
/// API is read. A name matches ignoring ASCII case, with `_` read as `-`
/// (`"Friction_Increase"` is `"friction-increase"`), so no option is case-sensitive where
/// another is not.
///
/// # Errors
/// A `ValueError` naming `what` and the allowed values, for a value that is not a `str` or
/// that names none of them.
pub fn choice(what: &str, obj: &Bound<'_, PyAny>, names: &[&str]) -> PyResult<usize> {
    let allowed = || {
        names
            .iter()
            .map(|n| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let given = obj.cast::<PyString>().map_err(|_| {
        value_error(format!(
            "{what}: expected one of {}, got {}",
            allowed(),
            type_name(obj)
        ))
    })?;
    let given = given.to_cow()?;
    let key = |s: &str| -> String {
        s.chars()
            .map(|c| {
                if c == '_' {
                    '-'
                } else {
                    c.to_ascii_lowercase()
                }
            })
            .collect()
    };
    let wanted = key(&given);
    names.iter().position(|n| key(n) == wanted).ok_or_else(|| {
        value_error(format!(
            "{what}: expected one of {}, got {given:?}",
            allowed()
        ))
    })
}

/// `choose(argument, value, allowed)`: the name among `allowed` that the string option
/// `value` names, read by [`choice`]; the Python package reads its own string options with
/// it (`pytwinworm.vocabulary.choose`).
///
/// # Errors
/// As [`choice`], naming `argument`.
#[pyfunction]
pub fn choose(argument: &str, value: &Bound<'_, PyAny>, allowed: Vec<String>) -> PyResult<String> {
    let names: Vec<&str> = allowed.iter().map(String::as_str).collect();
    let i = choice(argument, value, &names)?;
    Ok(allowed[i].clone())
}

/// The items of a list or tuple (a str is not a sequence here).
pub fn sequence<'py>(what: &str, obj: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if let Ok(t) = obj.cast::<PyTuple>() {
        return Ok(t.iter().collect());
    }
    if let Ok(l) = obj.cast::<PyList>() {
        return Ok(l.iter().collect());
    }
    Err(value_error(format!(
        "{what}: expected a list or tuple, got {}",
        type_name(obj)
    )))
}

/// A list or tuple of exactly `n` items (`shape` describes it for the message).
pub fn tuple_of<'py>(
    what: &str,
    obj: &Bound<'py, PyAny>,
    n: usize,
    shape: &str,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let items = sequence(what, obj).map_err(|_| {
        value_error(format!(
            "{what}: expected a tuple {shape}, got {}",
            type_name(obj)
        ))
    })?;
    if items.len() == n {
        Ok(items)
    } else {
        Err(value_error(format!(
            "{what}: expected a tuple {shape} of {n} items, got {} items",
            items.len()
        )))
    }
}

/// `(name, value)` pairs of a dict (in insertion order) or of a list of pairs.
pub fn pairs<'py>(
    what: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>> {
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(d.iter().collect());
    }
    let items = sequence(what, obj).map_err(|_| {
        value_error(format!(
            "{what}: expected a dict {{name: params}}, got {}",
            type_name(obj)
        ))
    })?;
    items
        .iter()
        .enumerate()
        .map(|(i, it)| {
            let kv = tuple_of(&format!("{what}[{i}]"), it, 2, "(name, params)")?;
            Ok((kv[0].clone(), kv[1].clone()))
        })
        .collect()
}

/// A float64 array of any shape from an array-like (copied only when numpy must convert).
pub fn array<'py>(
    what: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    if obj.is_instance_of::<PyString>() {
        return Err(value_error(format!(
            "{what}: expected an array of numbers, got str"
        )));
    }
    obj.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
        .map_err(|e| {
            value_error(format!(
                "{what}: cannot convert {} to a float64 array ({e})",
                type_name(obj)
            ))
        })
}

/// The data of `a` in logical (C) order as one slice, borrowed when the array is
/// C-contiguous (a Fortran-ordered or strided array is copied in logical order).
pub fn contiguous<'a>(
    a: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
) -> std::borrow::Cow<'a, [f64]> {
    if a.is_c_contiguous()
        && let Ok(s) = a.as_slice()
    {
        return std::borrow::Cow::Borrowed(s);
    }
    std::borrow::Cow::Owned(a.as_array().iter().copied().collect())
}

/// The shape of `a`.
pub fn shape_of(a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>) -> Vec<usize> {
    a.shape().to_vec()
}

/// A float64 array with `shape` holding `data` (moved, not copied).
pub fn to_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = ArrayD::from_shape_vec(shape.to_vec(), data)
        .map_err(|e| value_error(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// Maps `f` over a float array-like (`what` names it), keeping its shape.
pub fn map_array<'py>(
    py: Python<'py>,
    what: &str,
    obj: &Bound<'py, PyAny>,
    f: impl Fn(f64) -> f64 + Send + Sync,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let a = array(what, obj)?;
    let shape = shape_of(&a);
    let data = contiguous(&a);
    let out: Vec<f64> = data.iter().map(|&x| f(x)).collect();
    to_array(py, &shape, out)
}

/// A float as `json.loads` gives it back from serde JSON: non-finite values (which serde
/// JSON writes as `null`) become `None`.
pub fn json_float(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The Python objects of a serde value, exactly what `json.loads(value.to_string())` returns
/// (`dict` in the map's key order, `int`, `float`, `str`, `bool`, `None`, `list`) without
/// the detour through text.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, x) in map {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}
