//! The output variable and defuzzification: exact centroid, sampled centroid, weighted average.
//!
//! Given the clip level `h_k ∈ [0, 1]` of every output term, the aggregated set is
//! `μ(y) = max_k min(h_k, μ_k(y))` on the universe `[lo, hi]`, and
//!
//! * [`Defuzzifier::Centroid`] (default) returns `∫ y μ dy / ∫ μ dy` exactly (see the `centroid`
//!   module for the closed form);
//! * [`Defuzzifier::Sampled`] returns the same ratio as a Riemann sum over `N` points spaced
//!   evenly over the universe, both ends included, `Σ yᵢ μ(yᵢ) / Σ μ(yᵢ)`, which is what MATLAB,
//!   scikit-fuzzy and fuzzylite compute (their error is `O(1/N)`);
//! * [`Defuzzifier::WeightedAverage`] returns `Σ h_k c_k / Σ h_k` with `c_k` the centroid of the
//!   (unclipped) term `k` over the universe (of the whole term when it lies inside): cheap,
//!   and exact for symmetric terms that do not overlap.
//!
//! When no rule fired (all `h_k = 0`) every method returns `None`; it never returns NaN or a
//! made-up mid-range value. If rules fired but the aggregated set has no area inside the universe
//! (only singleton terms `a == d`, or terms outside the universe, fired), the centroid methods
//! return the weighted average instead. Every result lies in `[lo, hi]`.

use crate::centroid::Segments;
use crate::membership::Term;
use crate::real::{Real, clamp, clamp01, max, min};
use crate::variable::Variable;

/// How the aggregated output set becomes a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Defuzzifier {
    /// Exact centroid, in closed form.
    #[default]
    Centroid,
    /// Centroid sampled at `points` evenly spaced points over the universe, ends included
    /// (`points >= 2`; smaller values are read as 2 by [`Output::sampled_centroid`] and rejected
    /// when a system is built).
    Sampled {
        /// Number of sample points.
        points: u32,
    },
    /// Weighted average of the term centroids (each over the universe).
    WeightedAverage,
}

/// An output variable, prepared for defuzzification (its segments are sorted once here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<F, const M: usize> {
    pub(crate) variable: Variable<F, M>,
    pub(crate) centroids: [F; M],
    pub(crate) segments: Segments<F, M>,
}

impl<F: Real, const M: usize> Output<F, M> {
    /// Prepares `variable` for defuzzification.
    ///
    /// ```
    /// use twinworm_fuzzy::{Defuzzifier, Output, Term, Variable};
    /// let dkp = Output::new(Variable::new(0.0, 1.0, [
    ///     Term::<f64>::triangle(0.0, 0.0, 0.5)?,
    ///     Term::triangle(0.0, 0.5, 1.0)?,
    ///     Term::triangle(0.5, 1.0, 1.0)?,
    /// ])?);
    /// let y = dkp.defuzzify(&[0.6, 0.4, 0.0], Defuzzifier::Centroid).ok_or("no rule fired")?;
    /// assert!((y - 169.0 / 410.0).abs() < 1e-15);
    /// assert_eq!(dkp.centroid(&[0.0; 3]), None);
    /// # Ok::<(), Box<dyn core::error::Error>>(())
    /// ```
    pub fn new(variable: Variable<F, M>) -> Self {
        Self::with_active(variable, &[true; M])
    }

    /// An output whose terms marked `false` are known to keep level 0 (no rule concludes them
    /// with a positive weight): they are left out of the exact centroid's segments, which makes
    /// it cheaper. The systems of this crate build their outputs so; a positive level of an
    /// inactive term is ignored by [`Defuzzifier::Centroid`] (the other methods still see it).
    ///
    /// ```
    /// use twinworm_fuzzy::{Output, paper};
    /// let all = Output::new(paper::delta_kp::<f64>());
    /// let two = Output::with_active(paper::delta_kp::<f64>(), &[true, true, false]);
    /// let levels = [0.6, 0.4, 0.0];
    /// assert_eq!(two.centroid(&levels), all.centroid(&levels));
    /// ```
    pub fn with_active(variable: Variable<F, M>, active: &[bool; M]) -> Self {
        let terms = variable.terms();
        Self {
            // The centroid of each term over the universe (a foot far outside must not drag
            // it to the edge); a term with no area inside has none: NaN marks it, and
            // `weighted` leaves it out.
            centroids: terms.map(|t| t.centroid_within(variable.lo(), variable.hi())),
            segments: Segments::new(variable.lo(), variable.hi(), terms, active, true),
            variable,
        }
    }

