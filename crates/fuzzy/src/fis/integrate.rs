//! Defuzzification of a Mamdani output of a [`Fis`]: the output set is walked piece by piece.
//!
//! The universe `[lo, hi]` is cut at every kink of every term that some rule concludes with a
//! positive degree, and, for minimum implication, at every clip point `μ_k(y) = α` (solved in
//! closed form on a straight piece and on a Gaussian, `y = m ± σ√(2 ln(h/α))`, by bisection on
//! another smooth one, which is monotone between kinks). On each resulting piece every implied set is one smooth function. The clip points
//! of a kink interval are computed from its ends, a fixed set of numbers, so the walk visits
//! every piece and ends; it has no cap and never drops part of the set.
//!
//! With maximum aggregation, one implication and no complement, `max_k T(d_k, μ_t) =
//! T(max_k d_k, μ_t)` (a t-norm is monotone): the rules concluding one term count as one
//! implied set at their largest degree, so the cost grows with the terms, not the rules.
//!
//! * If every concluded term is piecewise linear, implication is minimum or product and
//!   aggregation is maximum or the unbounded sum, each implied set is a straight line on the
//!   piece; the maximum is their upper envelope, walked from the highest line at the left end
//!   to its first crossing by a steeper line. Each straight piece from `(y₁, f₁)` to
//!   `(y₂, f₂)` adds, exactly, `h(f₁ + f₂)/2` to the area and
//!   `h((y₁ − c)(2f₁ + f₂) + (y₂ − c)(f₁ + 2f₂))/6` to the moment about the centre `c` of the
//!   universe (`h = y₂ − y₁`).
//! * If every implied set is a Gaussian bump on the piece (the `closed` module): the
//!   term is a Gaussian or a two-sided Gaussian (`1` between its means, a half Gaussian or a
//!   product of two beyond), not complemented, under product implication (`α·h·G`) or
//!   minimum implication (`h·G` below the clip point, the constant `α` above it), and the
//!   aggregation is the unbounded sum, the probabilistic sum of at most six bumps that are
//!   not constant (`1 − ∏(1 − bₖ)` expanded into products of Gaussians, each a Gaussian) or
//!   the maximum of at most six (cut where two bumps cross, a quadratic in `y` for their
//!   logarithms): the area and moment are closed forms in `erf`. For the centroid, a set
//!   whose bumps hold on the whole universe (plain Gaussians, product implication or a
//!   degree at least the term's height) is integrated in one piece, not cut at the means.
//! * Otherwise the piece is integrated by adaptive Gauss–Kronrod quadrature (7/15 points,
//!   bisected until the Kronrod–Gauss difference is below `10⁻¹³` of the universe's width
//!   times the largest degree, the tolerance halving with each bisection, or below the
//!   rounding floor `50ε` of the piece's result, which bisection cannot lower: in `f32` that
//!   floor is what ends it): exact for the
//!   polynomial pieces of the probabilistic sum, and for smooth shapes far better than the
//!   `10⁻⁹` of the universe the centroid is promised to. This is the path of the bell, the
//!   sigmoids (their moments have no elementary antiderivative: a hypergeometric function,
//!   a dilogarithm), the S, Z, Pi, cosine, spike, concave, semi-ellipse and arc shapes, of
//!   complemented Gaussians, of every other t-norm and s-norm (the bounded sum, for one,
//!   needs the points where the sum reaches `1`), and of probabilistic sums or maxima of
//!   more than six Gaussians.
//!
//! The bisector solves `∫_lo^y μ = A/2` on the piece where the running area crosses half
//! (closed form on a straight piece, bisection of the quadrature on a smooth one). The maxima
//! are taken at the ends of the pieces, the clip points included, and inside smooth pieces by
//! golden-section search; the mean of maximum is the mean over the pieces where `μ` stays at
//! its maximum (weighted by length), or of the points where it reaches it if there is no such
//! piece.
//!
//! An output set of singletons only (zero area) has the weighted average of the singletons
//! inside the universe as its value; an output set with no area and no singleton inside the
//! universe (every concluded term lies outside it) reports "no rule fired".

