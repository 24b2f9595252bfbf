//! Running moves: the protocol's geometry and counts, one move of one controller on a fresh
//! plant of any kind (with a fault injected on demand), and whole tables in parallel.

use super::{
    ControllerKind, Controllers, FrictionModel, MoveSpec, PlantModel, Table, TablePlan, supervisor,
};
use crate::limits::{self, OutOfRange};
use rayon::prelude::*;
use twinworm_control::{
    Controller,
    hw::fault::Fault,
    run::MoveResult,
    sim::{self, Move, Options, Sim},
    telemetry::{Discard, Sink},
};
use twinworm_plant::{Karnopp, LuGre, ParamError, Params, Plant, Simulator, Stribeck};

/// Move geometry and repetition counts of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Protocol {
    /// Index step before each target, rad. Default the paper's 1° ([`sim::PAPER_STEP`]).
    pub step: f64,
    /// Move window, s. Default the paper's 1.5 ([`sim::PAPER_WINDOW`]).
    pub window: f64,
    /// Targets per class (`K`). Default 10.
    pub targets_per_class: usize,
    /// Moves per target (`M`). Default 10.
    pub repeats: usize,
    /// Seed of target selection and of every move's friction variation.
    pub seed: u64,
    /// Friction model of the simulated plant. Default Karnopp (the paper's).
    #[serde(default)]
    pub friction: FrictionModel,
    /// Which simulator runs the moves: the rigid wheel (default) or the compliant drive.
    /// Left out of the JSON when rigid, so rigid tables read as before.
    #[serde(default, skip_serializing_if = "PlantModel::is_rigid")]
    pub plant: PlantModel,
}

impl Default for Protocol {
    fn default() -> Self {
        Self {
            step: sim::PAPER_STEP,
            window: sim::PAPER_WINDOW,
            targets_per_class: 10,
            repeats: 10,
            seed: 1,
            friction: FrictionModel::Karnopp,
            plant: PlantModel::Rigid,
        }
    }
}

/// An invalid experiment setup.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentError {
    /// A plant parameter is invalid.
    Plant(twinworm_plant::ParamError),
    /// A controller parameter is invalid.
    Controller(twinworm_control::ConfigError),
    /// A protocol field is out of range (named).
    Protocol(&'static str),
    /// A count or length outside its [`crate::limits`] range (named, with the range).
    Limit(crate::limits::OutOfRange),
}

impl core::fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Plant(e) => write!(f, "{e}"),
            Self::Controller(e) => write!(f, "{e}"),
            Self::Protocol(field) => write!(f, "invalid protocol parameter `{field}`"),
            Self::Limit(e) => write!(f, "invalid protocol parameter: {e}"),
        }
    }
}

impl std::error::Error for ExperimentError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Plant(e) => Some(e),
            Self::Controller(e) => Some(e),
            Self::Protocol(_) => None,
            Self::Limit(e) => Some(e),
        }
    }
}

impl From<twinworm_plant::ParamError> for ExperimentError {
    fn from(e: twinworm_plant::ParamError) -> Self {
        Self::Plant(e)
    }
}

impl From<twinworm_control::ConfigError> for ExperimentError {
    fn from(e: twinworm_control::ConfigError) -> Self {
        Self::Controller(e)
    }
}

