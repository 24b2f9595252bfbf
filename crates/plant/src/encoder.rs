//! The incremental encoder on the worm wheel: see [`Encoder`].

use crate::rng::Rng;
use core::f64::consts::TAU;

/// Counts per wheel revolution of the default encoder (50,000 lines × 4).
pub const COUNTS_PER_REV: u32 = 200_000;

/// Wheel angle of one count of the default encoder, rad (6.48″ ≈ 3.1416e-5 rad).
pub const RAD_PER_COUNT: f64 = TAU / COUNTS_PER_REV as f64;

/// An encoder of `counts_per_rev` counts per wheel revolution.
///
/// The incremental encoder on the worm wheel: multi-turn `i64` counts.
///
/// A count is `c(θ) = ⌊θ/q⌋` with `q = 2π/counts_per_rev`, so negative angles floor towards
/// −∞ (`θ = −q/2` reads −1, not 0). The floor is made exact with respect to
/// [`Encoder::theta_of`]: `c` is the largest integer with `theta_of(c) ≤ θ`, so
/// `counts(theta_of(c)) == c` for every count (no off-by-one from rounding `θ·(1/q)`).
/// With read noise `σ > 0` the reading is `⌊θ/q + σ·N(0,1)⌋`.
///
/// ```
/// use twinworm_plant::{Encoder, RAD_PER_COUNT};
/// let enc = Encoder::new(200_000, 0.0);
/// assert_eq!(enc.counts(0.0), 0);
/// assert_eq!(enc.counts(-0.5 * RAD_PER_COUNT), -1);
/// assert_eq!(enc.counts(enc.theta_of(-7)), -7);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    counts_per_rev: u32,
    rad_per_count: f64,
    counts_per_rad: f64,
    noise: f64,
}

impl Encoder {
    /// An encoder with `counts_per_rev` (> 0, else treated as 1) and read noise `noise`
    /// (counts, 1σ; non-finite or negative values mean no noise).
    pub fn new(counts_per_rev: u32, noise: f64) -> Self {
        let n = counts_per_rev.max(1);
        let noise = if noise.is_finite() && noise > 0.0 {
            noise
        } else {
            0.0
        };
        Self {
            counts_per_rev: n,
            rad_per_count: TAU / f64::from(n),
            counts_per_rad: f64::from(n) / TAU,
            noise,
        }
    }

    /// Counts per revolution.
    pub const fn counts_per_rev(&self) -> u32 {
        self.counts_per_rev
    }

    /// Wheel angle of one count, rad.
    pub const fn rad_per_count(&self) -> f64 {
        self.rad_per_count
    }

    /// Read noise, counts (1σ).
    pub const fn noise(&self) -> f64 {
        self.noise
    }

    /// The noiseless count at `theta` (rad): the largest `c` with `theta_of(c) ≤ theta`.
    /// A NaN angle reads 0; angles beyond ±2⁶³ counts saturate.
    pub fn counts(&self, theta: f64) -> i64 {
        let q = self.rad_per_count;
        let mut c = floor(theta * self.counts_per_rad);
        // `theta·(1/q)` may round across an integer; settle on the exact side of `c·q`.
        if c * q > theta {
            c -= 1.0;
        } else if (c + 1.0) * q <= theta {
            c += 1.0;
        }
        c as i64
    }

    /// The angle of count `counts`, `counts·q`, rad.
    pub fn theta_of(&self, counts: i64) -> f64 {
        counts as f64 * self.rad_per_count
    }

    /// A reading at `theta`: [`Encoder::counts`] without noise, else `⌊θ/q + σ·N(0,1)⌋` with
    /// the Gaussian drawn from `rng`.
    pub fn read(&self, theta: f64, rng: &mut Rng) -> i64 {
        if self.noise > 0.0 {
            floor(theta * self.counts_per_rad + self.noise * rng.gaussian()) as i64
        } else {
            self.counts(theta)
        }
    }
}

/// `⌊x⌋` for `|x| < 2⁶³` by truncation (no library call; NaN gives 0, larger values saturate).
#[inline]
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use proptest::prelude::{prop_assert, prop_assert_eq, proptest};

    #[test]
    fn constants_match_the_paper() {
        // 1 count = 360·3600/200000 arc seconds = 6.48″.
        assert!((RAD_PER_COUNT * 180.0 / core::f64::consts::PI * 3600.0 - 6.48).abs() < 1e-12);
        assert!((RAD_PER_COUNT - 3.1416e-5).abs() < 1e-9);
    }

    #[test]
    fn negative_angles_floor_towards_minus_infinity() {
        let e = Encoder::new(COUNTS_PER_REV, 0.0);
        let q = RAD_PER_COUNT;
        assert_eq!(e.counts(-1e-15), -1);
        assert_eq!(e.counts(-0.5 * q), -1);
        assert_eq!(e.counts(-q), -1);
        assert_eq!(e.counts(-1.5 * q), -2);
        assert_eq!(e.counts(0.5 * q), 0);
        assert_eq!(e.counts(-TAU + 0.5 * q), -200_000);
        assert_eq!(e.counts(e.theta_of(-200_000)), -200_000);
    }

    #[test]
    fn multi_turn_counts_keep_growing() {
        let e = Encoder::new(COUNTS_PER_REV, 0.0);
        assert_eq!(e.counts(1000.0 * TAU + 0.5 * RAD_PER_COUNT), 200_000_000);
        assert_eq!(e.counts(-1000.0 * TAU - 0.5 * RAD_PER_COUNT), -200_000_001);
    }

    #[test]
    fn floor_agrees_with_libm() {
        for x in [
            -2.5, -2.0, -1e-300, -0.0, 0.0, 0.3, 7.0, 7.9999, -123456.5, 4.5e15,
        ] {
            assert_eq!(floor(x), libm::floor(x), "{x}");
        }
    }

    #[test]
    fn nan_reads_zero() {
        assert_eq!(Encoder::new(COUNTS_PER_REV, 0.0).counts(f64::NAN), 0);
    }

    #[test]
    fn noise_has_the_requested_spread() {
        let e = Encoder::new(COUNTS_PER_REV, 2.0);
        let mut rng = Rng::new(3);
        let theta = e.theta_of(1000) + 0.5 * RAD_PER_COUNT;
        let n = 20_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            // E⌊y⌋ = E y − 1/2 for a smooth y: the reading is unbiased at θ = 1000.5 counts.
            let d = (e.read(theta, &mut rng) - 1000) as f64;
            sum += d;
            sq += d * d;
        }
        let mean = sum / f64::from(n);
        // Var of a floored N(x, 4) is ≈ 4 + 1/12.
        let var = sq / f64::from(n) - mean * mean;
        assert!(mean.abs() < 0.06, "{mean} {var}");
        assert!((var - (4.0 + 1.0 / 12.0)).abs() < 0.25, "{var}");
    }

    proptest! {
        #[test]
        fn count_brackets_the_angle(theta in -1e4f64..1e4) {
            let e = Encoder::new(COUNTS_PER_REV, 0.0);
            let c = e.counts(theta);
            prop_assert!(e.theta_of(c) <= theta);
            prop_assert!(e.theta_of(c + 1) > theta);
        }

        #[test]
        fn theta_of_round_trips(c in -1_000_000_000i64..1_000_000_000) {
            let e = Encoder::new(COUNTS_PER_REV, 0.0);
            prop_assert_eq!(e.counts(e.theta_of(c)), c);
        }
    }
}
