//! `simulate`, `identify` and `run_table` on a board: the same calls as on a `Plant`, the
//! work done by the laboratory's board code (`twinworm_lab::board`, `identify::run_on`), the
//! GIL released while the board works.
//!
//! Each runs on a thread of its own while the calling thread waits with the GIL released,
//! taking it back every 50 ms to report progress and look for signals. A Ctrl-C stops the
//! work between two jobs (the board's rig refuses to start another, `Board::set_interrupt`),
//! with the board idle, and raises `KeyboardInterrupt` once the thread is done.

use super::{PyBoard, Session, values};
use crate::control::controller_config;
use crate::error::Error;
use crate::sim::{MoveSetup, Recording, check_setup, recording_to_py};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;
use twinworm_control::{
    job::{Job, Outcome, Sample, Setup},
    run::MoveResult,
    sim::{self, Move},
    telemetry::Sink,
};
use twinworm_lab::board::{self as lab_board, Board, BoardMove, Check};
use twinworm_lab::experiment::{ComplianceFilter, ControllerKind, Controllers, Protocol, Table};
use twinworm_lab::identify::{self, Identification};
use twinworm_lab::log::RunConfig;
use twinworm_lab::model::IdentifiedModel;
use twinworm_lab::rig::{Rig, RigError};
use twinworm_link::{settings::Settings, wire::Command};
use twinworm_mcap::{McapSink, MoveLabel, TelemetryError};
use twinworm_plant::Params;

