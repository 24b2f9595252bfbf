//! `pytwinworm.simulate`: one move on the simulator, every tick recorded.
//!
//! The move is the one protocol of every experiment ([`Move`]): a fresh plant seeded with
//! `seed`, placed at rest at `target_counts·q − step` (or at `start`), the per-move friction
//! variation drawn, and a `Runner` driving the controller for `round(duration/T)` periods. A
//! recording wrapper around [`Sim`] notes the true state at each encoder read and the torque
//! the actuator applies; it forwards every call unchanged, so the trajectory is the one the
//! laboratory's `experiment::run_move` computes, bit for bit (the Python tests compare the
//! two).

use crate::control::{ControllerConfig, controller_config};
use crate::convert::{integer, number, type_name, value_error};
use crate::error::Error;
use crate::plant::{Model, PyPlant};
use crate::telemetry::{FileSink, Tee};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;
use twinworm_control::{
    Controller, Saturation,
    hw::{Disturb, Disturbance, ErrorKind, ErrorType, Hardware, fault::Fault},
    run::MoveResult,
    sim::{self, Move, Options, Sim},
    supervisor::FaultCause,
    telemetry::Sample,
};
use twinworm_lab::experiment::{self, FrictionModel, PlantModel};
use twinworm_lab::limits;
use twinworm_lab::log::RunConfig;
use twinworm_mcap::{McapSink, MoveLabel, TelemetryError};
use twinworm_plant::compliant::{self, Drive};
use twinworm_plant::{
    Friction, FrictionParams, Frictionless, Karnopp, LuGre, Params, Simulator, Stribeck,
};

/// What the move is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveSetup {
    /// Target angle, rad (rounded to the nearest count).
    pub target: f64,
    /// Start angle, rad; `None`: `target_counts·q − step`, as the experiments do.
    pub start: Option<f64>,
    /// Index step before the target, rad (used when `start` is `None`).
    pub step: f64,
    /// Length of the move window, s.
    pub duration: f64,
    /// Seed of the plant (per-move friction variation, encoder noise).
    pub seed: u64,
}

/// Everything recorded, one entry per control period.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// Time of the encoder read, s (from the start of the move).
    pub time: Vec<f64>,
    /// True wheel angle at the read, rad.
    pub position: Vec<f64>,
    /// True wheel velocity at the read, rad/s.
    pub omega: Vec<f64>,
    /// Encoder reading, counts.
    pub counts: Vec<i64>,
    /// The controller's output of each tick (torque zeroed under a fault).
    pub samples: Vec<Sample<f64>>,
    /// Wheel torque the actuator applied (after the DAC and the saturation), N·m.
    pub torque_applied: Vec<f64>,
    /// Effective static friction of the control worm at the read, N·m.
    pub static_friction: Vec<f64>,
    /// The summary of the move.
    pub result: Option<MoveResult<f64>>,
    /// Target, counts.
    pub target_counts: i64,
    /// Per-move friction factor drawn for this move.
    pub variation: f64,
    /// Start angle, rad.
    pub start: f64,
    /// The compliant drive's bodies and springs at each read; `None` for the rigid wheel.
    pub compliant: Option<CompliantColumns>,
}

/// What the compliant drive records besides the wheel, one entry per control period, at the
/// encoder read (as `position`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CompliantColumns {
    /// Rotor angle `θ_r` (at the wheel), rad.
    pub rotor_angle: Vec<f64>,
    /// Worm-group angle `θ_k` (at the wheel), rad.
    pub worm_angle: Vec<f64>,
    /// Shaft torque `T₁` (rotor to worms, 0 in the dead band), N·m.
    pub shaft_torque: Vec<f64>,
    /// Mesh torque `T₂` (worms to wheel), N·m.
    pub mesh_torque: Vec<f64>,
}

/// A simulator whose true state the recording wrapper notes at each encoder read: the rigid
/// plant with any friction law, and the compliant drive.
trait Observed: Simulator {
    /// Appends the state before the write of `torque_nm` (the state at the tick's read).
    fn record(&self, out: &mut Recording, t0: f64, torque_nm: f64, nominal: &FrictionParams);
}

