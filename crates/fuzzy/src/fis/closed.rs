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
use super::{Float, Shape, TNorm, positive};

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
        if !positive(p) {
            return Self::constant(self.k * o.k);
        }
        let d = self.m - o.m;
        // Powers of one Gaussian (and a constant times a bump) keep their height.
        let scale = if d == F::zero() || self.p == F::zero() || o.p == F::zero() {
            F::one()
        } else {
            (-(self.p * o.p / p * d * d * F::of(0.5))).exp()
        };
        Self {
            k: self.k * o.k * scale,
            p,
            m: (self.p * self.m + o.p * o.m) / p,
        }
    }

    /// Area and moment about `c` over `[a, b]` (see the [module documentation](self)).
    pub(crate) fn integrals(self, a: F, b: F, c: F) -> (F, F) {
        self.integrals_with_ends(a, b, c, self.at(a), self.at(b))
    }

    /// [`Bump::integrals`] given the values `at_a`, `at_b` at the ends.
    fn integrals_with_ends(self, a: F, b: F, c: F, at_a: F, at_b: F) -> (F, F) {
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
        // `k·exp(−u²)` at the ends are the values there.
        (area, (m - c) * area + (at_a - at_b) / p)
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

/// Area and moment about `c` over `[a, b]` of `q + (1 − q)(1 − ∏ₖ(1 − bₖ))`: the
/// probabilistic sum of the bumps `bumps` and of constants whose probabilistic sum is `q`.
///
/// Bumps of one term (equal `p` and `m`) are grouped: a group of `j` bumps `κᵢG`, `G` of
/// height 1, gives the polynomial `∏ᵢ(1 − κᵢG) = Σₑ cₑGᵉ`, and `Gᵉ` is a bump. The
/// product over the groups is expanded into `∏(jₜ + 1) ≤ 2ⁿ` products of powers, each built
/// from its parent in the expansion by one multiplication, its values at the ends carried
/// along (the tails of its moment need no `exp`).
pub(crate) fn probabilistic_sum<F: Float>(bumps: &[Bump<F>], q: F, a: F, b: F, c: F) -> (F, F) {
    let mut groups = [Group::default(); CAP];
    let mut n = 0usize;
    for u in bumps.iter().take(CAP) {
        let unit = Bump { k: F::one(), ..*u };
        let found = groups
            .get_mut(..n)
            .unwrap_or(&mut [])
            .iter_mut()
            .find(|g| g.unit == unit);
        let g = match found {
            Some(g) => g,
            None => {
                let Some(g) = groups.get_mut(n) else { break };
                *g = Group {
                    unit,
                    at_a: unit.at(a),
                    at_b: unit.at(b),
                    ..Group::default()
                };
                n += 1;
                g
            }
        };
        // Multiply the group's polynomial by (1 − κG).
        let mut previous = F::zero();
        for slot in g.coefficients.iter_mut().take(g.degree + 2) {
            let here = *slot;
            *slot = here - u.k * previous;
            previous = here;
        }
        g.degree += 1;
    }
    let (mut area, mut moment) = Bump::constant(q).integrals(a, b, c);
    let groups = groups.get(..n).unwrap_or(&[]);
    let start = End {
        bump: Bump::constant(q - F::one()),
        at_a: q - F::one(),
        at_b: q - F::one(),
    };
    expand(groups, start, false, a, b, c, &mut area, &mut moment);
    (area, moment)
}

/// The bumps of one term in [`probabilistic_sum`]: `Σₑ cₑGᵉ`, `e ≤ degree`.
#[derive(Debug, Clone, Copy)]
struct Group<F> {
    unit: Bump<F>,
    at_a: F,
    at_b: F,
    coefficients: [F; CAP + 1],
    degree: usize,
}

impl<F: Float> Default for Group<F> {
    fn default() -> Self {
        let mut coefficients = [F::zero(); CAP + 1];
        coefficients[0] = F::one();
        Self {
            unit: Bump::constant(F::one()),
            at_a: F::one(),
            at_b: F::one(),
            coefficients,
            degree: 0,
        }
    }
}

/// A product of the expansion with its values at the ends of the piece.
#[derive(Debug, Clone, Copy)]
struct End<F> {
    bump: Bump<F>,
    at_a: F,
    at_b: F,
}

/// Adds `∫ t` and `∫ (y − c) t` of every product `t = cur·Πₜ c_{t,eₜ}G_tᵉᵗ` over the
/// groups, but for the one with every `eₜ = 0` (the constant, integrated by the caller).
#[allow(clippy::too_many_arguments)]
fn expand<F: Float>(
    groups: &[Group<F>],
    cur: End<F>,
    nonempty: bool,
    a: F,
    b: F,
    c: F,
    area: &mut F,
    moment: &mut F,
) {
    let Some((g, rest)) = groups.split_first() else {
        if nonempty {
            let (pa, pm) = cur.bump.integrals_with_ends(a, b, c, cur.at_a, cur.at_b);
            *area = *area + pa;
            *moment = *moment + pm;
        }
        return;
    };
    expand(rest, cur, nonempty, a, b, c, area, moment);
    let mut power = End {
        bump: Bump::constant(F::one()),
        at_a: F::one(),
        at_b: F::one(),
    };
    for &coefficient in g.coefficients.iter().take(g.degree + 1).skip(1) {
        power = End {
            bump: power.bump.times(g.unit),
            at_a: power.at_a * g.at_a,
            at_b: power.at_b * g.at_b,
        };
        let next = End {
            bump: Bump {
                k: cur.bump.k * coefficient,
                ..cur.bump
            }
            .times(power.bump),
            at_a: cur.at_a * coefficient * power.at_a,
            at_b: cur.at_b * coefficient * power.at_b,
        };
        expand(rest, next, true, a, b, c, area, moment);
    }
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
    sort_ascending(cuts);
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

/// Sorts `v` ascending by insertion (a dozen numbers at most, none NaN: every cut lies
/// strictly inside `(a, b)`). Not `sort_unstable_by`: core's sort keeps bounds checks and an
/// order-violation panic, and a board image must link no panic path.
fn sort_ascending<F: Float>(v: &mut [F]) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 {
            match v.get_mut(j - 1..=j) {
                Some([x, y]) if *x > *y => core::mem::swap(x, y),
                _ => break,
            }
            j -= 1;
        }
    }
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
