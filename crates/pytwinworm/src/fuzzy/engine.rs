//! A Mamdani system whose sizes are known only at run time, run by the engine of
//! `twinworm-fuzzy`.
//!
//! Python describes a system with any number of inputs and terms, so the sizes cannot be type
//! parameters here. Nothing of the engine is re-implemented: the rule loop is the crate's
//! [`RuleBaseIn`] over `Vec`s (the same code as `MamdaniN`'s array-backed rule base), every variable is a
//! [`Variable<f64, N>`] and the output an [`Output<f64, M>`] of the crate, chosen by a `match`
//! over `N, M ∈ 1..=MAX_TERMS` (macro-generated), so fuzzification and defuzzification (the
//! exact centroid above all) are the crate's own code too. What remains here is glue: the flat
//! degree vector, scratch buffers and the trace in `Vec`s. A system built here from the
//! paper's definitions therefore gives the same bits as `paper::two_input::<f64>()`; the Python
//! tests check that.

use twinworm_fuzzy::engine::{Cell, RuleBaseIn};
use twinworm_fuzzy::{Config, Defuzzifier, Output, SystemError, Term, TermIndex, Variable};

/// Most terms a variable may have (inputs and output alike).
pub const MAX_TERMS: usize = 16;

/// Degrees kept on the stack for one evaluation; larger systems use the heap.
const STACK_DEGREES: usize = 64;

/// One linguistic variable of any size from 1 to [`MAX_TERMS`].
macro_rules! sized {
    ($($n:literal => $v:ident),* $(,)?) => {
        /// An input variable of the fuzzy crate, whatever its number of terms.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum AnyVariable {
            $(
                #[doc = concat!("A variable with ", stringify!($n), " terms.")]
                $v(Variable<f64, $n>),
            )*
        }

        /// An output variable of the fuzzy crate, prepared for defuzzification, whatever its
        /// number of terms.
        ///
        /// The variants differ in size (the segments of the exact centroid grow with the
        /// terms), but a system holds one output, behind an `Arc`: boxing would only add an
        /// indirection to every evaluation.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum AnyOutput {
            $(
                #[doc = concat!("An output with ", stringify!($n), " terms.")]
                $v(Output<f64, $n>),
            )*
        }

        impl AnyVariable {
            /// The variable on `[lo, hi]` with `terms`, validated by the fuzzy crate.
            pub fn new(lo: f64, hi: f64, terms: &[Term<f64>]) -> Result<Self, BuildError> {
                match terms.len() {
                    $($n => match <[Term<f64>; $n]>::try_from(terms) {
                        Ok(t) => Ok(Self::$v(Variable::new(lo, hi, t)?)),
                        Err(_) => Err(BuildError::TermCount(terms.len())),
                    },)*
                    n => Err(BuildError::TermCount(n)),
                }
            }

            /// The membership of `x` in every term (after clamping), written into `out`.
            #[inline]
            pub fn fuzzify_into(&self, x: f64, out: &mut [f64]) {
                match self {
                    $(Self::$v(v) => {
                        for (o, d) in out.iter_mut().zip(v.fuzzify(x)) {
                            *o = d;
                        }
                    })*
                }
            }

            /// The terms.
            pub fn terms(&self) -> &[Term<f64>] {
                match self {
                    $(Self::$v(v) => v.terms(),)*
                }
            }

            /// `x` clamped into the universe, as fuzzification does.
            pub fn clamp(&self, x: f64) -> f64 {
                match self {
                    $(Self::$v(v) => v.clamp(x),)*
                }
            }
        }

        impl AnyOutput {
            /// The output on `[lo, hi]` with `terms`; `active[k] == false` marks a term that
            /// always keeps level 0 (no rule with a positive weight concludes it), which the
            /// exact centroid then leaves out, as the crate's systems do.
            pub fn new(
                lo: f64,
                hi: f64,
                terms: &[Term<f64>],
                active: &[bool],
            ) -> Result<Self, BuildError> {
                match terms.len() {
                    $($n => match <[Term<f64>; $n]>::try_from(terms) {
                        Ok(t) => {
                            let v = Variable::new(lo, hi, t)?;
                            Ok(Self::$v(Output::with_active(v, &fill_with(active, true))))
                        }
                        Err(_) => Err(BuildError::TermCount(terms.len())),
                    },)*
                    n => Err(BuildError::TermCount(n)),
                }
            }

            /// Defuzzifies the clip levels (one per term) with the crate's `Output::defuzzify`.
            #[inline]
            pub fn defuzzify(&self, levels: &[f64], method: Defuzzifier) -> Option<f64> {
                match self {
                    $(Self::$v(o) => o.defuzzify(&fill_with(levels, 0.0), method),)*
                }
            }

            /// The aggregated membership `max_k min(h_k, μ_k(y))` at `y`.
            pub fn membership(&self, levels: &[f64], y: f64) -> f64 {
                match self {
                    $(Self::$v(o) => o.membership(&fill_with(levels, 0.0), y),)*
                }
            }
        }
    };
}