/// Runs `work` on a thread of its own, the GIL released; every 50 ms the calling thread takes
/// the GIL to call `poll` (progress) and check for signals. A signal (or an error of `poll`)
/// sets `interrupt`, which stops the board's work before its next job; the error is raised
/// once `work` has returned.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    interrupt: &AtomicBool,
    work: impl FnOnce() -> T + Send,
    poll: &mut dyn FnMut() -> PyResult<()>,
) -> PyResult<T> {
    interrupt.store(false, Ordering::Relaxed);
    std::thread::scope(|s| {
        let worker = s.spawn(work);
        let mut pending: Option<PyErr> = None;
        loop {
            let finished = py.detach(|| {
                for _ in 0..10 {
                    if worker.is_finished() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                worker.is_finished()
            });
            if pending.is_none()
                && let Err(e) = poll().and_then(|()| py.check_signals())
            {
                interrupt.store(true, Ordering::Relaxed);
                pending = Some(e);
            }
            if finished {
                break;
            }
        }
        let out = worker
            .join()
            .map_err(|_| PyRuntimeError::new_err("the board's worker thread panicked"))?;
        match pending {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}

/// The controller the move runs: the one given (in the board's float, checked against the
/// board's period and resolution) or, without one, the one in force.
fn move_settings(
    board: &Board,
    current: &Settings,
    controller: Option<&Bound<'_, PyAny>>,
) -> PyResult<Settings> {
    let Some(c) = controller.filter(|c| !c.is_none()) else {
        return Ok(*current);
    };
    let config = controller_config(c)?;
    let on_board = values::to_board(&config).map_err(crate::convert::value_error)?;
    let (period, q) = values::axis_of(&on_board);
    let caps = board.capabilities();
    let near = |a: f32, b: f64| (f64::from(a) - b).abs() <= 1e-6 * b.abs();
    if !(near(period, caps.period()) && near(q, caps.rad_per_count())) {
        return Err(crate::convert::value_error(format!(
            "controller: its period {period} s and resolution {q} rad/count are not the \
             board's ({} s, {} rad/count): set period= and rad_per_count= to the board's",
            caps.period(),
            caps.rad_per_count()
        )));
    }
    Ok(Settings {
        controller: on_board,
        ..*current
    })
}

/// The plant parameters of the simulated table this host put the board on, if known.
fn known_params(table: Check) -> Option<Params> {
    match table {
        Check::None => None,
        Check::Rigid(p) => Some(p),
        Check::Compliant(p) => Some(p.rigid),
    }
}

/// One supervised move on the board (`simulate(board, ...)`): with `controller`, that one in
/// the board's float for this move only (the settings in force are put back after it);
/// placed (a simulated table, seeded) or positioned (a real one) at the start; checked bit for
/// bit against the same move in this process when the host knows the simulated table
/// (`Board.select_plant`); every term of the controller replayed from the board's
/// readings. The columns of `pytwinworm.Trace`, with what a board cannot measure (the true
/// velocity, the applied torque, the friction) as NaN.
pub fn simulate<'py>(
    py: Python<'py>,
    board: &PyBoard,
    controller: Option<&Bound<'py, PyAny>>,
    setup: &MoveSetup,
    mcap: Option<&Path>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut session = board.session()?;
    let Session {
        board: open, table, ..
    } = &mut *session;
    let b = open.as_mut().ok_or_else(super::closed)?;
    let table = *table;
    let caps = b.capabilities();
    let (period, q) = (caps.period(), caps.rad_per_count());
    check_setup(setup, period).map_err(crate::convert::value_error)?;
    let target = (setup.target / q).round() as i64;
    let one = Move {
        target,
        step: setup.step,
        ticks: sim::window_ticks(setup.duration, period),
        seed: setup.seed,
    };
    let start = setup.start.unwrap_or(target as f64 * q - setup.step);
    let current = py.detach(|| b.client().settings()).map_err(Error::from)?;
    let settings = move_settings(b, &current, controller)?;
    let inertia = values::inertia_of(&settings.controller);
    let done = interruptible(
        py,
        &board.interrupt,
        || -> Result<BoardMove, Error> {
            let changed = settings != current;
            if changed {
                b.command(
                    Command::SetSettings(settings),
                    "uploading the move's controller",
                )?;
            }
            let done = lab_board::run_move(b, &settings, &one, start, inertia, table, &mut |_| {});
            if changed {
                let restored = b.command(
                    Command::SetSettings(current),
                    "putting the board's settings back after the move",
                );
                // The move's own error first: a lost link fails both.
                let done = done?;
                restored?;
                return Ok(done);
            }
            Ok(done?)
        },
        &mut || Ok(()),
    )??;
    let telemetry = lab_board::replay(&settings, target, &done.samples).map_err(Error::Board)?;
    let result = done
        .outcome
        .summary
        .ok_or_else(|| Error::Board("the board's move ended without a summary".into()))?;
    if let Some(path) = mcap {
        log_move(
            path,
            setup.seed,
            known_params(table),
            &settings,
            &telemetry,
            &result,
        )?;
    }
    let nan = vec![f64::NAN; telemetry.len()];
    let rec = Recording {
        time: telemetry
            .iter()
            .map(|s| f64::from(s.tick) * period)
            .collect(),
        position: telemetry.iter().map(|s| s.counts as f64 * q).collect(),
        omega: nan.clone(),
        counts: telemetry.iter().map(|s| s.counts).collect(),
        samples: telemetry,
        torque_applied: nan.clone(),
        static_friction: nan,
        result: Some(result),
        target_counts: target,
        variation: f64::NAN,
        start,
        compliant: None,
    };
    let d = recording_to_py(py, &rec, period)?;
    let summary = d
        .get_item("summary")?
        .ok_or_else(|| Error::Internal("a trace without its summary".into()))?;
    let summary = summary.cast::<PyDict>()?;
    // Unknown on a board (it draws its own on a simulated table).
    summary.set_item("variation", py.None())?;
    summary.set_item("end", values::end_name(&done.outcome.end))?;
    summary.set_item("hash", done.outcome.hash)?;
    summary.set_item("checked", done.checked)?;
    d.set_item("controller", values::from_board(py, &settings.controller)?)?;
    d.set_item("plant", session.plant.clone())?;
    Ok(d)
}

/// Logs one board move as `simulate` logs one on a plant: the configuration, the move's label,
/// every replayed sample and its summary.
fn log_move(
    path: &Path,
    seed: u64,
    params: Option<Params>,
    settings: &Settings,
    telemetry: &[twinworm_control::telemetry::Sample<f64>],
    result: &MoveResult<f64>,
) -> Result<(), Error> {
    let at = |e: TelemetryError| Error::Write(path.to_path_buf(), e);
    let mut config = RunConfig::new("simulate").with_seed(seed);
    if let Some(p) = &params {
        config = config.with_plant(p);
    }
    let mut sink = McapSink::create(path, &config).map_err(at)?;
    sink.begin_move(&MoveLabel {
        seed: Some(seed),
        ..MoveLabel::new(settings.controller.name())
    });
    for s in telemetry {
        sink.record(s).map_err(at)?;
    }
    sink.end_move(result).map_err(at)?;
    sink.finish()
        .and_then(|out| out.persist().map_err(Into::into))
        .map_err(at)?;
    Ok(())
}

/// A rig that notes whether the board or its link failed under it (a failed job there reads
/// as an experiment that failed once it reaches the identification's error).
struct Watched<'f, R> {
    inner: R,
    link_failed: &'f mut bool,
}

impl<R: Rig> Watched<'_, R> {
    fn note<T>(&mut self, r: Result<T, RigError>) -> Result<T, RigError> {
        if matches!(r, Err(RigError::Link(_) | RigError::Interrupted(_))) {
            *self.link_failed = true;
        }
        r
    }
}

impl<R: Rig> Rig for Watched<'_, R> {
    fn setup(&self) -> Setup {
        self.inner.setup()
    }
    fn motor_rad_per_count(&self) -> Option<f64> {
        self.inner.motor_rad_per_count()
    }
    fn run(
        &mut self,
        job: &Job,
        sample: &mut dyn FnMut(&Sample),
    ) -> Result<Outcome<f64>, RigError> {
        let r = self.inner.run(job, sample);
        self.note(r)
    }
    fn stop(&mut self) -> Result<(), RigError> {
        let r = self.inner.stop();
        self.note(r)
    }
}

