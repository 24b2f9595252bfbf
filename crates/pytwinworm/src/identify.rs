//! System identification from Python (`pytwinworm.identify`), over
//! `twinworm_lab::identify` and the model file of `twinworm_lab::model`.
//!
//! Results cross as Python dicts built here and the model as its TOML text, which the Python
//! `Model` keeps: plain data that pickles and round-trips through the model file.

use crate::convert::{json_float, value_error};
use crate::error::Error;
use crate::plant::PyPlant;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;
use std::path::{Path, PathBuf};
use twinworm_lab::identify::{self, Identification};
use twinworm_lab::model::{
    FitReport, IdentifiedModel, WormModel, identified_fields, with_identified,
};
use twinworm_mcap as mcap;
use twinworm_plant::{Params, Profile};

/// Overlays `overrides` on `base`, naming any key that `base` does not have.
fn merge(base: &mut Value, overrides: &Value, path: &str) -> Result<(), String> {
    match (base, overrides) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                let here = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let keys = b.keys().cloned().collect::<Vec<_>>().join(", ");
                let slot = b
                    .get_mut(k)
                    .ok_or_else(|| format!("config: unknown key `{here}` (keys here: {keys})"))?;
                merge(slot, v, &here)?;
            }
            Ok(())
        }
        (b, o) => {
            *b = o.clone();
            Ok(())
        }
    }
}

/// The identification configuration for `params`, or for the compliant drive `compliant`.
pub fn config_for(
    params: &Params,
    compliant: Option<&twinworm_plant::compliant::Params>,
) -> identify::Config {
    compliant.map_or_else(
        || identify::Config::for_plant(params),
        identify::Config::for_compliant,
    )
}

/// `base` with `overrides` (a JSON object of its fields, nested) applied; an unknown key is
/// named.
pub fn with_overrides(
    base: identify::Config,
    overrides: Option<&str>,
) -> Result<identify::Config, String> {
    let Some(text) = overrides else {
        return Ok(base);
    };
    let o: Value = serde_json::from_str(text).map_err(|e| format!("config: {e}"))?;
    let mut v = serde_json::to_value(base).map_err(|e| format!("config: {e}"))?;
    merge(&mut v, &o, "")?;
    serde_json::from_value(v).map_err(|e| format!("config: {e}"))
}

/// An identification as Python objects: `model_toml` (the model file's text, which
/// `pytwinworm.Model` keeps) and `inertia` (`{"pairs", "std_error", "value"}`).
pub fn identification_py<'py>(
    py: Python<'py>,
    id: &Identification,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "model_toml",
        id.model.to_toml_string().map_err(Error::from)?,
    )?;
    let inertia = PyDict::new(py);
    inertia.set_item("pairs", id.inertia.pairs)?;
    inertia.set_item("std_error", json_float(id.inertia.std_error))?;
    inertia.set_item("value", json_float(id.inertia.value))?;
    d.set_item("inertia", inertia)?;
    Ok(d)
}

/// A profile: `mean` and `harmonics` (`order`, `amplitude`, `phase`).
fn profile_py<'py>(py: Python<'py>, p: &Profile) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mean", json_float(p.mean()))?;
    let harmonics = PyList::empty(py);
    for h in p.harmonics() {
        let t = PyDict::new(py);
        t.set_item("order", h.order)?;
        t.set_item("amplitude", json_float(h.amplitude))?;
        t.set_item("phase", json_float(h.phase))?;
        harmonics.append(t)?;
    }
    d.set_item("harmonics", harmonics)?;
    Ok(d)
}

/// A worm: `static_friction` and `dynamic_friction`.
fn worm_py<'py>(py: Python<'py>, w: &WormModel) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("static_friction", profile_py(py, &w.static_friction)?)?;
    d.set_item("dynamic_friction", profile_py(py, &w.dynamic_friction)?)?;
    Ok(d)
}

/// The goodness of fit of one profile.
fn fit_py<'py>(py: Python<'py>, f: &FitReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("samples", f.samples)?;
    d.set_item("orders", f.orders.clone())?;
    d.set_item("rms_residual", json_float(f.rms_residual))?;
    d.set_item("r_squared", json_float(f.r_squared))?;
    d.set_item("noise_floor", json_float(f.noise_floor))?;
    Ok(d)
}

/// The model file's fields as Python objects, in the file's (serde) names and order: what
/// `json.loads` made of the model's serde JSON (`report` and `drive` only when present).
fn model_py<'py>(py: Python<'py>, m: &IdentifiedModel) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("format", m.format)?;
    d.set_item("inertia", json_float(m.inertia))?;
    d.set_item("teeth", m.teeth)?;
    d.set_item("worm_a", worm_py(py, &m.worm_a)?)?;
    d.set_item("worm_b", worm_py(py, &m.worm_b)?)?;
    if let Some(r) = &m.report {
        let rd = PyDict::new(py);
        rd.set_item("inertia_pairs", r.inertia_pairs)?;
        rd.set_item("inertia_std_error", json_float(r.inertia_std_error))?;
        rd.set_item("untrusted", r.untrusted.clone())?;
        rd.set_item("worm_a_static", fit_py(py, &r.worm_a_static)?)?;
        rd.set_item("worm_a_dynamic", fit_py(py, &r.worm_a_dynamic)?)?;
        rd.set_item("worm_b_static", fit_py(py, &r.worm_b_static)?)?;
        rd.set_item("worm_b_dynamic", fit_py(py, &r.worm_b_dynamic)?)?;
        d.set_item("report", rd)?;
    }
    if let Some(drive) = &m.drive {
        let dd = PyDict::new(py);
        for (key, value) in identified_fields(drive).map_err(Error::from)? {
            dd.set_item(key, json_float(value))?;
        }
        d.set_item("drive", dd)?;
    }
    Ok(d)
}

