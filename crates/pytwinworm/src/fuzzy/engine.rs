//! A Mamdani system whose sizes are known only at run time, built from the const-generic parts
//! of `twinworm-fuzzy`.
//!
//! Python describes a system with any number of inputs and terms, so the sizes cannot be type
//! parameters here. Rather than re-implement the engine, every variable is a
//! [`Variable<f64, N>`] and the output an [`Output<f64, M>`] of the fuzzy crate, chosen by a
//! `match` over `N, M ∈ 1..=MAX_TERMS` (macro-generated); fuzzification and defuzzification
//! (the exact centroid above all) are the crate's own code. What remains here is the rule loop,
//! which performs exactly the operations of `Mamdani1`/`Mamdani2`/`MamdaniN`: the strength of a
//! rule is the [`And`](twinworm_fuzzy::And) of its antecedent degrees, times its weight if it has one, and the clip
//! level of an output term is the largest strength of its rules (compare-and-select, in any
//! order). A system built here from the paper's definitions therefore gives the same bits as
//! `paper::two_input::<f64>()`; the Python tests check that.

use twinworm_fuzzy::{Config, Defuzzifier, Output, Term, Variable};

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

        /// An output variable of the fuzzy crate, whatever its number of terms.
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
            /// The output on `[lo, hi]` with `terms`.
            pub fn new(lo: f64, hi: f64, terms: &[Term<f64>]) -> Result<Self, BuildError> {
                match terms.len() {
                    $($n => match <[Term<f64>; $n]>::try_from(terms) {
                        Ok(t) => Ok(Self::$v(Output::new(Variable::new(lo, hi, t)?))),
                        Err(_) => Err(BuildError::TermCount(terms.len())),
                    },)*
                    n => Err(BuildError::TermCount(n)),
                }
            }

            /// Defuzzifies the clip levels (one per term) with the crate's `Output::defuzzify`.
            #[inline]
            pub fn defuzzify(&self, levels: &[f64], method: Defuzzifier) -> Option<f64> {
                match self {
                    $(Self::$v(o) => o.defuzzify(&fill(levels), method),)*
                }
            }

            /// The aggregated membership `max_k min(h_k, μ_k(y))` at `y`.
            pub fn membership(&self, levels: &[f64], y: f64) -> f64 {
                match self {
                    $(Self::$v(o) => o.membership(&fill(levels), y),)*
                }
            }
        }
    };
}

sized!(
    1 => N1, 2 => N2, 3 => N3, 4 => N4, 5 => N5, 6 => N6, 7 => N7, 8 => N8,
    9 => N9, 10 => N10, 11 => N11, 12 => N12, 13 => N13, 14 => N14, 15 => N15, 16 => N16,
);

/// `levels` as an array of `M` (missing entries 0, extra ones ignored: never a panic).
#[inline(always)]
fn fill<const M: usize>(levels: &[f64]) -> [f64; M] {
    let mut a = [0.0; M];
    for (d, s) in a.iter_mut().zip(levels) {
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
        }
    }
}

/// A rule by indices: `(input, term)` antecedents, the output term and the weight.
pub type RuleIndices = (Vec<(usize, usize)>, usize, Option<f64>);

/// One rule, by indices: the antecedent terms as offsets into the flat degree vector.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledRule {
    /// `(input, term)` of every antecedent that takes part (at least one).
    pub antecedents: Vec<(usize, usize)>,
    /// Offsets of those degrees in the flat degree vector.
    offsets: Vec<usize>,
    /// Output term.
    pub consequent: usize,
    /// Weight in `[0, 1]`, if any.
    pub weight: Option<f64>,
}

impl CompiledRule {
    /// A rule; `term_offsets[k]` is where input `k`'s degrees start in the flat vector.
    pub fn new(
        antecedents: Vec<(usize, usize)>,
        consequent: usize,
        weight: Option<f64>,
        term_offsets: &[usize],
    ) -> Self {
        let offsets = antecedents
            .iter()
            .map(|&(k, t)| term_offsets.get(k).copied().unwrap_or(0) + t)
            .collect();
        Self {
            antecedents,
            offsets,
            consequent,
            weight,
        }
    }
}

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

/// A Mamdani system of run-time size over the fuzzy crate's variables and output.
///
/// Like the crate's systems, it integrates only the output terms that some rule concludes
/// with a positive weight (the others keep level 0): `Mamdani1`/`Mamdani2`/`MamdaniN` prune
/// them from the exact centroid's segments (`Output::with_active`), and an output built from
/// the active terms alone has exactly those segments, so the results agree to the bit.
#[derive(Debug, Clone, PartialEq)]
pub struct DynMamdani {
    inputs: Vec<AnyVariable>,
    /// Where each input's degrees start in the flat degree vector (plus the total at the end).
    term_offsets: Vec<usize>,
    /// The output over the active terms only, for defuzzification.
    output: AnyOutput,
    /// The output over all its terms, for the aggregated membership.
    full_output: AnyOutput,
    /// The output term (index into all terms) of each active term.
    active: Vec<usize>,
    output_terms: usize,
    /// Rules with their consequents as indices into the active terms.
    rules: Vec<CompiledRule>,
    config: Config<f64>,
}

