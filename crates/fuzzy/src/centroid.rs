//! Exact centroid of the aggregated output set, in closed form.
//!
//! The aggregated set `μ(y) = max_k min(h_k, μ_k(y))` is piecewise linear. Its centroid
//! `ȳ = ∫ y μ dy / ∫ μ dy` over the universe is computed without sampling:
//!
//! 1. At construction the vertices of all terms, clamped into the universe, are sorted once.
//!    Between two consecutive vertices (a *segment*) every term is one straight line. Segments no
//!    term covers are dropped, so there are at most `4M − 1`.
//! 2. Per evaluation each segment is split further at the clip points (`μ_k = h_k`) and at the
//!    crossings of the clipped terms; on each resulting piece `μ` is linear, and a piece from
//!    `(y1, f1)` to `(y2, f2)` with `h = y2 − y1` contributes exactly
//!
//!    ```text
//!    area   = h (f1 + f2) / 2
//!    moment = h (y1 (2 f1 + f2) + y2 (f1 + 2 f2)) / 6
//!    ```
//!
//! The splitting depends on what covers a segment, decided once at construction:
//!
//! * one term (`One`): a single clip point;
//! * one falling and one rising term (`Cross`, every segment of a triangular partition such as
//!   the paper's): `max(g1, g2)` with `g1 = min(h1, l1)` non-increasing and `g2 = min(h2, l2)`
//!   non-decreasing equals `g1` up to one meeting point `t*` and `g2` after it. From
//!   `g1 ≥ g2 ⟺ (h1 ≥ h2 ∨ l2 ≤ h1) ∧ (l1 ≥ h2 ∨ l1 ≥ l2)`, each a half-line in `t`, the
//!   meeting point is `t* = min(A, max(t[l1=l2], t[l1=h2]))` with `A = 1` if `h1 ≥ h2`, else
//!   `t[l2=h1]`. With the clip points `c1`, `c2` the pieces are, in order,
//!   `[0, min(c1,t*)]` flat at `h1`, then `l1` up to `t*`, then `l2` up to `max(c2,t*)`, then
//!   flat at `h2`: no sorting and no branch on the data;
//! * anything else (`General`: more than two terms, two rising, a plateau beside an edge): the
//!   clip points are sorted and the upper envelope of the lines between them is walked, from the
//!   highest line at the left end to each first crossing by a steeper one.
//!
//! The reciprocals of the slopes and the crossing `t[l1=l2]` are cached per segment, so the `One`
//! and `Cross` kernels do not divide: an evaluation divides once, for `ȳ` (the rare `General`
//! walk divides per clip point and crossing). Segments whose terms no rule concludes are left
//! out when a system is built, so the paper's two-input output is one `Cross` and one `One`.
//!
//! Error bound: the result is exact up to rounding, a few ulps in `f64`. The tests compare it
//! with an independent `2^20`-cell integral at 1000 inputs of the paper's system and at random
//! output sets; the largest deviation is below `1e-14` (the test bound is `1e-9`).

use crate::membership::Term;
use crate::real::{Real, clamp, clamp01, max, min, recip_or_zero};

/// What covers a segment, hence how it is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Nothing (unused slot).
    Empty,
    /// Term `k1` only.
    One,
    /// Term `k1` falls, term `k2` rises.
    Cross,
    /// Anything else.
    General,
}

/// A segment `[x0, x1]` in local coordinates `t = (x − x0)/w ∈ [0, 1]`, with the lines
/// `l1(t) = p0 + t·dp` of term `k1` and `l2(t) = q0 + t·dq` of term `k2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment<F> {
    pub(crate) kind: Kind,
    pub(crate) k1: usize,
    pub(crate) k2: usize,
    pub(crate) x0: F,
    pub(crate) x1: F,
    pub(crate) w: F,
    /// `3·x0·w` and `w²`, for the change of variable `t → x`.
    pub(crate) x0w3: F,
    pub(crate) ww: F,
    pub(crate) p0: F,
    pub(crate) dp: F,
    /// `1/dp` (0 if `dp == 0`).
    pub(crate) ip: F,
    /// `l1(1)` and `max(l1(0), l1(1))`.
    pub(crate) p1: F,
    pub(crate) pmax: F,
    pub(crate) q0: F,
    pub(crate) dq: F,
    /// `l2(1)`.
    pub(crate) q1: F,
    /// `1/dq`.
    pub(crate) iq: F,
    /// Where `l1 = l2`, `(p0 − q0)/(dq − dp)`.
    pub(crate) tx: F,
}

