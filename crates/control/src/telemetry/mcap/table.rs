//! Logging the moves of a Table 1 run.

use super::{McapSink, MoveLabel, TelemetryError};
use crate::{
    experiment::{self, ControllerKind, Controllers, ExperimentError, MoveSpec, Protocol},
    run::MoveResult,
    telemetry::{Sample, Sink},
};
use rayon::prelude::*;
use std::io::{Seek, Write};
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

impl std::error::Error for TableLogError {}

/// Runs every move of the Table 1 protocol and records it into `sink`, in table order
/// (controller, then class, target, repeat): the moves of
/// [`experiment::run_table_with_design`] bit for bit when `controllers` are the ones it used
/// (with the design inertia and the tuned PDF pole, see [`crate::experiment::Table::pdf_pole`]).
///
/// Moves are simulated in parallel batches and written in order; `progress` is called once
/// per written move.
///
/// # Errors
/// The first experiment or write error (the log then ends at the last complete move).
pub fn log_table<W: Write + Seek>(
    sink: &mut McapSink<W>,
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<MoveResult<f64>>, TableLogError> {
    let specs = experiment::plan(design, protocol).map_err(TableLogError::Experiment)?;
    let jobs: Vec<(ControllerKind, MoveSpec)> = ControllerKind::ALL
        .into_iter()
        .flat_map(|k| specs.iter().map(move |s| (k, *s)))
        .collect();
    let mut results = Vec::with_capacity(jobs.len());
    for batch in jobs.chunks(BATCH) {
        let moves: Vec<(Vec<Sample<f64>>, MoveResult<f64>)> = batch
            .par_iter()
            .map(|(kind, spec)| {
                let mut samples = Vec::new();
                experiment::run_move(plant, controllers, *kind, protocol, spec, &mut samples)
                    .map(|r| (samples, r))
            })
            .collect::<Result<_, _>>()
            .map_err(TableLogError::Experiment)?;
        for ((kind, spec), (samples, result)) in batch.iter().zip(moves) {
            sink.begin_move(&MoveLabel::of_spec(*kind, spec));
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
