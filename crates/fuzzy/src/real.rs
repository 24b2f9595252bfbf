//! The one float trait of twinworm, and NaN-aware compare-and-select helpers.
//!
//! [`FloatCore`] gives `abs`, `min`, `max`, `clamp` without `std`; the engine and the
//! controllers (`twinworm-control` re-exports this trait as `twinworm_control::Real`) also need a
//! square root (for `Kd = 2ζ·sqrt(J·Kp)`), `exp` and a few conversions. `sqrt` and `exp` go
//! through `libm`, so the host and a Cortex-M4F compute the same bits.
//!
//! The helpers are plain comparisons, never `f32::min`/`f32::max`: on a Cortex-M4F those become
//! calls to `fminf`/`fmaxf`, while a compare-and-select is two instructions. Each helper says
//! what it does with NaN, because the engine relies on it.

use core::fmt::Debug;
use num_traits::float::FloatCore;

/// A float the engine and the controllers run on: `f32` (firmware) or `f64` (host).
///
/// Implemented for `f32` and `f64`.
pub trait Real: FloatCore + Default + Debug + Send + Sync + 'static {
    /// Converts an `f64` constant, rounding to nearest (an `as` cast).
    fn of(x: f64) -> Self;
    /// Conversion from an encoder count difference, rounding to nearest (an `as` cast).
    fn of_counts(n: i64) -> Self;
    /// Widening conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Correctly rounded square root (`libm`); NaN for negative inputs.
    fn sqrt(self) -> Self;
    /// `e^self` (`libm`). The controllers use it only when a configuration is built, never per
    /// tick.
    fn exp(self) -> Self;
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
    /// `self` truncated towards zero, if that is within `i32` (`None` beyond it and for NaN):
    /// one conversion instruction on an FPU, inlined where `ToPrimitive::to_i32` is a call.
    #[inline(always)]
    fn truncated_i32(self) -> Option<i32> {
        self.to_i32()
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
    fn truncated_i32(self) -> Option<i32> {
        // The open interval of the values whose truncation fits (NaN compares false).
        (self > -2_147_483_904.0 && self < 2_147_483_648.0).then_some(self as i32)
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
    #[inline(always)]
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    fn exp(self) -> Self {
        libm::expf(self)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn truncated_i32(self) -> Option<i32> {
        // The open interval of the values whose truncation fits (NaN compares false).
        (self > -2_147_483_649.0 && self < 2_147_483_648.0).then_some(self as i32)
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
    #[inline(always)]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    fn exp(self) -> Self {
        libm::exp(self)
    }
}

/// The smaller of `a` and `b`; `a` when they are unordered (either is NaN).
#[inline(always)]
pub(crate) fn min<F: Real>(a: F, b: F) -> F {
    if b < a { b } else { a }
}

/// The larger of `a` and `b`; `a` when they are unordered (either is NaN).
#[inline(always)]
pub(crate) fn max<F: Real>(a: F, b: F) -> F {
    if b > a { b } else { a }
}

/// `x` clamped into `[0, 1]`; NaN gives `0`.
///
/// Where `minnum`/`maxnum` are single instructions (x86 SSE2, AArch64) this is
/// `min(max(x, 0), 1)` with them: written as two selects, LLVM merges the selects with constant
/// arms into a data-dependent branch tree on x86, which mispredicts on varying inputs. Elsewhere
/// (the Cortex-M4F, where `fmaxf` is a library call) it is two compare-and-selects, which
/// become conditionally executed moves.
#[inline(always)]
pub(crate) fn clamp01<F: Real>(x: F) -> F {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64"))]
    {
        clamp01_minmax(x)
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64")))]
    {
        clamp01_select(x)
    }
}

/// [`clamp01`] by `maxnum`/`minnum` (NaN-ignoring, so NaN gives `0`).
#[inline(always)]
#[cfg_attr(
    not(any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64")),
    allow(dead_code)
)]
fn clamp01_minmax<F: Real>(x: F) -> F {
    FloatCore::min(FloatCore::max(x, F::zero()), F::one())
}

/// [`clamp01`] by compare and select.
#[inline(always)]
#[cfg_attr(
    any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64"),
    allow(dead_code)
)]
fn clamp01_select<F: Real>(x: F) -> F {
    let x = if x > F::zero() { x } else { F::zero() };
    if x < F::one() { x } else { F::one() }
}

