//! Linguistic variables: a universe `[lo, hi]` and `N` terms.
//!
//! Fuzzification clamps the input into the universe first, so `x < lo` is read as `lo` and
//! `x > hi` (also `+∞`) as `hi`. A NaN input has membership `0` in every term: no rule that uses
//! the variable can fire, and a system with no other rule reports "no rule fired" (`None`, or the
//! configured fallback) rather than a number.

use core::fmt;

use crate::membership::Term;
use crate::real::{Real, clamp};

/// Why a linguistic variable was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// The named bound (`"lo"` or `"hi"`) is NaN or infinite.
    NonFinite(&'static str),
    /// `hi <= lo`, or `hi − lo` overflows: the universe has no width.
    EmptyUniverse,
    /// A bound is larger in magnitude than [`max_universe`]: the exact centroid's moments
    /// (products of a position and a width, summed over the segments) would overflow.
    Magnitude(&'static str),
}

/// The largest magnitude of a universe bound: `√F::MAX / 256` (about 5.2e151 for `f64`,
/// 7.2e16 for `f32`).
///
/// The exact centroid sums, per segment, `3·x₀·w·a` and `w²·t` with `|x₀|, w ≤ 2·max` and
/// `a ≤ 2`, `t ≤ 6`: each term stays below `F::MAX / 1000`, so the sum over any number of
/// segments a system of this crate can have stays finite, and the result inside the universe.
pub fn max_universe<F: Real>() -> F {
    F::max_value().sqrt() / F::of(256.0)
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite(b) => write!(f, "universe bound `{b}` is not finite"),
            Self::EmptyUniverse => f.write_str("universe needs lo < hi with a finite width"),
            Self::Magnitude(b) => write!(
                f,
                "universe bound `{b}` is beyond ±√MAX/256 of its float type (5.2e151 for f64, \
                 7.2e16 for f32), where the exact centroid would overflow"
            ),
        }
    }
}

impl core::error::Error for Error {}

/// A linguistic variable with universe `[lo, hi]` and `N` terms (indexed `0..N`).
///
/// Terms may reach beyond the universe; only the part inside it is ever used, because inputs are
/// clamped and outputs are defuzzified over the universe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable<F, const N: usize> {
    pub(crate) lo: F,
    pub(crate) hi: F,
    pub(crate) terms: [Term<F>; N],
}

impl<F: Real, const N: usize> Variable<F, N> {
    /// A variable on `[lo, hi]`; `N` must be at least 1 (checked at compile time).
    ///
    /// ```
    /// use twinworm_fuzzy::{Term, Variable};
    /// let error = Variable::new(0.0, 1.0, [
    ///     Term::triangle(0.0, 0.0, 0.5)?,
    ///     Term::triangle(0.0, 0.5, 1.0)?,
    ///     Term::triangle(0.5, 1.0, 1.0)?,
    /// ])?;
    /// assert_eq!(error.fuzzify(0.25), [0.5, 0.5, 0.0]);
    /// assert_eq!(error.fuzzify(7.0), [0.0, 0.0, 1.0]); // clamped to hi
    /// assert_eq!(error.fuzzify(f64::NAN), [0.0; 3]);   // no membership at all
    /// # Ok::<(), Box<dyn core::error::Error>>(())
    /// ```
    pub fn new(lo: F, hi: F, terms: [Term<F>; N]) -> Result<Self, Error> {
        const { assert!(N > 0, "a linguistic variable needs at least one term") };
        if !lo.is_finite() {
            return Err(Error::NonFinite("lo"));
        }
        if !hi.is_finite() {
            return Err(Error::NonFinite("hi"));
        }
        if !(hi > lo && (hi - lo).is_finite()) {
            return Err(Error::EmptyUniverse);
        }
        let limit = max_universe::<F>();
        if lo.abs() > limit {
            return Err(Error::Magnitude("lo"));
        }
        if hi.abs() > limit {
            return Err(Error::Magnitude("hi"));
        }
        Ok(Self::from_valid(lo, hi, terms))
    }

    /// A variable from bounds already known to be valid (finite, `lo < hi`).
    pub(crate) fn from_valid(lo: F, hi: F, terms: [Term<F>; N]) -> Self {
        const { assert!(N > 0, "a linguistic variable needs at least one term") };
        Self { lo, hi, terms }
    }

    /// Lower end of the universe.
    pub fn lo(&self) -> F {
        self.lo
    }

    /// Upper end of the universe.
    pub fn hi(&self) -> F {
        self.hi
    }

    /// The terms, in index order.
    pub fn terms(&self) -> &[Term<F>; N] {
        &self.terms
    }

    /// `x` clamped into `[lo, hi]`; NaN stays NaN.
    #[inline]
    pub fn clamp(&self, x: F) -> F {
        clamp(x, self.lo, self.hi)
    }