impl DynMamdani {
    /// A system from validated parts (the rules' indices must be in range: [`super::spec`]
    /// checks them; an index out of range would read a degree of 0, never panic).
    pub fn new(
        inputs: Vec<AnyVariable>,
        output_universe: (f64, f64),
        output_terms: &[Term<f64>],
        rules: Vec<RuleIndices>,
        config: Config<f64>,
    ) -> Result<Self, BuildError> {
        let (lo, hi) = output_universe;
        let full_output = AnyOutput::new(lo, hi, output_terms)?;
        let mut active: Vec<usize> = (0..output_terms.len())
            .filter(|&k| {
                rules
                    .iter()
                    .any(|(_, c, w)| *c == k && w.is_none_or(|w| w > 0.0))
            })
            .collect();
        if active.is_empty() {
            // No rule can ever fire: any output gives the same "no rule fired".
            active = (0..output_terms.len()).collect();
        }
        let active_terms: Vec<Term<f64>> = active
            .iter()
            .filter_map(|&k| output_terms.get(k).copied())
            .collect();
        let output = AnyOutput::new(lo, hi, &active_terms)?;
        let mut term_offsets = Vec::with_capacity(inputs.len() + 1);
        let mut total = 0;
        for v in &inputs {
            term_offsets.push(total);
            total += v.terms().len();
        }
        term_offsets.push(total);
        let rules = rules
            .into_iter()
            .map(|(a, c, w)| {
                // A consequent outside the active terms has weight 0: it can never raise a
                // level, so it is aimed past the end, where aggregation ignores it.
                let c = active.iter().position(|&k| k == c).unwrap_or(usize::MAX);
                CompiledRule::new(a, c, w, &term_offsets)
            })
            .collect();
        Ok(Self {
            inputs,
            term_offsets,
            output,
            full_output,
            active,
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

    /// The output, over all its terms (the aggregated membership of [`AnyOutput::membership`]
    /// takes one level per term).
    pub fn full_output(&self) -> &AnyOutput {
        &self.full_output
    }

    /// The rules.
    pub fn rules(&self) -> &[CompiledRule] {
        &self.rules
    }

    /// The inference options.
    pub fn config(&self) -> &Config<f64> {
        &self.config
    }

    fn total_terms(&self) -> usize {
        self.term_offsets.last().copied().unwrap_or(0)
    }

    /// Fuzzifies `x` (one value per input) into `degrees` and aggregates into `levels`.
    #[inline]
    fn levels_into(&self, x: &[f64], degrees: &mut [f64], levels: &mut [f64]) {
        for ((v, &xi), w) in self.inputs.iter().zip(x).zip(self.term_offsets.windows(2)) {
            if let [start, end] = *w
                && let Some(out) = degrees.get_mut(start..end)
            {
                v.fuzzify_into(xi, out);
            }
        }
        for l in levels.iter_mut() {
            *l = 0.0;
        }
        let and = self.config.and;
        for rule in &self.rules {
            let s = strength(rule, degrees, and);
            if let Some(l) = levels.get_mut(rule.consequent) {
                // Mamdani aggregation, `max` as the crate writes it.
                if s > *l {
                    *l = s;
                }
            }
        }
    }

    /// The crisp output for `x` (one value per input; missing inputs read as NaN); `None` if no
    /// rule fired and there is no fallback.
    #[inline]
    pub fn evaluate(&self, x: &[f64]) -> Option<f64> {
        let mut stack = [0.0; STACK_DEGREES];
        let mut heap = Vec::new();
        let degrees = self.scratch(&mut stack, &mut heap);
        let mut levels = [0.0; MAX_TERMS];
        let levels = &mut levels[..self.active.len().min(MAX_TERMS)];
        self.levels_into(x, degrees, levels);
        self.finish(levels)
    }

    /// Evaluates `columns[k][i]` for every row `i` into `out[i]` (NaN where no rule fired and
    /// there is no fallback). Every column must be as long as `out`; shorter ones read as NaN.
    pub fn evaluate_columns(&self, columns: &[&[f64]], out: &mut [f64]) {
        let mut stack = [0.0; STACK_DEGREES];
        let mut heap = Vec::new();
        let degrees = self.scratch(&mut stack, &mut heap);
        let mut levels = [0.0; MAX_TERMS];
        let levels = &mut levels[..self.active.len().min(MAX_TERMS)];
        let mut x = vec![f64::NAN; self.inputs.len()];
        for (i, o) in out.iter_mut().enumerate() {
            for (xk, col) in x.iter_mut().zip(columns) {
                *xk = col.get(i).copied().unwrap_or(f64::NAN);
            }
            self.levels_into(&x, degrees, levels);
            *o = self.finish(levels).unwrap_or(f64::NAN);
        }
    }

    /// Evaluates and returns every intermediate result.
    pub fn trace(&self, x: &[f64]) -> DynTrace {
        let mut degrees = vec![0.0; self.total_terms()];
        let mut active_levels = vec![0.0; self.active.len()];
        self.levels_into(x, &mut degrees, &mut active_levels);
        let mut levels = vec![0.0; self.output_terms];
        for (&k, &h) in self.active.iter().zip(&active_levels) {
            if let Some(l) = levels.get_mut(k) {
                *l = h;
            }
        }
        let strengths = self
            .rules
            .iter()
            .map(|r| strength(r, &degrees, self.config.and))
            .collect();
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
            output: self.finish(&active_levels),
            levels,
        }
    }

    fn finish(&self, levels: &[f64]) -> Option<f64> {
        self.output
            .defuzzify(levels, self.config.defuzzifier)
            .or(self.config.fallback)
    }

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

/// `w · AND_k μ_k`: the first degree, AND the others in order, times the weight if any.
#[inline(always)]
fn strength(rule: &CompiledRule, degrees: &[f64], and: twinworm_fuzzy::And) -> f64 {
    let mut it = rule
        .offsets
        .iter()
        .map(|&o| degrees.get(o).copied().unwrap_or(0.0));
    let first = it.next().unwrap_or(0.0);
    let s = it.fold(first, |s, d| and.apply(s, d));
    rule.weight.map_or(s, |w| s * w)
}
