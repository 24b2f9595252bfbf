//! Test helpers: a seeded PRNG, float comparison and an independent reference integral.
//!
//! The reference centroid shares no code with the engine: it evaluates trapezoids from their raw
//! parameters with divisions, samples the aggregated set at the midpoints of `2^20` cells and
//! integrates it with the midpoint rule. Where the samples show a bend nearby (a non-zero second
//! difference) the cell is re-integrated with `2^10` sub-cells; elsewhere `μ` is linear and the
//! midpoint rule is exact for `∫μ`, and exact for `∫yμ` after the `h³/12·μ'` correction. Cell
//! boundaries are dyadic, so jumps at shoulders on a dyadic grid never fall inside a sample.

/// SplitMix64: a tiny, seeded, reproducible generator.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `0..n`.
    pub(crate) fn below(&mut self, n: u32) -> u32 {
        (((self.next_u64() >> 32) * u64::from(n)) >> 32) as u32
    }
}

/// `|a − b| <= atol + rtol·|b|`.
pub(crate) fn isclose(a: f64, b: f64, rtol: f64, atol: f64) -> bool {
    (a - b).abs() <= atol + rtol * b.abs()
}

/// Trapezoid `(a, b, c, d)` membership straight from its definition.
pub(crate) fn trapezoid(p: &[f64; 4], x: f64) -> f64 {
    let [a, b, c, d] = *p;
    if x < a || x > d {
        0.0
    } else if x < b {
        (x - a) / (b - a)
    } else if x <= c {
        1.0
    } else {
        (d - x) / (d - c)
    }
}

/// Neumaier's compensated sum.
#[derive(Default)]
struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    fn value(&self) -> f64 {
        self.s + self.c
    }
}