    /// The membership of `x` in every term, after clamping into the universe; all `0` for NaN.
    #[inline]
    pub fn fuzzify(&self, x: F) -> [F; N] {
        let x = self.clamp(x);
        let mut out = [F::zero(); N];
        for (o, t) in out.iter_mut().zip(&self.terms) {
            *o = t.membership(x);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;
    use proptest::prelude::*;

    /// Found by the `fuzzy_engine` fuzz target: an output universe near −1e165 made the exact
    /// centroid's moment `3·x₀·w` overflow to −∞ and the result NaN. Such a universe is
    /// refused now; the largest one accepted gives a finite centroid inside it.
    #[test]
    fn universes_whose_centroid_moments_would_overflow_are_refused() {
        let t = Term::triangle(-1.0, 0.0, 1.0).unwrap();
        assert_eq!(
            Variable::new(-8.28e165, -5.97e143, [t]),
            Err(Error::Magnitude("lo"))
        );
        assert_eq!(Variable::new(0.0, 1e160, [t]), Err(Error::Magnitude("hi")));
        assert_eq!(
            Variable::new(-1e20f32, 0.0, [Term::triangle(-1.0, 0.0, 1.0).unwrap()]),
            Err(Error::Magnitude("lo"))
        );
        let m = max_universe::<f64>();
        let wide = Term::trapezoid(-m, -m, m, m).unwrap();
        let out = crate::Output::new(Variable::new(-m, m, [wide]).unwrap());
        let y = out.centroid(&[1.0]).unwrap();
        // The set is the whole universe at level 1: its centroid is the middle, 0, up to the
        // rounding of moments of size ~m².
        assert!(y.is_finite() && y.abs() <= 1e-6 * m, "{y}");
        let right = Term::trapezoid(0.0, 0.0, m, m).unwrap();
        let out = crate::Output::new(Variable::new(-m, m, [right]).unwrap());
        let y = out.centroid(&[0.5]).unwrap();
        assert!((y / m - 0.5).abs() < 1e-12, "{y}");
    }

    #[test]
    fn rejects_bad_universes() {
        let t = [Term::triangle(0.0, 0.5, 1.0).unwrap()];
        assert_eq!(Variable::new(f64::NAN, 1.0, t), Err(Error::NonFinite("lo")));
        assert_eq!(
            Variable::new(0.0, f64::INFINITY, t),
            Err(Error::NonFinite("hi"))
        );
        assert_eq!(Variable::new(1.0, 1.0, t), Err(Error::EmptyUniverse));
        assert_eq!(Variable::new(2.0, 1.0, t), Err(Error::EmptyUniverse));
        assert_eq!(
            Variable::new(-f64::MAX, f64::MAX, t),
            Err(Error::EmptyUniverse)
        );
        assert_eq!(
            Error::NonFinite("hi").to_string(),
            "universe bound `hi` is not finite"
        );
    }

    #[test]
    fn out_of_range_inputs_clamp() {
        let v = paper::velocity::<f64>();
        assert_eq!(v.fuzzify(-3.0), v.fuzzify(-1.0));
        assert_eq!(v.fuzzify(f64::NEG_INFINITY), [1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(v.fuzzify(f64::INFINITY), [0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(v.fuzzify(1.5), v.fuzzify(1.0));
    }

    #[test]
    fn nan_input_has_no_membership() {
        assert_eq!(paper::velocity::<f64>().fuzzify(f64::NAN), [0.0; 5]);
        assert_eq!(paper::error::<f32>().fuzzify(f32::NAN), [0.0; 3]);
    }

    #[test]
    fn paper_velocity_terms_peak_where_the_paper_puts_them() {
        let v = paper::velocity::<f64>();
        for (i, peak) in [-1.0, -0.5, 0.0, 0.5, 1.0].into_iter().enumerate() {
            let mut want = [0.0; 5];
            want[i] = 1.0;
            assert_eq!(v.fuzzify(peak), want, "peak {peak}");
        }
        assert_eq!(
            v.fuzzify(-0.8),
            [0.6000000000000001, 0.3999999999999999, 0.0, 0.0, 0.0]
        );
    }

    proptest! {
        /// The paper's sets form a triangular partition: the degrees sum to 1 everywhere.
        #[test]
        fn paper_partitions_sum_to_one(e in -0.5f64..1.5, v in -1.5f64..1.5) {
            let se: f64 = paper::error::<f64>().fuzzify(e).iter().sum();
            let sv: f64 = paper::velocity::<f64>().fuzzify(v).iter().sum();
            prop_assert!((se - 1.0).abs() < 1e-15 && (sv - 1.0).abs() < 1e-15, "{se} {sv}");
        }

        #[test]
        fn degrees_are_within_unit_interval(x in proptest::num::f64::ANY) {
            for d in paper::velocity::<f64>().fuzzify(x) {
                prop_assert!((0.0..=1.0).contains(&d));
            }
        }
    }
}