impl<F: Real> Segment<F> {
    fn empty() -> Self {
        let z = F::zero();
        Self {
            kind: Kind::Empty,
            k1: 0,
            k2: 0,
            x0: z,
            x1: z,
            w: z,
            x0w3: z,
            ww: z,
            p0: z,
            dp: z,
            ip: z,
            p1: z,
            pmax: z,
            q0: z,
            dq: z,
            q1: z,
            iq: z,
            tx: z,
        }
    }
}

/// The precomputed segments of an output variable. Capacity `4M` (held as `[[_; 4]; M]`, since
/// `4 * M` is not a stable const-generic expression); at most `4M − 1` are used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segments<F, const M: usize> {
    pub(crate) segs: [[Segment<F>; 4]; M],
    pub(crate) len: usize,
}

/// `2∫μ dt` and `6∫tμ dt` of one piece from `(ta, fa)` to `(tb, fb)` (the factors 2 and 6 are
/// divided out once at the end).
#[inline(always)]
fn piece<F: Real>(ta: F, fa: F, tb: F, fb: F) -> (F, F) {
    let h = tb - ta;
    (
        h * (fa + fb),
        h * (ta * (fa + fa + fb) + tb * (fa + fb + fb)),
    )
}

impl<F: Real, const M: usize> Segments<F, M> {
    /// Segments of the `active` ones among `terms` over the universe `[lo, hi]`; the others
    /// must always have level 0 (a system leaves out the terms no rule concludes). With
    /// `fast == false` every segment uses the general walk (to test the fast kernels).
    pub(crate) fn new(lo: F, hi: F, terms: &[Term<F>; M], active: &[bool; M], fast: bool) -> Self {
        // Inactive terms add only `lo`, which is a breakpoint anyway.
        let mut xs = [[lo; 4]; M];
        for ((row, t), &on) in xs.iter_mut().zip(terms).zip(active) {
            if on {
                *row = t.vertices().map(|v| clamp(v, lo, hi));
            }
        }
        let xs = xs.as_flattened_mut();
        // Insertion sort: 4M values, once. Pairs are taken with `get_mut` (never out of range:
        // `1 <= j <= i < len`), so that no bounds check and no panic path remains.
        for i in 1..xs.len() {
            for j in (1..=i).rev() {
                match xs.get_mut(j - 1..=j) {
                    Some([a, b]) if *b < *a => core::mem::swap(a, b),
                    _ => break,
                }
            }
        }
        // Drop duplicates in place; `n <= i`, so the slot written always exists.
        let mut n: usize = 0;
        for i in 0..xs.len() {
            let Some(&x) = xs.get(i) else { break };
            let fresh = match n.checked_sub(1).and_then(|last| xs.get(last)) {
                None => true,
                Some(&last) => x > last,
            };
            if fresh && let Some(slot) = xs.get_mut(n) {
                *slot = x;
                n += 1;
            }
        }
        let xs = xs.get(..n).unwrap_or(&[]);

        let mut out = Self {
            segs: [[Segment::empty(); 4]; M],
            len: 0,
        };
        for pair in xs.windows(2) {
            let &[x0, x1] = pair else { continue };
            let mid = (x0 + x1) * F::of(0.5);
            let mut seg = Segment {
                x0,
                x1,
                w: x1 - x0,
                ..Segment::empty()
            };
            let mut count = 0;
            for (k, (t, &on)) in terms.iter().zip(active).enumerate() {
                if !(on && t.a() < mid && mid < t.d()) {
                    continue;
                }
                let (v0, v1) = t.line_on(x0, x1);
                if count == 0 {
                    (seg.k1, seg.p0, seg.dp, seg.p1) = (k, v0, v1 - v0, v1);
                } else if count == 1 {
                    (seg.k2, seg.q0, seg.dq, seg.q1) = (k, v0, v1 - v0, v1);
                }
                count += 1;
            }
            seg.kind = match count {
                0 => continue,
                1 => Kind::One,
                2 if seg.dp < F::zero() && seg.dq > F::zero() => Kind::Cross,
                2 if seg.dp > F::zero() && seg.dq < F::zero() => {
                    (seg.k1, seg.k2) = (seg.k2, seg.k1);
                    (seg.p0, seg.q0) = (seg.q0, seg.p0);
                    (seg.dp, seg.dq) = (seg.dq, seg.dp);
                    (seg.p1, seg.q1) = (seg.q1, seg.p1);
                    Kind::Cross
                }
                _ => Kind::General,
            };
            if !fast {
                seg.kind = Kind::General;
            }
            seg.pmax = max(seg.p0, seg.p1);
            seg.x0w3 = F::of(3.0) * seg.x0 * seg.w;
            seg.ww = seg.w * seg.w;
            seg.ip = recip_or_zero(seg.dp);
            seg.iq = recip_or_zero(seg.dq);
            seg.tx = (seg.p0 - seg.q0) * recip_or_zero(seg.dq - seg.dp);
            // At most n − 1 <= 4M − 1 segments, so the slot exists.
            if let Some(slot) = out.segs.as_flattened_mut().get_mut(out.len) {
                *slot = seg;
                out.len += 1;
            }
        }
        out
    }

