//! Two-input Mamdani systems over a 2-D rule table.

use crate::defuzz::Output;
use crate::engine::{Cell, aggregate, group};
use crate::real::Real;
use crate::rules::RuleTable2;
use crate::system::{And, Config, Error, check_config, check_consequent, check_weight, finish};
use crate::variable::Variable;

/// A Mamdani system with inputs `A` (`NA` terms) and `B` (`NB` terms), output `M` terms, and
/// rules `IF A is i AND B is j THEN y is table[i][j]`.
///
/// The firing strength of cell `(i, j)` is `w_ij · AND(μ_Ai(a), μ_Bj(b))`; the clip level of
/// output term `k` is the largest strength among the cells that conclude `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mamdani2<F, const NA: usize, const NB: usize, const M: usize> {
    pub(crate) a: Variable<F, NA>,
    pub(crate) b: Variable<F, NB>,
    pub(crate) output: Output<F, M>,
    pub(crate) rules: RuleTable2<F, NA, NB>,
    pub(crate) config: Config<F>,
    /// The cells that hold a rule, grouped by consequent (the first `ends[0]` conclude term 0,
    /// the next up to `ends[1]` term 1, …), so that inference touches only real rules.
    pub(crate) cells: [[Cell<F>; NB]; NA],
    pub(crate) ends: [usize; M],
}

/// Everything one evaluation of a [`Mamdani2`] computed, for logs and plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trace2<F, const NA: usize, const NB: usize, const M: usize> {
    /// Membership of input `a` in each of its terms.
    pub degrees_a: [F; NA],
    /// Membership of input `b` in each of its terms.
    pub degrees_b: [F; NB],
    /// Weighted firing strength of every cell (`0` where the table has no rule).
    pub strengths: [[F; NB]; NA],
    /// Clip level of every output term.
    pub levels: [F; M],
    /// The result, as [`Mamdani2::evaluate`] returns it (fallback applied).
    pub output: Option<F>,
}

impl<F: Real, const NA: usize, const NB: usize, const M: usize> Trace2<F, NA, NB, M> {
    /// Whether any rule fired (some clip level is positive).
    pub fn fired(&self) -> bool {
        self.levels.iter().any(|&h| h > F::zero())
    }
}

impl<F: Real, const NA: usize, const NB: usize, const M: usize> Mamdani2<F, NA, NB, M> {
    /// Builds a system, checking the rule indices, the weights and the options.
    ///
    /// ```
    /// use twinworm_fuzzy::{Config, Mamdani2, RuleTable2, Term, Variable};
    /// let lh = || -> Result<_, twinworm_fuzzy::membership::Error> {
    ///     Ok([Term::<f64>::triangle(0.0, 0.0, 1.0)?, Term::triangle(0.0, 1.0, 1.0)?])
    /// };
    /// let a = Variable::new(0.0, 1.0, lh()?)?;
    /// let b = Variable::new(0.0, 1.0, lh()?)?;
    /// let y = Variable::new(0.0, 1.0, lh()?)?;
    /// // Low AND low -> low, high AND high -> high, nothing otherwise.
    /// let rules = RuleTable2::new([[Some(0), None], [None, Some(1)]]);
    /// let sys = Mamdani2::new(a, b, y, rules, Config::default())?;
    /// let high = sys.evaluate(1.0, 1.0).ok_or("no rule fired")?;
    /// assert!((high - 2.0 / 3.0).abs() < 1e-15); // centroid of the triangle (0, 1, 1)
    /// assert_eq!(sys.evaluate(0.0, 1.0), None); // no rule fired
    /// # Ok::<(), Box<dyn core::error::Error>>(())
    /// ```
    pub fn new(
        a: Variable<F, NA>,
        b: Variable<F, NB>,
        output: Variable<F, M>,
        rules: RuleTable2<F, NA, NB>,
        config: Config<F>,
    ) -> Result<Self, Error> {
        check_config(&config)?;
        for (i, row) in rules.consequents().iter().enumerate() {
            for (j, cell) in row.iter().enumerate() {
                let rule = i * NB + j;
                if let Some(t) = *cell {
                    check_consequent(rule, t, M)?;
                }
                check_weight(rule, rules.weights().map(|w| w[i][j]))?;
            }
        }
        Ok(Self::from_valid(a, b, output, rules, config))
    }

