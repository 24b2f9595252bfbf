//! The one rule loop, for fixed-size and run-time-sized rule bases alike.
//!
//! Every system compiles its rules the same way: the rules are grouped by consequent, each as a
//! [`Cell`] (the index of its strength and its weight), and the clip level of output term `k` is
//! `h_k = max_{cells → k} w · s_rule`, aggregated by one loop. Where the strengths come from
//! differs: a [`RuleTable2`](crate::RuleTable2) ANDs every pair of degrees at once (a short loop
//! the compiler vectorises), a [`RuleTable1`](crate::RuleTable1) has the degrees themselves, and
//! a rule list ANDs, per rule, the degrees its antecedents name.
//!
//! A compiled rule list is a [`RuleBaseInner`] over a [`Storage`], in the manner of heapless's
//! `VecInner<T, S>`: [`RuleBase`] keeps its parts in arrays sized by const generics (it is what a
//! [`MamdaniN`](crate::MamdaniN) holds), [`RuleBaseView`] borrows them as slices, and
//! [`RuleBaseIn`] keeps them in containers the caller brings (`Vec`s for the Python bindings,
//! whose systems are sized at run time), so the crate needs no `alloc`. All of them run the same
//! code, so a system built either way from the same rules gives the same bits.
//!
//! The degrees are one flat slice: input `k`'s degrees start after those of the inputs before
//! it. An antecedent is stored as the offset of its degree in that slice; an input a rule does
//! not use has no offset, and the strength starts at `1` and ANDs the used degrees in input
//! order, exactly as [`And::apply`] would one by one (`min(1, μ) = 1 · μ = μ` for `μ ∈ [0, 1]`).

use core::marker::PhantomData;

use crate::real::{Real, max};
use crate::rules::TermIndex;
use crate::system::{And, Error, check_consequent, check_weight};

/// The offset of an input that a rule does not use.
const UNUSED: usize = usize::MAX;

/// A compiled rule: the index of its strength (its position in the rule list, or its row-major
/// cell in a table) and its weight (`1` if it has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell<F> {
    pub(crate) rule: usize,
    pub(crate) weight: F,
}

impl<F: Real> Cell<F> {
    /// A placeholder for an unused slot.
    pub(crate) fn blank() -> Self {
        Self {
            rule: 0,
            weight: F::zero(),
        }
    }
}

/// A placeholder (rule 0, weight 0), to fill a buffer before [`RuleBaseInner::new_in`].
impl<F: Real> Default for Cell<F> {
    fn default() -> Self {
        Self::blank()
    }
}

impl<F: Copy> Cell<F> {
    /// The index of the rule's strength.
    pub fn rule(&self) -> usize {
        self.rule
    }

    /// The weight (`1` if the rule has none).
    pub fn weight(&self) -> F {
        self.weight
    }
}

/// Groups rules by consequent, keeping their order within a group: the first `ends[0]` cells
/// conclude output term 0, the next up to `ends[1]` term 1, and so on. `rules` yields, per rule
/// index, `Some((consequent, weight))` or `None` (a table cell without a rule). `active[k]` is
/// set if a rule with a positive weight concludes term `k`. Consequents must be in range;
/// others are dropped.
pub(crate) fn group<F: Real>(
    rules: impl Iterator<Item = Option<(TermIndex, F)>> + Clone,
    cells: &mut [Cell<F>],
    ends: &mut [usize],
    active: &mut [bool],
) {
    let mut n = 0;
    for (k, end) in ends.iter_mut().enumerate() {
        let mut on = false;
        for (rule, x) in rules.clone().enumerate() {
            let Some((c, weight)) = x else { continue };
            if usize::from(c) != k {
                continue;
            }
            if let Some(slot) = cells.get_mut(n) {
                *slot = Cell { rule, weight };
                n += 1;
            }
            on |= weight > F::zero();
        }
        *end = n;
        if let Some(a) = active.get_mut(k) {
            *a = on;
        }
    }
}

