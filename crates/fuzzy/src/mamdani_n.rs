//! Mamdani systems with any number of inputs over a general rule list.

use crate::defuzz::Output;
use crate::engine::RuleBase;
use crate::real::Real;
use crate::rules::RuleList;
use crate::system::{Config, Error, check_config, finish};
use crate::variable::Variable;

/// A Mamdani system with `I` inputs of `T` terms each, an output with `M` terms and a list of
/// `R` rules. The strength of a rule is `w · AND_k μ_{k, a_k}(x_k)` over the inputs `k` it uses.
///
/// All inputs share the term count `T` because a Rust array of variables must. For inputs with
/// different term counts, compile the rules with each input's count into an
/// [`engine::RuleBaseIn`](crate::engine::RuleBaseIn), which runs the same rule loop, fuzzify into
/// one flat slice and defuzzify with [`Output::defuzzify`] (the Python bindings do so).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MamdaniN<F, const I: usize, const T: usize, const M: usize, const R: usize> {
    inputs: [Variable<F, T>; I],
    output: Output<F, M>,
    rules: RuleList<F, I, R>,
    config: Config<F>,
    /// The rules compiled for the engine's one rule loop.
    compiled: RuleBase<F, I, R, M>,
}

/// Everything one evaluation of a [`MamdaniN`] computed, for logs and plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceN<F, const I: usize, const T: usize, const M: usize, const R: usize> {
    /// Membership of each input in each of its terms.
    pub degrees: [[F; T]; I],
    /// Weighted firing strength of every rule, in list order.
    pub strengths: [F; R],
    /// Clip level of every output term.
    pub levels: [F; M],
    /// The result, as [`MamdaniN::evaluate`] returns it (fallback applied).
    pub output: Option<F>,
}

impl<F: Real, const I: usize, const T: usize, const M: usize, const R: usize>
    TraceN<F, I, T, M, R>
{
    /// Whether any rule fired (some clip level is positive).
    pub fn fired(&self) -> bool {
        self.levels.iter().any(|&h| h > F::zero())
    }
}

