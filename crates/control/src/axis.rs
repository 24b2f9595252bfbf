//! What every controller needs to know about the axis it drives, and the velocity estimate.

use crate::Real;

/// Timing, encoder resolution and actuator range of the axis (SI at the worm wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Axis<F> {
    /// Control period, s. Default 1 ms.
    pub period: F,
    /// Encoder resolution, rad per count. Default `2π / 200 000` (6.48″).
    pub rad_per_count: F,
    /// Largest torque the controller commands, N·m at the wheel (symmetric). Default 180.
    pub torque_limit: F,
    /// Time constant of the first-order velocity filter, s; `0` = plain backward difference.
    pub velocity_filter_tau: F,
}

impl<F: Real> Default for Axis<F> {
    fn default() -> Self {
        Self {
            period: F::of(1e-3),
            rad_per_count: F::of(core::f64::consts::TAU / 200_000.0),
            torque_limit: F::of(180.0),
            velocity_filter_tau: F::zero(),
        }
    }
}

/// A configuration parameter that is out of its domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConfigError {
    /// Name of the offending field, as written in the config struct.
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: Problem,
}

/// The ways a parameter can be wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Problem {
    /// NaN or infinite.
    NotFinite,
    /// Must be > 0.
    NotPositive,
    /// Must be ≥ 0.
    Negative,
    /// Must be ≥ 1 (damping ratio, gain bounds).
    BelowOne,
    /// The discrete closed loop would be unstable at this value.
    Unstable,
    /// Outside the range its documentation gives (e.g. a filter frequency above Nyquist).
    OutOfRange,
}

impl Problem {
    /// What is wrong, as the end of a sentence naming the field ("must be finite").
    pub const fn describe(self) -> &'static str {
        match self {
            Self::NotFinite => "must be finite",
            Self::NotPositive => "must be > 0",
            Self::Negative => "must be >= 0",
            Self::BelowOne => "must be >= 1",
            Self::Unstable => "makes the discrete closed loop unstable",
            Self::OutOfRange => "is outside its documented range",
        }
    }
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "invalid controller parameter `{}`: {}",
            self.field,
            self.problem.describe()
        )
    }
}

impl core::error::Error for ConfigError {}

/// Checks that `x` is finite and > 0.
pub(crate) fn positive<F: Real>(field: &'static str, x: F) -> Result<F, ConfigError> {
    if !x.is_finite() {
        Err(ConfigError {
            field,
            problem: Problem::NotFinite,
        })
    } else if x <= F::zero() {
        Err(ConfigError {
            field,
            problem: Problem::NotPositive,
        })
    } else {
        Ok(x)
    }
}

/// Checks that `x` is finite and ≥ 0.
pub(crate) fn non_negative<F: Real>(field: &'static str, x: F) -> Result<F, ConfigError> {
    if !x.is_finite() {
        Err(ConfigError {
            field,
            problem: Problem::NotFinite,
        })
    } else if x < F::zero() {
        Err(ConfigError {
            field,
            problem: Problem::Negative,
        })
    } else {
        Ok(x)
    }
}

/// Checks that `x` is finite and ≥ 1.
pub(crate) fn at_least_one<F: Real>(field: &'static str, x: F) -> Result<F, ConfigError> {
    if !x.is_finite() {
        Err(ConfigError {
            field,
            problem: Problem::NotFinite,
        })
    } else if x < F::one() {
        Err(ConfigError {
            field,
            problem: Problem::BelowOne,
        })
    } else {
        Ok(x)
    }
}

impl<F: Real> Axis<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Axis<G> {
        Axis {
            period: G::of(self.period.to_f64()),
            rad_per_count: G::of(self.rad_per_count.to_f64()),
            torque_limit: G::of(self.torque_limit.to_f64()),
            velocity_filter_tau: G::of(self.velocity_filter_tau.to_f64()),
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("period", self.period)?;
        positive("rad_per_count", self.rad_per_count)?;
        positive("torque_limit", self.torque_limit)?;
        non_negative("velocity_filter_tau", self.velocity_filter_tau)?;
        Ok(())
    }
}

/// Position error and velocity estimate from encoder counts.
///
/// The error is formed in integer counts first, `e = (target − counts)·q` with `q` rad/count,
/// so it is exact in `f32` even after many turns. The velocity is the backward difference
/// `ω̂_raw = (n_k − n_{k−1})·q/T`, optionally smoothed by a first-order filter
/// `ω̂_k = ω̂_{k−1} + β(ω̂_raw − ω̂_{k−1})`, `β = 1 − e^{−T/τ}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Estimator<F> {
    rad_per_count: F,
    counts_to_velocity: F,
    beta: F,
    previous: Option<i64>,
    velocity: F,
}

