//! Running the study: its size, its points (parameter, value, seed), the reduced Table 1 of
//! fuzzy-2 and PDF at each point, in parallel.

use super::Parameter;
use crate::experiment::{
    self, ControllerKind, Controllers, ExperimentError, PlantModel, Protocol, Stats, TablePlan,
    classes::PositionClass,
};
use rayon::prelude::*;
use twinworm_plant::{Params, compliant::Drive};

/// A sensitivity study that cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum SensitivityError {
    /// A value outside its parameter's sane range ([`Parameter::range`]).
    OutOfRange {
        /// The parameter.
        parameter: Parameter,
        /// The value refused.
        value: f64,
    },
    /// A [`Config`] field out of range (named).
    Config(&'static str),
    /// The experiment refused its setup.
    Experiment(ExperimentError),
}

impl core::fmt::Display for SensitivityError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::OutOfRange { parameter, value } => {
                let (lo, hi) = parameter.range();
                write!(
                    f,
                    "{parameter} = {value} is outside its sane range {lo}..={hi} ({})",
                    parameter.title()
                )
            }
            Self::Config(field) => write!(f, "invalid sweep parameter `{field}`"),
            Self::Experiment(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SensitivityError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Experiment(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ExperimentError> for SensitivityError {
    fn from(e: ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

/// The study's size.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    /// Targets per class of each point's reduced Table 1. Default 4 (the paper: 10).
    pub targets_per_class: usize,
    /// Moves per target. Default 4 (the paper: 10).
    pub repeats: usize,
    /// First seed; a point's seed is one of `first_seed..first_seed + seeds`. Default 1.
    pub first_seed: u64,
    /// Seeds per parameter value. Default 3.
    pub seeds: usize,
    /// Relative half-span of the non-pole parameters. Default 0.3 (±30 %), in `(0, 0.9]`.
    pub span: f64,
    /// Values per non-pole parameter. Default 5 (odd includes the default), in `1..=41`.
    pub steps: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            targets_per_class: 4,
            repeats: 4,
            first_seed: 1,
            seeds: 3,
            span: 0.3,
            steps: 5,
        }
    }
}

impl Config {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SensitivityError> {
        use crate::limits;
        if limits::TARGETS_PER_CLASS
            .check_usize(self.targets_per_class)
            .is_err()
        {
            return Err(SensitivityError::Config("targets_per_class"));
        }
        if limits::REPEATS.check_usize(self.repeats).is_err() {
            return Err(SensitivityError::Config("repeats"));
        }
        if limits::SENSITIVITY_SEEDS.check_usize(self.seeds).is_err() {
            return Err(SensitivityError::Config("seeds"));
        }
        if !(self.span.is_finite() && self.span > 0.0 && self.span <= 0.9) {
            return Err(SensitivityError::Config("span"));
        }
        if limits::SENSITIVITY_STEPS.check_usize(self.steps).is_err() {
            return Err(SensitivityError::Config("steps"));
        }
        Ok(())
    }

    /// Every point of `parameters`: parameter, then value, then seed.
    pub fn points(&self, parameters: &[Parameter]) -> Result<Vec<Point>, SensitivityError> {
        self.validate()?;
        let mut out = Vec::new();
        for &parameter in parameters {
            for value in parameter.values(self.span, self.steps) {
                for s in 0..self.seeds as u64 {
                    out.push(Point {
                        parameter,
                        value,
                        seed: self.first_seed.wrapping_add(s),
                    });
                }
            }
        }
        Ok(out)
    }

    /// The protocol of a point: the default Table 1 protocol, reduced, with the point's seed.
    pub fn protocol(&self, seed: u64, plant: PlantModel) -> Protocol {
        Protocol {
            targets_per_class: self.targets_per_class,
            repeats: self.repeats,
            seed,
            plant,
            ..Protocol::default()
        }
    }
}

/// One point of the study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Point {
    /// The swept parameter.
    pub parameter: Parameter,
    /// Its value, in the parameter's unit ([`Parameter::title`]).
    pub value: f64,
    /// Seed of the reduced Table 1 (target selection, friction variation).
    pub seed: u64,
}

