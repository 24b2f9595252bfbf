//! Planning: the moves of a table (position classes, targets, repeats and their seeds), the
//! PDF pole tuned at one friction-increase position, and every job of a table in order.

use super::{
    ControllerKind, Controllers, ExperimentError, Protocol, Stats, Table,
    classes::{self, PositionClass},
    run_move,
};
use rayon::prelude::*;
use twinworm_control::{run::MoveResult, telemetry::Discard};
use twinworm_plant::Params;

/// One planned move: where, and with which seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveSpec {
    /// Position class of the target.
    pub class: PositionClass,
    /// Index of the target within its class.
    pub target_index: usize,
    /// Repeat number.
    pub repeat: usize,
    /// Target angle, rad.
    pub target: f64,
    /// Seed of the plant for this move.
    pub seed: u64,
}

impl MoveSpec {
    /// One move on its own, outside a table (`twinworm simulate`, Python's `simulate`): to
    /// `target` (rad) with plant seed `seed`, filed as the first repeat of the first random
    /// target.
    pub fn single(target: f64, seed: u64) -> Self {
        Self {
            class: PositionClass::Random,
            target_index: 0,
            repeat: 0,
            target,
            seed,
        }
    }
}

/// A seed for each move that depends only on its coordinates: SplitMix64's mixer of the
/// run's seed and the coordinates, each scaled by an odd constant.
pub fn mix_seed(seed: u64, a: u64, b: u64, c: u64) -> u64 {
    twinworm_plant::mix64(
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ b.wrapping_mul(0xBF58_476D_1CE4_E5B9)
            ^ c.wrapping_mul(0x94D0_49BB_1331_11EB),
    )
}

/// The moves of the protocol, in table order: class, target, repeat.
pub fn plan(params: &Params, protocol: &Protocol) -> Result<Vec<MoveSpec>, ExperimentError> {
    protocol.validate()?;
    params.validate()?;
    let mut specs = Vec::new();
    for (ci, class) in PositionClass::ALL.into_iter().enumerate() {
        let targets = classes::select(
            params,
            class,
            protocol.targets_per_class,
            mix_seed(protocol.seed, 0xC1A55, ci as u64, 0),
        );
        for (ti, &target) in targets.iter().enumerate() {
            for repeat in 0..protocol.repeats {
                let seed = mix_seed(protocol.seed, ci as u64 + 1, ti as u64, repeat as u64);
                specs.push(MoveSpec {
                    class,
                    target_index: ti,
                    repeat,
                    target,
                    seed,
                });
            }
        }
    }
    Ok(specs)
}

/// Candidate PDF poles searched by [`tune_pdf`], rad/s.
pub const PDF_POLES: [f64; 11] = [
    20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0,
];

/// Tunes the PDF pole at the first friction-increase target, as the paper tuned PDF "for
/// that position": each candidate of [`PDF_POLES`] runs the `M` repeats there, and the pole with
/// the smallest `mean|e| + average deviation` wins (ties: the smaller pole).
pub fn tune_pdf(
    params: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
) -> Result<f64, ExperimentError> {
    tune_pdf_with_design(params, params, controllers, protocol)
}

/// [`tune_pdf`] with the tuning position picked from the design model `design` (e.g. an
/// identified one) while the moves run on the true `plant`.
pub fn tune_pdf_with_design(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
) -> Result<f64, ExperimentError> {
    let params = plant;
    let specs: Vec<MoveSpec> = plan(design, protocol)?
        .into_iter()
        .filter(|s| s.class == PositionClass::FrictionIncrease && s.target_index == 0)
        .collect();
    let scores: Vec<(f64, f64)> = PDF_POLES
        .par_iter()
        .map(|&pole| {
            let mut c = *controllers;
            c.pdf.pole = pole;
            let errors: Result<Vec<i64>, ExperimentError> = specs
                .iter()
                .map(|s| {
                    run_move(params, &c, ControllerKind::Pdf, protocol, s, &mut Discard)
                        .map(|r| r.final_error)
                })
                .collect();
            errors.map(|e| {
                let s = Stats::from_errors(&e);
                (pole, s.mean_abs + s.average_deviation)
            })
        })
        .collect::<Result<_, _>>()?;
    let best = scores
        .iter()
        .fold(scores[0], |best, &c| if c.1 < best.1 { c } else { best });
    Ok(best.0)
}

/// A Table 1 run ready to go: the controllers with the PDF pole tuned, and every move of
/// every controller in table order (controller, then class, target, repeat).
///
/// [`run_table_with_design`](super::run_table_with_design) runs the jobs in parallel and
/// forgets their samples; the laboratory's `log::log_table` runs the same jobs once each and writes them to a log too,
/// and both give the same [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub struct TablePlan {
    /// The configurations every move is run with (PDF pole tuned).
    pub controllers: Controllers,
    /// The moves, in table order.
    pub jobs: Vec<(ControllerKind, MoveSpec)>,
}

impl TablePlan {
    /// Validates `controllers` (already designed), tunes the PDF pole at the first
    /// friction-increase target of `design` on the true `plant`, and plans the moves from
    /// `design`.
    pub fn new(
        plant: &Params,
        design: &Params,
        controllers: &Controllers,
        protocol: &Protocol,
    ) -> Result<Self, ExperimentError> {
        controllers.validate()?;
        protocol.validate()?;
        protocol.ticks(plant.period)?;
        let mut controllers = *controllers;
        controllers.pdf.pole = tune_pdf_with_design(plant, design, &controllers, protocol)?;
        let specs = plan(design, protocol)?;
        let jobs = ControllerKind::ALL
            .into_iter()
            .flat_map(|k| specs.iter().map(move |s| (k, *s)))
            .collect();
        Ok(Self { controllers, jobs })
    }

    /// The table of `results`, one per job in order, for a plant of control period `period`.
    pub fn table(&self, results: &[MoveResult<f64>], protocol: &Protocol, period: f64) -> Table {
        Table::from_results(
            &self.jobs,
            results,
            protocol,
            self.controllers.pdf.pole,
            period,
        )
    }
}

/// Number of moves [`run_table`](super::run_table) runs after the PDF tuning (for a progress
/// bar).
pub fn move_count(protocol: &Protocol) -> u64 {
    let per_controller = PositionClass::ALL.len() * protocol.targets_per_class * protocol.repeats;
    (per_controller * ControllerKind::ALL.len()) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn move_seeds_depend_on_coordinates_only() {
        assert_eq!(mix_seed(1, 2, 3, 4), mix_seed(1, 2, 3, 4));
        assert_ne!(mix_seed(1, 2, 3, 4), mix_seed(1, 2, 4, 3));
    }
}