impl Protocol {
    /// Checks the geometry and counts.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= limits::ANGLE.max) {
            return Err(ExperimentError::Protocol("step"));
        }
        if !self.window.is_finite() {
            return Err(ExperimentError::Protocol("window"));
        }
        limits::WINDOW
            .check(self.window)
            .map_err(ExperimentError::Limit)?;
        let k = limits::TARGETS_PER_CLASS
            .check_usize(self.targets_per_class)
            .map_err(ExperimentError::Limit)?;
        let m = limits::REPEATS
            .check_usize(self.repeats)
            .map_err(ExperimentError::Limit)?;
        // Both at most 1e5: the product fits in u64.
        limits::MOVES_PER_CLASS
            .check(k as u64 * m as u64)
            .map_err(ExperimentError::Limit)?;
        if !self.plant.is_rigid() && self.friction != FrictionModel::Karnopp {
            // The compliant drive has Karnopp contacts only.
            return Err(ExperimentError::Protocol("friction"));
        }
        Ok(())
    }

    /// Control periods in a move window at period `period` (s): `round(window / period)`,
    /// within [`limits::WINDOW_TICKS`] (a window shorter than half a period has no tick, and
    /// no result to report).
    ///
    /// # Errors
    /// [`ExperimentError::Limit`] naming `window / period` and its range.
    pub fn ticks(&self, period: f64) -> Result<u32, ExperimentError> {
        let ticks = (self.window / period).round();
        let text = |t: f64| OutOfRange {
            name: limits::WINDOW_TICKS.name,
            value: format!("{t} (window {} s, period {period} s)", self.window),
            range: limits::WINDOW_TICKS.range(),
        };
        if !(ticks >= limits::WINDOW_TICKS.min as f64 && ticks <= limits::WINDOW_TICKS.max as f64) {
            return Err(ExperimentError::Limit(text(ticks)));
        }
        Ok(sim::window_ticks(self.window, period))
    }

    /// The protocol move of `spec` on a plant with control period `period` (s) and encoder
    /// resolution `rad_per_count`: the target rounded to the nearest count.
    pub fn move_of(&self, spec: &MoveSpec, period: f64, rad_per_count: f64) -> Move {
        Move {
            target: (spec.target / rad_per_count).round() as i64,
            step: self.step,
            ticks: sim::window_ticks(self.window, period),
            seed: spec.seed,
        }
    }
}

/// Runs one move of `kind` on a fresh plant, recording into `sink`.
pub fn run_move<S: Sink<f64>>(
    params: &Params,
    controllers: &Controllers,
    kind: ControllerKind,
    protocol: &Protocol,
    spec: &MoveSpec,
    sink: &mut S,
) -> Result<MoveResult<f64>, ExperimentError> {
    run_faulty_move(params, controllers, kind, protocol, spec, None, sink)
}

/// [`run_move`] with `fault` injected from the given period on
/// ([`twinworm_control::hw::fault::FaultInjector`]; `None`: a healthy table).
pub fn run_faulty_move<S: Sink<f64>>(
    params: &Params,
    controllers: &Controllers,
    kind: ControllerKind,
    protocol: &Protocol,
    spec: &MoveSpec,
    fault: Option<(Fault, u32)>,
    sink: &mut S,
) -> Result<MoveResult<f64>, ExperimentError> {
    protocol.ticks(params.period)?;
    let seed = spec.seed;
    let on = MoveOn {
        one: protocol.move_of(spec, params.period, params.encoder.rad_per_count()),
        controllers,
        kind,
        options: Options {
            supervisor: supervisor(params, controllers.monitor, protocol.plant)?,
            fault,
        },
    };
    match (protocol.plant, protocol.friction) {
        (PlantModel::Compliant(drive), _) => {
            let compliant = twinworm_plant::compliant::Params {
                rigid: *params,
                drive,
            };
            on.run(
                || twinworm_plant::compliant::Plant::new(compliant, seed),
                sink,
            )
        }
        (PlantModel::Rigid, FrictionModel::Karnopp) => {
            on.run(|| Plant::<Karnopp>::with_model(*params, seed), sink)
        }
        (PlantModel::Rigid, FrictionModel::Stribeck) => {
            on.run(|| Plant::<Stribeck>::with_model(*params, seed), sink)
        }
        (PlantModel::Rigid, FrictionModel::LuGre) => {
            on.run(|| Plant::<LuGre>::with_model(*params, seed), sink)
        }
    }
}

/// One protocol move of one controller, to be run on a plant of any kind.
struct MoveOn<'a> {
    one: Move,
    controllers: &'a Controllers,
    kind: ControllerKind,
    /// The loop's supervisor for this move's plant ([`supervisor`]) and the fault to inject.
    options: Options<f64>,
}