    /// The output variable.
    pub fn variable(&self) -> &Variable<F, M> {
        &self.variable
    }

    /// The aggregated membership `μ(y) = max_k min(h_k, μ_k(y))` (levels clamped into `[0, 1]`,
    /// NaN levels read as 0).
    pub fn membership(&self, levels: &[F; M], y: F) -> F {
        aggregate(self.variable.terms(), &levels.map(clamp01), y)
    }

    /// Defuzzifies with `method`; `None` if no level is positive.
    #[inline]
    pub fn defuzzify(&self, levels: &[F; M], method: Defuzzifier) -> Option<F> {
        self.defuzzify_valid(&levels.map(clamp01), method)
    }

    /// [`Output::defuzzify`] for levels already in `[0, 1]` (as inference produces them).
    #[inline(always)]
    pub(crate) fn defuzzify_valid(&self, levels: &[F; M], method: Defuzzifier) -> Option<F> {
        match method {
            Defuzzifier::Centroid => self.centroid_valid(levels),
            Defuzzifier::Sampled { points } => self.sampled_centroid(levels, points),
            Defuzzifier::WeightedAverage => self.weighted(levels),
        }
    }

    /// The exact centroid; `None` if no level is positive.
    pub fn centroid(&self, levels: &[F; M]) -> Option<F> {
        self.centroid_valid(&levels.map(clamp01))
    }

    #[inline(always)]
    fn centroid_valid(&self, levels: &[F; M]) -> Option<F> {
        let (area2, moment6) = self.segments.integrate(self.variable.terms(), levels);
        if area2 > F::zero() {
            Some(self.within(moment6 / (F::of(3.0) * area2)))
        } else {
            self.weighted(levels)
        }
    }

    /// The centroid sampled at `points` (at least 2) evenly spaced points over the universe, ends
    /// included; `None` if no level is positive.
    pub fn sampled_centroid(&self, levels: &[F; M], points: u32) -> Option<F> {
        let levels = levels.map(clamp01);
        let n = points.max(2);
        let (lo, hi) = (self.variable.lo(), self.variable.hi());
        let step = (hi - lo) / F::of(f64::from(n - 1));
        let terms = self.variable.terms();
        let (mut sum, mut moment) = (F::zero(), F::zero());
        for i in 0..n {
            let y = if i + 1 == n {
                hi
            } else {
                lo + F::of(f64::from(i)) * step
            };
            let mu = aggregate(terms, &levels, y);
            sum = sum + mu;
            moment = moment + y * mu;
        }
        if sum > F::zero() {
            Some(self.within(moment / sum))
        } else {
            self.weighted(&levels)
        }
    }

    /// The weighted average of the term centroids, `Σ h_k c_k / Σ h_k`, clamped into the
    /// universe, over the terms that reach into the universe; `None` if none of them has a
    /// positive level (a rule whose consequent lies wholly outside the universe fires
    /// nothing).
    pub fn weighted_average(&self, levels: &[F; M]) -> Option<F> {
        self.weighted(&levels.map(clamp01))
    }

    fn weighted(&self, levels: &[F; M]) -> Option<F> {
        let (mut sum, mut moment) = (F::zero(), F::zero());
        for (&h, &c) in levels.iter().zip(&self.centroids) {
            // Terms that did not fire, or lie outside the universe, add nothing (and never
            // `0 · ∞`).
            if h.partial_cmp(&F::zero()) != Some(core::cmp::Ordering::Greater) || c.is_nan() {
                continue;
            }
            sum = sum + h;
            moment = moment + h * c;
        }
        (sum > F::zero()).then(|| self.within(moment / sum))
    }

    fn within(&self, y: F) -> F {
        clamp(y, self.variable.lo(), self.variable.hi())
    }
}

