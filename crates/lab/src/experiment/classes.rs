//! Position classes of Table 1, picked from the static friction profile.
//!
//! The profile `T_s(θ)` of the control worm for a positive approach (worm A) is sampled on a
//! fine grid and differentiated by central differences. Each meshing period (one tooth of the
//! wheel) contributes one candidate per class: its steepest rise ("friction increases") and
//! its steepest fall ("friction decreases"). `K` of these candidates are drawn without
//! replacement by a seeded shuffle; "random" targets are uniform over the revolution.

use twinworm_plant::{Params, SplitMix64};

pub use twinworm_control::sim::PositionClass;

/// Grid points per meshing period.
const POINTS_PER_PERIOD: usize = 64;

/// `k` target angles (rad, in `[0, 2π)`) of `class`, drawn with `seed`.
pub fn select(params: &Params, class: PositionClass, k: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    let tau = core::f64::consts::TAU;
    if class == PositionClass::Random {
        return (0..k).map(|_| rng.unit() * tau).collect();
    }
    let mut candidates = extremal_slopes(params, class);
    // Fisher–Yates, then take the first k (all of them, cycling, if k is larger).
    for i in (1..candidates.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        candidates.swap(i, j);
    }
    (0..k).map(|i| candidates[i % candidates.len()]).collect()
}

/// The steepest rise (or fall) of `T_s` in each meshing period, rad.
pub fn extremal_slopes(params: &Params, class: PositionClass) -> Vec<f64> {
    let periods = params.teeth.max(1) as usize;
    let n = periods * POINTS_PER_PERIOD;
    let h = core::f64::consts::TAU / n as f64;
    let slope = |i: usize| {
        let theta = i as f64 * h;
        (params.nominal_static_friction(theta + h) - params.nominal_static_friction(theta - h))
            / (2.0 * h)
    };
    let sign = if class == PositionClass::FrictionDecrease {
        -1.0
    } else {
        1.0
    };
    (0..periods)
        .map(|p| {
            let best = (p * POINTS_PER_PERIOD..(p + 1) * POINTS_PER_PERIOD)
                .max_by(|&a, &b| (sign * slope(a)).total_cmp(&(sign * slope(b))))
                .unwrap_or(p * POINTS_PER_PERIOD);
            best as f64 * h
        })
        .collect()
}