    /// A system from parts already known to be valid.
    pub(crate) fn from_valid(
        a: Variable<F, NA>,
        b: Variable<F, NB>,
        output: Variable<F, M>,
        rules: RuleTable2<F, NA, NB>,
        config: Config<F>,
    ) -> Self {
        let mut cells = [[Cell::blank(); NB]; NA];
        let (mut ends, mut active) = ([0; M], [false; M]);
        // Rule `r = i·NB + j` is cell `(i, j)`: its strength is `s[r]` of `fire`.
        let described = (0..NA * NB).map(|r| {
            let (i, j) = (r / NB, r % NB);
            let c = rules.consequents().get(i).and_then(|row| *row.get(j)?)?;
            Some((c, rules.weights().map_or(F::one(), |w| w[i][j])))
        });
        group(described, cells.as_flattened_mut(), &mut ends, &mut active);
        Self {
            a,
            b,
            output: Output::with_active(output, &active),
            rules,
            config,
            cells,
            ends,
        }
    }

    /// The crisp output for inputs `a`, `b` (clamped into their universes); `None` if no rule
    /// fired and no fallback is configured. Never NaN, never panics.
    #[inline]
    pub fn evaluate(&self, a: F, b: F) -> Option<F> {
        finish(&self.output, &self.levels(a, b), &self.config)
    }

    /// The clip level of every output term for inputs `a`, `b`.
    #[inline(always)]
    pub fn levels(&self, a: F, b: F) -> [F; M] {
        let (da, db) = (self.a.fuzzify(a), self.b.fuzzify(b));
        // One match outside the loop, so that each variant is a straight loop.
        match self.config.and {
            And::Min => self.fire(&da, &db, crate::real::min),
            And::Product => self.fire(&da, &db, |x, y| x * y),
        }
    }

    /// Mamdani aggregation over the compiled rules: `h_k = max_{rules → k} w · AND(μ_i, μ_j)`.
    #[inline(always)]
    fn fire(&self, da: &[F; NA], db: &[F; NB], and: impl Fn(F, F) -> F) -> [F; M] {
        // The AND of every cell first: a short loop the compiler vectorises, cheaper than
        // gathering two degrees per rule.
        let mut s = [[F::zero(); NB]; NA];
        for (row, &x) in s.iter_mut().zip(da) {
            for (c, &y) in row.iter_mut().zip(db) {
                *c = and(x, y);
            }
        }
        let s = s.as_flattened();
        let mut levels = [F::zero(); M];
        aggregate(self.cells.as_flattened(), &self.ends, &mut levels, |r| {
            // The index is in range by construction; `get` keeps this panic-free.
            s.get(r).copied().unwrap_or(F::zero())
        });
        levels
    }

    /// Evaluates and returns every intermediate result.
    pub fn trace(&self, a: F, b: F) -> Trace2<F, NA, NB, M> {
        let (degrees_a, degrees_b) = (self.a.fuzzify(a), self.b.fuzzify(b));
        let and = self.config.and;
        let mut strengths = [[F::zero(); NB]; NA];
        for c in self
            .cells
            .as_flattened()
            .iter()
            .take(self.ends.last().copied().unwrap_or(0))
        {
            let (i, j) = (c.rule() / NB, c.rule() % NB);
            if let (Some(s), Some(&x), Some(&y)) = (
                strengths.get_mut(i).and_then(|r| r.get_mut(j)),
                degrees_a.get(i),
                degrees_b.get(j),
            ) {
                *s = and.apply(x, y) * c.weight();
            }
        }
        let levels = self.levels(a, b);
        Trace2 {
            degrees_a,
            degrees_b,
            strengths,
            levels,
            output: finish(&self.output, &levels, &self.config),
        }
    }