/// The identification experiments on the board (`identify(board, ...)`), as `twinworm board
/// identify` runs them: the board's configuration (`quick`: `identify::Config::quick`) with
/// `overrides` applied, the motor encoder read unless the host put the board on the rigid
/// wheel, logged to `mcap` when given.
pub fn identify(
    py: Python<'_>,
    board: &PyBoard,
    overrides: Option<&str>,
    quick: bool,
    mcap: Option<&Path>,
) -> PyResult<Identification> {
    let mut session = board.session()?;
    let table = session.table;
    let b = session.board.as_mut().ok_or_else(super::closed)?;
    let motor =
        !matches!(table, Check::Rigid(_)) && b.capabilities().motor_rad_per_count().is_some();
    let config = crate::identify::with_overrides(b.identify_config(motor, quick), overrides)
        .map_err(crate::convert::value_error)?;
    config.validate().map_err(Error::from)?;
    let params = known_params(table);
    let mut link_failed = false;
    let work = || -> Result<Identification, Error> {
        let mut rig = Watched {
            inner: b.rig(motor),
            link_failed: &mut link_failed,
        };
        let Some(path) = mcap else {
            return Ok(identify::run_on(&mut rig, &config, None)?);
        };
        let at = |e: TelemetryError| Error::Write(path.to_path_buf(), e);
        let log =
            twinworm_mcap::Log::create(path, &twinworm_mcap::Options::default()).map_err(at)?;
        let mut trace_log =
            identify::log::McapTraceLog::new(log, &config, params.as_ref()).map_err(at)?;
        let id = identify::run_on(&mut rig, &config, Some(&mut trace_log));
        // What was received is kept: the log gets its footer whether or not the run ended.
        if let Ok(id) = &id {
            trace_log.write_model(0, &id.model).map_err(at)?;
        }
        let finished = trace_log
            .finish()
            .and_then(|out| out.persist().map_err(Into::into))
            .map_err(at);
        let id = id?;
        finished?;
        Ok(id)
    };
    let id = interruptible(py, &board.interrupt, work, &mut || Ok(()))?;
    // A job that failed on the link is the board's error, not a failed experiment.
    id.map_err(|e| match e {
        Error::Identify(e) if link_failed => Error::Board(e.to_string()),
        other => other,
    })
    .map_err(PyErr::from)
}