/// Runs the identification experiments on the simulated plant; returns the parts of
/// `pytwinworm.Identification` (see `identification_py`).
#[pyfunction(name = "identify")]
#[pyo3(signature = (plant, seed=None, config_json=None, mcap=None, quick=false))]
pub fn identify_py<'py>(
    py: Python<'py>,
    plant: &Bound<'_, PyAny>,
    seed: Option<u64>,
    config_json: Option<&str>,
    mcap: Option<PathBuf>,
    quick: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if let Ok(board) = plant.cast::<crate::board::PyBoard>() {
        if seed.is_some() {
            return Err(value_error(
                "seed: a board's table is its own (a simulated board's is seeded by \
                 Board.select_plant(seed=...))",
            ));
        }
        let id = crate::board::run::identify(py, board.get(), config_json, quick, mcap.as_deref())?;
        return identification_py(py, &id);
    }
    let seed = seed.unwrap_or(1);
    let plant = plant
        .cast::<PyPlant>()
        .map_err(|_| {
            value_error(format!(
                "plant: expected a pytwinworm.Plant or Board, got {}",
                crate::convert::type_name(plant)
            ))
        })?
        .get()
        .clone();
    let params = plant.params;
    let compliant = plant.compliant_params();
    let mut config = config_for(&params, compliant.as_ref());
    if quick {
        config = config.quick();
    }
    let config = with_overrides(config, config_json).map_err(value_error)?;
    config.validate().map_err(Error::from)?;
    let id = py.detach(|| run(&params, compliant.as_ref(), seed, &config, mcap.as_deref()))?;
    identification_py(py, &id)
}

/// The identification experiments on the rigid plant `params`, or on the compliant drive
/// `compliant` when given (`identify::run_on_compliant_sim`: the rigid model's experiments,
/// then, with the drive's motor encoder, the drive identification and the model's `drive`).
fn run(
    params: &Params,
    compliant: Option<&twinworm_plant::compliant::Params>,
    seed: u64,
    config: &identify::Config,
    mcap: Option<&Path>,
) -> PyResult<Identification> {
    let on_sim = |log: Option<&mut dyn identify::TraceLog>| match compliant {
        None => identify::run_on_sim(params, seed, config, log),
        Some(c) => identify::run_on_compliant_sim(c, seed, config, log),
    };
    let Some(path) = mcap else {
        return Ok(on_sim(None).map_err(Error::from)?);
    };
    let at = |e: mcap::TelemetryError| PyErr::from(Error::Write(path.to_path_buf(), e));
    let log = mcap::Log::create(path, &mcap::Options::default()).map_err(at)?;
    let mut trace_log = identify::log::McapTraceLog::new(log, config, Some(params)).map_err(at)?;
    let id = on_sim(Some(&mut trace_log)).map_err(Error::from)?;
    trace_log.write_model(0, &id.model).map_err(at)?;
    trace_log
        .finish()
        .and_then(|out| out.persist().map_err(Into::into))
        .map_err(at)?;
    Ok(id)
}

/// Replays the analysis of an identification logged to the MCAP file `path`.
#[pyfunction(name = "identify_mcap")]
pub fn identify_mcap_py(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let bytes = mcap::read::read_log_file(&path).map_err(|e| Error::Read(path.clone(), e))?;
    let (id, truncated) = py
        .detach(|| {
            let logged = identify::log::read_run(&bytes)?;
            identify::analyze_run(&logged).map(|id| (id, logged.truncated))
        })
        .map_err(Error::from)?;
    if let Some(why) = truncated {
        let message = std::ffi::CString::new(format!(
            "{}: the log is incomplete ({why}); identified from the periods before it",
            path.display()
        ))
        .unwrap_or_default();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyRuntimeWarning>(),
            &message,
            1,
        )?;
    }
    identification_py(py, &id)
}

/// Checks a model file's text; returns its fields (see `model_py`).
#[pyfunction]
pub fn model_dict<'py>(py: Python<'py>, toml: &str) -> PyResult<Bound<'py, PyDict>> {
    let m = IdentifiedModel::from_toml_str(toml).map_err(Error::from)?;
    model_py(py, &m)
}

/// Writes the model file text `toml` (checked first, as `model_dict` checks it) to `path`,
/// replacing an existing file only once the new one is complete.
#[pyfunction]
pub fn save_model_file(path: PathBuf, toml: &str) -> PyResult<()> {
    IdentifiedModel::from_toml_str(toml).map_err(Error::from)?;
    crate::error::write_output(&path, toml)
}

/// The "true model" of a plant (its inertia and profiles, preload folded in), as TOML.
#[pyfunction]
pub fn model_of_plant(plant: PyRef<'_, PyPlant>) -> PyResult<String> {
    IdentifiedModel::of_params(&plant.params)
        .to_toml_string()
        .map_err(|e| Error::from(e).into())
}

/// The plant `base` with the model's inertia and friction profiles (`IdentifiedModel::to_params`).
#[pyfunction]
pub fn model_to_plant(toml: &str, base: PyRef<'_, PyPlant>) -> PyResult<PyPlant> {
    let m = IdentifiedModel::from_toml_str(toml).map_err(Error::from)?;
    let params = m.to_params(&base.params).map_err(Error::from)?;
    params.validate().map_err(Error::from)?;
    // A compliant base keeps its drive, with the model's identified inertias, stiffnesses,
    // damping and dead band when it has a `drive` section; the model sets the total inertia
    // and the profiles.
    let drive = match (base.drive, &m.drive) {
        (Some(d), Some(identified)) => Some(with_identified(&d, identified).map_err(Error::from)?),
        (d, _) => d,
    };
    PyPlant::with_drive_checked(params, base.model, drive)
}