impl Point {
    /// The true plant of the point: rigid parameters and the simulator to run them on.
    pub fn plant(&self) -> Result<(Params, PlantModel), SensitivityError> {
        self.parameter.check(self.value)?;
        let mut rigid = Params::default();
        let mut drive = Drive::DEFAULT;
        let model = match self.parameter {
            Parameter::PoleRigid => return Ok((rigid, PlantModel::Rigid)),
            Parameter::PoleCompliant => PlantModel::Compliant(drive),
            Parameter::MeshStiffness => {
                drive.mesh_stiffness = self.value;
                PlantModel::Compliant(drive)
            }
            Parameter::DeadBand => {
                drive.dead_band = self.value * rigid.encoder.rad_per_count();
                PlantModel::Compliant(drive)
            }
            Parameter::DynamicRatio => {
                let f = &mut rigid.friction;
                f.worm_a.dynamic_friction = f.worm_a.static_friction.scaled(self.value);
                f.worm_b.dynamic_friction = f.worm_b.static_friction.scaled(self.value);
                PlantModel::Compliant(drive)
            }
        };
        Ok((rigid, model))
    }
}

/// The result of one point: fuzzy-2's and PDF's statistics per class, in
/// [`PositionClass::ALL`] order (friction increase, decrease, random).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// The point.
    pub point: Point,
    /// PDF's pole, rad/s: the swept value on the pole parameters, else the tuned one.
    pub pdf_pole: f64,
    /// Fuzzy-2, per class.
    pub fuzzy2: [Stats; 3],
    /// PDF, per class.
    pub pdf: [Stats; 3],
}

impl Outcome {
    /// The statistics of `kind` (fuzzy-2 or PDF) in `class`.
    pub fn stats(&self, kind: ControllerKind, class: PositionClass) -> Option<&Stats> {
        let i = class_index(class);
        match kind {
            ControllerKind::Fuzzy2 => Some(&self.fuzzy2[i]),
            ControllerKind::Pdf => Some(&self.pdf[i]),
            _ => None,
        }
    }
}

pub(super) fn class_index(class: PositionClass) -> usize {
    PositionClass::ALL
        .iter()
        .position(|&c| c == class)
        .unwrap_or(0)
}

/// Runs one point: designs the controllers from the point's true parameters, fixes or tunes
/// PDF's pole, and runs the reduced Table 1 of fuzzy-2 and PDF.
pub fn run_point(point: &Point, config: &Config) -> Result<Outcome, SensitivityError> {
    config.validate()?;
    let (params, model) = point.plant()?;
    let protocol = config.protocol(point.seed, model);
    // Designed as reproduce designs: from the point's parameters, the fuzzy gain bounded by
    // the sampled loop on the point's machine.
    let controllers = Controllers::default()
        .designed_for(&params)
        .bounded_for(&model.chain(&params));
    let compared = [ControllerKind::Fuzzy2, ControllerKind::Pdf];
    let plan = if point.parameter.is_pole() {
        let mut controllers = controllers;
        controllers.pdf.pole = point.value;
        controllers.validate().map_err(ExperimentError::from)?;
        let specs = experiment::plan(&params, &protocol)?;
        TablePlan {
            controllers,
            jobs: compared
                .into_iter()
                .flat_map(|k| specs.iter().map(move |s| (k, *s)))
                .collect(),
        }
    } else {
        let mut plan = TablePlan::new(&params, &params, &controllers, &protocol)?;
        plan.jobs.retain(|(k, _)| compared.contains(k));
        plan
    };
    let table = experiment::run_plan(&params, &plan, &protocol, &|| ())?;
    let per_class =
        |kind| PositionClass::ALL.map(|class| table.get(class, kind).copied().unwrap_or_default());
    Ok(Outcome {
        point: *point,
        pdf_pole: table.pdf_pole,
        fuzzy2: per_class(ControllerKind::Fuzzy2),
        pdf: per_class(ControllerKind::Pdf),
    })
}

/// Runs every point in parallel, results in the order of `points`; `progress` is called once
/// per finished point (from worker threads).
pub fn run(
    points: &[Point],
    config: &Config,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Outcome>, SensitivityError> {
    config.validate()?;
    for p in points {
        p.parameter.check(p.value)?;
    }
    points
        .par_iter()
        .map(|p| {
            let r = run_point(p, config);
            progress();
            r
        })
        .collect()
}