impl<M: Friction> Observed for twinworm_plant::Plant<M> {
    fn record(&self, out: &mut Recording, t0: f64, torque_nm: f64, _: &FrictionParams) {
        let s = self.state();
        out.time.push(s.time - t0);
        out.position.push(s.theta);
        out.omega.push(s.omega);
        out.counts.push(self.counts());
        out.static_friction.push(self.static_friction_at(s.theta));
        out.torque_applied
            .push(self.actuator().drive(torque_nm).torque);
    }
}

impl Observed for compliant::Plant {
    fn record(&self, out: &mut Recording, t0: f64, torque_nm: f64, nominal: &FrictionParams) {
        let theta = self.wheel_angle();
        out.time.push(self.time() - t0);
        out.position.push(theta);
        out.omega.push(self.velocities()[2]);
        out.counts.push(self.counts());
        // The chain's whole friction at the wheel angle (contact, rotor and wheel shares
        // together, the preload drag included) for the control worm, with the move's factor.
        out.static_friction
            .push(self.variation() * nominal.static_friction(self.worm(), theta));
        out.torque_applied
            .push(self.actuator().drive(torque_nm).torque);
        let c = out.compliant.get_or_insert_with(CompliantColumns::default);
        c.rotor_angle.push(self.rotor_angle());
        c.worm_angle.push(self.worm_angle());
        c.shaft_torque.push(self.shaft_torque());
        c.mesh_torque.push(self.mesh_torque());
    }
}

/// The simulator behind the `Hardware` trait, noting the true state as the runner uses it.
struct Recorder<'a, P: Observed> {
    sim: Sim<P>,
    t0: f64,
    /// The nominal friction of the plant's parameters (for the compliant drive's record).
    nominal: FrictionParams,
    out: &'a mut Recording,
}

impl<P: Observed> ErrorType for Recorder<'_, P> {
    type Error = ErrorKind;
}

impl<P: Observed> Hardware<f64> for Recorder<'_, P> {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        Hardware::<f64>::read_counts(&mut self.sim)
    }

    /// The compliant drive's motor encoder, for the supervisor's cross-check.
    fn read_motor_counts(&mut self) -> Option<Result<i64, ErrorKind>> {
        Hardware::<f64>::read_motor_counts(&mut self.sim)
    }

    fn write_torque(&mut self, torque_nm: f64) -> Result<(), ErrorKind> {
        // A non-finite command is refused, as `Sim` and every `Hardware` refuse it, and not
        // recorded: the plant does not move, and the runner then commands zero, which is the
        // tick's one recorded write.
        if !torque_nm.is_finite() {
            return Err(ErrorKind::InvalidCommand);
        }
        // Every tick writes exactly one accepted command (the controller's, or zero under a
        // fault), so the state before the write is the state at that tick's encoder read.
        self.sim
            .plant()
            .record(self.out, self.t0, torque_nm, &self.nominal);
        Hardware::<f64>::write_torque(&mut self.sim, torque_nm)
    }
}

/// A friction jump reaches the plant as it does through `Sim`.
impl<P: Observed> Disturb for Recorder<'_, P> {
    fn disturb(&mut self, disturbance: Disturbance) {
        self.sim.disturb(disturbance);
    }
}

/// The protocol move of `setup` on a plant of control period `period` and resolution `q`.
fn move_of(setup: &MoveSetup, period: f64, q: f64) -> (Move, i64, f64) {
    let target_counts = (setup.target / q).round() as i64;
    let one = Move {
        target: target_counts,
        step: setup.step,
        ticks: sim::window_ticks(setup.duration, period),
        seed: setup.seed,
    };
    let start = setup.start.unwrap_or(one.start(q));
    (one, target_counts, start)
}

