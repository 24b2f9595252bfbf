//! Locating an event inside a sub-step: a cheap screen on the end points, and the first root of
//! the exact solution's Taylor polynomial.
//!
//! Every event function `g` (a sliding body's velocity along its direction, a stuck body's
//! margin to breakaway, the clutch's distance to an edge of the dead band) is affine in the
//! state, so along the solution it is the polynomial `g(τ) = Σ pₙτⁿ` with `pₙ = g(dₙ/n!)`.
//!
//! - Screen ([`dips`]): an event is suspected in `(0, h]` if `g(h) ≤ 0`, or if the cubic
//!   Hermite interpolant of `g` and `g'` at the two ends dips below 0 inside (a velocity that
//!   crosses zero and comes back within one sub-step). With `ρ(A)·h ≤ 2` (the sub-step rule;
//!   1.4 for the defaults) the interpolant errs by at most about `(ρh)⁴/384·max|g|` (1 % with
//!   the defaults), so only near-tangent touches shallower than that can be missed; they are
//!   grazing stops whose velocity barely changes sign.
//! - Location ([`first_root`]): `g` and `g'` are evaluated at 2 points; the first interval whose
//!   end is `≤ 0`, or whose Hermite interpolant dips, is searched (the minimum by the Illinois
//!   method on `g'`, then the crossing by bracketed Newton) to [`TOLERANCE`] = 1e-11 of the
//!   segment (3 fs for the default 333 µs sub-step).

/// Relative width at which a bracket counts as located.
const TOLERANCE: f64 = 1e-11;
/// Most Illinois iterations for one root.
const MAX_ITERATIONS: usize = 100;
/// Scan points per segment.
const SCAN: usize = 2;

/// Most coefficients of a polynomial (the Taylor terms), padded to whole groups of four.
const PAD: usize = 28;

/// A polynomial `Σ pₙτⁿ` ready for evaluation: its coefficients and those of its derivative
/// (`(n + 1)·pₙ₊₁`), zero-padded to `4·quads` so that the Horner chains run without bounds
/// tests (the padding adds exact zeros at the top of each chain, so the values are those of
/// the unpadded sums bit for bit).
#[derive(Clone, Copy)]
pub(crate) struct Poly {
    v: [[f64; 4]; PAD / 4],
    d: [[f64; 4]; PAD / 4],
    quads: usize,
    /// `p₀` and `p₁`.
    start: (f64, f64),
}

impl Poly {
    /// The polynomial of `p` (at most [`PAD`] coefficients).
    #[inline]
    pub(crate) fn new(p: &[f64]) -> Self {
        let n = p.len().min(PAD);
        let mut v = [[0.0; 4]; PAD / 4];
        let mut d = [[0.0; 4]; PAD / 4];
        for (i, &c) in p[..n].iter().enumerate() {
            v[i / 4][i % 4] = c;
            if i > 0 {
                d[(i - 1) / 4][(i - 1) % 4] = i as f64 * c;
            }
        }
        Self {
            v,
            d,
            quads: n.div_ceil(4).min(PAD / 4),
            start: (
                p.first().copied().unwrap_or(0.0),
                p.get(1).copied().unwrap_or(0.0),
            ),
        }
    }

    /// The value and slope at `tau`: Horner's rule in `τ⁴` on the four residue classes of the
    /// powers (eight independent chains of a quarter of the length: the evaluation is latency
    /// bound), recombined as `v₀ + τv₁ + τ²(v₂ + τv₃)`.
    #[inline]
    pub(crate) fn eval(&self, tau: f64) -> (f64, f64) {
        let t2 = tau * tau;
        let t4 = t2 * t2;
        let mut v = [0.0; 4];
        let mut d = [0.0; 4];
        for (c, e) in self.v[..self.quads].iter().zip(&self.d[..self.quads]).rev() {
            for r in 0..4 {
                v[r] = v[r] * t4 + c[r];
                d[r] = d[r] * t4 + e[r];
            }
        }
        (
            (v[0] + tau * v[1]) + t2 * (v[2] + tau * v[3]),
            (d[0] + tau * d[1]) + t2 * (d[2] + tau * d[3]),
        )
    }
}

