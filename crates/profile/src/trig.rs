//! `sin`, `cos` and `sincos` in `f64` for a profile's argument range, without the
//! large-argument reduction: what [`Profile::value`](crate::Profile::value) and
//! [`Profile::slope`](crate::Profile::slope) evaluate with, and the simulator's other angles.
//!
//! # Method
//!
//! This is `libm` 0.2.16's port of FreeBSD msun (`s_sin.c`, `s_cos.c`, `k_sin.c`, `k_cos.c`,
//! `e_rem_pio2.c`; Sun Microsystems 1993, optimised by Bruce D. Evans), copied operation for
//! operation: the argument is reduced to `x = n·π/2 + (y₀ + y₁)` with `|y₀ + y₁| ≤ π/4` by
//! Cody–Waite reduction against `π/2` split into 33-bit pieces (up to three rounds, 151 bits,
//! exact cancellation handled), then the minimax kernels of degree 13 (sin) and 14 (cos) on
//! `[−π/4, π/4]` are evaluated on the double-double remainder. What is left out is the
//! Payne–Hanek reduction (`__rem_pio2_large`, 3 KB of code and tables on a Cortex-M4F) that
//! `libm` runs for `|x| ≥ 2²⁰·π/2 ≈ 1.6·10⁶` rad: the simulator's harmonic arguments `k·θ − φ`
//! stay far below that (`k = 180` reaches it only after ≈ 1 500 revolutions of the wheel).
//!
//! # Error bound
//!
//! - `|x| < 2²⁰·π/2`: the results are **bit for bit those of `libm`** (the same operations in
//!   the same order; the tests check it on millions of arguments), so they inherit msun's
//!   bound: error < 1 ulp.
//! - `2²⁰·π/2 ≤ |x| < 2⁵⁰`: the same Cody–Waite reduction, whose product `n·(π/2)₁` is then
//!   rounded. The remainder is off by at most `ulp(x)` (the product's rounding, the other
//!   terms are ≪ 1 ulp of the result), so the result is within `ulp(x) + 1` ulp of the exact
//!   value: of the order of the rounding already in an argument `k·θ − φ` computed in `f64`.
//!   The tests check `|error| ≤ ulp(x) + 2⁻⁵²` against `libm` on random arguments.
//! - `|x| ≥ 2⁵⁰ ≈ 1.1·10¹⁵` rad (adjacent `f64` values ≥ 0.25 rad apart, no phase left), `±∞`
//!   and NaN: NaN.
//!
//! All of it is integer and IEEE-754 `f64` arithmetic without fused multiply-add, so the bits
//! are the same on every target (soft-float on the Cortex-M4F included).
//
// The constants and kernels below are from libm 0.2.16 (MIT; <https://github.com/rust-lang/libm>),
// which carries this notice from FreeBSD msun:
//
// ====================================================
// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//
// Developed at SunPro, a Sun Microsystems, Inc. business.
// Permission to use, copy, modify, and distribute this
// software is freely granted, provided that this notice
// is preserved.
// ====================================================
//
// The constants are written as msun's bit patterns, so they are exactly msun's.

/// `1.5·2⁵²`: adding and subtracting it rounds to an integer (round to nearest).
const TO_INT: f64 = 1.5 / f64::EPSILON;
/// 53 bits of `2/π`.
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// First 33 bits of `π/2`.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// `π/2 − PIO2_1`.
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
/// Second 33 bits of `π/2`.
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
/// `π/2 − (PIO2_1 + PIO2_2)`.
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
/// Third 33 bits of `π/2`.
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
/// `π/2 − (PIO2_1 + PIO2_2 + PIO2_3)`.
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);

/// High word (`|x|`'s sign cleared) of `x` at and above which the result is NaN: `2⁵⁰`.
const HUGE: u32 = 0x4310_0000;

/// High word of `x` without its sign bit.
#[inline]
fn high_word(x: f64) -> u32 {
    (x.to_bits() >> 32) as u32 & 0x7fff_ffff
}

/// `cos(x + y)` on `|x + y| ≤ π/4`, `y` a tail `≪ ulp(x)` (msun `__kernel_cos`).
fn k_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// `sin(x + y)` on `|x + y| ≤ π/4`; `tail` says whether `y` is used (msun `__kernel_sin`).
fn k_sin(x: f64, y: f64, tail: bool) -> f64 {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    if tail {
        x - ((z * (0.5 * y - v * r) - y) - v * S1)
    } else {
        x + v * (S1 + z * r)
    }
}

