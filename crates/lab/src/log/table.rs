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

/// Moves simulated in parallel before their samples are written in order.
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
    let mut results = Vec::with_capacity(plan.jobs.len());
    for batch in plan.jobs.chunks(BATCH) {
        if stop() {
            break;
        }
        let moves: Vec<(Vec<Sample<f64>>, MoveResult<f64>)> = batch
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
            .map_err(TableLogError::Experiment)?;
        for ((kind, spec), (samples, result)) in batch.iter().zip(moves) {
            sink.begin_move(&super::move_label(*kind, spec, &protocol.plant));
            for s in &samples {
                sink.record(s).map_err(TableLogError::Telemetry)?;
            }
            sink.end_move(&result).map_err(TableLogError::Telemetry)?;
            results.push(result);
            progress();
        }
    }
    Ok(results)
}