/// Runs `one` on `plant` (placed at `start`, its move variation drawn) with `controller`,
/// recording every tick into a [`Recording`] and logging into `log` if given.
fn run_on<P: Observed, C: Controller<f64>>(
    mut plant: P,
    params: &Params,
    (one, target_counts, start): (Move, i64, f64),
    (mut controller, how): (C, Options<f64>),
    log: Option<&mut FileSink>,
    variation: impl Fn(&P) -> f64,
) -> Result<Recording, TelemetryError> {
    Move::place_at(&mut plant, start);
    let ticks = one.ticks;
    let mut out = Recording {
        target_counts,
        variation: variation(&plant),
        start,
        ..Recording::default()
    };
    let t0 = plant.time();
    let mut tee = Tee {
        samples: Vec::with_capacity(ticks as usize),
        log,
    };
    let result = {
        let mut hw = Recorder {
            sim: Sim::new(plant),
            t0,
            nominal: params.friction,
            out: &mut out,
        };
        // A failed log write does not stop the move; the sink keeps the error for end_move.
        one.drive(&mut hw, &mut controller, &mut tee, how)
    };
    if let Some(log) = tee.log {
        log.end_move(&result)?;
    }
    out.samples = tee.samples;
    out.result = Some(result);
    Ok(out)
}

/// Runs the move with friction model `M`, logging it into `log` if given.
fn run_with<M: Friction, C: Controller<f64>>(
    params: &Params,
    setup: &MoveSetup,
    controller: (C, Options<f64>),
    log: Option<&mut FileSink>,
) -> Result<Recording, TelemetryError> {
    let one = move_of(setup, params.period, params.encoder.rad_per_count());
    let Ok(plant) = twinworm_plant::Plant::<M>::with_model(*params, setup.seed) else {
        // The parameters were validated with the Plant; nothing else can fail here.
        return Ok(Recording::default());
    };
    run_on(plant, params, one, controller, log, |p| p.variation())
}

/// Runs the move on the compliant drive `drive` (the rigid part `params`), as the
/// laboratory's `run_move` with `PlantModel::Compliant` does.
fn run_compliant<C: Controller<f64>>(
    params: &Params,
    drive: &Drive,
    setup: &MoveSetup,
    controller: (C, Options<f64>),
    log: Option<&mut FileSink>,
) -> Result<Recording, TelemetryError> {
    let one = move_of(setup, params.period, params.encoder.rad_per_count());
    let p = compliant::Params {
        rigid: *params,
        drive: *drive,
    };
    let Ok(plant) = compliant::Plant::new(p, setup.seed) else {
        // The parameters were validated with the Plant; nothing else can fail here.
        return Ok(Recording::default());
    };
    run_on(
        plant,
        params,
        one,
        controller,
        log,
        compliant::Plant::variation,
    )
}

fn run_model<C: Controller<f64>>(
    params: &Params,
    model: Model,
    drive: Option<&Drive>,
    setup: &MoveSetup,
    controller: (C, Options<f64>),
    log: Option<&mut FileSink>,
) -> Result<Recording, TelemetryError> {
    if let Some(drive) = drive {
        // The compliant drive has Karnopp contacts only (checked with the Plant).
        return run_compliant(params, drive, setup, controller, log);
    }
    match model {
        Model::Friction(FrictionModel::Karnopp) => {
            run_with::<Karnopp, C>(params, setup, controller, log)
        }
        Model::Friction(FrictionModel::LuGre) => {
            run_with::<LuGre, C>(params, setup, controller, log)
        }
        Model::Friction(FrictionModel::Stribeck) => {
            run_with::<Stribeck, C>(params, setup, controller, log)
        }
        Model::Frictionless => run_with::<Frictionless, C>(params, setup, controller, log),
    }
}

/// Most control periods one simulated move records.
pub const MAX_TICKS: f64 = 2e6;

