//! General fuzzy systems, as the usual file formats describe them: several inputs and outputs,
//! AND/OR/NOT and hedges, any t-norm/s-norm, product or minimum implication, rule weights,
//! Mamdani outputs (centroid, bisector, mean/smallest/largest of maximum) and Takagi–Sugeno
//! outputs (constant or linear terms; weighted average or weighted sum).
//!
//! A [`Fis`] is size-erased and borrowed: every part is a slice (`&'a [T]`), so a system can
//! live in `static` data (`twinworm fuzzy codegen` emits one) or borrow the `Vec`s of a reader;
//! evaluating it never allocates. The caller brings a scratch buffer of
//! [`Fis::scratch_len`] numbers. The fixed systems of the crate ([`crate::Mamdani2`], …) are a
//! separate, faster path and are unchanged.
//!
//! ## Inference
//!
//! 1. Input `i` takes the value `xᵢ`, clamped into its range if [`Input::clamp`] (the
//!    default of systems built by the crate's readers unless the format says otherwise).
//! 2. A rule's antecedent is a small postfix program ([`Op`]): each proposition pushes
//!    `hedges(μ_term(xᵢ))`, AND/OR pop two degrees and push their t-norm/s-norm (of the rule's
//!    [`Block`]). The rule's strength is `w · antecedent`.
//! 3. Each conclusion gets the degree `α = hedges(strength)`; the implied set of a Mamdani
//!    output is `α ⊗ μ_term(y)` (the complement `1 − μ_term` for a negated conclusion), and
//!    the output set is the aggregation (s-norm) of all implied sets of that output.
//! 4. Mamdani outputs are defuzzified over `[lo, hi]` ([`integrate`]); Takagi–Sugeno outputs
//!    aggregate the degrees of each term and return `Σ αₖ zₖ / Σ αₖ` (or `Σ αₖ zₖ`) with `zₖ`
//!    the constant or linear value.
//! 5. If no rule fired (all degrees `0`, or an empty output set) the output is its
//!    [`Output::default`], `None` unless the file declares a value; never NaN.

mod closed;
pub mod cost;
mod eval;
pub mod integrate;
pub mod norm;
pub mod plan;
pub mod shape;
mod straight;

use core::fmt;

pub use norm::{Hedge, Hedges, SNorm, TNorm};
pub use plan::{Kink, OutputPlan, Plan, PlanSizes, Planned};
pub use shape::{FisTerm, Shape};

use crate::real::Real;

/// The floats a [`Fis`] runs on: [`Real`] plus the functions of the smooth shapes (`libm`, so
/// the host and the board compute the same bits). Sealed; implemented for `f32` and `f64`.
pub trait Float: Real + sealed::Sealed {
    /// `cos(self)`.
    fn cos(self) -> Self;
    /// `self^e`.
    fn powf(self, e: Self) -> Self;
    /// The natural logarithm.
    fn ln(self) -> Self;
    /// The error function `erf(x) = 2/√π ∫₀ˣ exp(−t²) dt`.
    fn erf(self) -> Self;
    /// `1 − erf(x)`, accurate where `erf(x)` is close to `1`.
    fn erfc(self) -> Self;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

impl Float for f32 {
    fn cos(self) -> Self {
        libm::cosf(self)
    }
    fn powf(self, e: Self) -> Self {
        libm::powf(self, e)
    }
    fn ln(self) -> Self {
        libm::logf(self)
    }
    fn erf(self) -> Self {
        libm::erff(self)
    }
    fn erfc(self) -> Self {
        libm::erfcf(self)
    }
}

impl Float for f64 {
    fn cos(self) -> Self {
        libm::cos(self)
    }
    fn powf(self, e: Self) -> Self {
        libm::pow(self, e)
    }
    fn ln(self) -> Self {
        libm::log(self)
    }
    fn erf(self) -> Self {
        libm::erf(self)
    }
    fn erfc(self) -> Self {
        libm::erfc(self)
    }
}

/// An input variable: a range and its terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input<F> {
    /// Lower end of the range.
    pub lo: F,
    /// Upper end of the range.
    pub hi: F,
    /// Index of its first term in [`Fis::terms`].
    pub first_term: u32,
    /// Number of terms.
    pub terms: u32,
    /// Whether a value outside `[lo, hi]` is clamped into it before fuzzification.
    pub clamp: bool,
}

