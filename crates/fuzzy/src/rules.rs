//! Rule bases: 1-D and 2-D tables and a general rule list, all fixed-size and `const`.
//!
//! A rule `IF x1 is A1 AND … THEN y is C` is stored by term indices (`u8`, so at most 256 terms
//! per variable). In a table, the cell of the antecedent terms holds `Some(consequent)`, or `None`
//! for "no adjustment" (no rule). Every rule may carry a weight `w ∈ [0, 1]` that scales its firing
//! strength; without weights every rule has `w = 1`.
//!
//! The constructors are `const fn`, so rule bases can live in `const` or `static` items. The term
//! indices and weights are checked when a system is built from them
//! ([`crate::system::Error`]).

/// A term index of a linguistic variable.
pub type TermIndex = u8;

/// A one-input rule table: `consequents[i]` is the output term for input term `i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuleTable1<F, const N: usize> {
    consequents: [Option<TermIndex>; N],
    weights: Option<[F; N]>,
}

impl<F: Copy, const N: usize> RuleTable1<F, N> {
    /// A table without weights.
    ///
    /// ```
    /// use twinworm_fuzzy::RuleTable1;
    /// // E small -> large, E medium -> medium, E large -> small (the paper's one-input rules).
    /// const RULES: RuleTable1<f64, 3> = RuleTable1::new([Some(2), Some(1), Some(0)]);
    /// assert_eq!(RULES.consequents()[0], Some(2));
    /// ```
    pub const fn new(consequents: [Option<TermIndex>; N]) -> Self {
        Self {
            consequents,
            weights: None,
        }
    }

    /// The same table with a weight per cell (used for the cells that hold a rule).
    pub const fn with_weights(self, weights: [F; N]) -> Self {
        Self {
            consequents: self.consequents,
            weights: Some(weights),
        }
    }

    /// The consequent of each input term.
    pub const fn consequents(&self) -> &[Option<TermIndex>; N] {
        &self.consequents
    }

    /// The weights, if any.
    pub const fn weights(&self) -> Option<&[F; N]> {
        self.weights.as_ref()
    }
}

/// A two-input rule table: `consequents[i][j]` is the output term for term `i` of the first
/// input and term `j` of the second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuleTable2<F, const NA: usize, const NB: usize> {
    consequents: [[Option<TermIndex>; NB]; NA],
    weights: Option<[[F; NB]; NA]>,
}

impl<F: Copy, const NA: usize, const NB: usize> RuleTable2<F, NA, NB> {
    /// A table without weights.
    ///
    /// ```
    /// use twinworm_fuzzy::RuleTable2;
    /// const RULES: RuleTable2<f32, 2, 2> = RuleTable2::new([[Some(0), None], [None, Some(1)]]);
    /// assert_eq!(RULES.consequents()[1][1], Some(1));
    /// assert!(RULES.weights().is_none());
    /// ```
    pub const fn new(consequents: [[Option<TermIndex>; NB]; NA]) -> Self {
        Self {
            consequents,
            weights: None,
        }
    }

    /// The same table with a weight per cell (used for the cells that hold a rule).
    pub const fn with_weights(self, weights: [[F; NB]; NA]) -> Self {
        Self {
            consequents: self.consequents,
            weights: Some(weights),
        }
    }

    /// The consequent of each pair of input terms.
    pub const fn consequents(&self) -> &[[Option<TermIndex>; NB]; NA] {
        &self.consequents
    }

    /// The weights, if any.
    pub const fn weights(&self) -> Option<&[[F; NB]; NA]> {
        self.weights.as_ref()
    }
}

/// One rule of a [`RuleList`] over `I` inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule<F, const I: usize> {
    antecedents: [Option<TermIndex>; I],
    consequent: TermIndex,
    weight: Option<F>,
}

impl<F: Copy, const I: usize> Rule<F, I> {
    /// `IF input k is antecedents[k] (for each k with Some) THEN output is consequent`.
    /// `None` leaves an input out of the rule; at least one input must take part.
    ///
    /// ```
    /// use twinworm_fuzzy::Rule;
    /// // IF error is large (2) AND velocity is S (2) THEN δKp is small (0).
    /// const R: Rule<f64, 2> = Rule::new([Some(2), Some(2)], 0).with_weight(0.5);
    /// assert_eq!(R.weight(), Some(0.5));
    /// ```
    pub const fn new(antecedents: [Option<TermIndex>; I], consequent: TermIndex) -> Self {
        Self {
            antecedents,
            consequent,
            weight: None,
        }
    }

    /// The same rule with weight `w` (must lie in `[0, 1]`).
    pub const fn with_weight(self, w: F) -> Self {
        Self {
            antecedents: self.antecedents,
            consequent: self.consequent,
            weight: Some(w),
        }
    }

    /// The antecedent term of each input (`None`: the input is not part of the rule).
    pub const fn antecedents(&self) -> &[Option<TermIndex>; I] {
        &self.antecedents
    }

    /// The output term.
    pub const fn consequent(&self) -> TermIndex {
        self.consequent
    }

    /// The weight, if set (otherwise 1).
    pub const fn weight(&self) -> Option<F> {
        self.weight
    }
}

/// A list of `R` rules over `I` inputs, owned as an array (no allocation). The result of
/// inference does not depend on the order of the rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuleList<F, const I: usize, const R: usize> {
    rules: [Rule<F, I>; R],
}

impl<F: Copy, const I: usize, const R: usize> RuleList<F, I, R> {
    /// A rule list from an array of rules.
    pub const fn new(rules: [Rule<F, I>; R]) -> Self {
        Self { rules }
    }

    /// The rules.
    pub const fn rules(&self) -> &[Rule<F, I>; R] {
        &self.rules
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T2: RuleTable2<f64, 2, 3> =
        RuleTable2::new([[Some(0), None, Some(1)], [None, None, Some(2)]])
            .with_weights([[1.0, 0.0, 0.5], [0.0, 0.0, 0.25]]);
    static LIST: RuleList<f32, 3, 2> = RuleList::new([
        Rule::new([Some(0), None, Some(1)], 2),
        Rule::new([None, Some(1), None], 0).with_weight(0.5),
    ]);

    #[test]
    fn tables_and_lists_are_const() {
        assert_eq!(T2.consequents()[0][2], Some(1));
        assert_eq!(T2.weights().map(|w| w[1][2]), Some(0.25));
        assert_eq!(LIST.rules()[1].weight(), Some(0.5));
        assert_eq!(LIST.rules()[0].antecedents(), &[Some(0), None, Some(1)]);
        assert_eq!(LIST.rules()[0].consequent(), 2);
        const T1: RuleTable1<f32, 3> =
            RuleTable1::new([Some(2), Some(1), Some(0)]).with_weights([1.0; 3]);
        assert_eq!(T1.weights(), Some(&[1.0; 3]));
    }
}
