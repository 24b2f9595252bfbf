//! One-input Mamdani systems over a 1-D rule table.

use crate::defuzz::Output;
use crate::engine::{Cell, aggregate, group};
use crate::real::Real;
use crate::rules::RuleTable1;
use crate::system::{Config, Error, check_config, check_consequent, check_weight, finish};
use crate::variable::Variable;

/// A Mamdani system with one input (`N` terms) and an output with `M` terms, and rules
/// `IF x is i THEN y is table[i]`. The strength of rule `i` is `w_i · μ_i(x)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mamdani1<F, const N: usize, const M: usize> {
    input: Variable<F, N>,
    output: Output<F, M>,
    rules: RuleTable1<F, N>,
    config: Config<F>,
    /// The rules grouped by consequent (the first `ends[0]` conclude term 0, …).
    cells: [Cell<F>; N],
    ends: [usize; M],
}

/// Everything one evaluation of a [`Mamdani1`] computed, for logs and plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trace1<F, const N: usize, const M: usize> {
    /// Membership of the input in each of its terms.
    pub degrees: [F; N],
    /// Weighted firing strength of every rule (`0` where the table has none).
    pub strengths: [F; N],
    /// Clip level of every output term.
    pub levels: [F; M],
    /// The result, as [`Mamdani1::evaluate`] returns it (fallback applied).
    pub output: Option<F>,
}

impl<F: Real, const N: usize, const M: usize> Trace1<F, N, M> {
    /// Whether any rule fired (some clip level is positive).
    pub fn fired(&self) -> bool {
        self.levels.iter().any(|&h| h > F::zero())
    }
}

impl<F: Real, const N: usize, const M: usize> Mamdani1<F, N, M> {
    /// Builds a system, checking the rule indices, the weights and the options.
    ///
    /// ```
    /// use twinworm_fuzzy::{Config, Mamdani1, RuleTable1, Term, Variable};
    /// let x = Variable::new(0.0, 1.0, [Term::<f64>::triangle(0.0, 0.0, 1.0)?, Term::triangle(0.0, 1.0, 1.0)?])?;
    /// let y = Variable::new(0.0, 1.0, [Term::triangle(0.0, 0.0, 1.0)?, Term::triangle(0.0, 1.0, 1.0)?])?;
    /// let sys = Mamdani1::new(x, y, RuleTable1::new([Some(1), Some(0)]), Config::default())?;
    /// let y0 = sys.evaluate(0.0).ok_or("no rule fired")?;
    /// assert!((y0 - 2.0 / 3.0).abs() < 1e-15);
    /// # Ok::<(), Box<dyn core::error::Error>>(())
    /// ```
    pub fn new(
        input: Variable<F, N>,
        output: Variable<F, M>,
        rules: RuleTable1<F, N>,
        config: Config<F>,
    ) -> Result<Self, Error> {
        check_config(&config)?;
        for (i, cell) in rules.consequents().iter().enumerate() {
            if let Some(t) = *cell {
                check_consequent(i, t, M)?;
            }
            check_weight(i, rules.weights().map(|w| w[i]))?;
        }
        Ok(Self::from_valid(input, output, rules, config))
    }

    /// A system from parts already known to be valid.
    pub(crate) fn from_valid(
        input: Variable<F, N>,
        output: Variable<F, M>,
        rules: RuleTable1<F, N>,
        config: Config<F>,
    ) -> Self {
        let mut cells = [Cell::blank(); N];
        let (mut ends, mut active) = ([0; M], [false; M]);
        let described = rules
            .consequents()
            .iter()
            .enumerate()
            .map(|(i, c)| c.map(|c| (c, rules.weights().map_or(F::one(), |w| w[i]))));
        group(described, &mut cells, &mut ends, &mut active);
        Self {
            input,
            output: Output::with_active(output, &active),
            rules,
            config,
            cells,
            ends,
        }
    }

    /// The crisp output for input `x` (clamped into its universe); `None` if no rule fired and
    /// no fallback is configured. Never NaN, never panics.
    #[inline]
    pub fn evaluate(&self, x: F) -> Option<F> {
        finish(&self.output, &self.levels(x), &self.config)
    }

    /// The clip level of every output term for input `x`.
    #[inline]
    pub fn levels(&self, x: F) -> [F; M] {
        self.levels_of(&self.input.fuzzify(x))
    }

    /// Evaluates and returns every intermediate result.
    pub fn trace(&self, x: F) -> Trace1<F, N, M> {
        let degrees = self.input.fuzzify(x);
        let levels = self.levels_of(&degrees);
        let mut strengths = [F::zero(); N];
        for (i, cell) in self.rules.consequents().iter().enumerate() {
            if cell.is_some() {
                strengths[i] = degrees[i] * self.rules.weights().map_or(F::one(), |w| w[i]);
            }
        }
        Trace1 {
            degrees,
            strengths,
            levels,
            output: finish(&self.output, &levels, &self.config),
        }
    }

    /// Clip levels from the degrees (with one input, a rule's strength is its degree).
    #[inline(always)]
    fn levels_of(&self, d: &[F; N]) -> [F; M] {
        let mut levels = [F::zero(); M];
        aggregate(&self.cells, &self.ends, &mut levels, |i| {
            // In range by construction; `get` keeps the impossible miss panic-free.
            d.get(i).copied().unwrap_or(F::zero())
        });
        levels
    }