impl<F: Real> Estimator<F> {
    pub(crate) fn new(axis: &Axis<F>) -> Self {
        let beta = if axis.velocity_filter_tau > F::zero() {
            F::one() - (-(axis.period / axis.velocity_filter_tau)).exp()
        } else {
            F::one()
        };
        Self {
            rad_per_count: axis.rad_per_count,
            counts_to_velocity: axis.rad_per_count / axis.period,
            beta,
            previous: None,
            velocity: F::zero(),
        }
    }

    /// Error (rad) to `target` and velocity estimate (rad/s) at reading `counts`.
    #[inline]
    pub(crate) fn update(&mut self, target: i64, counts: i64) -> (F, F) {
        let error = F::of_counts(target.saturating_sub(counts)) * self.rad_per_count;
        let raw = match self.previous {
            Some(previous) => {
                F::of_counts(counts.saturating_sub(previous)) * self.counts_to_velocity
            }
            None => F::zero(),
        };
        self.previous = Some(counts);
        self.velocity = self.velocity + self.beta * (raw - self.velocity);
        (error, self.velocity)
    }

    pub(crate) fn rad_per_count(&self) -> F {
        self.rad_per_count
    }
}

/// Which limit, if any, clipped the torque command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum Saturation {
    /// The command is inside the range.
    #[default]
    None,
    /// Clipped to `+torque_limit`.
    Upper,
    /// Clipped to `−torque_limit`.
    Lower,
}

/// Clips `u` into `±limit`, saying which side clipped. NaN passes through unclipped, so the
/// supervisor sees it.
#[inline]
pub(crate) fn saturate<F: Real>(u: F, limit: F) -> (F, Saturation) {
    if u > limit {
        (limit, Saturation::Upper)
    } else if u < -limit {
        (-limit, Saturation::Lower)
    } else {
        (u, Saturation::None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_exact_in_f32_far_from_zero() {
        let axis = Axis::<f32>::default();
        let mut est = Estimator::new(&axis);
        let (e, _) = est.update(1_000_000_003, 1_000_000_000);
        assert_eq!(e, 3.0 * axis.rad_per_count);
    }

    #[test]
    fn backward_difference_velocity() {
        let axis = Axis::<f64>::default();
        let mut est = Estimator::new(&axis);
        assert_eq!(est.update(0, 10).1, 0.0);
        let (_, v) = est.update(0, 20);
        assert!((v - 10.0 * axis.rad_per_count / 1e-3).abs() < 1e-12);
    }

    #[test]
    fn filtered_velocity_converges_to_the_raw_one() {
        let axis = Axis {
            velocity_filter_tau: 2e-3,
            ..Axis::<f64>::default()
        };
        let mut est = Estimator::new(&axis);
        let mut v = 0.0;
        for k in 0..200 {
            v = est.update(0, 5 * k).1;
        }
        let raw = 5.0 * axis.rad_per_count / 1e-3;
        assert!((v - raw).abs() < 1e-9 * raw);
    }

    #[test]
    fn extreme_counts_do_not_overflow() {
        let mut est = Estimator::<f64>::new(&Axis::default());
        let (e, _) = est.update(i64::MAX, i64::MIN);
        assert!(e.is_finite() && e > 0.0);
        let (_, v) = est.update(0, i64::MAX);
        assert!(v.is_finite());
    }

    #[test]
    fn validation_names_the_field() {
        let axis = Axis {
            period: f64::NAN,
            ..Axis::default()
        };
        assert_eq!(
            axis.validate(),
            Err(ConfigError {
                field: "period",
                problem: Problem::NotFinite
            })
        );
        let axis = Axis {
            torque_limit: 0.0,
            ..Axis::<f32>::default()
        };
        assert_eq!(axis.validate().unwrap_err().field, "torque_limit");
    }

    #[test]
    fn saturation_reports_the_side() {
        assert_eq!(saturate(200.0, 180.0), (180.0, Saturation::Upper));
        assert_eq!(saturate(-200.0, 180.0), (-180.0, Saturation::Lower));
        assert_eq!(saturate(1.0, 180.0), (1.0, Saturation::None));
        assert!(saturate(f64::NAN, 180.0).0.is_nan());
    }
}