    /// `(2·area, 6·moment)` of the aggregated set for clip levels `levels` (each in `[0, 1]`).
    #[inline(always)]
    pub(crate) fn integrate(&self, terms: &[Term<F>; M], levels: &[F; M]) -> (F, F) {
        let mut sums = (F::zero(), F::zero());
        for s in self.segs.as_flattened().iter().take(self.len) {
            sums = add(s, terms, levels, sums);
        }
        sums
    }

    /// [`Segments::integrate`] of the paper's δKp output, unrolled and written for its two
    /// segments: a unit `Cross` on `[0, x1]` (term `k1` falls from 1 to 0, term `k2` rises from 0
    /// to 1) and then a unit `One` (term `k1` falls from 1 to 0). With the segments in a
    /// constant the compiler folds their kinds and constants into straight-line code.
    ///
    /// The same value, bit for bit, for levels in `[0, 1]` that are never NaN or `-0.0` (every
    /// clip level of a min-AND system is one: see `paper::fixed_levels`): the operations left
    /// out are identities on such values. `paper_kernels_equal_the_general_ones` checks it.
    #[inline(always)]
    pub(crate) fn integrate_paper(&self, levels: &[F; M]) -> (F, F) {
        let segs = self.segs.as_flattened();
        let level = |k: usize| levels.get(k).copied().unwrap_or(F::zero());
        let (Some(c), Some(o)) = (segs.first(), segs.get(1)) else {
            return (F::zero(), F::zero());
        };
        let (a2, t6) = cross_unit(c, level(c.k1), level(c.k2));
        // `add` from zero with `x0 = 0`: `0 + w·a2` and `0 + (0·a2 + w²·t6)`. For a finite
        // `a2`, `0·a2` is a zero, and adding it before the `0 +` changes nothing.
        let (area2, moment6) = (F::zero() + c.w * a2, F::zero() + c.ww * t6);
        let (a2, t6) = one_unit(level(o.k1));
        (area2 + o.w * a2, moment6 + (o.x0w3 * a2 + o.ww * t6))
    }
}

/// `sums` plus segment `s`'s `(2·area, 6·moment)` in `x` (one step of [`Segments::integrate`]).
#[inline(always)]
fn add<F: Real, const M: usize>(
    s: &Segment<F>,
    terms: &[Term<F>; M],
    levels: &[F; M],
    (area2, moment6): (F, F),
) -> (F, F) {
    let level = |k: usize| levels.get(k).copied().unwrap_or(F::zero());
    let (a2, t6) = match s.kind {
        Kind::Empty => return (area2, moment6),
        Kind::One => one(s, level(s.k1)),
        Kind::Cross => cross(s, level(s.k1), level(s.k2)),
        Kind::General => general(s, terms, levels),
    };
    // x = x0 + w·t: ∫μ dx = w∫μ dt, ∫xμ dx = w·x0∫μ dt + w²∫tμ dt.
    (area2 + s.w * a2, moment6 + (s.x0w3 * a2 + s.ww * t6))
}

