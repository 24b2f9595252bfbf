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
    fn of_rounds_to_nearest() {
        assert_eq!(<f32 as Real>::of(0.1), 0.1f32);
        assert_eq!(<f64 as Real>::of(0.1), 0.1f64);
    }
}
