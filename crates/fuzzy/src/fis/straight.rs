//! The centroid of a straight output of a [plan](super::plan): the walk of
//! [`super::integrate`] over a set of straight lines (maximum aggregation, one implication,
//! no complement), step for step and operation for operation, so that it gives the same bits,
//! but with the inputs' work only: the next kink is read from the output's sorted kink list
//! (each entry visited once per evaluation, where the general walk searches every term's
//! kinks at every kink interval), and the implied line of each term on a piece is computed
//! once (where the general walk recomputes it at every step of the upper envelope).

use super::integrate::line_integrals;
use super::plan::Kink;
use super::shape::{FisTerm, Line};
use super::{Fis, Float, TNorm, positive};
use crate::real::{max, min};

/// Most terms an output may have to take the straight path: its lines live on the stack.
pub const TERMS: usize = 16;

/// One straight output's walk: its active terms (positive level, in order) and, on the
/// current kink interval `[a, b]`, each one's line and its values at the ends.
struct Walk<'s, 'a, F> {
    fis: &'s Fis<'a, F>,
    implication: TNorm,
    terms: [&'a FisTerm<F>; TERMS],
    levels: [F; TERMS],
    n: usize,
    a: F,
    b: F,
    /// The midpoint of `[a, b]`, where the general walk takes each term's piece.
    at: F,
    lines: [Line<F>; TERMS],
    va: [F; TERMS],
    vb: [F; TERMS],
}

impl<F: Float> Walk<'_, '_, F> {
    /// Moves to the kink interval `[a, b]`; `None` if a term is not piecewise linear.
    fn interval(&mut self, a: F, b: F) -> Option<()> {
        (self.a, self.b) = (a, b);
        self.at = a + (b - a) * F::of(0.5);
        for k in 0..self.n {
            let t = self.terms.get(k)?;
            let line = t.line_at(self.at, self.fis.points)?;
            *self.lines.get_mut(k)? = line;
            *self.va.get_mut(k)? = t.height_of(line.at(a));
            *self.vb.get_mut(k)? = t.height_of(line.at(b));
        }
        Some(())
    }

    /// Term `k` at `y` on the piece of the current interval (`shape_at(y, at)` of the general
    /// walk with `at` the interval's midpoint).
    #[inline(always)]
    fn value(&self, k: usize, y: F) -> F {
        match (self.terms.get(k), self.lines.get(k)) {
            (Some(t), Some(line)) => t.height_of(line.at(y)),
            _ => F::zero(),
        }
    }

    /// `Walker::next_clip` of the general walk from `y` (`first`: `y` is `a`).
    fn next_clip(&self, y: F, first: bool) -> F {
        let (a, b) = (self.a, self.b);
        let mut next = b;
        if self.implication != TNorm::Minimum {
            return next;
        }
        let mut at_b = true;
        for k in 0..self.n {
            let (d, v0, v1) = (
                self.levels.get(k).copied().unwrap_or(F::zero()),
                self.va.get(k).copied().unwrap_or(F::zero()),
                self.vb.get(k).copied().unwrap_or(F::zero()),
            );
            let crosses = |u: F, v: F| (u < d && v > d) || (u > d && v < d);
            let u = if first { v0 } else { self.value(k, y) };
            let v = if at_b { v1 } else { self.value(k, next) };
            if !crosses(u, v) || !crosses(v0, v1) {
                continue;
            }
            let root = a + (b - a) * ((d - v0) / (v1 - v0));
            if root > y && root < next {
                next = root;
                at_b = false;
            }
        }
        next
    }

    /// `Walker::line` of the general walk for term `k` on `[ya, yb]` inside the interval;
    /// `fast`: the piece's midpoint `at` picks the same piece of every term as the interval's.
    #[inline(always)]
    fn line(&self, k: usize, ya: F, yb: F, at: F, fast: bool) -> (F, F) {
        let d = self.levels.get(k).copied().unwrap_or(F::zero());
        let shape = |y: F| {
            if fast {
                self.value(k, y)
            } else {
                self.terms
                    .get(k)
                    .map_or(F::zero(), |t| t.branch_linear(y, at, self.fis.points))
            }
        };
        let (v0, v1) = (shape(ya), shape(yb));
        match self.implication {
            TNorm::Product => (d * v0, d * v1),
            _ => {
                if shape(at) >= d {
                    (d, d)
                } else {
                    (min(v0, d), min(v1, d))
                }
            }
        }
    }