/// Checks the move setup; the error names the argument.
pub fn check_setup(setup: &MoveSetup, period: f64) -> Result<(), String> {
    if !setup.target.is_finite() || setup.target.abs() > limits::ANGLE.max {
        return Err(format!(
            "target: must be a finite angle in rad, got {}",
            setup.target
        ));
    }
    if let Some(s) = setup.start
        && !(s.is_finite() && s.abs() <= limits::ANGLE.max)
    {
        return Err(format!("start: must be a finite angle in rad, got {s}"));
    }
    if !setup.step.is_finite() || setup.step.abs() > limits::ANGLE.max {
        return Err(format!("step: must be finite, got {}", setup.step));
    }
    if !(setup.duration.is_finite() && setup.duration > 0.0) {
        return Err(format!("duration: must be > 0 s, got {}", setup.duration));
    }
    if sim::window_ticks(setup.duration, period) < 1 {
        return Err(format!(
            "duration: at least one control period ({period} s) per move, got {} s",
            setup.duration
        ));
    }
    // Every period is recorded (~200 bytes): keep a move within a few hundred MB.
    let ticks = setup.duration / period;
    if ticks > MAX_TICKS {
        return Err(format!(
            "duration: at most {MAX_TICKS:.0} control periods per move, got {ticks:.3e}"
        ));
    }
    Ok(())
}

/// Simulates one move of `controller` on the plant under the laboratory's supervisor, with
/// `fault` injected `fault.1` s into the move if given, logging it to the MCAP file `mcap`
/// if given; the error names the argument at fault.
pub fn simulate(
    params: &Params,
    model: Model,
    drive: Option<&Drive>,
    controller: &ControllerConfig,
    setup: &MoveSetup,
    fault: Option<(Fault, f64)>,
    mcap: Option<&Path>,
) -> Result<Recording, Error> {
    check_setup(setup, params.period)?;
    controller.validate().map_err(|e| e.to_string())?;
    params.validate().map_err(|e| e.to_string())?;
    let plant_model = drive.map_or(PlantModel::Rigid, |d| PlantModel::Compliant(*d));
    let ticks = sim::window_ticks(setup.duration, params.period);
    let how = Options {
        supervisor: experiment::supervisor(params, None, plant_model).map_err(s)?,
        fault: match fault {
            Some((f, at)) => Some((
                f,
                experiment::fault::period_of(at, params.period, ticks)
                    .map_err(|e| format!("fault_at: {e}"))?,
            )),
            None => None,
        },
    };
    let mut log = match mcap {
        None => None,
        Some(path) => {
            let mut config = RunConfig::new("simulate")
                .with_seed(setup.seed)
                .with_plant(params);
            if !plant_model.is_rigid() {
                // The drive's parameters, as `reproduce` records its plants.
                config.extra = Some(serde_json::json!({ "plants": [plant_model] }));
            }
            let mut sink =
                McapSink::create(path, &config).map_err(|e| Error::Write(path.to_path_buf(), e))?;
            sink.begin_move(&MoveLabel {
                seed: Some(setup.seed),
                plant: (!plant_model.is_rigid()).then(|| plant_model.name().to_string()),
                ..MoveLabel::new(&controller.class_name().to_lowercase())
            });
            Some(sink)
        }
    };
    let at = |e: TelemetryError| Error::Write(mcap.map(Path::to_path_buf).unwrap_or_default(), e);
    let rec = match controller {
        ControllerConfig::Pd(c) => run_model(
            params,
            model,
            drive,
            setup,
            (c.build().map_err(s)?, how),
            log.as_mut(),
        ),
        ControllerConfig::Fuzzy1(c) => run_model(
            params,
            model,
            drive,
            setup,
            (c.clone().build().map_err(s)?, how),
            log.as_mut(),
        ),
        ControllerConfig::Fuzzy2(c) => run_model(
            params,
            model,
            drive,
            setup,
            (c.clone().build().map_err(s)?, how),
            log.as_mut(),
        ),
        ControllerConfig::Pdf(c) => run_model(
            params,
            model,
            drive,
            setup,
            (c.build().map_err(s)?, how),
            log.as_mut(),
        ),
    }
    .map_err(at)?;
    if let Some(sink) = log {
        sink.finish()
            .and_then(|out| out.persist().map_err(Into::into))
            .map_err(at)?;
    }
    Ok(rec)
}