/// How an output's set becomes a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// `∫ y μ dy / ∫ μ dy` (exact on piecewise-linear sets, closed forms on sets of
    /// Gaussians, adaptive quadrature otherwise).
    #[default]
    Centroid,
    /// The `y` that splits the area in two halves.
    Bisector,
    /// The mean of the set where `μ` is largest (of its length, or of its points if it has
    /// none).
    MeanOfMaximum,
    /// The smallest `y` where `μ` is largest.
    SmallestOfMaximum,
    /// The largest `y` where `μ` is largest.
    LargestOfMaximum,
    /// Takagi–Sugeno: `Σ αₖ zₖ / Σ αₖ`.
    WeightedAverage,
    /// Takagi–Sugeno: `Σ αₖ zₖ`.
    WeightedSum,
}

impl Method {
    /// Whether the output is Takagi–Sugeno (constant/linear terms).
    pub fn is_sugeno(self) -> bool {
        matches!(self, Self::WeightedAverage | Self::WeightedSum)
    }
}

/// An output variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<F> {
    /// Lower end of the range.
    pub lo: F,
    /// Upper end of the range.
    pub hi: F,
    /// Index of its first term in [`Fis::terms`].
    pub first_term: u32,
    /// Number of terms.
    pub terms: u32,
    /// How implied sets (Mamdani) or the degrees of one term (Takagi–Sugeno) are combined.
    pub aggregation: SNorm,
    /// The defuzzifier.
    pub method: Method,
    /// The value when no rule fired; `None` reports "no rule fired".
    pub default: Option<F>,
    /// Whether the result is clamped into `[lo, hi]` (Mamdani results always lie inside).
    pub clamp: bool,
}

/// A rule block: the connectives of its rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Block {
    /// AND.
    pub and: TNorm,
    /// OR.
    pub or: SNorm,
    /// Implication of Mamdani outputs.
    pub implication: TNorm,
    /// Index of its first rule in [`Fis::rules`].
    pub first_rule: u32,
    /// Number of rules.
    pub rules: u32,
}

/// One step of an antecedent program (postfix).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    /// Push `hedges(μ(x_input))` of term `term` (an index among the input's terms).
    Is {
        /// The input.
        input: u32,
        /// The term of that input.
        term: u32,
        /// Hedges, applied in order.
        hedges: Hedges,
    },
    /// Pop two, push their AND.
    And,
    /// Pop two, push their OR.
    Or,
}

/// One conclusion of a rule: `output is term`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Conclusion {
    /// The output.
    pub output: u32,
    /// The term of that output.
    pub term: u32,
    /// Hedges applied to the rule's strength.
    pub hedges: Hedges,
    /// Whether the implied set is the complement `1 − μ_term` (MATLAB's negative consequent).
    pub complement: bool,
}

/// A rule: its antecedent program, its conclusions and its weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule<F> {
    /// Index of its first op in [`Fis::program`].
    pub first_op: u32,
    /// Number of ops.
    pub ops: u32,
    /// Index of its first conclusion in [`Fis::conclusions`].
    pub first_conclusion: u32,
    /// Number of conclusions.
    pub conclusions: u32,
    /// Weight, in `[0, 1]`.
    pub weight: F,
}

impl<F: Copy> Input<F> {
    /// The same input with its range converted by `f` (see [`Shape::map`]).
    pub fn map<G>(self, f: impl Fn(F) -> G) -> Input<G> {
        let Self {
            lo,
            hi,
            first_term,
            terms,
            clamp,
        } = self;
        Input {
            lo: f(lo),
            hi: f(hi),
            first_term,
            terms,
            clamp,
        }
    }
}

