//! System identification from Python (`pytwinworm.identify`), over
//! `twinworm_lab::identify` and the model file of `twinworm_lab::model`.
//!
//! Results cross as JSON (the crate's serde types) and the model as its TOML text, which the
//! Python `Model` keeps: plain data that pickles and round-trips through the model file.

use crate::convert::value_error;
use crate::error::Error;
use crate::plant::PyPlant;
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use twinworm_lab::identify::{self, Identification};
use twinworm_lab::model::Model;
use twinworm_mcap as mcap;
use twinworm_plant::Params;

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

/// The identification configuration for `params` with `overrides` (a JSON object) applied.
pub fn config_for(params: &Params, overrides: Option<&str>) -> Result<identify::Config, String> {
    let base = identify::Config::for_plant(params);
    let Some(text) = overrides else {
        return Ok(base);
    };
    let o: Value = serde_json::from_str(text).map_err(|e| format!("config: {e}"))?;
    let mut v = serde_json::to_value(base).map_err(|e| format!("config: {e}"))?;
    merge(&mut v, &o, "")?;
    serde_json::from_value(v).map_err(|e| format!("config: {e}"))
}

/// An identification as JSON: the model (and its TOML text) and the inertia estimate.
fn identification_json(id: &Identification) -> PyResult<String> {
    let toml = id.model.to_toml_string().map_err(Error::from)?;
    let v = serde_json::json!({
        "model": id.model,
        "model_toml": toml,
        "inertia": {
            "value": id.inertia.value,
            "std_error": id.inertia.std_error,
            "pairs": id.inertia.pairs,
        },
    });
    Ok(v.to_string())
}

/// Runs the identification experiments on the simulated plant; returns the JSON of
/// `pytwinworm.Identification`.
#[pyfunction]
#[pyo3(signature = (plant, seed, config_json=None, mcap=None))]
pub fn identify_json(
    py: Python<'_>,
    plant: &Bound<'_, PyAny>,
    seed: u64,
    config_json: Option<&str>,
    mcap: Option<PathBuf>,
) -> PyResult<String> {
    let plant = plant
        .cast::<PyPlant>()
        .map_err(|_| {
            value_error(format!(
                "plant: expected a pytwinworm.Plant, got {}",
                crate::convert::type_name(plant)
            ))
        })?
        .get()
        .clone();
    let params = plant.params;
    let config = config_for(&params, config_json).map_err(value_error)?;
    config.validate().map_err(Error::from)?;
    let id = py.detach(|| run(&params, seed, &config, mcap.as_deref()))?;
    identification_json(&id)
}

fn run(
    params: &Params,
    seed: u64,
    config: &identify::Config,
    mcap: Option<&Path>,
) -> PyResult<Identification> {
    let Some(path) = mcap else {
        return Ok(identify::run_on_sim(params, seed, config, None).map_err(Error::from)?);
    };
    let at = |e: mcap::TelemetryError| PyErr::from(Error::Write(path.to_path_buf(), e));
    let log = mcap::Log::create(path, &mcap::Options::default()).map_err(at)?;
    let mut trace_log = identify::log::McapTraceLog::new(log, config, Some(params)).map_err(at)?;
    let id =
        identify::run_on_sim(params, seed, config, Some(&mut trace_log)).map_err(Error::from)?;
    trace_log.write_model(0, &id.model).map_err(at)?;
    trace_log.finish().map_err(at)?;
    Ok(id)
}

/// Replays the analysis of an identification logged to the MCAP file `path`.
#[pyfunction]
pub fn identify_mcap_json(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let bytes = std::fs::read(&path)
        .map_err(|e| PyOSError::new_err(format!("path: cannot read {}: {e}", path.display())))?;
    let id = py
        .detach(|| {
            let (config, trace) = identify::log::read_trace(&bytes)?;
            identify::analyze(&trace, &config)
        })
        .map_err(Error::from)?;
    identification_json(&id)
}

/// Checks a model file's text; returns the model as JSON.
#[pyfunction]
pub fn model_json(toml: &str) -> PyResult<String> {
    let m = Model::from_toml_str(toml).map_err(Error::from)?;
    serde_json::to_string(&m).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The "true model" of a plant (its inertia and profiles, preload folded in), as TOML.
#[pyfunction]
pub fn model_of_plant(plant: PyRef<'_, PyPlant>) -> PyResult<String> {
    Model::of_params(&plant.params)
        .to_toml_string()
        .map_err(|e| Error::from(e).into())
}

/// The plant `base` with the model's inertia and friction profiles (`Model::to_params`).
#[pyfunction]
pub fn model_to_plant(toml: &str, base: PyRef<'_, PyPlant>) -> PyResult<PyPlant> {
    let m = Model::from_toml_str(toml).map_err(Error::from)?;
    let params = m.to_params(&base.params).map_err(Error::from)?;
    params.validate().map_err(Error::from)?;
    PyPlant::new_checked(params, base.model)
}
