//! What the claim tests share: one protocol move on a fresh simulated plant.

use twinworm::control::{
    Controller,
    run::MoveResult,
    sim::{self, Move, Options, Sim},
    telemetry::Discard,
};
use twinworm::plant::{Karnopp, Params, Plant, SplitMix64};

/// The paper's protocol move to `target` counts with plant seed `seed`: one index step, one
/// window.
pub fn protocol_move(target: i64, seed: u64) -> Move {
    Move {
        target,
        step: sim::PAPER_STEP,
        ticks: sim::PAPER_WINDOW_TICKS,
        seed,
    }
}

/// A plant at rest one index step before `target` counts, with this move's friction drawn.
pub fn plant_before(target: i64, seed: u64) -> Plant {
    protocol_move(target, seed)
        .fresh_plant::<Karnopp>(&Params::default())
        .expect("default parameters are valid")
}

/// Runs `controller` for one move window to `target` and returns the summary and the plant.
pub fn run_move<C: Controller<f64>>(
    mut controller: C,
    target: i64,
    seed: u64,
) -> (MoveResult<f64>, Plant) {
    let mut sim = Sim::new(plant_before(target, seed));
    let result = protocol_move(target, seed).drive(
        &mut sim,
        &mut controller,
        &mut Discard,
        Options::default(),
    );
    (result, sim.into_inner())
}

/// Uniform target counts within one revolution, reproducible from `seed` (the project's
/// SplitMix64, `twinworm_plant::SplitMix64`).
pub fn random_targets(n: usize, seed: u64) -> Vec<i64> {
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| (rng.next_u64() % 200_000) as i64).collect()
}
