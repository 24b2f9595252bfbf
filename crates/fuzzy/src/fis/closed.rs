//! Closed-form area and moment of output sets made of Gaussians (see [`super::integrate`]).
//!
//! A *bump* is `k·exp(−p(y − m)²/2)` (`p = 1/σ²`), or the constant `k` when `p = 0`. The
//! product of two bumps is a bump:
//!
//! `p = p₁ + p₂`, `m = (p₁m₁ + p₂m₂)/p`, `k = k₁k₂·exp(−p₁p₂(m₁ − m₂)²/(2p))`,
//!
//! and a bump's area and moment about `c` over `[a, b]` are, with `r = √(p/2)` and
//! `u = (y − m)r`,
//!
//! `A = k·√π/(2r)·(erf(u_b) − erf(u_a))`, `M = (m − c)A + k/p·(exp(−u_a²) − exp(−u_b²))`
//!
//! (`A = k(b − a)`, `M = k(b − a)((a + b)/2 − c)` for a constant). The difference of the two
//! `erf` is taken as a difference of `erfc` when both ends lie on one side of the mean, so a
//! far tail keeps its relative accuracy.

use super::integrate::Contribution;
use super::{Float, Shape, TNorm};

/// Most implied sets that are not constant on a piece for which the probabilistic sum is
/// expanded (its `2ⁿ − 1` products); beyond, the piece is integrated by quadrature.
pub(crate) const CAP: usize = 6;

/// `k·exp(−p(y − m)²/2)`; the constant `k` when `p = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bump<F> {
    pub(crate) k: F,
    pub(crate) p: F,
    pub(crate) m: F,
}

impl<F: Float> Bump<F> {
    pub(crate) fn constant(k: F) -> Self {
        Self {
            k,
            p: F::zero(),
            m: F::zero(),
        }
    }

    /// `k·exp(−(y − m)²/(2σ²))`.
    pub(crate) fn gaussian(k: F, m: F, sd: F) -> Self {
        Self {
            k,
            p: F::one() / (sd * sd),
            m,
        }
    }

    pub(crate) fn is_constant(&self) -> bool {
        self.p == F::zero()
    }

    /// The value at `y`.
    pub(crate) fn at(&self, y: F) -> F {
        let d = y - self.m;
        self.k * (-(self.p * d * d * F::of(0.5))).exp()
    }

    /// `ln` of the value at `y` (`−∞` where it is `0`).
    fn ln_at(&self, y: F) -> F {
        let d = y - self.m;
        self.k.ln() - self.p * d * d * F::of(0.5)
    }

    /// The product of two bumps (see the [module documentation](self)).
    pub(crate) fn times(self, o: Self) -> Self {
        let p = self.p + o.p;
        if !(p > F::zero()) {
            return Self::constant(self.k * o.k);
        }
        let d = self.m - o.m;
        let e = self.p * o.p / p * d * d * F::of(0.5);
        Self {
            k: self.k * o.k * (-e).exp(),
            p,
            m: (self.p * self.m + o.p * o.m) / p,
        }
    }

    /// Area and moment about `c` over `[a, b]` (see the [module documentation](self)).
    pub(crate) fn integrals(self, a: F, b: F, c: F) -> (F, F) {
        let (k, p, m) = (self.k, self.p, self.m);
        if k == F::zero() {
            return (F::zero(), F::zero());
        }
        if self.is_constant() {
            let area = k * (b - a);
            return (area, area * ((a + b) * F::of(0.5) - c));
        }
        let r = (p * F::of(0.5)).sqrt();
        let (ua, ub) = ((a - m) * r, (b - m) * r);
        let d = if ua >= F::zero() {
            ua.erfc() - ub.erfc()
        } else if ub <= F::zero() {
            (-ub).erfc() - (-ua).erfc()
        } else {
            ub.erf() - ua.erf()
        };
        let area = k * d * F::of(0.886_226_925_452_758) / r;
        let tails = (-(ua * ua)).exp() - (-(ub * ub)).exp();
        (area, (m - c) * area + k * tails / p)
    }
}

/// The implied set of `c` as one bump on the piece `[ya, yb]` (no kink and no clip point
/// inside it), if there is one: a Gaussian or two-sided Gaussian term, not complemented,
/// under product implication (scaled) or minimum implication (the clipped plateau, a constant,
/// or the term below it). With `whole` the bump must hold on the whole universe: a plain
/// Gaussian under product implication, or under minimum with a degree at least its height
/// (never clipped).
pub(crate) fn bump<F: Float>(
    c: &Contribution<'_, F>,
    ya: F,
    yb: F,
    whole: bool,
) -> Option<Bump<F>> {
    if c.complement {
        return None;
    }
    let h = c.term.height;
    let at = ya + (yb - ya) * F::of(0.5);
    let shape = match c.term.shape {
        Shape::Gaussian(m, sd) => Bump::gaussian(h, m, sd),
        Shape::Gaussian2(m1, s1, m2, s2) if !whole => {
            // One piece lies on one side of each mean (both are kinks).
            let mut b = Bump::constant(h);
            if at < m1 {
                b = b.times(Bump::gaussian(F::one(), m1, s1));
            }
            if at > m2 {
                b = b.times(Bump::gaussian(F::one(), m2, s2));
            }
            b
        }
        _ => return None,
    };
    match c.implication {
        TNorm::Product => Some(Bump {
            k: c.degree * shape.k,
            ..shape
        }),
        TNorm::Minimum if c.degree >= h => Some(shape),
        TNorm::Minimum if !whole => Some(if shape.at(at) >= c.degree {
            Bump::constant(c.degree)
        } else {
            shape
        }),
        _ => None,
    }
}