/// `Σ pₙτⁿ` and its derivative ([`Poly::eval`]).
#[cfg(test)]
pub(crate) fn poly(p: &[f64], tau: f64) -> (f64, f64) {
    Poly::new(p).eval(tau)
}

/// Whether `g` may reach `≤ 0` in `(0, dt]`, from its values `g0 > 0`, `g1` and slopes `s0`,
/// `s1` (per second) at the ends: the end value or the Hermite interpolant's interior minimum.
#[inline]
pub(crate) fn dips(g0: f64, s0: f64, g1: f64, s1: f64, dt: f64) -> bool {
    if g1 <= 0.0 {
        return true;
    }
    // A minimum inside needs a falling start and a rising end.
    if !(s0 < 0.0 && s1 > 0.0) {
        return false;
    }
    let (m0, m1) = (s0 * dt, s1 * dt);
    // p(t) = a t³ + b t² + m0 t + g0 on t ∈ [0, 1].
    let a = 2.0 * g0 + m0 - 2.0 * g1 + m1;
    let b = -3.0 * g0 - 2.0 * m0 + 3.0 * g1 - m1;
    let p = |t: f64| ((a * t + b) * t + m0) * t + g0;
    // p'(t) = 3a t² + 2b t + m0; the root where p' turns from negative to positive.
    let t = if a.abs() < 1e-300 {
        if b > 0.0 {
            -m0 / (2.0 * b)
        } else {
            return false;
        }
    } else {
        let disc = b * b - 3.0 * a * m0;
        if disc < 0.0 {
            return false;
        }
        let r = libm::sqrt(disc);
        // p'' = 6a t + 2b > 0 at the minimum: t = (−b + r)/(3a).
        (-b + r) / (3.0 * a)
    };
    t > 0.0 && t < 1.0 && p(t) < 0.0
}

/// The first `τ ∈ (0, dt]` with `g(τ) ≤ 0`, `g` the polynomial `p` (with `g(0) ≥ 0`), or
/// `None`. The result lies on the `g ≤ 0` side of the root.
pub(crate) fn first_root(p: &[f64], dt: f64) -> Option<f64> {
    first_root_of(&Poly::new(p), dt)
}

/// [`first_root`] of a prepared polynomial.
pub(crate) fn first_root_of(p: &Poly, dt: f64) -> Option<f64> {
    let (mut ta, mut ga, mut sa) = (0.0, p.start.0, p.start.1);
    for j in 1..=SCAN {
        let tb = dt * j as f64 / SCAN as f64;
        let (gb, sb) = p.eval(tb);
        if gb <= 0.0 && ga > 0.0 {
            return Some(newton(p, ta, ga, tb, gb));
        }
        if gb <= 0.0 {
            // Only at the start: g(0) = 0, rising (else the event was due at once). Bracket
            // from the first positive point found by halving towards 0.
            let mut t = tb;
            for _ in 0..60 {
                t *= 0.5;
                let (g, _) = p.eval(t);
                if g > 0.0 {
                    return Some(newton(p, t, g, tb, gb));
                }
            }
            return Some(t);
        }
        if dips(ga.max(f64::MIN_POSITIVE), sa, gb, sb, tb - ta) {
            // The minimum of g in (ta, tb): the root of g' from negative to positive.
            let tm = illinois_slope(p, ta, sa, tb, sb);
            let (gm, _) = p.eval(tm);
            if gm <= 0.0 {
                return Some(if ga > 0.0 {
                    newton(p, ta, ga, tm, gm)
                } else {
                    tm
                });
            }
        }
        (ta, ga, sa) = (tb, gb, sb);
    }
    None
}