/// One term: `min(h, l1)` bends only at its clip point `c`. Its value there is
/// `min(h, max(l1(0), l1(1)))` whichever way the line runs (`h` if `c` is inside, the end value
/// if the clip point lies beyond it), so no product on the critical path is needed for it.
#[inline(always)]
fn one<F: Real>(s: &Segment<F>, h: F) -> (F, F) {
    let one = F::one();
    let c = clamp01((h - s.p0) * s.ip);
    let g0 = min(h, s.p0);
    let gc = min(h, s.pmax);
    let g1 = min(h, s.p1);
    let rest = one - c;
    let area2 = c * (g0 + gc) + rest * (gc + g1);
    let moment6 = c * c * (g0 + gc + gc) + rest * (c * (gc + gc + g1) + (gc + g1 + g1));
    (area2, moment6)
}

/// A falling term 1 and a rising term 2; see the module docs.
///
/// The value at the end of the flat part of term 1 is `min(h1, l1(0))`: `h1` if the clip point
/// `a` is positive, `l1(0)` if the line starts below `h1` (then `a = 0`); likewise
/// `min(h2, l2(1))` at the start of the flat part of term 2. Only `l1(t*)` and `l2(t*)` need
/// the meeting point.
#[inline(always)]
fn cross<F: Real>(s: &Segment<F>, h1: F, h2: F) -> (F, F) {
    let (zero, one) = (F::zero(), F::one());
    let c1 = (h1 - s.p0) * s.ip;
    let c2 = (h2 - s.q0) * s.iq;
    let t_l1_h2 = (h2 - s.p0) * s.ip;
    let t_l2_h1 = (h1 - s.q0) * s.iq;
    let bound = if h1 >= h2 { one } else { t_l2_h1 };
    let ts = clamp01(min(bound, max(s.tx, t_l1_h2)));
    // a = clamp(c1, 0, 1) capped at ts, b = clamp(c2, 0, 1) raised to ts.
    let a = min(max(c1, zero), ts);
    let b = max(min(c2, one), ts);
    let fa = min(h1, s.p0);
    let fb = min(h2, s.q1);
    let f1 = s.p0 + ts * s.dp;
    let f2 = s.q0 + ts * s.dq;
    cross_sums([h1, h2], [a, ts, b], [fa, f1, f2, fb])
}

/// The doubled area and six times the moment of a cross segment, from its levels `[h1, h2]`,
/// the clip points and the meeting point `[a, ts, b]` (unit coordinates) and the two lines'
/// values `[fa, f1, f2, fb]` at `a`, `ts` (line 1), `ts` (line 2) and `b`: flat at `h1` up to
/// `a`, trapezoids from `a` to `ts` and from `ts` to `b`, flat at `h2` after `b`. [`cross`] and
/// [`cross_unit`] share it, so both do the same operations in the same order.
#[inline(always)]
fn cross_sums<F: Real>([h1, h2]: [F; 2], [a, ts, b]: [F; 3], [fa, f1, f2, fb]: [F; 4]) -> (F, F) {
    let one = F::one();
    let (d1, s1) = (ts - a, fa + f1);
    let (d2, s2) = (b - ts, f2 + fb);
    let rest = one - b;
    let (h1a, h2r) = (h1 * a, h2 * rest);
    let area2 = (h1a + h1a + d1 * s1) + (d2 * s2 + (h2r + h2r));
    let m1 = d1 * ((a + ts) * s1 + (a * fa + ts * f1));
    let m2 = d2 * ((ts + b) * s2 + (ts * f2 + b * fb));
    let three = F::of(3.0);
    let moment6 = (three * h1a * a + m1) + (m2 + three * h2r * (one + b));
    (area2, moment6)
}