/// Mamdani aggregation over compiled rules: `levels[k] = max_{cells → k} strength(rule) · w`,
/// for every `k < ends.len()` (`levels` beyond that are left alone).
///
/// `max` is exact, so the result does not depend on the order of the rules; it starts at `0`,
/// so a term without a firing rule keeps level `0`.
#[inline(always)]
pub(crate) fn aggregate<F: Real>(
    cells: &[Cell<F>],
    ends: &[usize],
    levels: &mut [F],
    strength: impl Fn(usize) -> F,
) {
    let mut start = 0;
    for (level, &end) in levels.iter_mut().zip(ends) {
        let mut h = F::zero();
        for c in cells.get(start..end).unwrap_or_default() {
            h = max(h, strength(c.rule) * c.weight);
        }
        *level = h;
        start = end;
    }
}

mod sealed {
    pub trait Sealed {}
}

/// Where a [`RuleBaseInner`] keeps its parts: arrays ([`ArrayStorage`]), borrowed slices
/// ([`ViewStorage`]) or containers the caller brings ([`SliceStorage`]). Sealed: the parts are
/// consistent by construction.
pub trait Storage<F>: sealed::Sealed {
    /// The antecedent offsets, `arity` per rule, in rule order.
    fn slots(&self) -> &[usize];
    /// The rules grouped by consequent.
    fn cells(&self) -> &[Cell<F>];
    /// Where each output term's group of cells ends.
    fn ends(&self) -> &[usize];
}

/// The parts of a rule list of `R` rules over `I` inputs with an `M`-term output, in arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrayStorage<F, const I: usize, const R: usize, const M: usize> {
    slots: [[usize; I]; R],
    cells: [Cell<F>; R],
    ends: [usize; M],
}

impl<F, const I: usize, const R: usize, const M: usize> sealed::Sealed
    for ArrayStorage<F, I, R, M>
{
}

impl<F, const I: usize, const R: usize, const M: usize> Storage<F> for ArrayStorage<F, I, R, M> {
    fn slots(&self) -> &[usize] {
        self.slots.as_flattened()
    }
    fn cells(&self) -> &[Cell<F>] {
        &self.cells
    }
    fn ends(&self) -> &[usize] {
        &self.ends
    }
}

/// The parts of a rule base, borrowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewStorage<'a, F> {
    slots: &'a [usize],
    cells: &'a [Cell<F>],
    ends: &'a [usize],
}

impl<F> sealed::Sealed for ViewStorage<'_, F> {}

impl<F> Storage<F> for ViewStorage<'_, F> {
    fn slots(&self) -> &[usize] {
        self.slots
    }
    fn cells(&self) -> &[Cell<F>] {
        self.cells
    }
    fn ends(&self) -> &[usize] {
        self.ends
    }
}

/// The parts of a rule base of run-time size, in containers the caller brings: anything that
/// derefs to a slice (`Vec`, `Box<[_]>`, an array, a `&mut [_]`), so the crate itself never
/// allocates. Built by [`RuleBaseInner::new_in`].
#[derive(Debug, Clone, PartialEq)]
pub struct SliceStorage<S, C, E> {
    slots: S,
    cells: C,
    ends: E,
}

impl<S, C, E> sealed::Sealed for SliceStorage<S, C, E> {}

impl<F, S, C, E> Storage<F> for SliceStorage<S, C, E>
where
    S: AsRef<[usize]>,
    C: AsRef<[Cell<F>]>,
    E: AsRef<[usize]>,
{
    fn slots(&self) -> &[usize] {
        self.slots.as_ref()
    }
    fn cells(&self) -> &[Cell<F>] {
        self.cells.as_ref()
    }
    fn ends(&self) -> &[usize] {
        self.ends.as_ref()
    }
}

/// A compiled rule list over any [`Storage`]: the rule loop of [`MamdaniN`](crate::MamdaniN) and
/// of run-time-sized systems.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuleBaseInner<F, S> {
    arity: usize,
    storage: S,
    _float: PhantomData<F>,
}

/// A rule base of `R` rules over `I` inputs and `M` output terms, in arrays.
pub type RuleBase<F, const I: usize, const R: usize, const M: usize> =
    RuleBaseInner<F, ArrayStorage<F, I, R, M>>;

/// A borrowed rule base of any size ([`RuleBaseInner::as_view`]).
pub type RuleBaseView<'a, F> = RuleBaseInner<F, ViewStorage<'a, F>>;

