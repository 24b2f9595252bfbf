//! The centroid of a straight output of a [plan](super::plan): the walk of
//! [`super::integrate`] over a set of straight lines (maximum aggregation, one implication,
//! no complement), step for step and operation for operation, so that it gives the same bits,
//! but with the inputs' work only: the next kink is read from the output's sorted kink list
//! (each entry visited once per evaluation, where the general walk searches every term's
//! kinks at every kink interval), and the implied line of each term on a piece is computed
//! once (where the general walk recomputes it at every step of the upper envelope).

use super::integrate::line_integrals;
use super::plan::Kink;
use super::shape::FisTerm;
use super::{Fis, Float, TNorm, positive};
use crate::real::{max, min};

/// One straight output's walk: its terms with their clip levels.
struct Walk<'s, 'a, F> {
    fis: &'s Fis<'a, F>,
    terms: &'a [FisTerm<F>],
    levels: &'s [F],
    implication: TNorm,
}

impl<F: Float> Walk<'_, '_, F> {
    fn shape_at(&self, t: &FisTerm<F>, y: F, at: F) -> F {
        t.branch_linear(y, at, self.fis.points)
    }

    /// The active terms (positive level), in order.
    fn active(&self) -> impl Iterator<Item = (&FisTerm<F>, F)> {
        self.terms
            .iter()
            .zip(self.levels.iter().copied())
            .filter(|&(_, d)| positive(d))
    }

    /// `Walker::next_clip` of the general walk.
    fn next_clip(&self, a: F, b: F, y: F) -> F {
        let mut next = b;
        if self.implication != TNorm::Minimum {
            return next;
        }
        let at = a + (b - a) * F::of(0.5);
        for (t, d) in self.active() {
            let crosses = |u: F, v: F| (u < d && v > d) || (u > d && v < d);
            if !crosses(self.shape_at(t, y, at), self.shape_at(t, next, at)) {
                continue;
            }
            let (v0, v1) = (self.shape_at(t, a, at), self.shape_at(t, b, at));
            if !crosses(v0, v1) {
                continue;
            }
            let root = a + (b - a) * ((d - v0) / (v1 - v0));
            if root > y && root < next {
                next = root;
            }
        }
        next
    }

    /// `Walker::line` of the general walk.
    fn line(&self, t: &FisTerm<F>, d: F, ya: F, yb: F) -> (F, F) {
        let at = ya + (yb - ya) * F::of(0.5);
        let (v0, v1) = (self.shape_at(t, ya, at), self.shape_at(t, yb, at));
        match self.implication {
            TNorm::Product => (d * v0, d * v1),
            _ => {
                if self.shape_at(t, at, at) >= d {
                    (d, d)
                } else {
                    (min(v0, d), min(v1, d))
                }
            }
        }
    }

    /// `Walker::lines` of the general walk under maximum aggregation (the upper envelope),
    /// each line computed once into `cache`; `visit` gets each straight piece.
    fn lines(&self, ya: F, yb: F, cache: &mut [F], visit: &mut impl FnMut(F, F, F, F)) {
        let mut n = 0usize;
        for (t, d) in self.active() {
            let (p, q) = self.line(t, d, ya, yb);
            if let Some(s) = cache.get_mut(2 * n..2 * n + 2) {
                s.copy_from_slice(&[p, q]);
                n += 1;
            }
        }
        let cache = cache.get(..2 * n).unwrap_or(&[]);
        let (mut a, mut b) = (F::zero(), F::zero());
        for pq in cache.chunks_exact(2) {
            let (p, q) = (pq[0], pq[1]);
            if p > a || (p == a && q - p > b - a) {
                (a, b) = (p, q);
            }
        }
        let w = yb - ya;
        let mut t = F::zero();
        for _ in 0..n + 1 {
            let slope = b - a;
            let (mut tc, mut na, mut nb) = (F::one(), a, b);
            for pq in cache.chunks_exact(2) {
                let (p, q) = (pq[0], pq[1]);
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
    /// The centroid of straight output `o` with clip levels `levels` (one per term), its
    /// sorted kinks `kinks` and `cache` of two numbers per term: `Some(None)` if no rule
    /// fired, `None` if the set has no area (the general path then looks for singletons).
    pub(crate) fn straight_centroid(
        &self,
        o: usize,
        implication: TNorm,
        levels: &[F],
        kinks: &[Kink<F>],
        cache: &mut [F],
    ) -> Option<Option<F>> {
        let out = self.outputs.get(o)?;
        let terms = self.output_terms(o);
        let w = Walk {
            fis: self,
            terms,
            levels: levels.get(..terms.len())?,
            implication,
        };
        if w.active().next().is_none() {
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
            // for good (`a` only grows), ties are in the general walk's order.
            while kinks.get(cursor).is_some_and(|k| !(k.at > a)) {
                cursor += 1;
            }
            let mut kink = hi;
            let live = |k: &&Kink<F>| w.levels.get(k.term as usize).is_some_and(|&d| positive(d));
            if let Some(k) = kinks.get(cursor..).unwrap_or(&[]).iter().find(live)
                && k.at < kink
            {
                kink = k.at;
            }
            let b = min(kink, hi);
            if !positive(b - a) {
                break;
            }
            let mut y = a;
            while positive(b - y) {
                let next = w.next_clip(a, b, y);
                w.lines(y, next, cache, &mut visit);
                y = next;
            }
            a = b;
        }
        let within = |y: F| max(lo, min(hi, y));
        (area > F::zero()).then(|| Some(within(c + moment / area)))
    }
}