/// `x` clamped into `[lo, hi]` (`lo <= hi`); NaN stays NaN. Two independent selects.
#[inline(always)]
pub(crate) fn clamp<F: Real>(x: F, lo: F, hi: F) -> F {
    let x = if x < lo { lo } else { x };
    if x > hi { hi } else { x }
}

/// `1 / x` for `x > 0`, capped at the largest finite value so that `0 · (1/x)` stays `0`;
/// `0` for `x <= 0` (a degenerate edge: the callers never take that branch).
#[inline]
pub(crate) fn recip_or_zero<F: Real>(x: F) -> F {
    if x > F::zero() {
        min(x.recip(), F::max_value())
    } else if x < F::zero() {
        max(x.recip(), F::min_value())
    } else {
        F::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_and_max_select_without_nan_propagation_from_b() {
        assert_eq!(min(1.0, 2.0), 1.0);
        assert_eq!(max(1.0, 2.0), 2.0);
        assert_eq!(min(1.0, f64::NAN), 1.0);
        assert_eq!(max(1.0, f64::NAN), 1.0);
        assert!(min(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn clamp01_maps_nan_to_zero() {
        for f in [clamp01::<f64>, clamp01_minmax::<f64>, clamp01_select::<f64>] {
            assert_eq!(f(f64::NAN), 0.0);
            assert_eq!(f(-0.5), 0.0);
            assert_eq!(f(1.5), 1.0);
            assert_eq!(f(0.25), 0.25);
            assert_eq!(f(f64::INFINITY), 1.0);
            assert_eq!(f(f64::NEG_INFINITY), 0.0);
        }
        for f in [clamp01::<f32>, clamp01_minmax::<f32>, clamp01_select::<f32>] {
            assert_eq!(f(f32::NAN), 0.0);
            assert_eq!(f(0.75), 0.75);
        }
    }

    #[test]
    fn clamp_keeps_nan() {
        assert!(clamp(f64::NAN, 0.0, 1.0).is_nan());
        assert_eq!(clamp(f64::NEG_INFINITY, 0.0, 1.0), 0.0);
        assert_eq!(clamp(2.0, 0.0, 1.0), 1.0);
    }

    #[test]
    fn recip_or_zero_never_overflows() {
        assert_eq!(recip_or_zero(0.0f64), 0.0);
        assert_eq!(recip_or_zero(4.0f64), 0.25);
        assert_eq!(recip_or_zero(-4.0f64), -0.25);
        assert_eq!(recip_or_zero(f64::from_bits(1)), f64::MAX);
        assert_eq!(recip_or_zero(-f64::from_bits(1)), f64::MIN);
    }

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
        assert!(f64::NAN.at_most(1.0).is_nan());
        assert!(f64::NAN.at_least(0.0).is_nan());
        assert_eq!(f64::NAN.sign_or_zero(), 0.0);
        assert_eq!((-2.0f32).sign_or_zero(), -1.0);
    }

    #[test]
    fn sqrt_is_correctly_rounded_in_both_precisions() {
        assert_eq!(Real::sqrt(2.0f64), core::f64::consts::SQRT_2);
        assert_eq!(Real::sqrt(2.0f32), core::f32::consts::SQRT_2);
        assert!(Real::sqrt(-1.0f64).is_nan());
    }

    #[test]
    fn conversions() {
        assert_eq!(<f32 as Real>::of_counts(-3), -3.0);
        assert_eq!(<f64 as Real>::of_counts(1 << 60), 2f64.powi(60));
        assert_eq!(Real::to_f64(0.1f32), f64::from(0.1f32));
        assert_eq!(Real::exp(0.0f64), 1.0);
    }

    #[test]
    fn of_rounds_to_nearest() {
        assert_eq!(<f32 as Real>::of(0.1), 0.1f32);
        assert_eq!(<f64 as Real>::of(0.1), 0.1f64);
    }
}