impl MoveOn<'_> {
    /// Builds the plant with `fresh`, places it, builds the controller of `kind`, and runs
    /// the move.
    fn run<P: Simulator, S: Sink<f64>>(
        &self,
        fresh: impl FnOnce() -> Result<P, ParamError>,
        sink: &mut S,
    ) -> Result<MoveResult<f64>, ExperimentError> {
        let mut sim = Sim::new(fresh()?);
        self.one.place(sim.plant_mut());
        let c = self.controllers;
        let hw = &mut sim;
        // The arms differ only in which configuration is built; the controller types differ,
        // so each arm monomorphises `Move::drive` for its own controller.
        Ok(match self.kind {
            ControllerKind::Pd => self.drive(hw, &mut c.pd.build()?, sink),
            ControllerKind::Fuzzy1 => self.drive(hw, &mut c.fuzzy1.build()?, sink),
            ControllerKind::Fuzzy2 => self.drive(hw, &mut c.fuzzy2.build()?, sink),
            ControllerKind::Pdf => self.drive(hw, &mut c.pdf.build()?, sink),
        })
    }

    /// The move on the placed plant `hw` with `controller`, the fault injected if there is one.
    fn drive<P: Simulator, C: Controller<f64>, S: Sink<f64>>(
        &self,
        hw: &mut Sim<P>,
        controller: &mut C,
        sink: &mut S,
    ) -> MoveResult<f64> {
        self.one.drive(hw, controller, sink, self.options)
    }
}

/// Runs the whole Table 1: tunes PDF, then every move of every controller, in parallel.
///
/// `progress` is called once per finished move (from worker threads). The result is the same
/// whatever the number of threads.
pub fn run_table(
    params: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    run_designed_table(params, params, controllers, protocol, progress)
}

/// Table 1 as the paper ran it: the moves run on the true `plant`, but everything the
/// experimenter chooses comes from the design model `design` (an identified model, see
/// `crate::model`): the position classes from its static friction profile, the controllers'
/// inertia and friction level ([`Controllers::designed_for`]), the fuzzy gain bound of the
/// sampled loop on the protocol's plant ([`Controllers::bounded_for`]), and the PDF tuning
/// position.
pub fn run_table_with_design(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let controllers = controllers
        .designed_for(design)
        .bounded_for(&protocol.plant.chain(design));
    run_designed_table(plant, design, &controllers, protocol, progress)
}

fn run_designed_table(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let plan = TablePlan::new(plant, design, controllers, protocol)?;
    run_plan(plant, &plan, protocol, progress)
}

/// Runs every move of `plan` on the true `plant` in parallel and tabulates them; `progress` is
/// called once per finished move (from worker threads).
pub fn run_plan(
    plant: &Params,
    plan: &TablePlan,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let results: Vec<MoveResult<f64>> = plan
        .jobs
        .par_iter()
        .map(|(kind, spec)| {
            let r = run_move(
                plant,
                &plan.controllers,
                *kind,
                protocol,
                spec,
                &mut Discard,
            );
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    Ok(plan.table(&results, protocol, plant.period))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn protocol_errors_name_the_field() {
        let p = Protocol {
            repeats: 0,
            ..Protocol::default()
        };
        assert!(
            matches!(p.validate(), Err(ExperimentError::Limit(ref e)) if e.name == "repeats"),
            "{:?}",
            p.validate()
        );
        let p = Protocol {
            window: f64::NAN,
            ..Protocol::default()
        };
        assert_eq!(p.validate(), Err(ExperimentError::Protocol("window")));
        for (targets_per_class, repeats, name) in [
            (100_001, 1, "targets_per_class"),
            (usize::MAX, 1, "targets_per_class"),
            (1, 1 << 32, "repeats"),
            (2_000, 1_000, "targets_per_class x repeats"),
        ] {
            let p = Protocol {
                targets_per_class,
                repeats,
                ..Protocol::default()
            };
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{name}`")), "{e}");
            assert!(e.contains("valid: 1 to "), "{e}");
        }
    }

    #[test]
    fn a_window_shorter_than_a_period_is_refused() {
        let p = Protocol {
            window: 4e-4,
            ..Protocol::default()
        };
        assert!(p.validate().is_ok());
        let e = p.ticks(1e-3).unwrap_err().to_string();
        assert!(e.contains("window / period"), "{e}");
        assert_eq!(Protocol::default().ticks(1e-3).unwrap(), 1500);
        let e = run_move(
            &Params::default(),
            &Controllers::default(),
            ControllerKind::Pd,
            &p,
            &MoveSpec::single(1.0, 1),
            &mut twinworm_control::telemetry::Discard,
        )
        .unwrap_err();
        assert!(matches!(e, ExperimentError::Limit(_)), "{e}");
    }
}