/// Root of `g` in `[a, b]` with `g(a) > 0 ≥ g(b)`, on the `≤ 0` side: Newton's method on the
/// polynomial, kept inside the shrinking bracket (bisection when a step would leave it).
fn newton(p: &Poly, a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let tol = TOLERANCE * b.max(1e-300);
    let mut x = b - fb * (b - a) / (fb - fa);
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    for _ in 0..MAX_ITERATIONS {
        let (g, d) = p.eval(x);
        if g <= 0.0 {
            b = x;
        } else {
            a = x;
        }
        if b - a <= tol {
            return b;
        }
        let step = g / d;
        if libm::fabs(step) <= tol {
            // Within `tol` of the root: return the first point on its `g ≤ 0` side.
            if g <= 0.0 {
                return x;
            }
            let probe = (x + 2.0 * tol).min(b);
            if p.eval(probe).0 <= 0.0 {
                return probe;
            }
            a = probe;
        }
        let next = x - step;
        x = if next > a && next < b {
            next
        } else {
            0.5 * (a + b)
        };
    }
    b
}

/// Root of `g'` in `[a, b]` with `g'(a) < 0 < g'(b)`, taken where `g'` is `≥ 0`.
fn illinois_slope(p: &Poly, a: f64, sa: f64, b: f64, sb: f64) -> f64 {
    bracket(|t| -p.eval(t).1, a, -sa, b, -sb)
}

fn bracket(g: impl Fn(f64) -> f64, a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let tol = TOLERANCE * b.max(1e-300);
    let mut side = 0i8;
    for _ in 0..MAX_ITERATIONS {
        if b - a <= tol || fb == 0.0 {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = g(c);
        if fc <= 0.0 {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p_of(c: &[f64]) -> Vec<f64> {
        c.to_vec()
    }

    #[test]
    fn poly_evaluates_value_and_slope() {
        let p = p_of(&[1.0, -2.0, 3.0]);
        assert_eq!(poly(&p, 2.0), (1.0 - 4.0 + 12.0, -2.0 + 12.0));
    }

    #[test]
    fn finds_a_plain_crossing() {
        // (t − 0.3)(t + 1) with the sign flipped: positive at 0, root at 0.3.
        let p = p_of(&[0.3, -0.7, -1.0]);
        let t = first_root(&p, 1.0).unwrap();
        assert!((t - 0.3).abs() < 1e-12 && poly(&p, t).0 <= 0.0, "{t}");
    }

    #[test]
    fn finds_a_dip_between_scan_points() {
        // (t − 0.51)² − 1e-4: roots 0.50 and 0.52, both inside one scan interval [0.5, 0.625].
        let c = 0.51f64;
        let p = p_of(&[c * c - 1e-4, -2.0 * c, 1.0]);
        assert!(poly(&p, 0.5).0 >= 0.0 && poly(&p, 0.625).0 > 0.0);
        let t = first_root(&p, 1.0).unwrap();
        assert!((t - 0.50).abs() < 1e-11, "{t}");
    }

    #[test]
    fn a_start_at_zero_moving_away_is_no_root() {
        // g(0) = 0 rising: a body that just broke away.
        let p = p_of(&[0.0, 1.0, -0.1]);
        assert_eq!(first_root(&p, 1.0), None);
    }

    #[test]
    fn screen_sees_ends_and_dips() {
        assert!(dips(1.0, -1.0, -0.1, -1.0, 1.0));
        assert!(!dips(1.0, 1.0, 2.0, 1.0, 1.0));
        // g = (t − 0.5)² − 0.01 on [0, 1]: g0 = g1 = 0.24, slopes ∓1.
        assert!(dips(0.24, -1.0, 0.24, 1.0, 1.0));
        // g = (t − 0.5)² + 0.01: no dip.
        assert!(!dips(0.26, -1.0, 0.26, 1.0, 1.0));
    }
}