impl<F: Real> Output<F, 3> {
    /// [`Output::centroid_valid`] of the paper's δKp output (three terms, two segments since
    /// "large" is unused), unrolled: the same bits (the integral leaves out only operations
    /// that are identities on clip levels, see `Segments::integrate_paper`), and with the
    /// output in a constant every value folds ([`crate::paper::Fixed2`]).
    #[inline(always)]
    pub(crate) fn paper_centroid(&self, levels: &[F; 3]) -> Option<F> {
        let (area2, moment6) = self.segments.integrate_paper(levels);
        if area2 > F::zero() {
            Some(self.within(moment6 / (F::of(3.0) * area2)))
        } else {
            let (sum, moment) = self.paper_weighted(levels);
            (sum > F::zero()).then(|| self.within(moment / sum))
        }
    }

    /// [`Output::paper_centroid`] without branches, NaN for `None`: both quotients' operands
    /// are computed and selected, and one division is made, so that a loop over many inputs
    /// vectorises. The same operations on the same values, so the same bits.
    #[inline(always)]
    pub(crate) fn paper_centroid_or_nan(&self, levels: &[F; 3]) -> F {
        let (area2, moment6) = self.segments.integrate_paper(levels);
        let (sum, moment) = self.paper_weighted(levels);
        let exact = area2 > F::zero();
        let numerator = if exact { moment6 } else { moment };
        let denominator = if exact { F::of(3.0) * area2 } else { sum };
        let y = self.within(numerator / denominator);
        if exact || sum > F::zero() {
            y
        } else {
            F::nan()
        }
    }

    /// `weighted`'s sum of levels and moment, unrolled (every level is finite and not
    /// negative here, and every centroid finite).
    #[inline(always)]
    fn paper_weighted(&self, levels: &[F; 3]) -> (F, F) {
        let [c0, c1, c2] = self.centroids;
        let [h0, h1, h2] = *levels;
        let sum = ((F::zero() + h0) + h1) + h2;
        let moment = ((F::zero() + h0 * c0) + h1 * c1) + h2 * c2;
        (sum, moment)
    }
}