sized!(
    1 => N1, 2 => N2, 3 => N3, 4 => N4, 5 => N5, 6 => N6, 7 => N7, 8 => N8,
    9 => N9, 10 => N10, 11 => N11, 12 => N12, 13 => N13, 14 => N14, 15 => N15, 16 => N16,
);

/// `values` as an array of `M` (missing entries `missing`, extra ones ignored: never a panic).
#[inline(always)]
fn fill_with<T: Copy, const M: usize>(values: &[T], missing: T) -> [T; M] {
    let mut a = [missing; M];
    for (d, s) in a.iter_mut().zip(values) {
        *d = *s;
    }
    a
}

/// Why the fuzzy crate refused a variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BuildError {
    /// Not between 1 and [`MAX_TERMS`] terms.
    TermCount(usize),
    /// The universe is invalid.
    Universe(twinworm_fuzzy::VariableError),
    /// The fuzzy crate refused a rule.
    Rules(SystemError),
}

impl From<SystemError> for BuildError {
    fn from(e: SystemError) -> Self {
        Self::Rules(e)
    }
}

impl From<twinworm_fuzzy::VariableError> for BuildError {
    fn from(e: twinworm_fuzzy::VariableError) -> Self {
        Self::Universe(e)
    }
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TermCount(n) => write!(f, "needs 1 to {MAX_TERMS} terms, got {n}"),
            Self::Universe(e) => write!(f, "{e}"),
            Self::Rules(e) => write!(f, "{e}"),
        }
    }
}

/// The crate's rule base, in `Vec`s.
pub type RuleBaseVec = RuleBaseIn<f64, Vec<usize>, Vec<Cell<f64>>, Vec<usize>>;

/// A rule by indices: `(input, term)` antecedents, the output term and the weight.
pub type RuleIndices = (Vec<(usize, usize)>, usize, Option<f64>);

/// Everything one evaluation computed.
#[derive(Debug, Clone, PartialEq)]
pub struct DynTrace {
    /// Membership of each input in each of its terms.
    pub degrees: Vec<Vec<f64>>,
    /// Weighted firing strength of each rule, in rule order.
    pub strengths: Vec<f64>,
    /// Clip level of each output term.
    pub levels: Vec<f64>,
    /// The result (fallback applied).
    pub output: Option<f64>,
}

/// A Mamdani system of run-time size over the fuzzy crate's variables, rule base and output.
#[derive(Debug, Clone, PartialEq)]
pub struct DynMamdani {
    inputs: Vec<AnyVariable>,
    /// Where each input's degrees start in the flat degree vector (plus the total at the end).
    term_offsets: Vec<usize>,
    /// The output, its inactive terms left out of the exact centroid.
    output: AnyOutput,
    output_terms: usize,
    rules: RuleBaseVec,
    config: Config<f64>,
}