/// A rule base whose sizes are known only at run time, in the caller's containers
/// ([`RuleBaseInner::new_in`]).
pub type RuleBaseIn<F, S, C, E> = RuleBaseInner<F, SliceStorage<S, C, E>>;

/// One rule as [`compile`] reads it.
pub(crate) trait RuleParts<F> {
    fn antecedents(&self) -> &[Option<TermIndex>];
    fn consequent(&self) -> TermIndex;
    fn weight(&self) -> Option<F>;
}

impl<F: Copy, const I: usize> RuleParts<F> for crate::rules::Rule<F, I> {
    fn antecedents(&self) -> &[Option<TermIndex>] {
        crate::rules::Rule::antecedents(self)
    }
    fn consequent(&self) -> TermIndex {
        crate::rules::Rule::consequent(self)
    }
    fn weight(&self) -> Option<F> {
        crate::rules::Rule::weight(self)
    }
}

impl<F: Copy, A: AsRef<[Option<TermIndex>]>> RuleParts<F> for (A, TermIndex, Option<F>) {
    fn antecedents(&self) -> &[Option<TermIndex>] {
        self.0.as_ref()
    }
    fn consequent(&self) -> TermIndex {
        self.1
    }
    fn weight(&self) -> Option<F> {
        self.2
    }
}

/// Checks `rules` against inputs with `terms[k]` terms and an output with `ends.len()` terms,
/// and compiles them into `slots` (`terms.len()` per rule), `cells` (one per rule) and `ends`.
fn compile<F: Real, P: RuleParts<F>>(
    rules: &[P],
    terms: &[usize],
    slots: &mut [usize],
    cells: &mut [Cell<F>],
    ends: &mut [usize],
) -> Result<(), Error> {
    let arity = terms.len();
    for (r, rule) in rules.iter().enumerate() {
        check_consequent(r, rule.consequent(), ends.len())?;
        check_weight(r, rule.weight())?;
        let antecedents = rule.antecedents();
        if antecedents.len() != arity {
            return Err(Error::Inputs {
                rule: r,
                expected: arity,
                got: antecedents.len(),
            });
        }
        let row = slots
            .get_mut(r * arity..r * arity + arity)
            .unwrap_or_default();
        let (mut start, mut used) = (0, false);
        for (input, ((a, &n), slot)) in antecedents.iter().zip(terms).zip(row).enumerate() {
            *slot = UNUSED;
            if let Some(term) = *a {
                if usize::from(term) >= n {
                    return Err(Error::Antecedent {
                        rule: r,
                        input,
                        term,
                    });
                }
                *slot = start + usize::from(term);
                used = true;
            }
            start += n;
        }
        if !used {
            return Err(Error::NoAntecedent { rule: r });
        }
    }
    let described = rules
        .iter()
        .map(|r| Some((r.consequent(), r.weight().unwrap_or(F::one()))));
    group(described, cells, ends, &mut []);
    Ok(())
}

impl<F: Real, const I: usize, const R: usize, const M: usize> RuleBase<F, I, R, M> {
    /// Compiles `rules` for inputs with `terms[k]` terms and an output with `M` terms, checking
    /// every index and weight.
    pub fn new(rules: &[crate::rules::Rule<F, I>; R], terms: &[usize; I]) -> Result<Self, Error> {
        let mut storage = ArrayStorage {
            slots: [[UNUSED; I]; R],
            cells: [Cell::blank(); R],
            ends: [0; M],
        };
        compile(
            rules,
            terms,
            storage.slots.as_flattened_mut(),
            &mut storage.cells,
            &mut storage.ends,
        )?;
        Ok(Self {
            arity: I,
            storage,
            _float: PhantomData,
        })
    }
}

