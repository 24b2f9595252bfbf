//! The paper's Table 1 on a board: the laboratory's plan and statistics, every move run by
//! the board.
//!
//! Each move starts at rest one index step before its target, placed there (a simulated
//! table) or positioned (a real one) as [`moves::run_move`] does. PDF's pole is tuned on the
//! board too, at the first friction-increase target, as the paper did. Each move can be
//! checked against the same move run in this process with the board's float on the same
//! simulated table ([`Check`]): the board's trajectory hash and the host's must be equal.

use super::{Board, design::BoardDesign, moves, replay};
use crate::experiment::{self, ControllerKind, MoveSpec, PDF_POLES, Protocol, Stats, Table};
use std::io::{Seek, Write};
use twinworm_control::{
    job::{End, Sample},
    run::MoveResult,
};
use twinworm_link::{settings::Settings, wire::Command};
use twinworm_mcap::McapSink;
use twinworm_plant::compliant;

/// The simulated table a board stands on (the one its simulator commands built), for the
/// host's check of every move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// No check (a real table).
    None,
    /// The rigid wheel with these parameters.
    Rigid(twinworm_plant::Params),
    /// The compliant drive with these parameters.
    Compliant(compliant::Params),
}

/// What went wrong running Table 1 on a board.
#[derive(Debug)]
pub enum TableError {
    /// The plan or a setting is invalid.
    Experiment(experiment::ExperimentError),
    /// The board or the link failed (what was happening, and why).
    Board(String),
    /// A move's trajectory differs from the same move in this process.
    Mismatch(String),
    /// The log could not be written.
    Log(twinworm_mcap::TelemetryError),
    /// `stop()` asked the run to end (a signal): the moves run before it, `logged` of them
    /// written to the log, which the caller closes.
    Stopped {
        /// Moves written to the log.
        logged: usize,
    },
}

impl core::fmt::Display for TableError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Experiment(e) => write!(f, "{e}"),
            Self::Board(why) => f.write_str(why),
            Self::Mismatch(why) => f.write_str(why),
            Self::Log(e) => write!(f, "log: {e}"),
            Self::Stopped { logged } => {
                write!(f, "stopped on request after {logged} logged moves")
            }
        }
    }
}

impl std::error::Error for TableError {}