/// Centroid of `max_k min(levels[k], trapezoid_k(y))` over `[lo, hi]`, integrated
/// independently of the engine; `None` for zero area.
///
/// The samples are never taken at a vertex if the vertices lie on a dyadic grid of the universe
/// coarser than the cells (as in every test), so the closed-form
/// `max(0, min(1, (y − a)/(b − a), (d − y)/(d − c)))` is evaluated in its open pieces only.
pub(crate) fn reference_centroid(
    params: &[[f64; 4]],
    levels: &[f64],
    lo: f64,
    hi: f64,
) -> Option<f64> {
    const CELLS: usize = 1 << 20;
    const BLOCK: usize = 1 << 12;
    const SUB: usize = 1 << 10;
    const BEND: f64 = 1e-12;
    // (a, 1/(b − a), d, 1/(d − c), level); a shoulder has an infinite slope.
    // Terms at level 0 add nothing to the maximum and are left out.
    let terms: Vec<[f64; 5]> = params
        .iter()
        .zip(levels)
        .filter(|&(_, &h)| h > 0.0)
        .map(|(&[a, b, c, d], &h)| [a, 1.0 / (b - a), d, 1.0 / (d - c), h])
        .collect();
    // Plain compare-and-select (NaN never occurs away from the vertices): it vectorises.
    let lt = |x: f64, y: f64| if x < y { x } else { y };
    let gt = |x: f64, y: f64| if x > y { x } else { y };
    let one = |y: f64, &[a, ir, d, ifall, h]: &[f64; 5]| {
        lt(gt(lt(lt((y - a) * ir, (d - y) * ifall), 1.0), 0.0), h)
    };
    let mu = |y: f64| terms.iter().fold(0.0f64, |m, t| gt(m, one(y, t)));
    let h = (hi - lo) / CELLS as f64;
    let (mut area, mut moment) = (Sum::default(), Sum::default());
    // Samples of one block of cells plus two on each side (for the second differences).
    let mut ys = [0.0f64; BLOCK + 4];
    let mut f = [0.0f64; BLOCK + 4];
    let mut bend = [0.0f64; BLOCK + 2];
    let mut mask = [0.0f64; BLOCK];
    let mut refine = Vec::new();
    // Sample j of a block starting at cell `start` lies at lo + start·h + offsets[j].
    let offsets: Vec<f64> = (0..BLOCK + 4).map(|j| (j as f64 - 1.5) * h).collect();
    for start in (0..CELLS).step_by(BLOCK) {
        let base = lo + start as f64 * h;
        for (y, &o) in ys.iter_mut().zip(&offsets) {
            *y = base + o;
        }
        f.fill(0.0);
        for t in &terms {
            for (o, &y) in f.iter_mut().zip(&ys) {
                *o = gt(*o, one(y, t));
            }
        }
        // bend[i] is the second difference at sample i + 1.
        for (b, w) in bend.iter_mut().zip(f.windows(3)) {
            *b = (w[0] - 2.0 * w[1] + w[2]).abs();
        }
        // Cell k (sample k + 2) counts as linear if no second difference next to it is bent.
        for (m, w) in mask.iter_mut().zip(bend.windows(3)) {
            *m = if gt(gt(w[0], w[1]), w[2]) <= BEND {
                1.0
            } else {
                0.0
            };
        }
        // The samples beyond the universe say nothing: the two cells at each end are refined.
        if start == 0 {
            mask[..2].fill(0.0);
        }
        if start + BLOCK == CELLS {
            mask[BLOCK - 2..].fill(0.0);
        }
        // Where μ is linear around a cell the midpoint rule is exact for ∫μ, and for ∫yμ after
        // the correction h³/12·μ' with μ' = (f[j+1] − f[j−1])/(2h). Eight partial sums keep the
        // add chains independent (and each sums only BLOCK/8 terms).
        let (mut acc_a, mut acc_m) = ([0.0f64; 8], [0.0f64; 8]);
        let slope = h / 24.0;
        let rows = mask
            .chunks_exact(8)
            .zip(f[2..].chunks_exact(8))
            .zip(f[1..].chunks_exact(8).zip(f[3..].chunks_exact(8)))
            .zip(ys[2..].chunks_exact(8));
        for (((m, fj), (fl, fr)), y) in rows {
            for l in 0..8 {
                acc_a[l] += m[l] * fj[l];
                acc_m[l] += m[l] * (y[l] * fj[l] + slope * (fr[l] - fl[l]));
            }
        }
        if mask.contains(&0.0) {
            refine.extend((0..BLOCK).filter(|&k| mask[k] == 0.0).map(|k| start + k));
        }
        area.add(h * acc_a.iter().sum::<f64>());
        moment.add(h * acc_m.iter().sum::<f64>());
    }
    let hs = h / SUB as f64;
    for i in refine {
        let x0 = lo + i as f64 * h;
        let (mut a, mut m) = (0.0, 0.0);
        for j in 0..SUB {
            let y = x0 + (j as f64 + 0.5) * hs;
            let v = mu(y);
            a += v;
            m += y * v;
        }
        area.add(hs * a);
        moment.add(hs * m);
    }
    let (a, m) = (area.value(), moment.value());
    (a > 0.0).then(|| m / a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_integral_of_known_shapes() {
        // A right shoulder at full height: centroid 5/6.
        let c = reference_centroid(&[[0.5, 1.0, 1.0, 1.0]], &[1.0], 0.0, 1.0).unwrap();
        assert!((c - 5.0 / 6.0).abs() < 1e-13, "{c}");
        // An interior rectangle with jumps at 1/4 and 1/2: centroid 3/8.
        let c = reference_centroid(&[[0.25, 0.25, 0.5, 0.5]], &[0.7], 0.0, 1.0).unwrap();
        assert!((c - 0.375).abs() < 1e-13, "{c}");
        assert_eq!(
            reference_centroid(&[[0.0, 0.5, 0.5, 1.0]], &[0.0], 0.0, 1.0),
            None
        );
    }

    #[test]
    fn rng_is_reproducible_and_in_range() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        for _ in 0..1000 {
            let x = a.unit();
            assert_eq!(x, b.unit());
            assert!((0.0..1.0).contains(&x));
            assert!(a.below(5) < 5);
            b.below(5);
        }
        assert!(isclose(1.0, 1.0 + 1e-12, 1e-9, 0.0));
    }
}