impl<F, S, C, E> RuleBaseIn<F, S, C, E>
where
    F: Real,
    S: AsRef<[usize]> + AsMut<[usize]>,
    C: AsRef<[Cell<F>]> + AsMut<[Cell<F>]>,
    E: AsRef<[usize]> + AsMut<[usize]>,
{
    /// Compiles `rules`, each `(antecedent term per input or None, consequent, weight)`, for
    /// inputs with `terms[k]` terms and an output with `ends.len()` terms, checking every index
    /// and weight. The containers are overwritten; they must hold `rules.len() · terms.len()`
    /// slots and `rules.len()` cells ([`Error::Storage`] otherwise); their contents do not
    /// matter ([`Cell::default`] fills a cell buffer).
    ///
    /// ```
    /// use twinworm_fuzzy::{And, engine::{Cell, RuleBaseIn}};
    /// // Input 0 has 2 terms, input 1 has 3; the output has 2.
    /// let rules = [
    ///     (vec![Some(0), Some(2)], 1, None),    // IF x0 is 0 AND x1 is 2 THEN y is 1
    ///     (vec![None, Some(0)], 0, Some(0.5)), // IF x1 is 0 THEN y is 0, weight 0.5
    /// ];
    /// let base = RuleBaseIn::new_in(&[2, 3], &rules, vec![0; 4], vec![Cell::default(); 2], vec![0; 2])?;
    /// // Degrees of input 0, then of input 1.
    /// let degrees = [0.25, 0.75, 1.0, 0.0, 0.5];
    /// let mut levels = [0.0; 2];
    /// base.levels(And::Min, &degrees, &mut levels);
    /// assert_eq!(levels, [0.5, 0.25]);
    /// # Ok::<(), twinworm_fuzzy::SystemError>(())
    /// ```
    pub fn new_in<A: AsRef<[Option<TermIndex>]>>(
        terms: &[usize],
        rules: &[(A, TermIndex, Option<F>)],
        mut slots: S,
        mut cells: C,
        mut ends: E,
    ) -> Result<Self, Error> {
        let n = rules.len();
        if slots.as_ref().len() != n * terms.len() || cells.as_ref().len() != n {
            return Err(Error::Storage);
        }
        compile(rules, terms, slots.as_mut(), cells.as_mut(), ends.as_mut())?;
        Ok(Self {
            arity: terms.len(),
            storage: SliceStorage { slots, cells, ends },
            _float: PhantomData,
        })
    }
}