impl<F: Copy> Output<F> {
    /// The same output with its range and default converted by `f` (see [`Shape::map`]).
    pub fn map<G>(self, f: impl Fn(F) -> G) -> Output<G> {
        let Self {
            lo,
            hi,
            first_term,
            terms,
            aggregation,
            method,
            default,
            clamp,
        } = self;
        Output {
            lo: f(lo),
            hi: f(hi),
            default: default.map(&f),
            first_term,
            terms,
            aggregation,
            method,
            clamp,
        }
    }
}

impl<F: Copy> Rule<F> {
    /// The same rule with its weight converted by `f` (see [`Shape::map`]).
    pub fn map<G>(self, f: impl Fn(F) -> G) -> Rule<G> {
        let Self {
            first_op,
            ops,
            first_conclusion,
            conclusions,
            weight,
        } = self;
        Rule {
            first_op,
            ops,
            first_conclusion,
            conclusions,
            weight: f(weight),
        }
    }
}

/// A general fuzzy system over borrowed tables; see the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fis<'a, F> {
    /// Inputs.
    pub inputs: &'a [Input<F>],
    /// Outputs.
    pub outputs: &'a [Output<F>],
    /// Terms of all variables, each variable's terms contiguous.
    pub terms: &'a [FisTerm<F>],
    /// `(x, y)` pairs of [`Shape::Points`] terms.
    pub points: &'a [[F; 2]],
    /// Coefficients of [`Shape::Linear`] terms.
    pub params: &'a [F],
    /// Rule blocks, each a contiguous run of rules.
    pub blocks: &'a [Block],
    /// Rules.
    pub rules: &'a [Rule<F>],
    /// Antecedent programs of all rules.
    pub program: &'a [Op],
    /// Conclusions of all rules.
    pub conclusions: &'a [Conclusion],
}

/// Deepest antecedent a [`Fis`] evaluates (operands waiting on its stack).
pub const STACK: usize = 32;

/// Why a [`Fis`] is inconsistent, or cannot be evaluated with the buffers given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// A variable's range is not finite or empty (`input` says which kind, `index` which);
    /// a Takagi–Sugeno output may have `lo == hi`.
    Range {
        /// Input (`true`) or output.
        input: bool,
        /// Its index.
        index: usize,
    },
    /// A variable's terms, or a term's points/coefficients, are outside the tables.
    Table {
        /// What is out of range.
        what: &'static str,
        /// The index of the variable, term or rule.
        index: usize,
    },
    /// Term `index` has parameters its shape does not allow.
    Term {
        /// The term's index in [`Fis::terms`].
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// Rule `rule` names a variable or term that does not exist, is not a well-formed postfix
    /// program, or has a weight outside `[0, 1]`.
    Rule {
        /// The rule.
        rule: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A Takagi–Sugeno output with a term that is not constant or linear (or a Mamdani
    /// output with one).
    OutputKind {
        /// The output.
        output: usize,
    },
    /// Evaluating Mamdani output `output` may cost `steps`, more than
    /// [`cost::MAX_STEPS`] (see [`cost`]).
    Cost {
        /// The output.
        output: usize,
        /// Its bound on the steps of one evaluation.
        steps: u64,
    },
    /// The inputs, scratch or outputs given to [`Fis::evaluate`] have the wrong length.
    Buffers,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Range { input, index } => write!(
                f,
                "{} {index}: range needs finite lo < hi",
                if input { "input" } else { "output" }
            ),
            Self::Table { what, index } => write!(f, "{what} {index}: outside the tables"),
            Self::Term { index, reason } => write!(f, "term {index}: {reason}"),
            Self::Rule { rule, reason } => write!(f, "rule {rule}: {reason}"),
            Self::OutputKind { output } => write!(
                f,
                "output {output}: Takagi-Sugeno outputs need constant or linear terms, \
                 Mamdani outputs need membership shapes"
            ),
            Self::Cost { output, steps } => write!(f, "output {output}: {}", cost::explain(steps)),
            Self::Buffers => f.write_str("input, scratch or output buffer has the wrong length"),
        }
    }
}