/// `max_k min(h_k, μ_k(y))`.
#[inline(always)]
fn aggregate<F: Real, const M: usize>(terms: &[Term<F>; M], levels: &[F; M], y: F) -> F {
    let mut mu = F::zero();
    for (t, &h) in terms.iter().zip(levels) {
        mu = max(mu, min(h, t.membership(y)));
    }
    mu
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{Rng, reference_centroid};
    use proptest::prelude::*;

    fn paper_output() -> Output<f64, 3> {
        Output::new(crate::paper::delta_kp())
    }

    #[test]
    fn no_level_means_none_for_every_method() {
        let o = paper_output();
        for m in [
            Defuzzifier::Centroid,
            Defuzzifier::Sampled { points: 101 },
            Defuzzifier::WeightedAverage,
        ] {
            assert_eq!(o.defuzzify(&[0.0; 3], m), None);
            assert_eq!(o.defuzzify(&[f64::NAN, -1.0, 0.0], m), None);
        }
    }

    #[test]
    fn sampled_centroid_follows_the_linspace_convention() {
        let o = paper_output();
        // Only "large" at full height: samples 0, 0.5, 1 see μ = 0, 0, 1.
        assert_eq!(o.sampled_centroid(&[0.0, 0.0, 1.0], 3), Some(1.0));
        // Five points: 0, .25, .5, .75, 1 with μ = 0, 0, 0, .5, 1: (0.375 + 1)/1.5.
        let y = o.sampled_centroid(&[0.0, 0.0, 1.0], 5).unwrap();
        assert!((y - 1.375 / 1.5).abs() < 1e-15);
        // Fewer than 2 points are read as 2 (the ends).
        assert_eq!(o.sampled_centroid(&[0.0, 0.0, 1.0], 0), Some(1.0));
        // 1001 points approach the exact value with an O(1/N) error.
        let exact = o.centroid(&[0.6, 0.4, 0.0]).unwrap();
        let s = o.sampled_centroid(&[0.6, 0.4, 0.0], 1001).unwrap();
        assert!(
            (s - exact).abs() < 1e-3 && (s - exact).abs() > 1e-9,
            "{s} vs {exact}"
        );
    }

    #[test]
    fn weighted_average_of_term_centroids() {
        let o = paper_output();
        let y = o.weighted_average(&[0.5, 0.5, 0.0]).unwrap();
        assert!((y - (1.0 / 6.0 + 0.5) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn zero_area_fired_output_falls_back_to_weighted_average() {
        let v = Variable::new(
            0.0,
            1.0,
            [
                Term::triangle(0.25, 0.25, 0.25).unwrap(),
                Term::triangle(0.0, 0.5, 1.0).unwrap(),
            ],
        )
        .unwrap();
        let o = Output::new(v);
        assert_eq!(o.centroid(&[1.0, 0.0]), Some(0.25));
        assert_eq!(o.sampled_centroid(&[1.0, 0.0], 4), Some(0.25));
    }

    /// A consequent wholly outside the universe, beside an unused term with a far foot:
    /// no method may return NaN (`0 · -∞` in the weighted average) or the universe's edge.
    #[test]
    fn consequent_outside_the_universe_fires_nothing() {
        let v = Variable::new(
            0.0,
            1.0,
            [
                Term::triangle(2.0, 3.0, 4.0).unwrap(),
                Term::trapezoid(-1e200, 0.5, 0.9, 1.0).unwrap(),
            ],
        )
        .unwrap();
        let o = Output::<f64, 2>::new(v);
        for m in [
            Defuzzifier::Centroid,
            Defuzzifier::Sampled { points: 101 },
            Defuzzifier::WeightedAverage,
        ] {
            assert_eq!(o.defuzzify(&[0.7, 0.0], m), None, "{m:?}");
        }
        let y: f64 = o.weighted_average(&[0.7, 0.5]).unwrap();
        assert!(y.is_finite() && (0.0..=1.0).contains(&y), "{y}");
    }

    #[test]
    fn aggregated_membership_is_max_of_clipped_terms() {
        let o = paper_output();
        assert_eq!(o.membership(&[0.6, 0.4, 0.0], 0.0), 0.6);
        assert_eq!(o.membership(&[0.6, 0.4, 0.0], 0.5), 0.4);
        assert!((o.membership(&[0.6, 0.4, 0.0], 0.9) - 0.2).abs() < 1e-15);
        assert_eq!(o.membership(&[2.0, 0.0, 0.0], 0.0), 1.0);
    }

    /// Random output variables with vertices on a 1/16 grid of [0, 1] (shoulders, plateaus,
    /// deep overlaps) against the independent reference integral.
    #[test]
    fn exact_centroid_matches_reference_on_random_outputs() {
        let mut rng = Rng::new(0x5eed_0002);
        let mut worst = 0.0f64;
        let mut cases = 0;
        while cases < 200 {
            let terms: [Term<f64>; 4] = core::array::from_fn(|_| {
                let mut v = [0u32; 4].map(|_| rng.below(17));
                v.sort_unstable();
                let f = v.map(|x| f64::from(x) / 16.0);
                Term::trapezoid(f[0], f[1], f[2], f[3]).unwrap()
            });
            let levels: [f64; 4] = core::array::from_fn(|_| match rng.below(4) {
                0 => 0.0,
                1 => 1.0,
                _ => rng.unit(),
            });
            let o = Output::new(Variable::new(0.0, 1.0, terms).unwrap());
            let params = terms.map(|t| t.vertices());
            let Some(reference) = reference_centroid(&params, &levels, 0.0, 1.0) else {
                continue;
            };
            let exact = o.centroid(&levels).unwrap();
            worst = worst.max((exact - reference).abs());
            cases += 1;
        }
        println!("random outputs: max |exact - reference| = {worst:.3e} over {cases} cases");
        assert!(worst < 1e-9, "{worst}");
    }

    proptest! {
        #[test]
        fn every_method_stays_inside_the_universe(
            t in crate::centroid::tests::grid_terms(),
            h in proptest::array::uniform4(0.0f64..=1.0),
            lo in -1.0f64..0.5,
        ) {
            // A universe that may cut the terms on the left.
            let o = Output::new(Variable::new(lo, 1.0, t).unwrap());
            for m in [Defuzzifier::Centroid, Defuzzifier::Sampled { points: 64 }, Defuzzifier::WeightedAverage] {
                if let Some(y) = o.defuzzify(&h, m) {
                    prop_assert!((lo..=1.0).contains(&y), "{m:?}: {y}");
                }
            }
        }
    }
}