impl<F: Real, S: Storage<F>> RuleBaseInner<F, S> {
    /// The same rule base, borrowed as slices.
    pub fn as_view(&self) -> RuleBaseView<'_, F> {
        RuleBaseInner {
            arity: self.arity,
            storage: ViewStorage {
                slots: self.storage.slots(),
                cells: self.storage.cells(),
                ends: self.storage.ends(),
            },
            _float: PhantomData,
        }
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.arity
    }

    /// Number of rules.
    pub fn len(&self) -> usize {
        self.storage.cells().len()
    }

    /// Whether there is no rule.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of output terms.
    pub fn outputs(&self) -> usize {
        self.storage.ends().len()
    }

    /// The rules grouped by consequent (in rule order within a group).
    pub fn cells(&self) -> &[Cell<F>] {
        self.storage.cells()
    }

    /// `active[k]` for every output term `k`: whether a rule with a positive weight concludes
    /// it. Terms that are not active always keep level `0`.
    pub fn active_into(&self, active: &mut [bool]) {
        let (cells, ends) = (self.storage.cells(), self.storage.ends());
        let mut start = 0;
        for (a, &end) in active.iter_mut().zip(ends) {
            let group = cells.get(start..end).unwrap_or_default();
            *a = group.iter().any(|c| c.weight > F::zero());
            start = end;
        }
    }

    /// The unweighted strength of rule `r`: the AND of the degrees its antecedents name.
    #[inline(always)]
    fn raw(&self, and: And, degrees: &[F], r: usize) -> F {
        let slots = self.storage.slots();
        let row = slots
            .get(r * self.arity..r * self.arity + self.arity)
            .unwrap_or_default();
        let mut s = F::one();
        for &o in row {
            // Unused inputs have an offset past any degree vector.
            if let Some(&d) = degrees.get(o) {
                s = and.apply(s, d);
            }
        }
        s
    }

    /// The clip level of every output term from the flat `degrees` (see the module docs),
    /// written into `levels[..self.outputs()]`.
    #[inline]
    pub fn levels(&self, and: And, degrees: &[F], levels: &mut [F]) {
        let (cells, ends) = (self.storage.cells(), self.storage.ends());
        aggregate(cells, ends, levels, |r| self.raw(and, degrees, r));
    }

    /// The weighted strength of every rule, in rule order, written into `out[..self.len()]`.
    pub fn strengths(&self, and: And, degrees: &[F], out: &mut [F]) {
        for c in self.storage.cells() {
            if let Some(s) = out.get_mut(c.rule) {
                *s = self.raw(and, degrees, c.rule) * c.weight;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::Rule;

    #[test]
    fn groups_by_consequent_in_rule_order() {
        let rules = [
            Rule::new([Some(0), None], 1),
            Rule::new([None, Some(1)], 0).with_weight(0.0),
            Rule::new([Some(1), Some(0)], 1).with_weight(0.5),
        ];
        let base = RuleBase::<f64, 2, 3, 3>::new(&rules, &[2, 2]).unwrap();
        let order: Vec<_> = base
            .cells()
            .iter()
            .map(|c| (c.rule(), c.weight()))
            .collect();
        assert_eq!(order, [(1, 0.0), (0, 1.0), (2, 0.5)]);
        let mut active = [true; 3];
        base.active_into(&mut active);
        assert_eq!(active, [false, true, false]);
        // Degrees of input 0 (2 terms), then input 1 (2 terms).
        let d = [0.25, 0.75, 0.5, 1.0];
        let mut levels = [9.0; 3];
        base.levels(And::Min, &d, &mut levels);
        assert_eq!(levels, [0.0, 0.25, 0.0]);
        let mut s = [9.0; 3];
        base.strengths(And::Product, &d, &mut s);
        assert_eq!(s, [0.25, 0.0, 0.375 * 0.5]);
        assert_eq!(base.as_view().len(), 3);
    }

    #[test]
    fn rejects_what_a_rule_list_rejects() {
        let bad = |r: Rule<f64, 2>| RuleBase::<f64, 2, 1, 2>::new(&[r], &[2, 3]);
        assert_eq!(
            bad(Rule::new([None, Some(3)], 0)),
            Err(Error::Antecedent {
                rule: 0,
                input: 1,
                term: 3
            })
        );
        assert_eq!(
            bad(Rule::new([None, None], 0)),
            Err(Error::NoAntecedent { rule: 0 })
        );
        assert_eq!(
            bad(Rule::new([Some(0), None], 2)),
            Err(Error::Consequent { rule: 0, term: 2 })
        );
    }

    type Vecs = RuleBaseIn<f64, Vec<usize>, Vec<Cell<f64>>, Vec<usize>>;

    fn vecs<A: AsRef<[Option<TermIndex>]>>(
        terms: &[usize],
        outputs: usize,
        rules: &[(A, TermIndex, Option<f64>)],
    ) -> Result<Vecs, Error> {
        let (n, a) = (rules.len(), terms.len());
        RuleBaseIn::new_in(
            terms,
            rules,
            vec![0; n * a],
            vec![Cell::default(); n],
            vec![0; outputs],
        )
    }

    #[test]
    fn slice_storage_checks_the_input_count_and_matches_arrays() {
        let wrong = vecs(&[2, 2], 2, &[(vec![Some(0)], 0, None)]);
        assert_eq!(
            wrong,
            Err(Error::Inputs {
                rule: 0,
                expected: 2,
                got: 1
            })
        );
        let short = RuleBaseIn::new_in(
            &[2],
            &[([Some(0)], 0, None::<f64>)],
            [0; 0],
            [Cell::default()],
            [0],
        );
        assert_eq!(short, Err(Error::Storage));
        let rules = [
            Rule::new([Some(0), Some(1)], 1),
            Rule::new([Some(1), None], 0).with_weight(0.5),
        ];
        let arrays = RuleBase::<f64, 2, 2, 2>::new(&rules, &[2, 2]).unwrap();
        let parts: Vec<_> = rules
            .iter()
            .map(|r| (r.antecedents().to_vec(), r.consequent(), r.weight()))
            .collect();
        let vecs = vecs(&[2, 2], 2, &parts).unwrap();
        assert_eq!(arrays.as_view(), vecs.as_view());
    }
}