fn s(e: impl core::fmt::Display) -> String {
    e.to_string()
}

/// The Python name of a fault cause.
pub fn fault_name(f: FaultCause) -> String {
    match f {
        FaultCause::Hardware(kind) => format!("hardware: {kind}"),
        FaultCause::NonFinite => "non-finite".into(),
        FaultCause::Runaway => "runaway".into(),
        FaultCause::Stall => "stall".into(),
        FaultCause::Implausible(what) => format!("implausible: {what}"),
    }
}

/// The recording as a dict of numpy arrays plus a ``summary`` dict, for `pytwinworm.Trace`.
pub fn recording_to_py<'py>(
    py: Python<'py>,
    r: &Recording,
    period: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&Sample<f64>) -> f64| -> Vec<f64> { r.samples.iter().map(f).collect() };
    d.set_item("time", r.time.clone().into_pyarray(py))?;
    d.set_item("position", r.position.clone().into_pyarray(py))?;
    d.set_item("omega", r.omega.clone().into_pyarray(py))?;
    d.set_item("counts", r.counts.clone().into_pyarray(py))?;
    let errors: Vec<i64> = r
        .samples
        .iter()
        .map(|s| s.target.saturating_sub(s.counts))
        .collect();
    d.set_item("error_counts", errors.into_pyarray(py))?;
    d.set_item("error", col(&|s| s.output.error).into_pyarray(py))?;
    d.set_item("velocity", col(&|s| s.output.velocity).into_pyarray(py))?;
    d.set_item("torque", col(&|s| s.output.torque).into_pyarray(py))?;
    d.set_item("torque_applied", r.torque_applied.clone().into_pyarray(py))?;
    d.set_item("p", col(&|s| s.output.p).into_pyarray(py))?;
    d.set_item("d", col(&|s| s.output.d).into_pyarray(py))?;
    d.set_item("i", col(&|s| s.output.i).into_pyarray(py))?;
    d.set_item("kp", col(&|s| s.output.kp).into_pyarray(py))?;
    d.set_item("kd", col(&|s| s.output.kd).into_pyarray(py))?;
    d.set_item("delta_kp", col(&|s| s.output.delta_kp).into_pyarray(py))?;
    let sat: Vec<bool> = r
        .samples
        .iter()
        .map(|s| s.output.saturation != Saturation::None)
        .collect();
    d.set_item("saturated", sat.into_pyarray(py))?;
    let faulted: Vec<bool> = r.samples.iter().map(|s| s.fault.is_some()).collect();
    d.set_item("faulted", faulted.into_pyarray(py))?;
    d.set_item(
        "static_friction",
        r.static_friction.clone().into_pyarray(py),
    )?;
    // The compliant drive's columns; None for the rigid wheel.
    let c = r.compliant.as_ref();
    let column = |f: fn(&CompliantColumns) -> &Vec<f64>| c.map(|c| f(c).clone().into_pyarray(py));
    d.set_item("rotor_angle", column(|c| &c.rotor_angle))?;
    d.set_item("worm_angle", column(|c| &c.worm_angle))?;
    d.set_item("shaft_torque", column(|c| &c.shaft_torque))?;
    d.set_item("mesh_torque", column(|c| &c.mesh_torque))?;

    let summary = PyDict::new(py);
    if let Some(m) = r.result {
        summary.set_item("target_counts", m.target)?;
        summary.set_item("final_counts", m.final_counts)?;
        summary.set_item("final_error", m.final_error)?;
        summary.set_item(
            "settling_time",
            m.settling_tick.map(|t| f64::from(t) * period),
        )?;
        summary.set_item("overshoot", m.overshoot)?;
        summary.set_item("limit_cycle", m.limit_cycle)?;
        summary.set_item("final_kp", m.final_kp)?;
        summary.set_item("fault", m.fault.map(|(_, c)| fault_name(c)))?;
        summary.set_item("fault_time", m.fault.map(|(t, _)| f64::from(t) * period))?;
        summary.set_item("ticks", m.ticks)?;
    }
    summary.set_item("variation", r.variation)?;
    summary.set_item("start", r.start)?;
    d.set_item("summary", summary)?;
    Ok(d)
}