/// Cody–Waite reduction: `(n mod 4, y₀, y₁)` with `x ≈ n·π/2 + y₀ + y₁` (msun's "medium"
/// case). For `|x| ≥ 2²⁰·π/2` the first product is rounded (see the module's error bound).
fn medium(x: f64, ix: u32) -> (i32, f64, f64) {
    let f_n = (x * INV_PIO2 + TO_INT) - TO_INT;
    // Only the quadrant matters; through i64 it stays right beyond 2³¹ (|f_n| < 2⁴⁹ here).
    let n = (f_n as i64 & 3) as i32;
    let mut r = x - f_n * PIO2_1;
    let mut w = f_n * PIO2_1T; // first round, good to 85 bits
    let mut y0 = r - w;
    let ex = (ix >> 20) as i32;
    let ey = (y0.to_bits() >> 52) as i32 & 0x7ff;
    if ex - ey > 16 {
        // Second round, good to 118 bits.
        let t = r;
        w = f_n * PIO2_2;
        r = t - w;
        w = f_n * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        let ey = (y0.to_bits() >> 52) as i32 & 0x7ff;
        if ex - ey > 49 {
            // Third round, good to 151 bits: covers all cases.
            let t = r;
            w = f_n * PIO2_3;
            r = t - w;
            w = f_n * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    (n, y0, y1)
}

/// `x − n·π/2` for small `n` with one rounding of the tail (msun's fast cases).
#[inline]
fn near(x: f64, n: i32) -> (i32, f64, f64) {
    let k = f64::from(n);
    let z = x - k * PIO2_1;
    let y0 = z - k * PIO2_1T;
    let y1 = (z - y0) - k * PIO2_1T;
    (n & 3, y0, y1)
}

/// `(n mod 4, y₀, y₁)` with `x = n·π/2 + y₀ + y₁`, for `π/4 < |x| < 2⁵⁰` (msun `__rem_pio2`
/// without its large-argument branch).
fn rem_pio2(x: f64) -> (i32, f64, f64) {
    let ix = high_word(x);
    let sign = if x.is_sign_negative() { -1 } else { 1 };
    if ix <= 0x400f_6a7a {
        // |x| ~<= 5π/4.
        if (ix & 0xf_ffff) == 0x9_21fb {
            return medium(x, ix); // |x| ~= π/2 or 2π/2: cancellation
        }
        return near(x, sign * if ix <= 0x4002_d97c { 1 } else { 2 });
    }
    if ix <= 0x401c_463b {
        // |x| ~<= 9π/4.
        if ix <= 0x4015_fdbc {
            if ix == 0x4012_d97c {
                return medium(x, ix); // |x| ~= 3π/2
            }
            return near(x, sign * 3);
        }
        if ix == 0x4019_21fb {
            return medium(x, ix); // |x| ~= 4π/2
        }
        return near(x, sign * 4);
    }
    medium(x, ix)
}

/// `|x| ~< π/4`.
#[inline]
fn small(ix: u32) -> bool {
    ix <= 0x3fe9_21fb
}

/// `|x| < 2⁻²⁷·√2`: `sin x = x` and `cos x = 1` after rounding.
#[inline]
fn tiny(ix: u32) -> bool {
    ix < 0x3e46_a09e
}

/// Sine of `x` (rad). Bit for bit `libm::sin` for `|x| < 2²⁰·π/2`; see the module docs.
pub fn sin(x: f64) -> f64 {
    let ix = high_word(x);
    if small(ix) {
        // msun's sin switches at 2⁻²⁶ (sincos and cos at 2⁻²⁷·√2); both round to x there.
        return if ix < 0x3e50_0000 {
            x
        } else {
            k_sin(x, 0.0, false)
        };
    }
    if ix >= HUGE {
        return f64::NAN;
    }
    let (n, y0, y1) = rem_pio2(x);
    match n {
        0 => k_sin(y0, y1, true),
        1 => k_cos(y0, y1),
        2 => -k_sin(y0, y1, true),
        _ => -k_cos(y0, y1),
    }
}

/// Cosine of `x` (rad). Bit for bit `libm::cos` for `|x| < 2²⁰·π/2`; see the module docs.
pub fn cos(x: f64) -> f64 {
    let ix = high_word(x);
    if small(ix) {
        return if tiny(ix) { 1.0 } else { k_cos(x, 0.0) };
    }
    if ix >= HUGE {
        return f64::NAN;
    }
    let (n, y0, y1) = rem_pio2(x);
    match n {
        0 => k_cos(y0, y1),
        1 => -k_sin(y0, y1, true),
        2 => -k_cos(y0, y1),
        _ => k_sin(y0, y1, true),
    }
}

/// `(sin x, cos x)`. Bit for bit `libm::sincos` for `|x| < 2²⁰·π/2`; see the module docs.
pub fn sincos(x: f64) -> (f64, f64) {
    let ix = high_word(x);
    if small(ix) {
        return if tiny(ix) {
            (x, 1.0)
        } else {
            (k_sin(x, 0.0, false), k_cos(x, 0.0))
        };
    }
    if ix >= HUGE {
        return (f64::NAN, f64::NAN);
    }
    let (n, y0, y1) = rem_pio2(x);
    let (s, c) = (k_sin(y0, y1, true), k_cos(y0, y1));
    match n {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::SmallRng};

    /// `2²⁰·π/2`: below it the functions are `libm`'s bit for bit.
    const MEDIUM: f64 = 1_647_099.0;

    fn same_as_libm(x: f64) {
        assert_eq!(sin(x).to_bits(), libm::sin(x).to_bits(), "sin {x:e}");
        assert_eq!(cos(x).to_bits(), libm::cos(x).to_bits(), "cos {x:e}");
        let (s, c) = sincos(x);
        let (ls, lc) = libm::sincos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (ls.to_bits(), lc.to_bits()),
            "sincos {x:e}"
        );
    }

    #[test]
    fn the_pieces_of_pi_over_2_add_up() {
        use core::f64::consts::{FRAC_2_PI, FRAC_PI_2};
        assert_eq!(INV_PIO2, FRAC_2_PI);
        assert_eq!(PIO2_1 + PIO2_1T, FRAC_PI_2);
        assert_eq!(PIO2_2 + PIO2_2T, PIO2_1T);
        assert_eq!(PIO2_3 + PIO2_3T, PIO2_2T);
        // 33 significant bits each: products with |n| < 2²⁰ are exact.
        for p in [PIO2_1, PIO2_2, PIO2_3] {
            assert_eq!(p.to_bits() & ((1 << 20) - 1), 0);
        }
    }

    #[test]
    fn bit_identical_to_libm_on_a_dense_sweep_of_the_plant_range() {
        // θ over several turns times the harmonic orders of the default profile (1, 90, 180)
        // minus phases: every branch of the reduction up to |x| ≈ 2 300 rad.
        for i in -400_000..=400_000 {
            let theta = f64::from(i) * 3.1e-5 + 0.123;
            for k in [1.0, 90.0, 180.0] {
                same_as_libm(k * theta - 0.7);
            }
        }
    }

    #[test]
    fn bit_identical_to_libm_at_random_arguments_below_the_large_range() {
        let mut rng = SmallRng::seed_from_u64(3);
        for _ in 0..1_000_000 {
            // Log-uniform magnitude from 1e-10 to 2²⁰·π/2, random sign.
            let mag = libm::exp(rng.random::<f64>() * libm::log(MEDIUM / 1e-10)) * 1e-10;
            let x = if rng.random::<f64>() < 0.5 { -mag } else { mag };
            same_as_libm(x.min(MEDIUM));
        }
    }

    #[test]
    fn bit_identical_to_libm_near_multiples_of_pi_over_2() {
        // The cancellation cases: the second and third reduction rounds.
        for n in -5000i32..=5000 {
            let m = f64::from(n) * core::f64::consts::FRAC_PI_2;
            let mut x = m;
            for _ in 0..4 {
                same_as_libm(x);
                x = f64::from_bits(x.to_bits() + 1);
            }
            if n != 0 {
                same_as_libm(f64::from_bits(m.to_bits() - 1));
            }
        }
        // msun's own hard case for the medium path and the special high words.
        for x in [
            3.141592025756836,
            core::f64::consts::PI,
            3.0 * core::f64::consts::FRAC_PI_2,
            core::f64::consts::TAU,
            1.4e-8,
            -0.0,
            0.0,
            f64::MIN_POSITIVE,
        ] {
            same_as_libm(x);
            same_as_libm(-x);
        }
    }

    #[test]
    fn large_arguments_are_within_one_ulp_of_the_argument() {
        let mut rng = SmallRng::seed_from_u64(4);
        for _ in 0..200_000 {
            // Log-uniform from 2²⁰·π/2 to 2⁵⁰.
            let x = libm::exp(libm::log(MEDIUM) + rng.random::<f64>() * libm::log(1.1e15 / MEDIUM));
            let x = if rng.random::<f64>() < 0.5 { -x } else { x };
            let ulp_x = f64::from_bits(x.abs().to_bits() + 1) - x.abs();
            let bound = ulp_x + f64::EPSILON;
            let (s, c) = sincos(x);
            assert!((s - libm::sin(x)).abs() <= bound, "sin {x:e}");
            assert!((c - libm::cos(x)).abs() <= bound, "cos {x:e}");
            assert_eq!(sin(x).to_bits(), s.to_bits());
            assert_eq!(cos(x).to_bits(), c.to_bits());
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0);
        }
    }

    #[test]
    fn outside_the_domain_is_nan() {
        for x in [
            1.2e15,
            -1.2e15,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert!(sin(x).is_nan() && cos(x).is_nan(), "{x}");
            let (s, c) = sincos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
    }

    #[test]
    fn agrees_with_std_to_an_ulp_or_so() {
        // An independent reference (the platform's libm through std).
        for i in 0..100_000 {
            let x = -1500.0 + 0.030_001 * f64::from(i);
            assert!((sin(x) - x.sin()).abs() <= 2.0 * f64::EPSILON, "{x}");
            assert!((cos(x) - x.cos()).abs() <= 2.0 * f64::EPSILON, "{x}");
        }
    }
}
