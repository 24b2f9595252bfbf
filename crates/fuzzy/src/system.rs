//! What every Mamdani system shares: the inference options, the build errors and the checks.
//!
//! Inference is Mamdani's: the firing strength of a rule is the AND of its antecedent degrees
//! (minimum, or optionally the product) times its weight; implication clips the consequent term
//! at that strength (minimum); aggregation takes, per output term, the largest strength of the
//! rules that conclude it (maximum), and the aggregated output set is
//! `μ(y) = max_k min(h_k, μ_k(y))` with `h_k` the clip level of output term `k`.

use core::fmt;

use crate::defuzz::{Defuzzifier, Output};
use crate::real::Real;
use crate::rules::TermIndex;

/// The fuzzy AND of the antecedents of a rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum And {
    /// `min(μ1, μ2, …)`, Mamdani's choice (and the paper's).
    #[default]
    Min,
    /// `μ1 · μ2 · …`.
    Product,
}

impl And {
    /// The AND of two degrees in `[0, 1]`.
    #[inline(always)]
    pub fn apply<F: Real>(self, a: F, b: F) -> F {
        match self {
            Self::Min => crate::real::min(a, b),
            Self::Product => a * b,
        }
    }
}

/// Inference options of a system; [`Default`] is min-AND, exact centroid, no fallback.
///
/// ```
/// use twinworm_fuzzy::{And, Config, Defuzzifier};
/// let c = Config { and: And::Product, fallback: Some(0.0), ..Config::default() };
/// assert_eq!(c.defuzzifier, Defuzzifier::Centroid);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<F> {
    /// The fuzzy AND.
    pub and: And,
    /// How the aggregated output set becomes a number.
    pub defuzzifier: Defuzzifier,
    /// The result when no rule fires: `None` reports it as such, `Some(v)` returns `v` (for a
    /// gain change, `Some(0.0)` means "no adjustment"). Must be finite.
    pub fallback: Option<F>,
}

impl<F> Default for Config<F> {
    fn default() -> Self {
        Self {
            and: And::Min,
            defuzzifier: Defuzzifier::Centroid,
            fallback: None,
        }
    }
}

/// Why a system could not be built from its parts.
///
/// Rules are numbered from 0: in a rule list by position, in a table row-major (cell `(i, j)` of
/// a table with `NB` columns is rule `i·NB + j`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// The consequent names an output term that does not exist.
    Consequent {
        /// The rule.
        rule: usize,
        /// The output term index it names.
        term: TermIndex,
    },
    /// An antecedent names an input term that does not exist.
    Antecedent {
        /// The rule.
        rule: usize,
        /// The input.
        input: usize,
        /// The term index it names.
        term: TermIndex,
    },
    /// A rule of a run-time-sized rule list has not one antecedent per input.
    Inputs {
        /// The rule.
        rule: usize,
        /// The number of inputs.
        expected: usize,
        /// The number of antecedents it has.
        got: usize,
    },
    /// A rule of a rule list uses no input at all.
    NoAntecedent {
        /// The rule.
        rule: usize,
    },
    /// A weight is NaN or outside `[0, 1]`.
    Weight {
        /// The rule.
        rule: usize,
    },
    /// The containers given for a run-time-sized rule base do not fit the rules
    /// ([`crate::engine::RuleBaseInner::new_in`]).
    Storage,
    /// A sampled centroid needs at least 2 points.
    SampledPoints(u32),
    /// The fallback is NaN or infinite.
    Fallback,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Consequent { rule, term } => {
                write!(f, "rule {rule}: output term {term} does not exist")
            }
            Self::Antecedent { rule, input, term } => {
                write!(
                    f,
                    "rule {rule}: term {term} of input {input} does not exist"
                )
            }
            Self::Inputs {
                rule,
                expected,
                got,
            } => write!(
                f,
                "rule {rule}: {got} antecedent(s) for {expected} input(s)"
            ),
            Self::NoAntecedent { rule } => write!(f, "rule {rule} uses no input"),
            Self::Weight { rule } => write!(f, "rule {rule}: weight outside [0, 1]"),
            Self::SampledPoints(n) => {
                write!(f, "sampled centroid needs at least 2 points, got {n}")
            }
            Self::Fallback => f.write_str("fallback is not finite"),
            Self::Storage => f.write_str("rule base buffers do not fit the rules"),
        }
    }
}

impl core::error::Error for Error {}

/// Checks the options against the rest of a system.
pub(crate) fn check_config<F: Real>(config: &Config<F>) -> Result<(), Error> {
    if let Defuzzifier::Sampled { points } = config.defuzzifier
        && points < 2
    {
        return Err(Error::SampledPoints(points));
    }
    match config.fallback {
        Some(v) if !v.is_finite() => Err(Error::Fallback),
        _ => Ok(()),
    }
}

/// Checks a consequent index against `M` output terms.
pub(crate) fn check_consequent(rule: usize, term: TermIndex, m: usize) -> Result<(), Error> {
    if usize::from(term) < m {
        Ok(())
    } else {
        Err(Error::Consequent { rule, term })
    }
}

/// Checks an optional weight.
pub(crate) fn check_weight<F: Real>(rule: usize, w: Option<F>) -> Result<(), Error> {
    match w {
        Some(w) if !(w >= F::zero() && w <= F::one()) => Err(Error::Weight { rule }),
        _ => Ok(()),
    }
}

/// Defuzzifies the clip levels, or returns the fallback if no rule fired.
#[inline(always)]
pub(crate) fn finish<F: Real, const M: usize>(
    output: &Output<F, M>,
    levels: &[F; M],
    config: &Config<F>,
) -> Option<F> {
    output
        .defuzzify_valid(levels, config.defuzzifier)
        .or(config.fallback)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn and_variants() {
        assert_eq!(And::Min.apply(0.25, 0.5), 0.25);
        assert_eq!(And::Product.apply(0.25, 0.5), 0.125);
        assert_eq!(And::default(), And::Min);
    }

    #[test]
    fn config_checks() {
        let ok = Config::<f64>::default();
        assert_eq!(check_config(&ok), Ok(()));
        let few = Config::<f64> {
            defuzzifier: Defuzzifier::Sampled { points: 1 },
            ..ok
        };
        assert_eq!(check_config(&few), Err(Error::SampledPoints(1)));
        let nan = Config {
            fallback: Some(f64::NAN),
            ..ok
        };
        assert_eq!(check_config(&nan), Err(Error::Fallback));
    }

    #[test]
    fn weight_checks() {
        assert_eq!(check_weight::<f64>(3, None), Ok(()));
        assert_eq!(check_weight(3, Some(1.0)), Ok(()));
        assert_eq!(check_weight(3, Some(1.5)), Err(Error::Weight { rule: 3 }));
        assert_eq!(
            check_weight(3, Some(f32::NAN)),
            Err(Error::Weight { rule: 3 })
        );
    }

    #[test]
    fn error_messages() {
        assert_eq!(
            Error::Consequent { rule: 4, term: 7 }.to_string(),
            "rule 4: output term 7 does not exist"
        );
        assert_eq!(
            Error::Antecedent {
                rule: 1,
                input: 0,
                term: 9
            }
            .to_string(),
            "rule 1: term 9 of input 0 does not exist"
        );
    }
}