/// Area and moment about `c` over `[a, b]` of `1 − R·∏ₖ(1 − bₖ)` (the probabilistic sum of
/// the bumps `bumps` and of constants whose `∏(1 − αⱼ)` is `rest`), expanded as
/// `(1 − R) + R·Σ_{S ≠ ∅} (−1)^{|S|+1} ∏_{k∈S} bₖ`: `2ⁿ − 1` products, each built from a
/// smaller one by one multiplication.
pub(crate) fn probabilistic_sum<F: Float>(bumps: &[Bump<F>], rest: F, a: F, b: F, c: F) -> (F, F) {
    let (mut area, mut moment) = Bump::constant(F::one() - rest).integrals(a, b, c);
    let n = bumps.len().min(CAP);
    let mut products = [Bump::constant(rest); 1 << CAP];
    for mask in 1..(1usize << n) {
        let lowest = mask.trailing_zeros() as usize;
        let (Some(&smaller), Some(&factor)) = (products.get(mask & (mask - 1)), bumps.get(lowest))
        else {
            continue;
        };
        let product = smaller.times(factor);
        if let Some(slot) = products.get_mut(mask) {
            *slot = product;
        }
        let (pa, pm) = product.integrals(a, b, c);
        if mask.count_ones() % 2 == 1 {
            area = area + pa;
            moment = moment + pm;
        } else {
            area = area - pa;
            moment = moment - pm;
        }
    }
    (area, moment)
}

/// Area and moment about `c` over `[a, b]` of `maxₖ bₖ`: the envelope changes only where two
/// bumps cross, where the difference of their logarithms, a quadratic in `y`, vanishes; on
/// each stretch between crossings the largest bump at its midpoint is integrated.
pub(crate) fn maximum<F: Float>(bumps: &[Bump<F>], a: F, b: F, c: F) -> (F, F) {
    const CUTS: usize = CAP * (CAP - 1) + 2;
    let mut cuts = [b; CUTS];
    let mut n = 0usize;
    let mut cut = |y: F| {
        if y > a
            && y < b
            && let Some(slot) = cuts.get_mut(n)
        {
            *slot = y;
            n += 1;
        }
    };
    for (i, u) in bumps.iter().enumerate() {
        for v in bumps.iter().skip(i + 1) {
            crossings(u, v, &mut cut);
        }
    }
    let cuts = cuts.get_mut(..n).unwrap_or(&mut []);
    cuts.sort_unstable_by(|x, y| x.partial_cmp(y).unwrap_or(core::cmp::Ordering::Equal));
    let (mut area, mut moment) = (F::zero(), F::zero());
    let mut y0 = a;
    for &y1 in cuts.iter().chain(core::iter::once(&b)) {
        if y1 > y0 {
            let mid = y0 + (y1 - y0) * F::of(0.5);
            let mut top: Option<Bump<F>> = None;
            for u in bumps {
                if top.is_none_or(|t| u.ln_at(mid) > t.ln_at(mid)) {
                    top = Some(*u);
                }
            }
            if let Some(t) = top {
                let (pa, pm) = t.integrals(y0, y1, c);
                area = area + pa;
                moment = moment + pm;
            }
            y0 = y1;
        }
    }
    (area, moment)
}

/// Calls `f` with the points where bumps `u` and `v` are equal: the roots of
/// `ln kᵤ − pᵤ(y − mᵤ)²/2 = ln k_v − p_v(y − m_v)²/2`, `qy² + ly + s = 0`.
fn crossings<F: Float>(u: &Bump<F>, v: &Bump<F>, f: &mut impl FnMut(F)) {
    if !(u.k > F::zero() && v.k > F::zero()) {
        return;
    }
    let half = F::of(0.5);
    let q = (v.p - u.p) * half;
    let l = u.p * u.m - v.p * v.m;
    let s = u.k.ln() - v.k.ln() - (u.p * u.m * u.m - v.p * v.m * v.m) * half;
    if q == F::zero() {
        if l != F::zero() {
            f(-s / l);
        }
        return;
    }
    let disc = l * l - F::of(4.0) * q * s;
    if disc < F::zero() {
        return;
    }
    // The two roots in the form that does not cancel.
    let root = disc.sqrt();
    let t = -half * (l + if l >= F::zero() { root } else { -root });
    if t != F::zero() {
        f(t / q);
        f(s / t);
    } else {
        f(F::zero());
    }
}