/// [`cross`] of a unit cross (`p0 = 1`, `dp = ip = −1`, `q0 = 0`, `dq = iq = q1 = 1`) for
/// levels in `[0, 1]`, never NaN or `-0.0`: the same bits with the identities left out. There
/// `c1 = −(h1 − 1) ≥ −0` and `c2 = h2 ≤ 1`, so `max(c1, 0) = c1` and `min(c2, 1) = c2`; the
/// meeting point before its clamp is already in `[0, 1]` (`min` of `h1` or 1 and of a value in
/// `[tx, 1]`) and never `-0.0`, so `clamp01` keeps it and `0 + ts·1 = ts`; and
/// `min(h1, 1) = h1`, `min(h2, 1) = h2`.
#[inline(always)]
fn cross_unit<F: Real>(s: &Segment<F>, h1: F, h2: F) -> (F, F) {
    let one = F::one();
    let c1 = (h1 - s.p0) * s.ip;
    let c2 = (h2 - s.q0) * s.iq;
    let t_l1_h2 = (h2 - s.p0) * s.ip;
    let t_l2_h1 = (h1 - s.q0) * s.iq;
    let bound = if h1 >= h2 { one } else { t_l2_h1 };
    let ts = min(bound, max(s.tx, t_l1_h2));
    let a = min(c1, ts);
    let b = max(c2, ts);
    let f1 = s.p0 + ts * s.dp;
    cross_sums([h1, h2], [a, ts, b], [h1, f1, ts, h2])
}

/// [`one`] of a unit falling term (`p0 = pmax = 1`, `dp = ip = −1`, `p1 = 0`) for a level `h`
/// in `[0, 1]`, never NaN or `-0.0`: the same bits with the identities left out. The clip point
/// `clamp01(−(h − 1))` is `1 − h` (round to nearest is symmetric, and the clamp turns the one
/// `-0.0`, at `h = 1`, into `+0.0`); `min(h, 1) = h`, `min(h, 0) = +0`, and `x + 0 = x` for the
/// sums here, which are never `-0.0`.
#[inline(always)]
fn one_unit<F: Real>(h: F) -> (F, F) {
    let one = F::one();
    let c = one - h;
    let rest = one - c;
    let hh = h + h;
    let area2 = c * hh + rest * h;
    let moment6 = c * c * (hh + h) + rest * (c * hh + h);
    (area2, moment6)
}

/// Any number of terms: sort the clip points, walk the envelope of the lines between them.
#[inline(never)]
fn general<F: Real, const M: usize>(
    s: &Segment<F>,
    terms: &[Term<F>; M],
    levels: &[F; M],
) -> (F, F) {
    let zero = F::zero();
    let mid = (s.x0 + s.x1) * F::of(0.5);
    let (mut h, mut v0, mut dv) = ([zero; M], [zero; M], [zero; M]);
    let mut n = 0;
    // `n` counts the terms kept, at most `M`: the slots always exist (`get_mut` instead of
    // indexing leaves no bounds check behind).
    for (t, &level) in terms.iter().zip(levels) {
        if level > zero
            && t.a() < mid
            && mid < t.d()
            && let (Some(hn), Some(v0n), Some(dvn)) = (h.get_mut(n), v0.get_mut(n), dv.get_mut(n))
        {
            let (a, b) = t.line_on(s.x0, s.x1);
            (*hn, *v0n, *dvn) = (level, a, b - a);
            n += 1;
        }
    }

    // Clip points strictly inside (0, 1), sorted by insertion.
    let mut cuts = [zero; M];
    let mut nc = 0;
    for ((&hi, &v0i), &dvi) in h.iter().zip(&v0).zip(&dv).take(n) {
        let (e0, e1) = (v0i - hi, v0i + dvi - hi);
        if (e0 < zero && e1 > zero) || (e0 > zero && e1 < zero) {
            let t = clamp01((hi - v0i) / dvi);
            // `nc` is below the number of lines, so `j <= nc < M`.
            let mut j = nc;
            while j > 0 {
                match cuts.get_mut(j - 1..=j) {
                    Some([before, here]) if *before > t => {
                        *here = *before;
                        j -= 1;
                    }
                    _ => break,
                }
            }
            if let Some(slot) = cuts.get_mut(j) {
                *slot = t;
                nc += 1;
            }
        }
    }

    let (mut area2, mut moment6) = (zero, zero);
    let mut ta = zero;
    for tb in cuts.iter().take(nc).copied().chain([F::one()]) {
        if tb > ta {
            let (a, m) = envelope(&h, &v0, &dv, n, ta, tb);
            area2 = area2 + a;
            moment6 = moment6 + m;
            ta = tb;
        }
    }
    (area2, moment6)
}

