//! Position classes of Table 1, picked from the static friction profile.
//!
//! The profile `T_s(θ)` of the control worm for a positive approach (worm A) is sampled on a
//! fine grid and differentiated by central differences. Each meshing period (one tooth of the
//! wheel) contributes one candidate per class: its steepest rise ("friction increases") and
//! its steepest fall ("friction decreases"). `K` of these candidates are drawn without
//! replacement by a seeded shuffle; "random" targets are uniform over the revolution.

use twinworm_plant::Params;

/// The three position classes of Table 1.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum PositionClass {
    /// Where `dT_s/dθ > 0`, steepest.
    FrictionIncrease,
    /// Where `dT_s/dθ < 0`, steepest.
    FrictionDecrease,
    /// Uniformly random.
    Random,
}

impl PositionClass {
    /// All three, in table order.
    pub const ALL: [Self; 3] = [Self::FrictionIncrease, Self::FrictionDecrease, Self::Random];

    /// Column title, as in the paper.
    pub fn title(self) -> &'static str {
        match self {
            Self::FrictionIncrease => "Friction increase",
            Self::FrictionDecrease => "Friction decrease",
            Self::Random => "Random position",
        }
    }
}

/// Grid points per meshing period.
const POINTS_PER_PERIOD: usize = 64;

/// A small seeded generator for the shuffle (SplitMix64).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        super::mix_seed(self.0, 0, 0, 0)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// `k` target angles (rad, in `[0, 2π)`) of `class`, drawn with `seed`.
pub fn select(params: &Params, class: PositionClass, k: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix(seed);
    let tau = core::f64::consts::TAU;
    if class == PositionClass::Random {
        return (0..k).map(|_| rng.unit() * tau).collect();
    }
    let mut candidates = extremal_slopes(params, class);
    // Fisher–Yates, then take the first k (all of them, cycling, if k is larger).
    for i in (1..candidates.len()).rev() {
        let j = (rng.next() % (i as u64 + 1)) as usize;
        candidates.swap(i, j);
    }
    (0..k).map(|i| candidates[i % candidates.len()]).collect()
}

/// The steepest rise (or fall) of `T_s` in each meshing period, rad.
pub fn extremal_slopes(params: &Params, class: PositionClass) -> Vec<f64> {
    let periods = params.teeth().max(1) as usize;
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
