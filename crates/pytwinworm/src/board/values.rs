//! A board's data as Python objects: its info and status as dicts, its settings in their serde
//! form (and back), a move's end, and the controllers of the settings as the package's
//! controller classes (and back).
//!
//! The settings cross as TOML values rather than JSON: the board's validation refuses a
//! non-finite gain with the field named, and a TOML float can be NaN where a JSON number
//! cannot, so such settings reach the board as written.

use crate::control::{ControllerConfig, PyFuzzy1, PyFuzzy2, PyPd, PyPdf, paper_one, paper_two};
use crate::convert::{type_name, value_error};
use crate::fuzzy::Engine;
use crate::fuzzy::System;
use crate::sim::fault_name;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use twinworm_control::job::End;
use twinworm_fuzzy::paper::{OneInput, TwoInput};
use twinworm_link::{
    settings::{ControllerSettings, Settings},
    wire::{Fault, Float, Info, Source, State, Status},
};

/// `x` as the shortest decimal of the `f32` it is, when it is one: the settings are the
/// board's `f32` values, widened exactly to `f64` on the way out, and `0.05` reads better than
/// `0.05000000074505806` (both round to the same `f32` on the way back).
fn shown(x: f64) -> f64 {
    let narrow = x as f32;
    if f64::from(narrow) == x {
        format!("{narrow}").parse().unwrap_or(x)
    } else {
        x
    }
}

/// A TOML value as Python objects.
fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => PyFloat::new(py, shown(*x)).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, item) in t {
                d.set_item(k, toml_to_py(py, item)?)?;
            }
            d.into_any()
        }
    })
}

/// Python objects as a TOML value; `None` in a dict leaves the key out (an absent option).
fn py_to_toml(path: &str, obj: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let bad = || {
        value_error(format!(
            "{path}: expected a dict, list, bool, int, float or str, got {}",
            type_name(obj)
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let i: i64 = obj
            .extract()
            .map_err(|_| value_error(format!("{path}: an integer out of range")))?;
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(x) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(x.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| value_error(format!("{path}: keys must be str")))?;
            if !v.is_none() {
                let here = format!("{path}.{key}");
                table.insert(key, py_to_toml(&here, &v)?);
            }
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(py_to_toml(&format!("{path}[{i}]"), &item?)?);
        }
        return Ok(toml::Value::Array(items));
    }
    Err(bad())
}

/// The settings in their serde form: ``{"controller": {"Fuzzy2": {...}}, "gain_limit": ...,
/// "limits": {...}, "monitor": {...} or None, "crosscheck": ..., "watchdog_ms": ...}``.
pub fn settings_to_py<'py>(py: Python<'py>, s: &Settings) -> PyResult<Bound<'py, PyAny>> {
    let v = toml::Value::try_from(s).map_err(|e| {
        crate::error::Error::Internal(format!("the settings do not serialize: {e}"))
    })?;
    let d = toml_to_py(py, &v)?;
    // The options TOML leaves out, back as None.
    if let Ok(d) = d.cast::<PyDict>() {
        for key in ["monitor", "crosscheck"] {
            if !d.contains(key)? {
                d.set_item(key, py.None())?;
            }
        }
    }
    Ok(d)
}

/// Settings from their serde form (as [`settings_to_py`] gives them); not validated here:
/// that is the board's.
pub fn settings_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Settings> {
    if !obj.is_instance_of::<PyDict>() {
        return Err(value_error(format!(
            "settings: expected a dict in the form Board.settings gives, got {}",
            type_name(obj)
        )));
    }
    let v = py_to_toml("settings", obj)?;
    let settings: Settings = v
        .clone()
        .try_into()
        .map_err(|e: toml::de::Error| value_error(format!("settings: {}", e.message())))?;
    // The settings' serde form ignores a key it does not know; a misspelt field would then
    // upload the old value unseen, so every key given must be one the settings have.
    let known = toml::Value::try_from(settings).map_err(|e| {
        crate::error::Error::Internal(format!("the settings do not serialize: {e}"))
    })?;
    if let Some(key) = unknown_key(&v, &known, "settings") {
        return Err(value_error(format!(
            "{key}: the settings have no such field"
        )));
    }
    Ok(settings)
}

