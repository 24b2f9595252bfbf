//! The validation of a `Plant`: the plant crate's own checks.

use super::options::Model;
use crate::convert::value_error;
use crate::error::Error;
use pyo3::prelude::*;
use twinworm_lab::experiment::FrictionModel;
use twinworm_plant::Params;
use twinworm_plant::compliant::{self, Drive};

/// Checks a plant: `params` by [`Params::validate`]; with a `drive`, the compliant plant
/// (Karnopp only, and buildable: its sub-step count within the plant's limit).
///
/// # Errors
/// A `ValueError` naming the keyword.
pub fn check(params: &Params, model: Model, drive: Option<Drive>) -> PyResult<()> {
    match drive {
        None => params.validate().map_err(Error::from)?,
        Some(drive) => {
            if model != Model::Friction(FrictionModel::Karnopp) {
                return Err(value_error(format!(
                    "model: the compliant drive has Karnopp contacts only, got model={:?}",
                    model.name()
                )));
            }
            let p = compliant::Params {
                rigid: *params,
                drive,
            };
            compliant::Plant::new(p, 0).map_err(Error::from)?;
        }
    }
    Ok(())
}