/// Simulates one move; returns the columns for `pytwinworm.Trace` (see `python/sim.py`). On
/// a `Board` the board runs the move ([`crate::board::run::simulate`]), with the configured
/// controller when `controller` is `None`.
#[pyfunction]
#[pyo3(signature = (plant, controller, target, duration=None, seed=None, *, step=None, start=None, mcap=None, fault=None, fault_at=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_columns<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    duration: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    step: Option<&Bound<'py, PyAny>>,
    start: Option<&Bound<'py, PyAny>>,
    mcap: Option<std::path::PathBuf>,
    fault: Option<&Bound<'py, PyAny>>,
    fault_at: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opt = |what: &str, v: Option<&Bound<'py, PyAny>>| -> PyResult<Option<f64>> {
        match v {
            Some(v) if !v.is_none() => number(what, v).map(Some),
            _ => Ok(None),
        }
    };
    let setup = MoveSetup {
        target: number("target", target)?,
        start: opt("start", start)?,
        step: opt("step", step)?.unwrap_or(sim::PAPER_STEP),
        duration: opt("duration", duration)?.unwrap_or(sim::PAPER_WINDOW),
        seed: match seed {
            Some(s) if !s.is_none() => integer("seed", s, 0, i128::from(u64::MAX))? as u64,
            _ => 1,
        },
    };
    if let Ok(board) = plant.cast::<crate::board::PyBoard>() {
        if fault.is_some_and(|f| !f.is_none()) {
            return Err(value_error(
                "fault: faults are injected into the simulator; a board runs its own hardware",
            ));
        }
        return crate::board::run::simulate(
            py,
            board.get(),
            Some(controller),
            &setup,
            mcap.as_deref(),
        );
    }
    let fault = match fault {
        Some(f) if !f.is_none() => {
            let text: String = f.extract().map_err(|_| {
                value_error(format!(
                    "fault: expected a fault name such as \"stuck-encoder\", got {}",
                    type_name(f)
                ))
            })?;
            let parsed =
                experiment::fault::parse(&text).map_err(|e| value_error(format!("fault: {e}")))?;
            let at = match fault_at {
                Some(t) if !t.is_none() => number("fault_at", t)?,
                _ => 0.1,
            };
            Some((parsed, at))
        }
        _ => None,
    };
    let plant = plant
        .cast::<PyPlant>()
        .map_err(|_| {
            value_error(format!(
                "plant: expected a pytwinworm.Plant or Board, got {}",
                type_name(plant)
            ))
        })?
        .get()
        .clone();
    let controller = controller_config(controller)?;
    let (params, model, drive) = (plant.params, plant.model, plant.drive);
    let rec = py.detach(|| {
        simulate(
            &params,
            model,
            drive.as_ref(),
            &controller,
            &setup,
            fault,
            mcap.as_deref(),
        )
    })?;
    recording_to_py(py, &rec, params.period)
}

/// Writes `torque` once through the recording hardware of `simulate` on a default plant at
/// rest; returns the refusal (the `ErrorKind` text, `None` if accepted) and how many ticks
/// were recorded. For the tests: a non-finite command never reaches `write_torque` through
/// the runner (the supervisor stops the move first), so this is the way to check that the
/// wrapper refuses it as the `Hardware` contract says.
#[pyfunction(name = "_write_torque_probe")]
pub fn write_torque_probe(torque: f64) -> PyResult<(Option<String>, usize)> {
    let plant = twinworm_plant::Plant::<Karnopp>::new(Params::DEFAULT, 1).map_err(Error::from)?;
    let mut out = Recording::default();
    let mut hw = Recorder {
        t0: plant.time(),
        sim: Sim::new(plant),
        nominal: Params::DEFAULT.friction,
        out: &mut out,
    };
    let refused = hw.write_torque(torque).err().map(|e| e.to_string());
    Ok((refused, out.time.len()))
}
