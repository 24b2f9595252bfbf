//! One supervised move on a board: the table brought to the move's start, the move run with
//! the settings in force, and, on a simulated table this host knows, checked bit for bit
//! against the same move in this process.
//!
//! On a board whose hardware is the simulator a fresh table is placed at the start with the
//! move's seed (the start of a protocol move, exactly as the laboratory places one); on a real
//! table the board positions it there first (a [`Position`] job, then the move). Table 1 on a
//! board ([`super::run_table`]) and the Python `simulate` on a board run their moves here.

use super::{Board, Check, TableError};
use crate::rig::{HardwareRig, Rig};
use twinworm_control::{
    job::{End, Job, MoveJob, Outcome, Sample},
    primitive::Position,
    run::Runner,
    sim::{Move, Sim},
};
use twinworm_link::{
    settings::Settings,
    wire::{Command, SimCommand},
};
use twinworm_plant::{Karnopp, Plant, compliant};

/// A move the board ran.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardMove {
    /// How it ended: the move's summary and its trajectory hash.
    pub outcome: Outcome<f64>,
    /// Every period of the move, as the board streamed it.
    pub samples: Vec<Sample>,
    /// Whether it was checked against the same move in this process (a move that differs is
    /// an error, [`TableError::Mismatch`]).
    pub checked: bool,
}

/// A failure of the board or the link, as the table's error.
fn failed(e: impl core::fmt::Display) -> TableError {
    TableError::Board(e.to_string())
}

/// Brings the table to rest at `start` (rad) for a move: on a simulated board a fresh table
/// seeded with `seed`, its per-move friction variation drawn; on a real one a [`Position`]
/// job designed for `inertia` (kg·m²).
///
/// # Errors
/// The board refused or failed, or the positioning did not complete.
pub fn place(board: &mut Board, start: f64, seed: u64, inertia: f64) -> Result<(), TableError> {
    let setup = board.setup();
    if board.capabilities().simulated {
        return board
            .command(
                Command::Simulator(SimCommand::Place { seed, angle: start }),
                "placing the simulated table",
            )
            .map_err(failed);
    }
    let from = (start / setup.rad_per_count).round() as i64;
    let to = board
        .rig(false)
        .run(
            &Job::Position(Position::to(from, inertia, setup.period)),
            &mut |_| {},
        )
        .map_err(failed)?;
    if to.end == End::Completed {
        Ok(())
    } else {
        Err(TableError::Board(format!(
            "positioning before the move ended {:?}",
            to.end
        )))
    }
}

/// Runs the move `one` with the settings in force on the board (`settings`: the host
/// configured them), from rest at `start` (rad; placed or positioned with [`place`]),
/// handing every period to `sample` as it arrives; `check` compares it with the same move on
/// the same simulated table in this process.
///
/// # Errors
/// The board refused or failed, or the move differs from the host's.
pub fn run_move(
    board: &mut Board,
    settings: &Settings,
    one: &Move,
    start: f64,
    inertia: f64,
    check: Check,
    sample: &mut dyn FnMut(&Sample),
) -> Result<BoardMove, TableError> {
    place(board, start, one.seed, inertia)?;
    let job = Job::Move(MoveJob {
        target: one.target,
        ticks: one.ticks,
    });
    let mut samples = Vec::with_capacity(one.ticks as usize);
    let outcome = board
        .rig(false)
        .run(&job, &mut |s| {
            samples.push(*s);
            sample(s);
        })
        .map_err(failed)?;
    let checked = match host_hash(board, check, settings, &job, one.seed, start)? {
        None => false,
        Some(hash) if hash == outcome.hash => true,
        Some(hash) => {
            return Err(TableError::Mismatch(format!(
                "the board's move to {} (seed {:#x}) differs from the same move in this \
                 process: trajectory hash {:#018x} against {:#018x}",
                one.target, one.seed, outcome.hash, hash
            )));
        }
    };
    Ok(BoardMove {
        outcome,
        samples,
        checked,
    })
}

/// The trajectory hash of the same move on the same simulated table in this process, with
/// the board's float and settings; `None` without a table to check against.
fn host_hash(
    board: &Board,
    check: Check,
    settings: &Settings,
    job: &Job,
    seed: u64,
    start: f64,
) -> Result<Option<u64>, TableError> {
    let setup = board.setup();
    let controller = settings.controller.build().map_err(failed)?;
    let runner = Runner::new(settings.supervisor().map_err(failed)?);
    let outcome = match check {
        Check::None => return Ok(None),
        Check::Rigid(params) => {
            let mut plant = Plant::<Karnopp>::with_model_ref(&params, seed).map_err(failed)?;
            Move::place_at(&mut plant, start);
            let mut sim = Sim::new(plant);
            HardwareRig::with_controller(&mut sim, setup, None, runner, controller)
                .run(job, &mut |_| {})
        }
        Check::Compliant(params) => {
            let mut plant = compliant::Plant::new(params, seed).map_err(failed)?;
            Move::place_at(&mut plant, start);
            let mut sim = Sim::new(plant);
            HardwareRig::with_controller(&mut sim, setup, None, runner, controller)
                .run(job, &mut |_| {})
        }
    };
    Ok(Some(outcome.map_err(failed)?.hash))
}
