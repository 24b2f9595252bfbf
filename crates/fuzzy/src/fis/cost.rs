//! The cost of evaluating a [`Fis`], bounded by [`Fis::validate`] so that every system it
//! accepts evaluates in a bounded time.
//!
//! A Mamdani output's set is walked piece by piece ([`super::integrate`]); each piece costs a
//! few steps per implied set (the next kink, the clip points, the lines or the quadrature's
//! memberships). The pieces are at most `1 + K + Σ (kᵢ + 1)`, `K` the kinks of the output's
//! terms and the sum over the implied sets, `kᵢ` the kinks of set `i`'s term. The cost is
//! counted as
//!
//! `steps = pieces × (sets + 1) × (1 + ⌈log₂ n⌉) × s × w`
//!
//! with `n` the longest point list among the output's terms (bisected for each kink and
//! membership), `s` = [`SMOOTH`] if the set is not made of straight lines (a smooth term, an
//! s-norm other than maximum and unbounded sum, an implication other than minimum and
//! product: adaptive quadrature and bisected clip points) else 1, and `w` = 2 for the bisector and the maxima (two walks) else 1. With
//! maximum aggregation, one implication and no complement the rules concluding one term make
//! one implied set, so `sets` is at most the output's terms. Takagi–Sugeno outputs cost one
//! step per conclusion and term and are not bounded here. A [plan](super::plan) walks the same
//! pieces with less work per piece (each of its sorted kinks is passed once per evaluation,
//! fewer than the pieces), so the bound holds for it too.

use core::fmt;

use super::{Fis, Float, Method, SNorm, TNorm, range};

/// The most [steps](self) one output of a system may cost. A step took 15 to 35 ns on a
/// 2-core machine at load average 9 (optimised build), so one evaluation at the bound takes
/// at most about 0.6 s there, and less on an idle machine.
pub const MAX_STEPS: u64 = 1 << 24;

/// Steps of a smooth piece relative to a straight one (its quadrature evaluates the set at
/// 15 points per panel, a few panels, and bisects its clip points).
pub const SMOOTH: u64 = 64;

impl<F: Float> Fis<'_, F> {
    /// The steps evaluating output `o` costs at most (see the [module](self)); `0` for a
    /// Takagi–Sugeno output or one that does not exist.
    pub fn output_steps(&self, o: usize) -> u64 {
        let Some(out) = self.outputs.get(o) else {
            return 0;
        };
        if out.method.is_sugeno() {
            return 0;
        }
        let terms = self.output_terms(o);
        let kinks = |t: usize| terms.get(t).map_or(0, |t| t.kink_count() as u64);
        let (mut all_kinks, mut term_pieces, mut longest, mut smooth) = (0u64, 0u64, 0u64, false);
        for (t, term) in terms.iter().enumerate() {
            all_kinks = all_kinks.saturating_add(kinks(t));
            term_pieces = term_pieces.saturating_add(kinks(t) + 1);
            if let super::Shape::Points { len, .. } = term.shape {
                longest = longest.max(u64::from(len));
            }
            smooth |= !term.is_linear();
        }
        // Only max and unbounded sum of lines are lines: other s-norms need the quadrature.
        smooth |= !matches!(out.aggregation, SNorm::Maximum | SNorm::UnboundedSum);
        let (mut sets, mut set_pieces) = (0u64, 0u64);
        let (mut implication, mut uniform) = (None, true);
        for block in self.blocks {
            let rules = range(self.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let cs = range(self.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for c in cs.iter().filter(|c| c.output as usize == o) {
                    sets += 1;
                    set_pieces = set_pieces.saturating_add(kinks(c.term as usize) + 1);
                    uniform &= !c.complement && implication.is_none_or(|i| i == block.implication);
                    implication = Some(block.implication);
                    smooth |= !matches!(block.implication, TNorm::Minimum | TNorm::Product);
                }
            }
        }
        // The rules concluding one term count once (see `integrate`).
        if out.aggregation == SNorm::Maximum && uniform {
            sets = sets.min(terms.len() as u64);
            set_pieces = set_pieces.min(term_pieces);
        }
        let pieces = 1u64.saturating_add(all_kinks).saturating_add(set_pieces);
        let walks = match out.method {
            Method::Centroid | Method::WeightedAverage | Method::WeightedSum => 1,
            _ => 2,
        };
        pieces
            .saturating_mul(sets + 1)
            .saturating_mul(bisections(longest))
            .saturating_mul(if smooth { SMOOTH } else { 1 })
            .saturating_mul(walks)
    }
}

/// What [`super::Error::Cost`] says after naming the output.
pub fn explain(steps: u64) -> impl fmt::Display {
    struct Text(u64);
    impl fmt::Display for Text {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(
                f,
                "one evaluation may take {} steps (pieces of its set × implied sets × the cost of a piece), \
                 more than the bound of {} (use fewer rules, terms or points; with maximum \
                 aggregation the rules that conclude one term count once)",
                self.0, MAX_STEPS
            )
        }
    }
    Text(steps)
}

/// `1 + ⌈log₂ n⌉`: the steps of bisecting a list of `n` points.
fn bisections(n: u64) -> u64 {
    1 + u64::from(u64::BITS - n.saturating_sub(1).leading_zeros())
}

#[cfg(test)]
mod tests {
    #[test]
    fn bisections_of_a_point_list() {
        let got = [0, 1, 2, 3, 4, 5, 65_536, 65_537].map(super::bisections);
        assert_eq!(got, [1, 1, 2, 3, 3, 4, 17, 18]);
    }
}