impl DynMamdani {
    /// A system from validated parts (the rules' indices must be in range: [`super::spec`]
    /// checks them with messages in Python's terms; the crate checks them again).
    pub fn new(
        inputs: Vec<AnyVariable>,
        output_universe: (f64, f64),
        output_terms: &[Term<f64>],
        rules: Vec<RuleIndices>,
        config: Config<f64>,
    ) -> Result<Self, BuildError> {
        let terms: Vec<usize> = inputs.iter().map(|v| v.terms().len()).collect();
        let mut parts = Vec::with_capacity(rules.len());
        for (antecedents, consequent, weight) in rules {
            let mut a: Vec<Option<TermIndex>> = vec![None; terms.len()];
            for (k, t) in antecedents {
                let t = TermIndex::try_from(t).map_err(|_| BuildError::TermCount(t))?;
                if let Some(slot) = a.get_mut(k) {
                    *slot = Some(t);
                }
            }
            let c =
                TermIndex::try_from(consequent).map_err(|_| BuildError::TermCount(consequent))?;
            parts.push((a, c, weight));
        }
        let (n, m) = (parts.len(), output_terms.len());
        let slots = vec![0; n * terms.len()];
        let rules =
            RuleBaseVec::new_in(&terms, &parts, slots, vec![Cell::default(); n], vec![0; m])?;
        let mut active = vec![false; output_terms.len()];
        rules.active_into(&mut active);
        let (lo, hi) = output_universe;
        let output = AnyOutput::new(lo, hi, output_terms, &active)?;
        let mut term_offsets = Vec::with_capacity(inputs.len() + 1);
        let mut total = 0;
        for n in &terms {
            term_offsets.push(total);
            total += n;
        }
        term_offsets.push(total);
        Ok(Self {
            inputs,
            term_offsets,
            output,
            output_terms: output_terms.len(),
            rules,
            config,
        })
    }

    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        self.inputs.len()
    }

    /// The inputs.
    pub fn inputs(&self) -> &[AnyVariable] {
        &self.inputs
    }

    /// The output (its aggregated membership, [`AnyOutput::membership`], takes one level per
    /// term).
    pub fn output(&self) -> &AnyOutput {
        &self.output
    }

    /// The compiled rules.
    pub fn rules(&self) -> &RuleBaseVec {
        &self.rules
    }

    /// The inference options.
    pub fn config(&self) -> &Config<f64> {
        &self.config
    }

    fn total_terms(&self) -> usize {
        self.term_offsets.last().copied().unwrap_or(0)
    }

    /// Fuzzifies `x` (one value per input; missing inputs keep degree 0) into `degrees`.
    #[inline]
    fn fuzzify_into(&self, x: &[f64], degrees: &mut [f64]) {
        for ((v, &xi), w) in self.inputs.iter().zip(x).zip(self.term_offsets.windows(2)) {
            if let [start, end] = *w
                && let Some(out) = degrees.get_mut(start..end)
            {
                v.fuzzify_into(xi, out);
            }
        }
    }

    /// The crisp output for `x` (one value per input); `None` if no rule fired and there is no
    /// fallback.
    #[inline]
    pub fn evaluate(&self, x: &[f64]) -> Option<f64> {
        let mut stack = [0.0; STACK_DEGREES];
        let mut heap = Vec::new();
        let degrees = self.scratch(&mut stack, &mut heap);
        let mut levels = [0.0; MAX_TERMS];
        let levels = &mut levels[..self.output_terms.min(MAX_TERMS)];
        self.fuzzify_into(x, degrees);
        self.rules.levels(self.config.and, degrees, levels);
        self.finish(levels)
    }

    /// Evaluates `columns[k][i]` for every row `i` into `out[i]` (NaN where no rule fired and
    /// there is no fallback). Every column must be as long as `out`; shorter ones read as NaN.
    pub fn evaluate_columns(&self, columns: &[&[f64]], out: &mut [f64]) {
        let mut stack = [0.0; STACK_DEGREES];
        let mut heap = Vec::new();
        let degrees = self.scratch(&mut stack, &mut heap);
        let mut levels = [0.0; MAX_TERMS];
        let levels = &mut levels[..self.output_terms.min(MAX_TERMS)];
        let mut x = vec![f64::NAN; self.inputs.len()];
        for (i, o) in out.iter_mut().enumerate() {
            for (xk, col) in x.iter_mut().zip(columns) {
                *xk = col.get(i).copied().unwrap_or(f64::NAN);
            }
            self.fuzzify_into(&x, degrees);
            self.rules.levels(self.config.and, degrees, levels);
            *o = self.finish(levels).unwrap_or(f64::NAN);
        }
    }

    /// Evaluates and returns every intermediate result.
    pub fn trace(&self, x: &[f64]) -> DynTrace {
        let mut degrees = vec![0.0; self.total_terms()];
        self.fuzzify_into(x, &mut degrees);
        let and = self.config.and;
        let mut levels = vec![0.0; self.output_terms];
        self.rules.levels(and, &degrees, &mut levels);
        let mut strengths = vec![0.0; self.rules.len()];
        self.rules.strengths(and, &degrees, &mut strengths);
        let per_input = self
            .term_offsets
            .windows(2)
            .map(|w| match *w {
                [a, b] => degrees.get(a..b).map(<[f64]>::to_vec).unwrap_or_default(),
                _ => Vec::new(),
            })
            .collect();
        DynTrace {
            degrees: per_input,
            strengths,
            output: self.finish(&levels),
            levels,
        }
    }

    fn finish(&self, levels: &[f64]) -> Option<f64> {
        self.output
            .defuzzify(levels, self.config.defuzzifier)
            .or(self.config.fallback)
    }

    /// The flat degree vector, zeroed: on the stack when it fits.
    fn scratch<'a>(
        &self,
        stack: &'a mut [f64; STACK_DEGREES],
        heap: &'a mut Vec<f64>,
    ) -> &'a mut [f64] {
        let n = self.total_terms();
        if n <= STACK_DEGREES {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            heap.as_mut_slice()
        }
    }
}