use super::closed::{self, Bump};
use super::shape::{FisTerm, Shape};
use super::{Fis, Float, Method, SNorm, TNorm, positive};
use crate::real::{max, min};

/// Deepest bisection of the adaptive quadrature.
const MAX_DEPTH: u32 = 48;

/// One implied set: `α ⊗ μ(y)` (or `α ⊗ (1 − μ(y))`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contribution<'t, F> {
    pub(crate) term: &'t FisTerm<F>,
    /// The term's index among the output's terms.
    pub(crate) index: usize,
    pub(crate) degree: F,
    pub(crate) implication: TNorm,
    pub(crate) complement: bool,
}

impl<F: Float> Contribution<'_, F> {
    fn shape_at(&self, fis: &Fis<'_, F>, y: F, at: F) -> F {
        let mu = self.term.branch(y, at, fis.points, fis.params);
        if self.complement { F::one() - mu } else { mu }
    }
}

/// A piece of the output set: straight from `(ya, fa)` to `(yb, fb)`, or a smooth stretch.
#[derive(Debug, Clone, Copy)]
enum Piece<F> {
    Line { ya: F, fa: F, yb: F, fb: F },
    Smooth { ya: F, yb: F },
}

struct Walker<'s, 'a, F> {
    fis: &'s Fis<'a, F>,
    o: usize,
    degrees: &'s [F],
    /// With maximum aggregation, one implication and no complement, the set depends on the
    /// largest degree of each term only (`max_k T(d_k, μ) = T(max_k d_k, μ)`, a t-norm being
    /// monotone): those degrees, one per term of the output, and the implication.
    levels: Option<(&'s [F], TNorm)>,
    aggregation: SNorm,
    lo: F,
    hi: F,
}

impl<F: Float> Walker<'_, '_, F> {
    /// Calls `f` with every implied set of the output.
    fn each(&self, mut f: impl FnMut(Contribution<'_, F>)) {
        match self.levels {
            Some((levels, implication)) => {
                let terms = self.fis.output_terms(self.o).iter();
                for (index, (term, &degree)) in terms.zip(levels).enumerate() {
                    if positive(degree) {
                        f(Contribution {
                            term,
                            index,
                            degree,
                            implication,
                            complement: false,
                        });
                    }
                }
            }
            None => self.fis.contributions(self.o, self.degrees, f),
        }
    }

    /// The aggregated membership at `y`.
    fn mu(&self, y: F) -> F {
        let mut m = F::zero();
        self.each(|c| {
            let v = c.implication.apply(c.degree, c.shape_at(self.fis, y, y));
            m = self.aggregation.apply(m, v);
        });
        m
    }

    /// Whether every piece is straight (see the module documentation).
    fn straight(&self) -> bool {
        let mut ok = matches!(self.aggregation, SNorm::Maximum | SNorm::UnboundedSum);
        self.each(|c| {
            ok &= c.term.is_linear() && matches!(c.implication, TNorm::Minimum | TNorm::Product);
        });
        ok
    }

    /// The first kink of a concluded term after `y`, or `hi`.
    fn next_kink(&self, y: F) -> F {
        let mut kink = self.hi;
        self.each(|c| {
            if let Some(k) = c.term.next_kink(y, self.fis.points)
                && k < kink
            {
                kink = k;
            }
        });
        kink
    }

    /// The first clip point after `y` inside the kink interval `(a, b)`, or `b`. The clip point
    /// of each implied set, `μ(y) = α`, is found from the values at `a` and `b` (on a straight
    /// piece in closed form, on a smooth one, monotone between kinks, by bisection), so it is
    /// the same number whatever `y` is: the pieces of an interval are at most one more than
    /// its implied sets, and a walk always ends.
    fn next_clip(&self, a: F, b: F, y: F) -> F {
        let at = a + (b - a) * F::of(0.5);
        let mut next = b;
        self.each(|c| {
            if c.implication != TNorm::Minimum {
                return;
            }
            let d = c.degree;
            let crosses = |u: F, v: F| (u < d && v > d) || (u > d && v < d);
            // Only a clip point between `y` and the nearest end found so far matters: the
            // others are not bisected.
            if !crosses(c.shape_at(self.fis, y, at), c.shape_at(self.fis, next, at)) {
                return;
            }
            let (v0, v1) = (c.shape_at(self.fis, a, at), c.shape_at(self.fis, b, at));
            if !crosses(v0, v1) {
                return;
            }
            let root = if c.term.is_linear() {
                a + (b - a) * ((d - v0) / (v1 - v0))
            } else if let Shape::Gaussian(m, sd) = c.term.shape {
                // `h·exp(−(y − m)²/(2σ²)) = α` on the side of the mean (a kink) the
                // interval lies on.
                let dy = sd * (F::of(2.0) * (c.term.height / d).ln()).sqrt();
                let y = if at < m { m - dy } else { m + dy };
                max(a, min(b, y))
            } else {
                let (mut l, mut r) = (a, b);
                for _ in 0..200 {
                    let m = l + (r - l) * F::of(0.5);
                    if !(m > l && m < r) {
                        break;
                    }
                    let vm = c.shape_at(self.fis, m, m);
                    if (vm < d) == (v0 < d) {
                        l = m;
                    } else {
                        r = m;
                    }
                }
                l + (r - l) * F::of(0.5)
            };
            if root > y && root < next {
                next = root;
            }
        });
        next
    }

    /// Calls `visit` with every piece, left to right: each kink interval of the concluded
    /// terms, cut at the clip points inside it. Both loops advance through finite sets of
    /// numbers (the kinks; the clip points of an interval), so every piece is visited and
    /// the walk ends.
    fn walk(&self, mut visit: impl FnMut(Piece<F>)) {
        let straight = self.straight();
        let mut a = self.lo;
        while positive(self.hi - a) {
            let b = min(self.next_kink(a), self.hi);
            if !positive(b - a) {
                break;
            }
            let mut y = a;
            while positive(b - y) {
                let next = self.next_clip(a, b, y);
                if straight {
                    self.lines(y, next, &mut visit);
                } else {
                    visit(Piece::Smooth { ya: y, yb: next });
                }
                y = next;
            }
            a = b;
        }
    }

    /// The implied set of `c` on `[ya, yb]` as its values at the ends.
    fn line(&self, c: &Contribution<'_, F>, ya: F, yb: F) -> (F, F) {
        let at = ya + (yb - ya) * F::of(0.5);
        let (v0, v1) = (c.shape_at(self.fis, ya, at), c.shape_at(self.fis, yb, at));
        match c.implication {
            TNorm::Product => (c.degree * v0, c.degree * v1),
            _ => {
                if c.shape_at(self.fis, at, at) >= c.degree {
                    (c.degree, c.degree)
                } else {
                    (min(v0, c.degree), min(v1, c.degree))
                }
            }
        }
    }

    /// The straight pieces of `[ya, yb]`: the sum of the lines, or their upper envelope.
    fn lines(&self, ya: F, yb: F, visit: &mut impl FnMut(Piece<F>)) {
        if self.aggregation == SNorm::UnboundedSum {
            let (mut fa, mut fb) = (F::zero(), F::zero());
            self.each(|c| {
                let (a, b) = self.line(&c, ya, yb);
                fa = fa + a;
                fb = fb + b;
            });
            visit(Piece::Line { ya, fa, yb, fb });
            return;
        }
        // Upper envelope in local coordinates t ∈ [0, 1]: l(t) = a + t (b − a).
        let (mut a, mut b) = (F::zero(), F::zero());
        self.each(|c| {
            let (p, q) = self.line(&c, ya, yb);
            if p > a || (p == a && q - p > b - a) {
                (a, b) = (p, q);
            }
        });
        let w = yb - ya;
        let mut t = F::zero();
        // Each step moves to a strictly steeper line, so there are at most as many steps as
        // implied sets (and the loop's bound never cuts the envelope short).
        let mut lines = 1usize;
        self.each(|_| lines += 1);
        for _ in 0..lines {
            let slope = b - a;
            let (mut tc, mut na, mut nb) = (F::one(), a, b);
            self.each(|c| {
                let (p, q) = self.line(&c, ya, yb);
                let s = q - p;
                if s > slope {
                    let tx = (p - a) / (slope - s);
                    if tx > t && (tx < tc || (tx == tc && s > nb - na)) {
                        (tc, na, nb) = (tx, p, q);
                    }
                }
            });
            let f0 = a + t * slope;
            let f1 = a + tc * slope;
            visit(Piece::Line {
                ya: ya + t * w,
                fa: max(f0, F::zero()),
                yb: if tc >= F::one() { yb } else { ya + tc * w },
                fb: max(f1, F::zero()),
            });
            if tc >= F::one() {
                break;
            }
            (t, a, b) = (tc, na, nb);
        }
    }

    /// Adaptive Gauss–Kronrod integral of `μ` and `(y − c)μ` over `[a, b]`.
    fn quad(&self, a: F, b: F, c: F, tol: F, depth: u32) -> (F, F) {
        let (ka, km, ea, em) = gk15(|y| self.mu(y), a, b, c);
        let scale = max(self.hi - self.lo, F::one());
        let m = a + (b - a) * F::of(0.5);
        // An estimate at the rounding floor of the two rules (QUADPACK's `50ε` of the result)
        // cannot shrink by bisecting: without this floor an `f32` system, whose floor is far
        // above `10⁻¹³` of the universe, would bisect every piece to the full depth (2^48
        // pieces).
        let floor = F::of(50.0) * F::epsilon();
        let area_ok = ea <= max(tol, floor * ka.abs());
        let moment_ok = em <= max(tol * scale, floor * km.abs());
        // A non-finite estimate (a shape that overflows inside the piece) cannot improve by
        // bisecting either: without this every half would fail again, to the full depth.
        let finite = ea.is_finite() && em.is_finite();
        if depth == 0 || (area_ok && moment_ok) || !finite || !(m > a && m < b) {
            return (ka, km);
        }
        let half = tol * F::of(0.5);
        let (a1, m1) = self.quad(a, m, c, half, depth - 1);
        let (a2, m2) = self.quad(m, b, c, half, depth - 1);
        (a1 + a2, m1 + m2)
    }

    fn tolerance(&self) -> F {
        let mut d = F::zero();
        self.each(|c| d = max(d, c.degree));
        F::of(1e-13) * (self.hi - self.lo) * max(d, F::of(1e-300))
    }

    /// Area and moment about `c` of a piece.
    fn integrate(&self, p: Piece<F>, c: F, tol: F) -> (F, F) {
        match p {
            Piece::Line { ya, fa, yb, fb } => line_integrals(ya, fa, yb, fb, c),
            Piece::Smooth { ya, yb } => self
                .closed(ya, yb, c, false)
                .unwrap_or_else(|| self.quad(ya, yb, c, tol, MAX_DEPTH)),
        }
    }

    /// Area and moment about `c` of the set on `[ya, yb]` in closed form, if every implied
    /// set is one bump there ([`closed::bump`]; with `whole`, on the whole universe) and the
    /// aggregation is the unbounded sum, the probabilistic sum of at most [`closed::CAP`]
    /// bumps that are not constant, or the maximum of at most [`closed::CAP`] bumps.
    fn closed(&self, ya: F, yb: F, c: F, whole: bool) -> Option<(F, F)> {
        let agg = self.aggregation;
        if !matches!(
            agg,
            SNorm::UnboundedSum | SNorm::ProbabilisticSum | SNorm::Maximum
        ) {
            return None;
        }
        let mut bumps = [Bump::constant(F::zero()); closed::CAP];
        let (mut n, mut ok) = (0usize, true);
        let (mut rest, mut area, mut moment) = (F::zero(), F::zero(), F::zero());
        self.each(|k| {
            let Some(b) = closed::bump(&k, ya, yb, whole).filter(|_| ok) else {
                ok = false;
                return;
            };
            if agg == SNorm::UnboundedSum {
                let (a, m) = b.integrals(ya, yb, c);
                area = area + a;
                moment = moment + m;
            } else if agg == SNorm::ProbabilisticSum && b.is_constant() {
                // Their probabilistic sum, accumulated without cancellation.
                rest = rest + b.k - rest * b.k;
            } else if let Some(slot) = bumps.get_mut(n) {
                *slot = b;
                n += 1;
            } else {
                ok = false;
            }
        });
        let bumps = bumps.get(..n)?;
        let (area, moment) = match agg {
            _ if !ok => return None,
            SNorm::ProbabilisticSum => closed::probabilistic_sum(bumps, rest, ya, yb, c),
            SNorm::Maximum => closed::maximum(bumps, ya, yb, c),
            _ => (area, moment),
        };
        (area.is_finite() && moment.is_finite()).then_some((area, moment))
    }
}

pub(crate) fn line_integrals<F: Float>(ya: F, fa: F, yb: F, fb: F, c: F) -> (F, F) {
    let h = yb - ya;
    let two = F::of(2.0);
    let area = h * (fa + fb) * F::of(0.5);
    let moment = h * ((ya - c) * (two * fa + fb) + (yb - c) * (fa + two * fb)) / F::of(6.0);
    (area, moment)
}

/// Kronrod 15-point nodes on `[0, 1]` (of `[-1, 1]`, the positive half) and weights, and the
/// weights of the 7-point Gauss rule on the odd nodes.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// `(∫f, ∫(y − c)f, |K − G| of each)` over `[a, b]`.
fn gk15<F: Float>(f: impl Fn(F) -> F, a: F, b: F, c: F) -> (F, F, F, F) {
    let half = (b - a) * F::of(0.5);
    let mid = a + half;
    let (mut ka, mut km, mut ga, mut gm) = (F::zero(), F::zero(), F::zero(), F::zero());
    for (i, (&x, &w)) in XGK.iter().zip(&WGK).enumerate() {
        let gw = if i % 2 == 1 {
            WG.get(i / 2).copied()
        } else {
            None
        };
        let nodes: &[F] = if i == 7 {
            &[mid]
        } else {
            &[mid - half * F::of(x), mid + half * F::of(x)]
        };
        for &y in nodes {
            let v = f(y);
            let mv = (y - c) * v;
            ka = ka + F::of(w) * v;
            km = km + F::of(w) * mv;
            if let Some(g) = gw {
                ga = ga + F::of(g) * v;
                gm = gm + F::of(g) * mv;
            }
        }
    }
    (
        ka * half,
        km * half,
        ((ka - ga) * half).abs(),
        ((km - gm) * half).abs(),
    )
}

/// The largest degree of each term of output `o` into `levels` (one per term), if the set
/// depends on those alone: maximum aggregation, one implication for every conclusion of the
/// output, no complement. Then the walk sees one implied set per term, not one per rule.
fn collapse<'l, F: Float>(
    fis: &Fis<'_, F>,
    o: usize,
    degrees: &[F],
    levels: &'l mut [F],
) -> Option<(&'l [F], TNorm)> {
    let out = fis.outputs.get(o)?;
    let levels = levels.get_mut(..out.terms as usize)?;
    if out.aggregation != SNorm::Maximum {
        return None;
    }
    let (mut implication, mut uniform) = (None, true);
    fis.contributions(o, degrees, |c| {
        uniform &= !c.complement && implication.is_none_or(|i| i == c.implication);
        implication = Some(c.implication);
    });
    let implication = implication.filter(|_| uniform)?;
    levels.iter_mut().for_each(|l| *l = F::zero());
    fis.contributions(o, degrees, |c| {
        if let Some(l) = levels.get_mut(c.index) {
            *l = max(*l, c.degree);
        }
    });
    Some((levels, implication))
}

/// The value of Mamdani output `o` for the conclusion degrees `degrees`; `None` if the output
/// set is empty. `levels` is scratch, one number per term of the output.
pub(crate) fn defuzzify<F: Float>(
    fis: &Fis<'_, F>,
    o: usize,
    degrees: &[F],
    levels: &mut [F],
) -> Option<F> {
    let out = fis.outputs.get(o)?;
    let w = Walker {
        fis,
        o,
        degrees,
        levels: collapse(fis, o, degrees, levels),
        aggregation: out.aggregation,
        lo: out.lo,
        hi: out.hi,
    };
    let mut any = false;
    w.each(|_| any = true);
    if !any {
        return None;
    }
    let c = out.lo + (out.hi - out.lo) * F::of(0.5);
    let tol = w.tolerance();
    let within = |y: F| max(out.lo, min(out.hi, y));
    let y = match out.method {
        Method::Centroid | Method::WeightedAverage | Method::WeightedSum => {
            // A set of Gaussians that needs no cut is integrated in one piece.
            let (area, moment) = w.closed(out.lo, out.hi, c, true).unwrap_or_else(|| {
                let (mut area, mut moment) = (F::zero(), F::zero());
                w.walk(|p| {
                    let (a, m) = w.integrate(p, c, tol);
                    area = area + a;
                    moment = moment + m;
                });
                (area, moment)
            });
            (area > F::zero()).then(|| within(c + moment / area))
        }
        Method::Bisector => bisector(&w, c, tol).map(within),
        Method::MeanOfMaximum | Method::SmallestOfMaximum | Method::LargestOfMaximum => {
            maximum(&w, out.method)
        }
    };
    y.or_else(|| singletons(&w))
}

/// The weighted average of the concluded singletons inside the universe (each conclusion
/// counted, as the rules give them).
fn singletons<F: Float>(w: &Walker<'_, '_, F>) -> Option<F> {
    let (mut sum, mut moment) = (F::zero(), F::zero());
    w.fis.contributions(w.o, w.degrees, |c| {
        if let Some(x) = c.term.singleton_at()
            && !c.complement
            && x >= w.lo
            && x <= w.hi
        {
            let h = c.implication.apply(c.degree, c.term.height);
            sum = sum + h;
            moment = moment + h * x;
        }
    });
    (sum > F::zero()).then(|| max(w.lo, min(w.hi, moment / sum)))
}

fn bisector<F: Float>(w: &Walker<'_, '_, F>, c: F, tol: F) -> Option<F> {
    let mut total = F::zero();
    w.walk(|p| total = total + w.integrate(p, c, tol).0);
    if !positive(total) {
        return None;
    }
    let target = total * F::of(0.5);
    let (mut run, mut found) = (F::zero(), None);
    w.walk(|p| {
        if found.is_some() {
            return;
        }
        let a = w.integrate(p, c, tol).0;
        if run + a < target {
            run = run + a;
            return;
        }
        let r = target - run;
        found = Some(match p {
            Piece::Line { ya, fa, yb, fb } => {
                let h = yb - ya;
                let k = if h > F::zero() {
                    (fb - fa) / h
                } else {
                    F::zero()
                };
                // fa·s + k s²/2 = r, in the form that does not cancel.
                let disc = max(fa * fa + F::of(2.0) * k * r, F::zero()).sqrt();
                let s = if fa + disc > F::zero() {
                    F::of(2.0) * r / (fa + disc)
                } else {
                    F::zero()
                };
                min(yb, ya + s)
            }
            Piece::Smooth { ya, yb } => {
                let (mut lo, mut hi) = (ya, yb);
                for _ in 0..100 {
                    let m = lo + (hi - lo) * F::of(0.5);
                    if !(m > lo && m < hi) {
                        break;
                    }
                    if w.quad(ya, m, c, tol, MAX_DEPTH).0 < r {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                lo + (hi - lo) * F::of(0.5)
            }
        });
    });
    found
}

/// Largest value of a smooth piece and where (golden-section search, ends included).
fn smooth_max<F: Float>(w: &Walker<'_, '_, F>, a: F, b: F) -> (F, F) {
    let (fa, fb) = (w.mu(a), w.mu(b));
    let (mut best, mut at) = if fb > fa { (fb, b) } else { (fa, a) };
    let g = F::of(0.618_033_988_749_894_9);
    let (mut lo, mut hi) = (a, b);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (w.mu(x1), w.mu(x2));
    for _ in 0..80 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = w.mu(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = w.mu(x1);
        }
    }
    for (f, x) in [(f1, x1), (f2, x2)] {
        if f > best {
            (best, at) = (f, x);
        }
    }
    (best, at)
}

fn maximum<F: Float>(w: &Walker<'_, '_, F>, method: Method) -> Option<F> {
    let mut top = F::zero();
    w.walk(|p| {
        let m = match p {
            Piece::Line { fa, fb, .. } => max(fa, fb),
            Piece::Smooth { ya, yb } => smooth_max(w, ya, yb).0,
        };
        top = max(top, m);
    });
    if !positive(top) {
        return None;
    }
    let tol = top * F::of(1e-12);
    let at_top = |v: F| v >= top - tol;
    let (mut first, mut last) = (None::<F>, None::<F>);
    let (mut length, mut moment) = (F::zero(), F::zero());
    let (mut points, mut count) = (F::zero(), F::zero());
    let mut previous = None::<F>;
    let mut point = |x: F, points: &mut F, count: &mut F| {
        // The end of one piece is the start of the next: count each point once.
        if previous != Some(x) {
            *points = *points + x;
            *count = *count + F::one();
            previous = Some(x);
        }
    };
    let mut note = |x: F| {
        if first.is_none() {
            first = Some(x);
        }
        last = Some(x);
    };
    w.walk(|p| {
        let (ya, yb, fa, fb, flat, inner) = match p {
            Piece::Line { ya, fa, yb, fb } => (ya, yb, fa, fb, at_top(fa) && at_top(fb), None),
            Piece::Smooth { ya, yb } => {
                let (fa, fb) = (w.mu(ya), w.mu(yb));
                let q = |s: f64| w.mu(ya + (yb - ya) * F::of(s));
                let flat = at_top(fa)
                    && at_top(fb)
                    && at_top(q(0.25))
                    && at_top(q(0.5))
                    && at_top(q(0.75));
                let (m, x) = smooth_max(w, ya, yb);
                (ya, yb, fa, fb, flat, (at_top(m) && !flat).then_some(x))
            }
        };
        if flat {
            note(ya);
            note(yb);
            length = length + (yb - ya);
            moment = moment + (yb - ya) * (ya + (yb - ya) * F::of(0.5));
            return;
        }
        for (f, x) in [(fa, ya), (fb, yb)] {
            if at_top(f) {
                note(x);
                point(x, &mut points, &mut count);
            }
        }
        if let Some(x) = inner {
            note(x);
            point(x, &mut points, &mut count);
        }
    });
    match method {
        Method::SmallestOfMaximum => first,
        Method::LargestOfMaximum => last,
        _ => {
            if length > F::zero() {
                Some(moment / length)
            } else if count > F::zero() {
                Some(points / count)
            } else {
                None
            }
        }
    }
}
