//! Logging the moves of a Table 1 run.

use crate::experiment::{self, ExperimentError, Protocol, TablePlan};
use rayon::prelude::*;
use std::io::{Seek, Write};
use twinworm_control::{
    run::MoveResult,
    telemetry::{Sample, Sink},
};
use twinworm_mcap::{McapSink, TelemetryError};
use twinworm_plant::Params;

/// Moves simulated in parallel before their samples are written in order (the next batch is
/// simulated while one is written).
const BATCH: usize = 64;

/// Why a Table 1 log failed.
#[derive(Debug)]
pub enum TableLogError {
    /// The experiment could not run.
    Experiment(ExperimentError),
    /// The log could not be written.
    Telemetry(TelemetryError),
}

impl core::fmt::Display for TableLogError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Experiment(e) => write!(f, "{e}"),
            Self::Telemetry(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for TableLogError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Experiment(e) => Some(e),
            Self::Telemetry(e) => Some(e),
        }
    }
}

/// Runs every move of a planned Table 1 once and records it into `sink`, in table order
/// (controller, then class, target, repeat), returning the results in that order: feed them
/// to [`TablePlan::table`] for the same table as
/// [`experiment::run_table_with_design`](crate::experiment::run_table_with_design).
///
/// Moves are simulated in parallel batches and written in order; `progress` is called once
/// per written move.
///
/// # Errors
/// The first experiment or write error (the log then ends at the last complete move).
pub fn log_table<W: Write + Seek>(
    sink: &mut McapSink<W>,
    plant: &Params,
    plan: &TablePlan,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<MoveResult<f64>>, TableLogError> {
    log_table_until(sink, plant, plan, protocol, progress, &|| false)
}

/// [`log_table`], stopping before the next batch of moves once `stop()` is true (a signal
/// asked the run to end): the moves already run are written and returned, fewer than
/// `plan.jobs`, and the caller finishes the sink so the log is complete.
///
/// # Errors
/// As [`log_table`].
pub fn log_table_until<W: Write + Seek>(
    sink: &mut McapSink<W>,
    plant: &Params,
    plan: &TablePlan,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
    stop: &dyn Fn() -> bool,
) -> Result<Vec<MoveResult<f64>>, TableLogError> {
    type Job = (experiment::ControllerKind, experiment::MoveSpec);
    type Batch = Vec<(Vec<Sample<f64>>, MoveResult<f64>)>;
    let simulate = |batch: &[Job]| -> Result<Batch, TableLogError> {
        batch
            .par_iter()
            .map(|(kind, spec)| {
                let mut samples = Vec::new();
                experiment::run_move(
                    plant,
                    &plan.controllers,
                    *kind,
                    protocol,
                    spec,
                    &mut samples,
                )
                .map(|r| (samples, r))
            })
            .collect::<Result<_, _>>()
            .map_err(TableLogError::Experiment)
    };
    let mut results = Vec::with_capacity(plan.jobs.len());
    let mut batches = plan.jobs.chunks(BATCH);
    let mut current = batches.next().map(|b| (b, simulate(b)));
    while let Some((batch, moves)) = current.take() {
        if stop() {
            break;
        }
        let moves = moves?;
        // The next batch is simulated while this one is written: writing (zstd above all)
        // takes longer than simulating, and would otherwise leave the other cores idle.
        let next = batches.next();
        let (written, simulated) = std::thread::scope(|scope| {
            let handle = next.map(|b| scope.spawn(move || simulate(b)));
            let mut written = Ok(());
            for ((kind, spec), (samples, result)) in batch.iter().zip(moves) {
                sink.begin_move(&super::move_label(*kind, spec, &protocol.plant));
                written = samples
                    .iter()
                    .try_for_each(|s| sink.record(s))
                    .and_then(|()| sink.end_move(&result));
                if written.is_err() {
                    break;
                }
                results.push(result);
                progress();
            }
            let simulated =
                handle.map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
            (written, simulated)
        });
        written.map_err(TableLogError::Telemetry)?;
        current = next.zip(simulated);
    }
    Ok(results)
}