/// The integral of the upper envelope of the clipped lines on `[ta, tb]`, where none of them
/// bends: each is the straight segment from `ga` to `gb`. Uses the first `n` lines.
fn envelope<F: Real, const M: usize>(
    h: &[F; M],
    v0: &[F; M],
    dv: &[F; M],
    n: usize,
    ta: F,
    tb: F,
) -> (F, F) {
    let zero = F::zero();
    let n = n.min(M);
    let (mut ga, mut d) = ([zero; M], [zero; M]);
    for i in 0..n {
        ga[i] = min(h[i], v0[i] + ta * dv[i]);
        d[i] = min(h[i], v0[i] + tb * dv[i]) - ga[i];
    }
    if n == 0 {
        return (zero, zero);
    }
    // Start on the highest line at the left end, the steepest among equals.
    let mut cur = 0;
    for i in 1..n {
        if ga[i] > ga[cur] || (ga[i] == ga[cur] && d[i] > d[cur]) {
            cur = i;
        }
    }
    let span = tb - ta;
    let (mut area2, mut moment6) = (zero, zero);
    let mut u = zero;
    // Each switch goes to a strictly steeper line, so there are at most n pieces.
    for _ in 0..n {
        let mut best = F::one();
        let mut next = None;
        for j in 0..n {
            if d[j] > d[cur] {
                let uc = (ga[cur] - ga[j]) / (d[j] - d[cur]);
                if uc < best {
                    best = uc;
                    next = Some(j);
                }
            }
        }
        let end = max(best, u);
        let (fa, fb) = (ga[cur] + u * d[cur], ga[cur] + end * d[cur]);
        let (a, m) = piece(ta + u * span, fa, ta + end * span, fb);
        area2 = area2 + a;
        moment6 = moment6 + m;
        match next {
            Some(j) => (u, cur) = (end, j),
            None => break,
        }
    }
    (area2, moment6)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    fn paper_terms() -> [Term<f64>; 3] {
        [
            Term::triangle(0.0, 0.0, 0.5).unwrap(),
            Term::triangle(0.0, 0.5, 1.0).unwrap(),
            Term::triangle(0.5, 1.0, 1.0).unwrap(),
        ]
    }

    fn centroid<const M: usize>(s: &Segments<f64, M>, t: &[Term<f64>; M], h: &[f64; M]) -> f64 {
        let (a2, m6) = s.integrate(t, h);
        m6 / (3.0 * a2)
    }

    #[test]
    fn paper_output_has_two_cross_segments() {
        let t = paper_terms();
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        assert_eq!(s.len, 2);
        let kinds: Vec<_> = s.segs.as_flattened()[..2].iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [Kind::Cross, Kind::Cross]);
    }

    #[test]
    fn full_levels_give_term_areas() {
        let t = paper_terms();
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        // Only "small" at full height: the shoulder triangle, area 1/4, centroid 1/6.
        let (a2, m6) = s.integrate(&t, &[1.0, 0.0, 0.0]);
        assert!((a2 / 2.0 - 0.25).abs() < 1e-15);
        assert!((m6 / (3.0 * a2) - 1.0 / 6.0).abs() < 1e-15);
        // Everything at full height: max(1 − 2y, 2y) on [0, .5] and its mirror image, area 3/4.
        let (a2, m6) = s.integrate(&t, &[1.0, 1.0, 1.0]);
        assert!((a2 / 2.0 - 0.75).abs() < 1e-15);
        assert!((m6 / (3.0 * a2) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn hand_computed_two_level_case() {
        // small at 0.6, medium at 0.4 (the paper's input (0, -0.8)): 169/410.
        let t = paper_terms();
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        assert!((centroid(&s, &t, &[0.6, 0.4, 0.0]) - 169.0 / 410.0).abs() < 1e-15);
        let g = Segments::new(0.0, 1.0, &t, &[true; _], false);
        assert!((centroid(&g, &t, &[0.6, 0.4, 0.0]) - 169.0 / 410.0).abs() < 1e-15);
    }

    #[test]
    fn terms_beyond_the_universe_are_cut() {
        // A triangle (-1, 0, 1) seen on [0, 1] is the falling half only: centroid 1/3.
        let t = [Term::triangle(-1.0, 0.0, 1.0).unwrap()];
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        assert_eq!(s.len, 1);
        assert!((centroid(&s, &t, &[1.0]) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn overlapping_terms_use_the_general_walk() {
        // Three terms over one segment.
        let t = [
            Term::trapezoid(0.0, 0.0, 1.0, 1.0).unwrap(),
            Term::triangle(0.0, 1.0, 1.0).unwrap(),
            Term::triangle(0.0, 0.0, 1.0).unwrap(),
        ];
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        assert_eq!(s.segs[0][0].kind, Kind::General);
        // Levels 0.2 flat, rising clipped at 0.8, falling clipped at 0.6.
        // μ = max(0.2, min(0.8, t), min(0.6, 1 − t)): 0.6 on [0, 0.4], 1 − t to 0.5, t to 0.8,
        // 0.8 to 1.
        let (a2, m6): (f64, f64) = s.integrate(&t, &[0.2, 0.8, 0.6]);
        let area: f64 = 0.6 * 0.4 + 0.1 * (0.6 + 0.5) / 2.0 + 0.3 * (0.5 + 0.8) / 2.0 + 0.8 * 0.2;
        assert!((a2 / 2.0 - area).abs() < 1e-15, "{} vs {area}", a2 / 2.0);
        let moment: f64 = 0.6 * 0.4 * 0.2
            + 0.1 * (0.4 * (1.2 + 0.5) + 0.5 * (0.6 + 1.0)) / 6.0
            + 0.3 * (0.5 * (1.0 + 0.8) + 0.8 * (0.5 + 1.6)) / 6.0
            + 0.8 * 0.2 * 0.9;
        assert!((m6 / 6.0 - moment).abs() < 1e-15);
    }

    #[test]
    fn inactive_terms_are_left_out() {
        // Without "large", the right half is "medium" alone.
        let t = paper_terms();
        let s = Segments::new(0.0, 1.0, &t, &[true, true, false], true);
        let kinds: Vec<_> = s.segs.as_flattened()[..s.len]
            .iter()
            .map(|s| s.kind)
            .collect();
        assert_eq!(kinds, [Kind::Cross, Kind::One]);
        let full = Segments::new(0.0, 1.0, &t, &[true; 3], true);
        let h = [0.3, 0.7, 0.0];
        let (a, b) = (s.integrate(&t, &h), full.integrate(&t, &h));
        assert!((a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-15);
    }

    /// The paper's kernels give the general ones' bits on the paper's output (its two
    /// segments, unit `Cross` and unit `One`), at every pair of levels from an edge grid and
    /// at random levels, in `f64` and `f32`.
    #[test]
    fn paper_kernels_equal_the_general_ones() {
        fn check<F: Real + core::fmt::Debug>(levels: &[(f64, f64)]) {
            let t = [0.0, 0.5, 1.0].map(|p: f64| {
                let (a, c) = ((p - 0.5).max(0.0), (p + 0.5).min(1.0));
                Term::triangle(F::of(a), F::of(p), F::of(c)).unwrap()
            });
            let s = Segments::new(F::zero(), F::one(), &t, &[true, true, false], true);
            let [c, o] = [s.segs[0][0], s.segs[0][1]];
            assert_eq!((s.len, c.kind, o.kind), (2, Kind::Cross, Kind::One));
            let unit = [c.p0, c.dp, c.ip, c.q0, c.dq, c.iq, c.q1, c.x0, c.x0w3];
            let want = [1.0, -1.0, -1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0].map(F::of);
            assert_eq!(unit, want);
            assert_eq!(
                [o.p0, o.pmax, o.dp, o.ip, o.p1],
                [1.0, 1.0, -1.0, -1.0, 0.0].map(F::of)
            );
            for &(h0, h1) in levels {
                let h = [F::of(h0), F::of(h1), F::zero()];
                let (got, want) = (s.integrate_paper(&h), s.integrate(&t, &h));
                assert_eq!(
                    (got.0.to_f64().to_bits(), got.1.to_f64().to_bits()),
                    (want.0.to_f64().to_bits(), want.1.to_f64().to_bits()),
                    "{h:?}"
                );
            }
        }
        let grid = [
            0.0,
            1e-300,
            1e-30,
            0.1,
            0.25,
            0.3,
            0.5,
            0.7,
            0.75,
            0.9,
            1.0 - 1e-9,
            1.0,
        ];
        let mut levels: Vec<(f64, f64)> = grid.iter().flat_map(|&a| grid.map(|b| (a, b))).collect();
        let mut rng = crate::testing::Rng::new(3);
        levels.extend((0..20_000).map(|_| (rng.unit(), rng.unit())));
        check::<f64>(&levels);
        check::<f32>(&levels);
    }

    #[test]
    fn singletons_have_no_area() {
        let t = [Term::triangle(0.5, 0.5, 0.5).unwrap()];
        let s = Segments::new(0.0, 1.0, &t, &[true; _], true);
        assert_eq!(s.integrate(&t, &[1.0]), (0.0, 0.0));
    }

    /// Output terms with vertices on a 1/16 grid of [0, 1]: shoulders, plateaus, overlaps of
    /// any depth.
    pub(crate) fn grid_terms() -> impl Strategy<Value = [Term<f64>; 4]> {
        proptest::array::uniform4(proptest::array::uniform4(0u8..=16)).prop_map(|vs| {
            vs.map(|mut v| {
                v.sort_unstable();
                let f = v.map(|x| f64::from(x) / 16.0);
                Term::trapezoid(f[0], f[1], f[2], f[3]).unwrap()
            })
        })
    }

    fn levels() -> impl Strategy<Value = [f64; 4]> {
        proptest::array::uniform4(prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// The branch-free kernels agree with the general walk.
        #[test]
        fn fast_kernels_match_the_general_walk(t in grid_terms(), h in levels()) {
            let fast = Segments::new(0.0, 1.0, &t, &[true; _], true).integrate(&t, &h);
            let slow = Segments::new(0.0, 1.0, &t, &[true; _], false).integrate(&t, &h);
            prop_assert!((fast.0 - slow.0).abs() < 1e-14, "{fast:?} {slow:?}");
            prop_assert!((fast.1 - slow.1).abs() < 1e-14, "{fast:?} {slow:?}");
        }

        /// Leaving out terms that keep level 0 changes nothing.
        #[test]
        fn inactive_terms_change_nothing(
            t in grid_terms(),
            h in levels(),
            active in proptest::array::uniform4(any::<bool>()),
        ) {
            let h: [f64; 4] = core::array::from_fn(|k| if active[k] { h[k] } else { 0.0 });
            let pruned = Segments::new(0.0, 1.0, &t, &active, true).integrate(&t, &h);
            let full = Segments::new(0.0, 1.0, &t, &[true; 4], false).integrate(&t, &h);
            prop_assert!((pruned.0 - full.0).abs() < 1e-14, "{pruned:?} {full:?}");
            prop_assert!((pruned.1 - full.1).abs() < 1e-14, "{pruned:?} {full:?}");
        }

        /// A Ruspini partition with random peaks exercises only `Cross` segments.
        #[test]
        fn random_partitions_match_the_general_walk(
            mut p in proptest::array::uniform3(0.05f64..0.95),
            h in proptest::array::uniform5(0.0f64..=1.0),
        ) {
            p.sort_by(f64::total_cmp);
            let peaks = [0.0, p[0], p[1], p[2], 1.0];
            let t: [Term<f64>; 5] = core::array::from_fn(|i| {
                let a = peaks[i.saturating_sub(1)];
                let c = peaks[(i + 1).min(4)];
                Term::triangle(a, peaks[i], c).unwrap()
            });
            let fast = Segments::new(0.0, 1.0, &t, &[true; _], true);
            prop_assert!(fast.segs.as_flattened()[..fast.len].iter().all(|s| s.kind == Kind::Cross));
            let slow = Segments::new(0.0, 1.0, &t, &[true; _], false);
            let (f, s) = (fast.integrate(&t, &h), slow.integrate(&t, &h));
            prop_assert!((f.0 - s.0).abs() < 1e-14 && (f.1 - s.1).abs() < 1e-14, "{f:?} {s:?}");
        }
    }
}