/// What `run_table(board, ...)` was given.
pub struct TableArgs<'a, 'py> {
    /// The configured controllers (defaults where not given).
    pub controllers: Controllers,
    /// The protocol's counts, seed, step and window (its plant is the design's).
    pub protocol: Protocol,
    /// `design=`: None, `"identified"`, `"true"`, a `Plant` or a `Model`.
    pub design: Option<&'a Bound<'py, PyAny>>,
    /// `compliance_filter=`: `None` for the laboratory's choice.
    pub filter: Option<ComplianceFilter>,
    /// `progress=`: a callable `(done, total)`.
    pub progress: Option<&'a Bound<'py, PyAny>>,
    /// `mcap=`.
    pub mcap: Option<PathBuf>,
}

/// The model a board's Table 1 is designed from.
fn design_model(session: &Session, design: Option<&Bound<'_, PyAny>>) -> PyResult<IdentifiedModel> {
    let unset = || {
        crate::convert::value_error(
            "design: a board runs Table 1 from an identified model: pass design=Model (from \
             identify(board)) or call board.configure(model) first",
        )
    };
    let Some(d) = design.filter(|d| !d.is_none()) else {
        return Err(unset());
    };
    if let Ok(p) = d.cast::<crate::plant::PyPlant>() {
        let p = p.get();
        return Ok(IdentifiedModel {
            drive: p.drive,
            ..IdentifiedModel::of_params(&p.params)
        });
    }
    if let Ok(name) = d.extract::<String>() {
        return match name.as_str() {
            "identified" => session.model.clone().ok_or_else(unset),
            "true" => match &session.plant {
                Some(p) => Ok(IdentifiedModel {
                    drive: p.drive,
                    ..IdentifiedModel::of_params(&p.params)
                }),
                None => Err(crate::convert::value_error(
                    "design: \"true\" is the model of the simulated table the board stands on; \
                     call board.select_plant(...) first",
                )),
            },
            other => Err(crate::convert::value_error(format!(
                "design: expected \"identified\", \"true\", a Model or a Plant, got {other:?}"
            ))),
        };
    }
    let toml: String = d
        .call_method0("to_toml")
        .and_then(|t| t.extract())
        .map_err(|_| {
            crate::convert::value_error(format!(
                "design: expected \"identified\", \"true\", a Model or a Plant, got {}",
                crate::convert::type_name(d)
            ))
        })?;
    Ok(IdentifiedModel::from_toml_str(&toml).map_err(Error::from)?)
}

/// Table 1 on the board (`run_table(board, ...)`), as `twinworm board reproduce` runs it: the
/// laboratory's board design for the model, every move run by the board, each checked against
/// the same move in this process when the host knows the simulated table.
pub fn run_table(py: Python<'_>, board: &PyBoard, args: TableArgs<'_, '_>) -> PyResult<Table> {
    let mut session = board.session()?;
    let model = design_model(&session, args.design)?;
    let base = session.plant.as_ref().map_or(Params::DEFAULT, |p| p.params);
    let design =
        lab_board::design(&model, &base, &args.controllers, args.filter).map_err(Error::from)?;
    let protocol = Protocol {
        plant: design.plant,
        ..args.protocol
    };
    protocol.validate().map_err(Error::from)?;
    let table = session.table;
    let b = session.board.as_mut().ok_or_else(super::closed)?;
    let mut sink = match &args.mcap {
        None => None,
        Some(path) => {
            let mut config = RunConfig::new("run_table")
                .with_seed(protocol.seed)
                .with_design(&design.designed.params)
                .with_controllers(&design.designed.controllers)
                .with_protocol(&protocol);
            if let Some(p) = known_params(table) {
                config = config.with_plant(&p);
            }
            Some(McapSink::create(path, &config).map_err(|e| Error::Write(path.clone(), e))?)
        }
    };
    let done = AtomicU64::new(0);
    let total = AtomicU64::new(0);
    let work = || {
        let result = lab_board::run_table(
            b,
            &design,
            &protocol,
            table,
            sink.as_mut(),
            &mut |d, t| {
                done.store(d as u64, Ordering::Relaxed);
                total.store(t as u64, Ordering::Relaxed);
            },
            &|| false,
        ); // a signal stops the board's rig between jobs (Board::set_interrupt)
        // What was received is kept: the log gets its footer whether or not the run ended.
        let finished = sink.map(|s| s.finish().and_then(|out| out.persist().map_err(Into::into)));
        (result, finished)
    };
    let mut poll = || -> PyResult<()> {
        match args.progress {
            Some(callback) => callback
                .call1((done.load(Ordering::Relaxed), total.load(Ordering::Relaxed)))
                .map(|_| ()),
            None => Ok(()),
        }
    };
    let (result, finished) = interruptible(py, &board.interrupt, work, &mut poll)?;
    let path = || args.mcap.clone().unwrap_or_default();
    let run = result.map_err(|e| match e {
        lab_board::TableError::Log(e) => Error::Write(path(), e),
        other => other.into(),
    })?;
    if let Some(f) = finished {
        f.map_err(|e| Error::Write(path(), e))?;
    }
    Ok(run.table)
}

