//! Design sweeps: Table 1 once per design, a design being parameters set by name on the
//! default setup ([`crate::defaults::Setup`]), every design in parallel (`twinworm sweep
//! --design`; Python's `pytwinworm.sweep` is the same idea on any executor). The other kind
//! of sweep, the sensitivity of Table 1 to the plant, is [`crate::sensitivity`].
//!
//! A [`Setting`] names a parameter by a dotted key: `controller.path` (`pd`, `fuzzy1`,
//! `fuzzy2`, `pdf`) or `plant.path`, the path being that of the serde form of
//! `Controllers` / `Params` (`fuzzy2.gain_step`, `fuzzy2.pd.omega_n`, `plant.inertia`,
//! `plant.friction.preload_drag`); a last segment that names one leaf of the subtree
//! uniquely may stand for its full path (`fuzzy2.omega_n` is `fuzzy2.pd.omega_n`).
//!
//! The design step ([`Setup::design`]) sets the inertias, the fuzzy error scales and gain
//! bounds, and Table 1 tunes PDF's pole; a design that sets one of those holds it at the
//! design's value ([`Setup::pdf_pole`] for the pole).
//!
//! One concern per file: this one the grid and the parallel run, `settings` the keys and
//! what the design step holds ([`apply`], [`hold_keys`]), `csv` the output ([`to_csv`]).

mod csv;
mod settings;
#[cfg(test)]
mod tests;

pub use csv::{STATS_ORDER, to_csv};
pub use settings::{HELD, apply, hold_keys};

use crate::defaults::{Setup, SetupError};
use crate::experiment::{Table, run_plan};
use crate::limits::{self, OutOfRange};
use rayon::prelude::*;
use settings::hold;

/// One parameter of a design: a dotted key and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// `controller.path` or `plant.path` (see the module documentation).
    pub key: String,
    /// The value (a number; integer parameters take integral values).
    pub value: f64,
}

/// A design: the settings applied to the base setup, in order.
pub type Design = Vec<Setting>;

/// Why a design, or a grid of them, cannot run.
#[derive(Debug)]
pub enum DesignError {
    /// A setting's key or value is not usable (the key, why).
    Setting(String, String),
    /// A key given twice in a grid ([`grid`]): its values would replace each other, so all
    /// but the last would silently not run.
    Repeated(String),
    /// More designs than [`limits::DESIGNS`] (the count, and the value counts it multiplies).
    TooMany(OutOfRange, String),
    /// The designed setup is invalid or its design failed.
    Setup(SetupError),
}

impl core::fmt::Display for DesignError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Setting(key, why) => write!(f, "design key `{key}`: {why}"),
            Self::Repeated(key) => write!(
                f,
                "design key `{key}` is given twice: give all its values once (`{key}=V1,V2,...`)"
            ),
            Self::TooMany(e, counts) => write!(f, "{e}: the grid of {counts} values"),
            Self::Setup(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DesignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Setup(e) => Some(e),
            Self::TooMany(e, _) => Some(e),
            Self::Setting(..) | Self::Repeated(_) => None,
        }
    }
}

impl From<SetupError> for DesignError {
    fn from(e: SetupError) -> Self {
        Self::Setup(e)
    }
}

/// The designs a grid of `axes` (key, values) makes, `Π nᵢ` for `nᵢ` values of each key,
/// within [`limits::DESIGNS`] (the product saturates, so no count overflows).
///
/// # Errors
/// [`DesignError::TooMany`] naming the count, the range and the value counts.
pub fn grid_size(axes: &[(String, Vec<f64>)]) -> Result<u64, DesignError> {
    let count = axes.iter().fold(1u64, |n, (_, values)| {
        n.saturating_mul(u64::try_from(values.len()).unwrap_or(u64::MAX))
    });
    limits::DESIGNS.check(count).map_err(|e| {
        let counts: Vec<String> = axes
            .iter()
            .map(|(key, values)| format!("{} {key}", values.len()))
            .collect();
        DesignError::TooMany(e, counts.join(" x "))
    })
}

/// The cartesian product of `axes` (key, values), the first axis varying slowest: the one
/// grid rule of the command line (`sweep --design`) and Python (`pytwinworm.grid`, whose
/// keys are a dict's and so distinct): each key once, at most [`limits::DESIGNS`] designs.
/// Checked before any design is built.
///
/// # Errors
/// [`DesignError::Repeated`] for a key given twice; [`DesignError::TooMany`] past the cap.
pub fn grid(axes: &[(String, Vec<f64>)]) -> Result<Vec<Design>, DesignError> {
    for (i, (key, _)) in axes.iter().enumerate() {
        if axes[..i].iter().any(|(k, _)| k == key) {
            return Err(DesignError::Repeated(key.clone()));
        }
    }
    grid_size(axes)?;
    Ok(axes
        .iter()
        .fold(vec![Vec::new()], |designs, (key, values)| {
            designs
                .iter()
                .flat_map(|d| {
                    values.iter().map(move |&value| {
                        let mut d = d.clone();
                        d.push(Setting {
                            key: key.clone(),
                            value,
                        });
                        d
                    })
                })
                .collect()
        }))
}

/// Designs, holds, plans and runs one design's Table 1 (its moves in parallel).
pub fn run_design(base: &Setup, design: &[Setting]) -> Result<Table, DesignError> {
    run_design_with(base, design, &|| ())
}

/// [`run_design`], `progress` called once per finished move of the table.
fn run_design_with(
    base: &Setup,
    design: &[Setting],
    progress: &(dyn Fn() + Sync),
) -> Result<Table, DesignError> {
    let (setup, held) = apply(base, design)?;
    let mut designed = setup.design()?;
    let given = serde_json::to_value(setup.controllers)
        .map_err(|e| DesignError::Setting("controllers".into(), e.to_string()))?;
    designed.controllers = hold(&designed.controllers, &given, &held)
        .map_err(|why| DesignError::Setting("controllers".into(), why))?;
    let plan = setup.plan(&designed)?;
    Ok(run_plan(&setup.plant, &plan, &setup.protocol, progress).map_err(SetupError::from)?)
}

/// The moves [`run`] reports through its `progress` for `designs` designs on `base`: each
/// design's Table 1 ([`crate::experiment::move_count`]; its design step and PDF tuning come
/// before them).
pub fn move_count(base: &Setup, designs: usize) -> u64 {
    crate::experiment::move_count(&base.protocol)
        .saturating_mul(u64::try_from(designs).unwrap_or(u64::MAX))
}

/// Every design's Table 1, in parallel, in the order of `designs`; `progress` once per
/// finished move ([`move_count`] in all, from worker threads), so a sweep shows its progress
/// within its first designs. The tables depend on the designs only, never on the thread
/// count.
///
/// # Errors
/// More designs than [`limits::DESIGNS`], or the first design that cannot run.
pub fn run(
    base: &Setup,
    designs: &[Design],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Table>, DesignError> {
    // An empty sweep runs nothing; the cap is on the other side.
    limits::DESIGNS
        .check_usize(designs.len().max(1))
        .map_err(|e| DesignError::TooMany(e, format!("{} designs", designs.len())))?;
    designs
        .par_iter()
        .map(|d| run_design_with(base, d, progress))
        .collect()
}
