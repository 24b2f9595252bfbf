//! The one float trait the controllers are generic over.
//!
//! [`FloatCore`] gives `abs`, `min`, `max`, `clamp` without `std`; the controllers also need a
//! square root (for `Kd = 2ζ·sqrt(J·Kp)`) and a few conversions. `sqrt` goes through `libm`, which
//! is correctly rounded, so the host and a Cortex-M4F compute the same bits.

use num_traits::float::FloatCore;

/// A float the controllers can run on: `f32` (firmware) or `f64` (host).
pub trait Real: FloatCore + Default + core::fmt::Debug + Send + Sync + 'static {
    /// Correctly rounded square root (`libm`); NaN for negative inputs.
    fn sqrt(self) -> Self;
    /// `e^self` (`libm`). Used only when a configuration is built, never per tick.
    fn exp(self) -> Self;
    /// Conversion from `f64`, rounding to nearest.
    fn of(x: f64) -> Self;
    /// Conversion from an encoder count difference, rounding to nearest.
    fn of_counts(n: i64) -> Self;
    /// Widening conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// `self` if it is not greater than `hi`, else `hi`, with a plain compare: unlike
    /// `f32::min` this never becomes a call to `fminf` on the Cortex-M4F. NaN stays NaN.
    #[inline(always)]
    fn at_most(self, hi: Self) -> Self {
        if self > hi { hi } else { self }
    }
    /// `self` if it is not less than `lo`, else `lo` (see [`Real::at_most`]). NaN stays NaN.
    #[inline(always)]
    fn at_least(self, lo: Self) -> Self {
        if self < lo { lo } else { self }
    }
    /// `self` clamped into `[lo, hi]` by compare and select; NaN stays NaN.
    #[inline(always)]
    fn within(self, lo: Self, hi: Self) -> Self {
        self.at_least(lo).at_most(hi)
    }
    /// `+1`, `-1` or `0` (for `0` and NaN): the sign used to orient velocities.
    #[inline(always)]
    fn sign_or_zero(self) -> Self {
        if self > Self::zero() {
            Self::one()
        } else if self < Self::zero() {
            -Self::one()
        } else {
            Self::zero()
        }
    }
}

impl Real for f32 {
    #[inline(always)]
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    fn exp(self) -> Self {
        libm::expf(self)
    }
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn of_counts(n: i64) -> Self {
        n as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    fn exp(self) -> Self {
        libm::exp(self)
    }
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn of_counts(n: i64) -> Self {
        n as f64
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    #[test]
    fn clamp_helpers_match_min_max_for_numbers() {
        for &(x, lo, hi) in &[(0.5f64, 0.0, 1.0), (-3.0, -1.0, 1.0), (7.0, -1.0, 1.0)] {
            assert_eq!(x.within(lo, hi), x.clamp(lo, hi));
            assert_eq!(x.at_most(hi), x.min(hi));
            assert_eq!(x.at_least(lo), x.max(lo));
        }
    }

    #[test]
    fn nan_propagates_through_clamp_helpers() {
        assert!(f32::NAN.within(0.0, 1.0).is_nan());
        assert_eq!(f64::NAN.sign_or_zero(), 0.0);
    }

    #[test]
    fn sqrt_is_correctly_rounded_in_both_precisions() {
        assert_eq!(Real::sqrt(2.0f64), core::f64::consts::SQRT_2);
        assert_eq!(Real::sqrt(2.0f32), core::f32::consts::SQRT_2);
    }
}