    /// The input variable.
    pub fn input(&self) -> &Variable<F, N> {
        &self.input
    }
    /// The output variable.
    pub fn output(&self) -> &Variable<F, M> {
        self.output.variable()
    }
    /// The rule table.
    pub fn rules(&self) -> &RuleTable1<F, N> {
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

    /// Output universe [0, 1], the one rule concludes a triangle (2, 3, 4) wholly outside
    /// it, beside an unused trapezoid with a far foot: every defuzzifier reports "no rule
    /// fired" (it used to return NaN: `0 · -∞` in the weighted average), and the fallback is
    /// returned when configured.
    #[test]
    fn consequent_outside_the_universe_is_no_rule_fired() {
        use crate::{Defuzzifier, Term};
        let input =
            Variable::new(0.0, 1.0, [Term::<f64>::triangle(0.0, 0.5, 1.0).unwrap()]).unwrap();
        let output = Variable::new(
            0.0,
            1.0,
            [
                Term::triangle(2.0, 3.0, 4.0).unwrap(),
                Term::trapezoid(-1e200, 0.5, 0.9, 1.0).unwrap(),
            ],
        )
        .unwrap();
        for defuzzifier in [
            Defuzzifier::Centroid,
            Defuzzifier::Sampled { points: 101 },
            Defuzzifier::WeightedAverage,
        ] {
            let config = Config {
                defuzzifier,
                ..Config::default()
            };
            let sys = Mamdani1::new(input, output, RuleTable1::new([Some(0)]), config).unwrap();
            assert_eq!(sys.evaluate(0.3), None, "{defuzzifier:?}");
            let with = Config {
                fallback: Some(0.25),
                ..config
            };
            let sys = Mamdani1::new(input, output, RuleTable1::new([Some(0)]), with).unwrap();
            assert_eq!(sys.evaluate(0.3), Some(0.25), "{defuzzifier:?}");
        }
    }

    /// A consequent `trapezoid(-1e100, .5, .9, 1)` on the universe [0, 1]: the weighted
    /// average used the whole term's centroid, about -3e99, and returned the clamp edge 0.
    /// It is the centroid of the term's part inside the universe, checked against a
    /// 10^6-cell midpoint integral of the membership, and near the exact centroid of the
    /// clipped set.
    #[test]
    fn weighted_average_of_a_term_with_a_far_foot_is_its_centroid_inside() {
        use crate::{Defuzzifier, Term};
        let far = Term::<f64>::trapezoid(-1e100, 0.5, 0.9, 1.0).unwrap();
        let input =
            Variable::new(0.0, 1.0, [Term::<f64>::triangle(0.0, 0.5, 1.0).unwrap()]).unwrap();
        let output = Variable::new(0.0, 1.0, [far]).unwrap();
        let sys = |defuzzifier| {
            let config = Config {
                defuzzifier,
                ..Config::default()
            };
            Mamdani1::new(input, output, RuleTable1::new([Some(0)]), config).unwrap()
        };
        let cells = 1_000_000;
        let (mut area, mut moment) = (0.0, 0.0);
        for k in 0..cells {
            let x = (k as f64 + 0.5) / cells as f64;
            area += far.membership(x);
            moment += x * far.membership(x);
        }
        let reference = moment / area;
        let y = sys(Defuzzifier::WeightedAverage).evaluate(0.3).unwrap();
        assert!((y - reference).abs() < 1e-9, "{y} vs {reference}");
        let exact = sys(Defuzzifier::Centroid).evaluate(0.3).unwrap();
        assert!((y - exact).abs() < 0.02, "{y} vs the centroid {exact}");
    }

    #[test]
    fn rejects_bad_rules() {
        let (x, y) = (paper::error::<f64>(), paper::delta_kp::<f64>());
        assert_eq!(
            Mamdani1::new(
                x,
                y,
                RuleTable1::new([Some(0), Some(5), None]),
                Config::default()
            ),
            Err(Error::Consequent { rule: 1, term: 5 })
        );
        let rules = RuleTable1::new([Some(0), None, None]).with_weights([1.0, 1.0, f64::NAN]);
        assert_eq!(
            Mamdani1::new(x, y, rules, Config::default()),
            Err(Error::Weight { rule: 2 })
        );
    }

    #[test]
    fn trace_and_weights() {
        let (x, y) = (paper::error::<f64>(), paper::delta_kp::<f64>());
        let rules = RuleTable1::new(paper::ONE_INPUT_RULES).with_weights([1.0, 0.5, 0.25]);
        let sys = Mamdani1::new(x, y, rules, Config::default()).unwrap();
        let t = sys.trace(0.75);
        assert_eq!(t.degrees, [0.0, 0.5, 0.5]);
        assert_eq!(t.strengths, [0.0, 0.25, 0.125]);
        assert_eq!(t.levels, [0.125, 0.25, 0.0]);
        assert!(t.fired());
        assert_eq!(t.output, sys.evaluate(0.75));
    }

    #[test]
    fn nan_input_fires_nothing() {
        let sys = paper::one_input::<f64>();
        assert_eq!(sys.evaluate(f64::NAN), None);
        assert!(!sys.trace(f64::NAN).fired());
    }
}
