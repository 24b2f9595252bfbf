//! What the claim tests share: one move on a fresh simulated plant.

use twinworm::control::{
    Controller,
    run::{MoveResult, Runner},
    sim::Sim,
    telemetry::Discard,
};
use twinworm::plant::{Params, Plant, SplitMix64};

/// Index step before every target: 1°, rad.
pub const STEP: f64 = core::f64::consts::PI / 180.0;
/// Ticks in the 1.5 s move window at 1 ms.
pub const WINDOW_TICKS: u32 = 1500;

/// A plant at rest one index step before `target` counts, with this move's friction drawn.
pub fn plant_before(target: i64, seed: u64) -> Plant {
    let mut plant = Plant::new(Params::default(), seed).expect("default parameters are valid");
    let q = plant.rad_per_count();
    plant.reset_to(target as f64 * q - STEP);
    plant.begin_move();
    plant
}

/// Runs `controller` for one move window to `target` and returns the summary and the plant.
pub fn run_move<C: Controller<f64>>(
    mut controller: C,
    target: i64,
    seed: u64,
) -> (MoveResult<f64>, Plant) {
    let mut sim = Sim::new(plant_before(target, seed));
    let result = Runner::default()
        .run_move(
            &mut sim,
            &mut controller,
            target,
            WINDOW_TICKS,
            &mut Discard,
        )
        .unwrap_or_else(|failure| match failure.error {});
    (result, sim.into_inner())
}

/// Uniform target counts within one revolution, reproducible from `seed` (the project's
/// SplitMix64, `twinworm_plant::SplitMix64`).
pub fn random_targets(n: usize, seed: u64) -> Vec<i64> {
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| (rng.next_u64() % 200_000) as i64).collect()
}
