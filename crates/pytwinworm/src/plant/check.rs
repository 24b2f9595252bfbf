//! The validation of a `Plant`: the plant crate's own checks, then the laboratory's ranges,
//! the same code that checks a model file and the command line, so that Python refuses what
//! they refuse. Each error names the keyword the user gives.

use super::keywords::keyword_of;
use super::options::Model;
use crate::convert::value_error;
use crate::error::Error;
use pyo3::prelude::*;
use twinworm_lab::experiment::FrictionModel;
use twinworm_lab::limits::{self, OutOfRange};
use twinworm_lab::model::{self as model_file, ModelError};
use twinworm_plant::Params;
use twinworm_plant::compliant::{self, Drive};

/// Checks a plant: `params` by [`Params::validate`]; the inertia and the friction profiles by
/// the rules a model file of them meets ([`model_file::IdentifiedModel::of_params`], then
/// [`model_file::IdentifiedModel::validate`]: [`limits::INERTIA`], [`limits::FRICTION_TORQUE`]); the
/// encoder noise within [`limits::ENCODER_NOISE`]; and with a `drive`, the compliant plant
/// (Karnopp only, and buildable: its sub-step count within the plant's limit).
///
/// # Errors
/// A `ValueError` naming the keyword.
pub fn check(params: &Params, model: Model, drive: Option<Drive>) -> PyResult<()> {
    // A value outside its range first: that is the plainest error, where a rule of the plant
    // between fields would blame another one (an inertia of 1e-5 kg·m² makes the LuGre
    // sub-step too long). A value that is not finite, or a profile that can become negative,
    // the plant's own check names more exactly.
    let ranges = model_file::IdentifiedModel::of_params(params).validate();
    if let Err(e @ ModelError::OutOfRange { .. }) = ranges {
        return Err(model_error(e));
    }
    params.validate().map_err(Error::from)?;
    ranges.map_err(model_error)?;
    limits::ENCODER_NOISE
        .check(params.encoder.noise)
        .map_err(out_of_range)?;
    if let Some(drive) = drive {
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
    Ok(())
}

/// `name = value is out of range (valid: range)`, the limit's name being the keyword.
fn out_of_range(e: OutOfRange) -> PyErr {
    value_error(format!(
        "{} = {} is out of range (valid: {})",
        e.name, e.value, e.range
    ))
}

/// A model-file error of the model of the parameters, under the keywords the user gives.
fn model_error(e: ModelError) -> PyErr {
    match e {
        ModelError::OutOfRange {
            field,
            value,
            range,
        } => value_error(format!(
            "{} = {} is out of range (valid: {range})",
            keyword_of_model_field(&field),
            limits::shown(value)
        )),
        ModelError::Invalid { field, problem } => {
            value_error(format!("{} {problem}", keyword_of_model_field(&field)))
        }
        ModelError::NotFinite(field) => {
            value_error(format!("{} must be finite", keyword_of_model_field(&field)))
        }
        other => Error::Model(other).into(),
    }
}

/// The keyword of a model-file field, and its part: a model file's `worm_a.static_friction`
/// is the keyword `static_friction_a` with `preload_drag` folded into its mean, so
/// `worm_a.static_friction.mean` reads `static_friction_a mean + preload_drag`.
fn keyword_of_model_field(field: &str) -> String {
    let mut parts = field.splitn(3, '.');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(worm), Some(kind), part) if worm.starts_with("worm_") => {
            let keyword = keyword_of(&format!("friction.{worm}.{kind}"));
            match part {
                Some("mean") => format!("{keyword} mean + preload_drag"),
                Some(part) => format!("{keyword} {part}"),
                None => keyword,
            }
        }
        _ => keyword_of(field),
    }
}