/// The first key of `given` (its path from `path`) that `known`, the same settings as
/// serialized, does not have.
fn unknown_key(given: &toml::Value, known: &toml::Value, path: &str) -> Option<String> {
    let (toml::Value::Table(g), toml::Value::Table(k)) = (given, known) else {
        return None;
    };
    g.iter().find_map(|(key, value)| {
        let here = format!("{path}.{key}");
        match k.get(key) {
            None => Some(here),
            Some(inner) => unknown_key(value, inner, &here),
        }
    })
}

/// The handshake's answer: ``firmware``, ``protocol``, ``interface`` and ``capabilities``.
pub fn info_to_py<'py>(py: Python<'py>, info: &Info) -> PyResult<Bound<'py, PyDict>> {
    let c = &info.capabilities;
    let caps = PyDict::new(py);
    caps.set_item(
        "float",
        match c.float {
            Float::F32 => "f32",
            Float::F64 => "f64",
        },
    )?;
    caps.set_item("period", c.period())?;
    caps.set_item("counts_per_rev", c.counts_per_rev)?;
    caps.set_item("motor_counts_per_rev", c.motor_counts_per_rev)?;
    caps.set_item("torque_limit", c.torque_limit)?;
    caps.set_item("simulated", c.simulated)?;
    caps.set_item("sample_capacity", c.sample_capacity)?;
    let d = PyDict::new(py);
    d.set_item("firmware", info.firmware_name())?;
    d.set_item("protocol", info.protocol)?;
    d.set_item("interface", info.interface)?;
    d.set_item("capabilities", caps)?;
    Ok(d)
}

/// A latched fault's name.
fn fault_text(f: &Fault) -> String {
    match f {
        Fault::Loop(cause) => fault_name(*cause),
        Fault::LinkLost { .. } => "link-lost".into(),
    }
}

/// The board's state: ``state`` (``"idle"`` or ``"running"``), ``job``, ``run``, ``tick``
/// (while running), ``fault`` (``None`` or ``{"fault", "message", "at"}``), ``link`` (the
/// counters), ``samples_dropped``, ``settings`` (``"defaults"``, ``"flash"``, ``"host"``),
/// ``ticks``.
pub fn status_to_py<'py>(py: Python<'py>, s: &Status) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match s.state {
        State::Idle => {
            d.set_item("state", "idle")?;
            d.set_item("job", py.None())?;
        }
        State::Running { run, job, tick } => {
            d.set_item("state", "running")?;
            d.set_item("job", format!("{job:?}").to_lowercase())?;
            d.set_item("run", run)?;
            d.set_item("tick", tick)?;
        }
    }
    match &s.fault {
        None => d.set_item("fault", py.None())?,
        Some(l) => {
            let f = PyDict::new(py);
            f.set_item("fault", fault_text(&l.fault))?;
            f.set_item("message", l.fault.to_string())?;
            f.set_item("at", l.at)?;
            d.set_item("fault", f)?;
        }
    }
    let l = s.link;
    let link = PyDict::new(py);
    link.set_item("frames", l.frames)?;
    link.set_item("crc_errors", l.crc_errors)?;
    link.set_item("malformed", l.malformed)?;
    link.set_item("oversized", l.oversized)?;
    link.set_item("undecodable", l.undecodable)?;
    link.set_item("unsent", l.unsent)?;
    d.set_item("link", link)?;
    d.set_item("samples_dropped", s.samples_dropped)?;
    d.set_item(
        "settings",
        match s.settings {
            Source::Defaults => "defaults",
            Source::Flash => "flash",
            Source::Host => "host",
        },
    )?;
    d.set_item("ticks", s.ticks)?;
    Ok(d)
}

