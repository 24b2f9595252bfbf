//! Matrix exponential of a small fixed-size matrix: scaling and squaring with a Taylor series.
//!
//! Method (Moler & Van Loan, "Nineteen dubious ways to compute the exponential of a matrix",
//! SIAM Review 45, 2003, method 3): balance `A` by an exact power-of-two diagonal similarity,
//! choose `s ≥ 0` with `‖A‖₁/2ˢ ≤ 1/2`, sum the Taylor series
//! of `exp(A/2ˢ)` to degree [`DEGREE`], and square the result `s` times.
//!
//! Accuracy: with `‖A/2ˢ‖₁ ≤ 1/2` the truncated tail is below `(1/2)¹⁹/19!·e^{1/2} ≈ 4e-23`
//! relative, far under rounding, so the result carries only the rounding of the sums and the
//! squarings (a few ulps per squaring; about 1e-15 relative for the drive's balanced matrices,
//! `s ≤ 3`). Used at construction only, never per period.
//!
//! Rows of `A` that are zero stay identity rows exactly: their Taylor terms are exactly 0 and
//! squaring a matrix with an identity row keeps it (`1·x + 0·y` is exact).

/// Highest power in the Taylor sum.
pub(crate) const DEGREE: usize = 18;

/// An `N × N` matrix, row major.
pub(crate) type Mat<const N: usize> = [[f64; N]; N];

/// The identity.
pub(crate) fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// `a·b`.
pub(crate) fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..N {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// Largest absolute column sum `‖a‖₁`.
pub(crate) fn norm1<const N: usize>(a: &Mat<N>) -> f64 {
    (0..N)
        .map(|j| a.iter().map(|row| libm::fabs(row[j])).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Balances `a` in place by an exact diagonal similarity `D⁻¹·a·D` with powers of two
/// (Parlett & Reinsch 1969, as LAPACK's `gebal`) and returns `D`'s diagonal. The drive's
/// matrices mix angles and velocities (entries from `h` to `k·h/J`); balancing brings their
/// norm from ~1e3 to ~1, which saves about ten squarings and their rounding.
#[allow(clippy::needless_range_loop)] // row and column i together read best by index
fn balance<const N: usize>(a: &mut Mat<N>) -> [f64; N] {
    let mut d = [1.0; N];
    for _ in 0..64 {
        let mut done = true;
        for i in 0..N {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..N {
                if j != i {
                    c += libm::fabs(a[j][i]);
                    r += libm::fabs(a[i][j]);
                }
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let sum = c + r;
            let mut f = 1.0;
            while c < 0.5 * r {
                c *= 2.0;
                r *= 0.5;
                f *= 2.0;
            }
            while c > 2.0 * r {
                c *= 0.5;
                r *= 2.0;
                f *= 0.5;
            }
            if c + r < 0.95 * sum {
                done = false;
                d[i] *= f;
                for j in 0..N {
                    a[i][j] /= f;
                    a[j][i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    d
}

/// `exp(a)`. A non-finite input gives a non-finite result (validated parameters never do).
pub(crate) fn expm<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let mut b = *a;
    let d = balance(&mut b);
    let mut e = expm_balanced(&b);
    // exp(a) = D·exp(D⁻¹aD)·D⁻¹, exact in powers of two.
    for i in 0..N {
        for j in 0..N {
            e[i][j] = e[i][j] * d[i] / d[j];
        }
    }
    e
}

fn expm_balanced<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let norm = norm1(a);
    let mut s = 0u32;
    let mut scale = 1.0;
    // Cap the squarings so that a huge or infinite norm cannot loop forever.
    while norm * scale > 0.5 && s < 1000 {
        s += 1;
        scale *= 0.5;
    }
    let mut x = *a;
    for row in &mut x {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    // Horner: I + X(I + X/2(I + X/3(…))).
    let mut e = identity::<N>();
    for k in (1..=DEGREE).rev() {
        let mut t = mul(&x, &e);
        let inv = 1.0 / k as f64;
        for (i, row) in t.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v *= inv;
            }
            row[i] += 1.0;
        }
        e = t;
    }
    for _ in 0..s {
        e = mul(&e, &e);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    /// `exp([[0, w], [−w, 0]]·t)` is the rotation `[[cos, sin], [−sin, cos]]`, even over many
    /// turns (heavy squaring).
    #[test]
    fn rotation_generator_gives_a_rotation() {
        for wt in [1e-3, 0.7, 3.0, 40.0] {
            let e = expm(&[[0.0, wt], [-wt, 0.0]]);
            let (s, c) = (f64::sin(wt), f64::cos(wt));
            let tol = 1e-14 * wt.max(1.0);
            assert!(
                close(e[0][0], c, tol) && close(e[1][1], c, tol),
                "{wt}: {e:?}"
            );
            assert!(
                close(e[0][1], s, tol) && close(e[1][0], -s, tol),
                "{wt}: {e:?}"
            );
        }
    }

    /// A damped oscillator `x'' + 2ζωx' + ω²x = 0`: the first column against its closed form.
    #[test]
    fn damped_oscillator_matches_its_closed_form() {
        let (w, z, t) = (3000.0, 0.05, 2e-4);
        let e = expm(&[[0.0, t], [-w * w * t, -2.0 * z * w * t]]);
        let wd = w * (1.0 - z * z).sqrt();
        let decay = (-z * w * t).exp();
        let x = decay * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let v = -decay * w * w / wd * (wd * t).sin();
        assert!(close(e[0][0], x, 1e-14), "{} vs {x}", e[0][0]);
        assert!(close(e[1][0], v, 1e-14 * w), "{} vs {v}", e[1][0]);
    }

    /// Nilpotent: `exp([[0, 1, 0], [0, 0, 1], [0, 0, 0]]·t)` is `I + Nt + N²t²/2` exactly.
    #[test]
    fn nilpotent_series_terminates() {
        let t = 2.5;
        let e = expm(&[[0.0, t, 0.0], [0.0, 0.0, t], [0.0, 0.0, 0.0]]);
        assert_eq!(e[0], [1.0, t, t * t / 2.0]);
        assert_eq!(e[1], [0.0, 1.0, t]);
        assert_eq!(e[2], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn zero_rows_stay_identity_rows() {
        let e = expm(&[[0.0, 0.0, 0.0], [5.0, -2.0, 7.0], [0.0, 0.0, 0.0]]);
        assert_eq!(e[0], [1.0, 0.0, 0.0]);
        assert_eq!(e[2], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn non_finite_input_does_not_hang() {
        let e = expm(&[[f64::INFINITY, 0.0], [0.0, 0.0]]);
        assert!(!e[0][0].is_finite());
    }
}
