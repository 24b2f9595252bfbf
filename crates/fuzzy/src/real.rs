//! The float bound of the crate and NaN-aware compare-and-select helpers.
//!
//! The helpers are plain comparisons, never `f32::min`/`f32::max`: on a Cortex-M4F those become
//! calls to `fminf`/`fmaxf` (EMBEDDED.md), while a compare-and-select is two instructions. Each
//! helper says what it does with NaN, because the engine relies on it.

use core::fmt::Debug;
use num_traits::{AsPrimitive, float::FloatCore};

/// A float the engine runs on: `f32` (firmware) or `f64` (host).
///
/// Blanket-implemented for every [`FloatCore`] type that an `f64` literal converts into, which in
/// practice means `f32` and `f64`.
pub trait Real: FloatCore + Debug + Send + Sync + 'static {
    /// Converts an `f64` constant, rounding to nearest (an `as` cast).
    fn of(x: f64) -> Self;
}

impl<T> Real for T
where
    T: FloatCore + Debug + Send + Sync + 'static,
    f64: AsPrimitive<T>,
{
    #[inline(always)]
    fn of(x: f64) -> T {
        x.as_()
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
#[inline(always)]
pub(crate) fn clamp01<F: Real>(x: F) -> F {
    if x > F::zero() {
        if x < F::one() { x } else { F::one() }
    } else {
        F::zero()
    }
}

/// `x` clamped into `[lo, hi]` (`lo <= hi`); NaN stays NaN.
#[inline(always)]
pub(crate) fn clamp<F: Real>(x: F, lo: F, hi: F) -> F {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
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
        assert_eq!(clamp01(f64::NAN), 0.0);
        assert_eq!(clamp01(-0.5f32), 0.0);
        assert_eq!(clamp01(1.5f32), 1.0);
        assert_eq!(clamp01(0.25f64), 0.25);
        assert_eq!(clamp01(f64::INFINITY), 1.0);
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
    fn of_rounds_to_nearest() {
        assert_eq!(<f32 as Real>::of(0.1), 0.1f32);
        assert_eq!(<f64 as Real>::of(0.1), 0.1f64);
    }
}