impl From<experiment::ExperimentError> for TableError {
    fn from(e: experiment::ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

fn board_error(e: impl core::fmt::Display) -> TableError {
    TableError::Board(e.to_string())
}

/// A Table 1 run on a board.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardTable {
    /// The table, as the laboratory tabulates it.
    pub table: Table,
    /// Moves run (PDF's tuning included).
    pub moves: usize,
    /// Moves checked against the same move in this process, and how many agreed bit for bit.
    pub checked: (usize, usize),
}

/// Runs Table 1 of `protocol` on the board with the design `design` (positions and tuning
/// target from its model), every move logged to `log` when given; `check` compares each move
/// with the host's; `progress(done, total)` after each move; once `stop()` is true no
/// further move starts.
///
/// # Errors
/// A bad plan, a refusal or failure of the board, a move the host does not reproduce, a
/// failed log write; [`TableError::Stopped`] when `stop()` ended the run.
pub fn run_table<W: Write + Seek>(
    board: &mut Board,
    design: &BoardDesign,
    protocol: &Protocol,
    check: Check,
    mut log: Option<&mut McapSink<W>>,
    progress: &mut dyn FnMut(usize, usize),
    stop: &dyn Fn() -> bool,
) -> Result<BoardTable, TableError> {
    let params = &design.designed.params;
    let specs = experiment::plan(params, protocol)?;
    let tuning: Vec<MoveSpec> = specs
        .iter()
        .filter(|s| {
            s.class == experiment::classes::PositionClass::FrictionIncrease && s.target_index == 0
        })
        .copied()
        .collect();
    let total = PDF_POLES.len() * tuning.len() + ControllerKind::ALL.len() * specs.len();
    // The design's settings keep the board's link watchdog.
    let watchdog_ms = board.client().settings().map_err(board_error)?.watchdog_ms;
    let settings_of = |kind, pole| Settings {
        watchdog_ms,
        ..design.settings(kind, Some(pole))
    };
    let mut runner = MoveRunner {
        board,
        design,
        protocol,
        check,
        done: 0,
        total,
        checked: (0, 0),
        configured: None,
    };
    // PDF's pole at the first friction-increase target, as the paper tuned it.
    let mut best = (f64::INFINITY, PDF_POLES[0]);
    for pole in PDF_POLES {
        let settings = settings_of(ControllerKind::Pdf, pole);
        let mut errors = Vec::new();
        for spec in &tuning {
            if stop() {
                return Err(TableError::Stopped { logged: 0 });
            }
            let (result, _) = runner.run(&settings, spec, progress)?;
            errors.push(result.final_error);
        }
        let s = Stats::from_errors(&errors);
        let score = s.mean_abs + s.average_deviation;
        if score < best.0 {
            best = (score, pole);
        }
    }
    let pole = best.1;
    let jobs: Vec<(ControllerKind, MoveSpec)> = ControllerKind::ALL
        .into_iter()
        .flat_map(|k| specs.iter().map(move |s| (k, *s)))
        .collect();
    let mut results = Vec::with_capacity(jobs.len());
    for (kind, spec) in &jobs {
        if stop() {
            let logged = if log.is_some() { results.len() } else { 0 };
            return Err(TableError::Stopped { logged });
        }
        let settings = settings_of(*kind, pole);
        let (result, samples) = runner.run(&settings, spec, progress)?;
        if let Some(sink) = log.as_deref_mut() {
            let target = runner.target(spec);
            let full = replay::replay(&settings, target, &samples).map_err(TableError::Mismatch)?;
            sink.begin_move(&crate::log::move_label(*kind, spec, &protocol.plant));
            for s in &full {
                twinworm_control::telemetry::Sink::record(sink, s).map_err(TableError::Log)?;
            }
            sink.end_move(&result).map_err(TableError::Log)?;
        }
        results.push(result);
    }
    let period = runner.board.setup().period;
    let table = Table::from_results(&jobs, &results, protocol, pole, period);
    Ok(BoardTable {
        table,
        moves: runner.done,
        checked: runner.checked,
    })
}

/// Runs the moves of a table on the board, one at a time.
struct MoveRunner<'a> {
    board: &'a mut Board,
    design: &'a BoardDesign,
    protocol: &'a Protocol,
    check: Check,
    done: usize,
    total: usize,
    checked: (usize, usize),
    configured: Option<Settings>,
}

impl MoveRunner<'_> {
    fn target(&self, spec: &MoveSpec) -> i64 {
        let q = self.board.setup().rad_per_count;
        (spec.target / q).round() as i64
    }

    /// One protocol move with `settings` on the board: configured if they changed, then run
    /// ([`moves::run_move`]: placed or positioned, checked against the host's when a check is
    /// set); a supervisor fault is cleared for the next move. Returns the move's summary and
    /// its samples.
    fn run(
        &mut self,
        settings: &Settings,
        spec: &MoveSpec,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<(MoveResult<f64>, Vec<Sample>), TableError> {
        let setup = self.board.setup();
        let one = self
            .protocol
            .move_of(spec, setup.period, setup.rad_per_count);
        if self.configured.as_ref() != Some(settings) {
            self.board
                .command(Command::SetSettings(*settings), "configuring the board")
                .map_err(board_error)?;
            self.configured = Some(*settings);
        }
        let start = one.target as f64 * setup.rad_per_count - one.step;
        let done = moves::run_move(
            self.board,
            settings,
            &one,
            start,
            self.design.designed.params.inertia,
            self.check,
            &mut |_| {},
        )?;
        let result = done
            .outcome
            .summary
            .ok_or_else(|| TableError::Board("the board's move ended without a summary".into()))?;
        if let End::Fault(_) = done.outcome.end {
            // A supervisor fault ends one move of the protocol, not the run: clear it.
            self.board
                .command(Command::ClearFault, "clearing a move's fault")
                .map_err(board_error)?;
        }
        if done.checked {
            self.checked.0 += 1;
            self.checked.1 += 1;
        }
        self.done += 1;
        progress(self.done, self.total);
        Ok((result, done.samples))
    }
}