    /// Input `a`.
    pub fn input_a(&self) -> &Variable<F, NA> {
        &self.a
    }
    /// Input `b`.
    pub fn input_b(&self) -> &Variable<F, NB> {
        &self.b
    }
    /// The output variable.
    pub fn output(&self) -> &Variable<F, M> {
        self.output.variable()
    }
    /// The rule table.
    pub fn rules(&self) -> &RuleTable2<F, NA, NB> {
        &self.rules
    }
    /// The inference options.
    pub fn config(&self) -> &Config<F> {
        &self.config
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    fn parts() -> (Variable<f64, 3>, Variable<f64, 5>, Variable<f64, 3>) {
        (paper::error(), paper::velocity(), paper::delta_kp())
    }

    #[test]
    fn rejects_bad_consequents_and_weights() {
        let (a, b, y) = parts();
        let mut table = paper::TWO_INPUT_RULES;
        table[2][4] = Some(3);
        assert_eq!(
            Mamdani2::new(a, b, y, RuleTable2::new(table), Config::default()),
            Err(Error::Consequent { rule: 14, term: 3 })
        );
        let mut w = [[1.0; 5]; 3];
        w[1][2] = -0.1;
        let rules = RuleTable2::new(paper::TWO_INPUT_RULES).with_weights(w);
        assert_eq!(
            Mamdani2::new(a, b, y, rules, Config::default()),
            Err(Error::Weight { rule: 7 })
        );
    }

    #[test]
    fn weights_scale_the_strengths() {
        let (a, b, y) = parts();
        let rules = RuleTable2::new(paper::TWO_INPUT_RULES).with_weights([[0.5; 5]; 3]);
        let sys = Mamdani2::new(a, b, y, rules, Config::default()).unwrap();
        // (0.5, 0): medium AND S, both 1, weight 0.5.
        assert_eq!(sys.levels(0.5, 0.0), [0.0, 0.5, 0.0]);
        assert_eq!(sys.trace(0.5, 0.0).strengths[1][2], 0.5);
    }

    #[test]
    fn product_and() {
        let (a, b, y) = parts();
        let config = Config {
            and: And::Product,
            ..Config::default()
        };
        let sys = Mamdani2::new(a, b, y, RuleTable2::new(paper::TWO_INPUT_RULES), config).unwrap();
        // (0.3, 0.6): small 0.4, medium 0.6; PM 0.8, PL 0.2.
        let l = sys.levels(0.3, 0.6);
        assert!((l[0] - 0.08).abs() < 1e-15 && (l[1] - 0.48).abs() < 1e-15 && l[2] == 0.0);
    }

    #[test]
    fn trace_reports_every_cell() {
        let sys = paper::two_input::<f64>();
        let t = sys.trace(0.3, 0.6);
        assert!(t.fired());
        assert!((t.degrees_a[0] - 0.4).abs() < 1e-15);
        assert!((t.degrees_b[3] - 0.8).abs() < 1e-15);
        // medium AND PM -> medium at min(0.6, 0.8).
        assert!((t.strengths[1][3] - 0.6).abs() < 1e-15);
        // small AND PM has no rule.
        assert_eq!(t.strengths[0][3], 0.0);
        assert_eq!(t.output, sys.evaluate(0.3, 0.6));
        let none = sys.trace(0.0, 0.0);
        assert!(!none.fired());
        assert_eq!(none.output, None);
    }

    #[test]
    fn fallback_replaces_no_rule_fired() {
        let (a, b, y) = parts();
        let config = Config {
            fallback: Some(0.0),
            ..Config::default()
        };
        let sys = Mamdani2::new(a, b, y, RuleTable2::new(paper::TWO_INPUT_RULES), config).unwrap();
        assert_eq!(sys.evaluate(0.0, 0.0), Some(0.0));
        assert_eq!(sys.evaluate(f64::NAN, 0.3), Some(0.0));
        assert_eq!(sys.evaluate(0.5, 0.0), Some(0.5));
    }
}