impl<F: Real, const I: usize, const T: usize, const M: usize, const R: usize>
    MamdaniN<F, I, T, M, R>
{
    /// Builds a system, checking the rule indices, the weights and the options.
    ///
    /// ```
    /// use twinworm_fuzzy::{paper, Config, MamdaniN, Rule, RuleList};
    /// // Two inputs on the paper's velocity terms (NL NM S PM PL = 0..5), dKp small/medium/large.
    /// let v = paper::velocity::<f64>();
    /// let rules = RuleList::new([
    ///     Rule::new([Some(4), Some(4)], 0), // IF x is PL AND z is PL THEN small
    ///     Rule::new([Some(2), None], 1),    // IF x is S THEN medium (z does not matter)
    /// ]);
    /// let sys = MamdaniN::new([v, v], paper::delta_kp(), rules, Config::default())?;
    /// let y = sys.evaluate([0.0, -1.0]).ok_or("no rule fired")?;
    /// assert!((y - 0.5).abs() < 1e-15);
    /// assert_eq!(sys.evaluate([-1.0, 0.0]), None);
    /// # Ok::<(), Box<dyn core::error::Error>>(())
    /// ```
    pub fn new(
        inputs: [Variable<F, T>; I],
        output: Variable<F, M>,
        rules: RuleList<F, I, R>,
        config: Config<F>,
    ) -> Result<Self, Error> {
        check_config(&config)?;
        let compiled = RuleBase::new(rules.rules(), &[T; I])?;
        let mut active = [false; M];
        compiled.active_into(&mut active);
        Ok(Self {
            inputs,
            output: Output::with_active(output, &active),
            rules,
            config,
            compiled,
        })
    }

    /// The crisp output for the inputs (each clamped into its universe); `None` if no rule
    /// fired and no fallback is configured. Never NaN, never panics.
    #[inline]
    pub fn evaluate(&self, x: [F; I]) -> Option<F> {
        finish(&self.output, &self.levels(x), &self.config)
    }

    /// The clip level of every output term.
    pub fn levels(&self, x: [F; I]) -> [F; M] {
        let mut levels = [F::zero(); M];
        let degrees = self.fuzzify(x);
        self.compiled
            .levels(self.config.and, degrees.as_flattened(), &mut levels);
        levels
    }

    /// Evaluates and returns every intermediate result.
    pub fn trace(&self, x: [F; I]) -> TraceN<F, I, T, M, R> {
        let degrees = self.fuzzify(x);
        let (and, flat) = (self.config.and, degrees.as_flattened());
        let mut levels = [F::zero(); M];
        self.compiled.levels(and, flat, &mut levels);
        let mut strengths = [F::zero(); R];
        self.compiled.strengths(and, flat, &mut strengths);
        TraceN {
            degrees,
            strengths,
            levels,
            output: finish(&self.output, &levels, &self.config),
        }
    }

    fn fuzzify(&self, x: [F; I]) -> [[F; T]; I] {
        let mut d = [[F::zero(); T]; I];
        for ((row, v), &x) in d.iter_mut().zip(&self.inputs).zip(&x) {
            *row = v.fuzzify(x);
        }
        d
    }

    /// The inputs.
    pub fn inputs(&self) -> &[Variable<F, T>; I] {
        &self.inputs
    }
    /// The output variable.
    pub fn output(&self) -> &Variable<F, M> {
        self.output.variable()
    }
    /// The rule list.
    pub fn rules(&self) -> &RuleList<F, I, R> {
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
    use crate::rules::Rule;
    use crate::system::And;
    use crate::testing::Rng;
    use proptest::prelude::*;

    type List = [Rule<f64, 2>; 8];

    /// The paper's eight rules as a list: (error, velocity) -> dKp.
    fn paper_list() -> List {
        let mut list = [Rule::new([None, None], 0); 8];
        let mut n = 0;
        for (i, row) in paper::TWO_INPUT_RULES.iter().enumerate() {
            for (j, cell) in row.iter().enumerate() {
                if let Some(c) = *cell {
                    list[n] = Rule::new([Some(i as u8), Some(j as u8)], c);
                    n += 1;
                }
            }
        }
        assert_eq!(n, 8);
        list
    }

    /// The error variable padded to five terms with two that never fire inside [0, 1].
    fn padded_error() -> Variable<f64, 5> {
        let e = paper::error::<f64>();
        let [s, m, l] = *e.terms();
        let never = crate::membership::Term::triangle(5.0, 6.0, 7.0).unwrap();
        Variable::new(0.0, 1.0, [s, m, l, never, never]).unwrap()
    }

    fn system(list: List, and: And) -> MamdaniN<f64, 2, 5, 3, 8> {
        let config = Config {
            and,
            ..Config::default()
        };
        MamdaniN::new(
            [padded_error(), paper::velocity()],
            paper::delta_kp(),
            RuleList::new(list),
            config,
        )
        .unwrap()
    }

    #[test]
    fn rejects_bad_rules() {
        let (e, v, y) = (
            padded_error(),
            paper::velocity::<f64>(),
            paper::delta_kp::<f64>(),
        );
        let bad = |r: Rule<f64, 2>| MamdaniN::new([e, v], y, RuleList::new([r]), Config::default());
        assert_eq!(
            bad(Rule::new([Some(5), None], 0)),
            Err(Error::Antecedent {
                rule: 0,
                input: 0,
                term: 5
            })
        );
        assert_eq!(
            bad(Rule::new([None, None], 0)),
            Err(Error::NoAntecedent { rule: 0 })
        );
        assert_eq!(
            bad(Rule::new([Some(0), None], 3)),
            Err(Error::Consequent { rule: 0, term: 3 })
        );
        assert_eq!(
            bad(Rule::new([Some(0), None], 0).with_weight(2.0)),
            Err(Error::Weight { rule: 0 })
        );
    }

    #[test]
    fn matches_the_table_system() {
        let table = paper::two_input::<f64>();
        let list = system(paper_list(), And::Min);
        let mut rng = Rng::new(11);
        for _ in 0..2000 {
            let (e, v) = (rng.range(-0.1, 1.1), rng.range(-1.1, 1.1));
            assert_eq!(list.evaluate([e, v]), table.evaluate(e, v), "({e}, {v})");
        }
    }

    #[test]
    fn trace_lists_strengths_in_rule_order() {
        let list = system(paper_list(), And::Min);
        let t = list.trace([0.3, 0.6]);
        // Rule order: row-major over the table: (small, NL), (small, NM), (small, PL),
        // (medium, S), (medium, PM), (medium, PL), (large, S), (large, PL).
        assert!((t.strengths[2] - 0.2).abs() < 1e-15);
        assert!((t.strengths[4] - 0.6).abs() < 1e-15);
        assert_eq!(t.strengths[0], 0.0);
        assert!(t.fired());
        assert_eq!(t.output, list.evaluate([0.3, 0.6]));
    }

    proptest! {
        /// Max-aggregation is commutative, so the order of the rules cannot matter: the result
        /// is bit-for-bit the same for any permutation.
        #[test]
        fn order_of_rules_does_not_matter(
            perm in Just((0..8).collect::<Vec<usize>>()).prop_shuffle(),
            e in -0.2f64..1.2,
            v in -1.2f64..1.2,
            product in any::<bool>(),
        ) {
            let and = if product { And::Product } else { And::Min };
            let base = paper_list();
            let shuffled: List = core::array::from_fn(|i| base[perm[i]]);
            let (a, b) = (system(base, and), system(shuffled, and));
            prop_assert_eq!(a.evaluate([e, v]), b.evaluate([e, v]));
            prop_assert_eq!(a.levels([e, v]), b.levels([e, v]));
        }
    }
}