/// How a job ended: ``"completed"``, ``"failed: …"``, ``"fault: …"`` or ``"beyond: …"``.
pub fn end_name(end: &End) -> String {
    match end {
        End::Completed => "completed".into(),
        End::Failed(why) => format!("failed: {why:?}"),
        End::Fault(cause) => format!("fault: {}", fault_name(*cause)),
        End::Beyond { counts } => format!("beyond: the encoder read {counts} counts"),
    }
}

/// Whether `rules` is the paper's rule base with the default options: the one a board runs
/// (its rules are compiled in).
fn is_paper(rules: &System) -> bool {
    matches!(
        rules.engine,
        Engine::PaperOneInput(_) | Engine::PaperTwoInput(_)
    ) && rules.spec.config == twinworm_fuzzy::Config::default()
}

/// A controller of the package as the board runs it: the same tuning in `f32`, the fuzzy ones
/// with the paper's rules.
///
/// # Errors
/// A fuzzy controller with other rules, or other options of the paper's.
pub fn to_board(c: &ControllerConfig) -> Result<ControllerSettings, String> {
    let custom = || {
        "controller: a board runs the paper's rule bases with their default options (compiled \
         in); this controller has other rules"
            .to_string()
    };
    Ok(match c {
        ControllerConfig::Pd(c) => ControllerSettings::Pd(c.cast()),
        ControllerConfig::Pdf(c) => ControllerSettings::Pdf(c.cast()),
        ControllerConfig::Fuzzy1(c) => {
            if !is_paper(&c.rules) {
                return Err(custom());
            }
            ControllerSettings::Fuzzy1(c.clone().with_rules(OneInput::default()).cast())
        }
        ControllerConfig::Fuzzy2(c) => {
            if !is_paper(&c.rules) {
                return Err(custom());
            }
            ControllerSettings::Fuzzy2(c.clone().with_rules(TwoInput::default()).cast())
        }
    })
}

/// The controller of a board's settings as the package's class (its `f32` values widened,
/// exactly; the fuzzy ones with the paper's rules).
pub fn from_board<'py>(py: Python<'py>, c: &ControllerSettings) -> PyResult<Bound<'py, PyAny>> {
    Ok(match c {
        ControllerSettings::Pd(c) => Bound::new(
            py,
            PyPd {
                config: ControllerConfig::Pd(c.cast()),
            },
        )?
        .into_any(),
        ControllerSettings::Pdf(c) => Bound::new(
            py,
            PyPdf {
                config: ControllerConfig::Pdf(c.cast()),
            },
        )?
        .into_any(),
        ControllerSettings::Fuzzy1(c) => Bound::new(
            py,
            PyFuzzy1 {
                config: ControllerConfig::Fuzzy1(c.cast::<f64>().with_rules(paper_one()?)),
            },
        )?
        .into_any(),
        ControllerSettings::Fuzzy2(c) => Bound::new(
            py,
            PyFuzzy2 {
                config: ControllerConfig::Fuzzy2(c.cast::<f64>().with_rules(paper_two()?)),
            },
        )?
        .into_any(),
    })
}

/// The inertia a controller's settings are designed for, kg·m² (what positioning a real table
/// before a move uses).
pub fn inertia_of(c: &ControllerSettings) -> f64 {
    f64::from(match c {
        ControllerSettings::Pd(c) => c.inertia,
        ControllerSettings::Fuzzy1(c) => c.pd.inertia,
        ControllerSettings::Fuzzy2(c) => c.pd.inertia,
        ControllerSettings::Pdf(c) => c.inertia,
    })
}

/// The axis (period, resolution) a controller's settings run at.
pub fn axis_of(c: &ControllerSettings) -> (f32, f32) {
    let a = match c {
        ControllerSettings::Pd(c) => &c.axis,
        ControllerSettings::Fuzzy1(c) => &c.pd.axis,
        ControllerSettings::Fuzzy2(c) => &c.pd.axis,
        ControllerSettings::Pdf(c) => &c.axis,
    };
    (a.period, a.rad_per_count)
}