    /// `Walker::lines` of the general walk under maximum aggregation (the upper envelope),
    /// each implied line computed once; `visit` gets each straight piece.
    fn lines(&self, ya: F, yb: F, visit: &mut impl FnMut(F, F, F, F)) {
        let at = ya + (yb - ya) * F::of(0.5);
        // Every comparison that picks a term's piece is with one of its kinks, and no active
        // term has a kink inside `(a, b)`: two midpoints inside it pick the same piece.
        let inside = |y: F| self.a < y && y < self.b;
        let fast = inside(at) && inside(self.at);
        let mut cache = [(F::zero(), F::zero()); TERMS];
        for (k, slot) in cache.iter_mut().enumerate().take(self.n) {
            *slot = self.line(k, ya, yb, at, fast);
        }
        let cache = cache.get(..self.n).unwrap_or(&[]);
        let (mut a, mut b) = (F::zero(), F::zero());
        for &(p, q) in cache {
            if p > a || (p == a && q - p > b - a) {
                (a, b) = (p, q);
            }
        }
        let w = yb - ya;
        let mut t = F::zero();
        for _ in 0..self.n + 1 {
            let slope = b - a;
            let (mut tc, mut na, mut nb) = (F::one(), a, b);
            for &(p, q) in cache {
                let s = q - p;
                if s > slope {
                    let tx = (p - a) / (slope - s);
                    if tx > t && (tx < tc || (tx == tc && s > nb - na)) {
                        (tc, na, nb) = (tx, p, q);
                    }
                }
            }
            let f0 = a + t * slope;
            let f1 = a + tc * slope;
            visit(
                ya + t * w,
                max(f0, F::zero()),
                if tc >= F::one() { yb } else { ya + tc * w },
                max(f1, F::zero()),
            );
            if tc >= F::one() {
                break;
            }
            (t, a, b) = (tc, na, nb);
        }
    }
}

impl<F: Float> Fis<'_, F> {
    /// The centroid of straight output `o` with clip levels `levels` (one per term) and its
    /// sorted kinks `kinks`: `Some(None)` if no rule fired, `None` if the set has no area
    /// (the general path then looks for singletons) or the output does not fit the path.
    pub(crate) fn straight_centroid(
        &self,
        o: usize,
        implication: TNorm,
        levels: &[F],
        kinks: &[Kink<F>],
    ) -> Option<Option<F>> {
        let out = self.outputs.get(o)?;
        let terms = self.output_terms(o);
        let levels = levels.get(..terms.len())?;
        let first = terms.first()?;
        let mut w = Walk {
            fis: self,
            implication,
            terms: [first; TERMS],
            levels: [F::zero(); TERMS],
            n: 0,
            a: out.lo,
            b: out.hi,
            at: out.lo,
            lines: [Line::Constant(F::zero()); TERMS],
            va: [F::zero(); TERMS],
            vb: [F::zero(); TERMS],
        };
        for (t, &d) in terms.iter().zip(levels) {
            if positive(d) {
                *w.terms.get_mut(w.n)? = t;
                *w.levels.get_mut(w.n)? = d;
                w.n += 1;
            }
        }
        if w.n == 0 {
            return Some(None);
        }
        let (lo, hi) = (out.lo, out.hi);
        let c = lo + (hi - lo) * F::of(0.5);
        let (mut area, mut moment) = (F::zero(), F::zero());
        let mut visit = |ya, fa, yb, fb| {
            let (s, m) = line_integrals(ya, fa, yb, fb, c);
            area = area + s;
            moment = moment + m;
        };
        let mut cursor = 0usize;
        let mut a = lo;
        while positive(hi - a) {
            // The first kink after `a` of an active term: kinks at or before `a` are passed
            // for good (`a` only grows; both are finite), ties are in the general walk's order.
            while kinks.get(cursor).is_some_and(|k| k.at <= a) {
                cursor += 1;
            }
            let mut kink = hi;
            let live = |k: &&Kink<F>| levels.get(k.term as usize).is_some_and(|&d| positive(d));
            if let Some(k) = kinks.get(cursor..).unwrap_or(&[]).iter().find(live)
                && k.at < kink
            {
                kink = k.at;
            }
            let b = min(kink, hi);
            if !positive(b - a) {
                break;
            }
            w.interval(a, b)?;
            let mut y = a;
            let mut first = true;
            while positive(b - y) {
                let next = w.next_clip(y, first);
                w.lines(y, next, &mut visit);
                y = next;
                first = false;
            }
            a = b;
        }
        let within = |y: F| max(lo, min(hi, y));
        (area > F::zero()).then(|| Some(within(c + moment / area)))
    }
}