/// One move of the configured controller from where the table is (`Board.move`), as `twinworm
/// board move` runs it; its summary.
pub fn move_from_here<'py>(
    py: Python<'py>,
    board: &PyBoard,
    target_deg: f64,
    window: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let mut session = board.session()?;
    let b = session.board.as_mut().ok_or_else(super::closed)?;
    let setup = b.setup();
    if !target_deg.is_finite() || target_deg.abs() > twinworm_lab::limits::ANGLE.max.to_degrees() {
        return Err(crate::convert::value_error(format!(
            "target_deg: must be a finite angle in degrees, got {target_deg}"
        )));
    }
    if !(window.is_finite() && window > 0.0) {
        return Err(crate::convert::value_error(format!(
            "window: must be > 0 s, got {window}"
        )));
    }
    let target = (target_deg.to_radians() / setup.rad_per_count).round() as i64;
    let ticks = twinworm_lab::limits::WINDOW_TICKS
        .check((window / setup.period).round() as u64)
        .map_err(|e| crate::convert::value_error(format!("window: {e}")))? as u32;
    let job = Job::Move(twinworm_control::job::MoveJob { target, ticks });
    let outcome = interruptible(
        py,
        &board.interrupt,
        || b.rig(false).run(&job, &mut |_| {}),
        &mut || Ok(()),
    )?
    .map_err(|e| Error::Board(e.to_string()))?;
    let r = outcome
        .summary
        .ok_or_else(|| Error::Board("the board's move ended without a summary".into()))?;
    let d = PyDict::new(py);
    d.set_item("target_counts", r.target)?;
    d.set_item("final_counts", r.final_counts)?;
    d.set_item("final_error", r.final_error)?;
    d.set_item(
        "settling_time",
        r.settling_tick.map(|t| f64::from(t) * setup.period),
    )?;
    d.set_item("overshoot", r.overshoot)?;
    d.set_item("limit_cycle", r.limit_cycle)?;
    d.set_item("final_kp", r.final_kp)?;
    d.set_item("fault", r.fault.map(|(_, c)| crate::sim::fault_name(c)))?;
    d.set_item(
        "fault_time",
        r.fault.map(|(t, _)| f64::from(t) * setup.period),
    )?;
    d.set_item("ticks", r.ticks)?;
    d.set_item("end", values::end_name(&outcome.end))?;
    d.set_item("hash", outcome.hash)?;
    Ok(d)
}

/// The controller kind a `configure(controller=...)` names.
pub fn controller_kind(obj: &Bound<'_, PyAny>) -> PyResult<ControllerKind> {
    let name = crate::convert::string("controller", obj)?;
    name.parse::<ControllerKind>()
        .map_err(|e| Error::from(e).into())
}