impl core::error::Error for Error {}

/// `x > 0` (false for NaN).
pub(crate) fn positive<F: Real>(x: F) -> bool {
    x > F::zero()
}

fn range<T>(s: &[T], first: u32, len: u32) -> Option<&[T]> {
    let a = first as usize;
    s.get(a..a.checked_add(len as usize)?)
}

impl<'a, F: Float> Fis<'a, F> {
    /// The terms of input `i` (empty if it does not exist).
    pub fn input_terms(&self, i: usize) -> &'a [FisTerm<F>] {
        self.inputs
            .get(i)
            .and_then(|v| range(self.terms, v.first_term, v.terms))
            .unwrap_or(&[])
    }

    /// The terms of output `o` (empty if it does not exist).
    pub fn output_terms(&self, o: usize) -> &'a [FisTerm<F>] {
        self.outputs
            .get(o)
            .and_then(|v| range(self.terms, v.first_term, v.terms))
            .unwrap_or(&[])
    }

    /// The scratch length [`Fis::evaluate`] needs: one per input, per conclusion and per
    /// output term.
    pub fn scratch_len(&self) -> usize {
        let out_terms: usize = self.outputs.iter().map(|o| o.terms as usize).sum();
        self.inputs.len() + self.conclusions.len() + out_terms
    }

    /// Checks every index, range and parameter, and bounds the cost of an evaluation
    /// ([`cost`]); a system that passes evaluates every input to `None` or a finite value
    /// (inside the range for Mamdani outputs) in bounded time. Evaluating one that
    /// does not never panics either, but its results mean nothing.
    pub fn validate(&self) -> Result<(), Error> {
        for (index, v) in self.inputs.iter().enumerate() {
            if !(v.lo.is_finite() && v.hi.is_finite() && v.lo < v.hi && (v.hi - v.lo).is_finite()) {
                return Err(Error::Range { input: true, index });
            }
            if range(self.terms, v.first_term, v.terms).is_none() {
                return Err(Error::Table {
                    what: "input",
                    index,
                });
            }
        }
        for (index, v) in self.outputs.iter().enumerate() {
            // A Takagi-Sugeno output never integrates over its range: an empty one (lo == hi)
            // is allowed there.
            let ordered = v.lo < v.hi || (v.method.is_sugeno() && v.lo == v.hi);
            if !(v.lo.is_finite() && v.hi.is_finite() && ordered && (v.hi - v.lo).is_finite()) {
                return Err(Error::Range {
                    input: false,
                    index,
                });
            }
            let Some(terms) = range(self.terms, v.first_term, v.terms) else {
                return Err(Error::Table {
                    what: "output",
                    index,
                });
            };
            let sugeno = v.method.is_sugeno();
            for t in terms {
                let is_sugeno_term = matches!(t.shape, Shape::Constant(_) | Shape::Linear { .. });
                if sugeno != is_sugeno_term {
                    return Err(Error::OutputKind { output: index });
                }
            }
            if v.default.is_some_and(|d| !d.is_finite()) {
                return Err(Error::Range {
                    input: false,
                    index,
                });
            }
        }
        for (index, t) in self.terms.iter().enumerate() {
            self.check_term(t)
                .map_err(|reason| Error::Term { index, reason })?;
        }
        for (b, block) in self.blocks.iter().enumerate() {
            if range(self.rules, block.first_rule, block.rules).is_none() {
                return Err(Error::Table {
                    what: "block",
                    index: b,
                });
            }
        }
        for (rule, r) in self.rules.iter().enumerate() {
            self.check_rule(r)
                .map_err(|reason| Error::Rule { rule, reason })?;
        }
        for output in 0..self.outputs.len() {
            let steps = self.output_steps(output);
            if steps > cost::MAX_STEPS {
                return Err(Error::Cost { output, steps });
            }
        }
        Ok(())
    }

    fn check_term(&self, t: &FisTerm<F>) -> Result<(), &'static str> {
        let (zero, one) = (F::zero(), F::one());
        if !(t.height >= zero && t.height <= one) {
            return Err("height outside [0, 1]");
        }
        let finite = |v: &[F]| v.iter().all(|x| x.is_finite());
        let ordered = |v: &[F]| v.windows(2).all(|w| matches!(w, [a, b] if a <= b));
        let ok = match t.shape {
            Shape::Triangle(a, b, c) => finite(&[a, b, c]) && ordered(&[a, b, c]),
            Shape::Trapezoid(a, b, c, d) | Shape::PiShape(a, b, c, d) => {
                finite(&[a, b, c, d]) && ordered(&[a, b, c, d])
            }
            Shape::Rectangle(s, e) => finite(&[s, e]) && s <= e,
            Shape::Ramp(s, e) | Shape::Arc(s, e) => finite(&[s, e]) && s != e,
            Shape::SShape(s, e) | Shape::ZShape(s, e) | Shape::SemiEllipse(s, e) => {
                finite(&[s, e]) && s < e
            }
            Shape::Points { first, len } => match range(self.points, first, len) {
                Some(p) if !p.is_empty() => {
                    p.iter().all(|q| finite(q))
                        && p.windows(2).all(|w| matches!(w, [a, b] if a[0] <= b[0]))
                        && p.iter().all(|q| q[1] >= zero && q[1] <= one)
                }
                _ => false,
            },
            Shape::Singleton(x) | Shape::Constant(x) => x.is_finite(),
            Shape::Gaussian(m, s) => finite(&[m, s]) && s > zero,
            Shape::Gaussian2(m1, s1, m2, s2) => finite(&[m1, s1, m2, s2]) && s1 > zero && s2 > zero,
            Shape::Bell(c, w, s) => finite(&[c, w, s]) && w != zero,
            Shape::Sigmoid(i, s) => finite(&[i, s]),
            Shape::SigmoidDifference(a, b, c, d) | Shape::SigmoidProduct(a, b, c, d) => {
                finite(&[a, b, c, d])
            }
            Shape::Cosine(c, w) | Shape::Spike(c, w) => finite(&[c, w]) && w > zero,
            Shape::Concave(i, e) => finite(&[i, e]) && i != e,
            Shape::Binary { start, .. } => start.is_finite(),
            Shape::Linear { first, len } => match range(self.params, first, len) {
                Some(c) => finite(c) && (c.len() == self.inputs.len() + 1),
                None => false,
            },
        };
        if ok {
            Ok(())
        } else {
            Err("invalid parameters")
        }
    }

    fn check_rule(&self, r: &Rule<F>) -> Result<(), &'static str> {
        if !(r.weight >= F::zero() && r.weight <= F::one()) {
            return Err("weight outside [0, 1]");
        }
        let ops = range(self.program, r.first_op, r.ops).ok_or("antecedent outside the table")?;
        let mut depth = 0usize;
        for op in ops {
            match *op {
                Op::Is { input, term, .. } => {
                    let v = self.inputs.get(input as usize).ok_or("no such input")?;
                    if term >= v.terms {
                        return Err("no such input term");
                    }
                    depth += 1;
                    if depth > STACK {
                        return Err("antecedent nests too deep");
                    }
                }
                Op::And | Op::Or => {
                    if depth < 2 {
                        return Err("malformed antecedent");
                    }
                    depth -= 1;
                }
            }
        }
        if depth != 1 {
            return Err("malformed antecedent");
        }
        let cs = range(self.conclusions, r.first_conclusion, r.conclusions)
            .ok_or("conclusions outside the table")?;
        for c in cs {
            let o = self
                .outputs
                .get(c.output as usize)
                .ok_or("no such output")?;
            if c.term >= o.terms {
                return Err("no such output term");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod closed_tests;
#[cfg(test)]
mod tests;
