//! A plan of a [`Fis`], compiled once where the system is built: what of the evaluation does
//! not depend on the inputs, chosen from the system's structure, so that one evaluation does
//! less work and gives exactly the same numbers as [`Fis::evaluate`].
//!
//! * **Rules.** If every antecedent is a left-deep chain (`p₁ p₂ ∘ p₃ ∘ …`, each `∘` an AND
//!   or an OR: what every reader writes for a flat rule), the membership of each input term
//!   the rules name is computed once per evaluation ([`Plan::input_terms`]) and each rule
//!   folds its propositions left to right, as the postfix program would, with no stack.
//! * **Outputs.** A Mamdani output with the centroid, maximum aggregation, at most 16 terms,
//!   every one piecewise linear, one implication (minimum or product) for all its
//!   conclusions and no complement ([`OutputPlan::straight`]) keeps the kinks of its terms
//!   sorted once ([`Plan::kinks`]): its set is walked from the sorted list, each term's
//!   straight piece taken once per kink interval and each implied line once per piece,
//!   instead of searching every term's kinks and re-evaluating every shape at each step.
//!
//! Everything else (other programs, smooth terms, other aggregations and methods, an output
//! set of no area) runs the general path of [`Fis::evaluate`]. A plan owns no memory: its
//! tables are slices the caller fills with [`Fis::plan`] (`twinworm-fuzzy-io` keeps them
//! beside the system's other tables), and evaluation writes only the caller's scratch.

use super::{Error, Fis, Float, Method, Op, SNorm, TNorm, range};

/// An entry of an output's sorted kink list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kink<F> {
    /// Where the kink is.
    pub at: F,
    /// The term it belongs to, among the output's terms.
    pub term: u32,
    /// Its place in the order the general walk meets kinks (terms in order, each term's kinks
    /// in [`super::FisTerm::kinks`] order): it breaks ties between equal positions the same way.
    pub order: u32,
}

/// How an output is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputPlan {
    /// Whether the output takes the straight path (see the [module documentation](self)).
    pub straight: bool,
    /// The implication of its conclusions (on the straight path).
    pub implication: TNorm,
    /// Index of its first kink in [`Plan::kinks`].
    pub first_kink: u32,
    /// Number of kinks.
    pub kinks: u32,
    /// Index of its first clip level in the levels part of the scratch.
    pub first_level: u32,
}

/// The plan's tables; see the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan<'a, F> {
    /// Whether every antecedent is a left-deep chain of propositions.
    pub chains: bool,
    /// `[input, term]` (the term's index in [`Fis::terms`]) of every input term a rule names,
    /// each once.
    pub input_terms: &'a [[u32; 2]],
    /// One per output.
    pub outputs: &'a [OutputPlan],
    /// The kinks of the straight outputs, each output's run sorted by position.
    pub kinks: &'a [Kink<F>],
}

/// The lengths of the tables [`Fis::plan`] fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlanSizes {
    /// Input terms ([`Plan::input_terms`] is at most this long).
    pub input_terms: usize,
    /// Outputs.
    pub outputs: usize,
    /// Kinks of the straight outputs.
    pub kinks: usize,
}

/// A system and its plan: evaluates as [`Fis::evaluate`] does, to the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planned<'a, F> {
    /// The system.
    pub fis: Fis<'a, F>,
    /// Its plan (from [`Fis::plan`] on the same tables).
    pub plan: Plan<'a, F>,
}

fn chain(ops: &[Op]) -> bool {
    let mut it = ops.iter();
    matches!(it.next(), Some(Op::Is { .. }))
        && it
            .as_slice()
            .chunks(2)
            .all(|w| matches!(w, [Op::Is { .. }, Op::And | Op::Or]))
}

impl OutputPlan {
    /// An output on the general path (what a table is filled with before [`Fis::plan`]).
    pub const GENERAL: Self = Self {
        straight: false,
        implication: TNorm::Minimum,
        first_kink: 0,
        kinks: 0,
        first_level: 0,
    };
}

impl<F: Float> Fis<'_, F> {
    /// The implication of output `o` if it takes the straight path of a plan.
    fn straight(&self, o: usize) -> Option<TNorm> {
        let out = self.outputs.get(o)?;
        if out.method != Method::Centroid || out.aggregation != SNorm::Maximum {
            return None;
        }
        let terms = self.output_terms(o);
        if terms.len() > super::straight::TERMS || !terms.iter().all(|t| t.is_linear()) {
            return None;
        }
        let mut implication = None;
        for block in self.blocks {
            let rules = range(self.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let cs = range(self.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for c in cs.iter().filter(|c| c.output as usize == o) {
                    if c.complement || implication.is_some_and(|i| i != block.implication) {
                        return None;
                    }
                    implication = Some(block.implication);
                }
            }
        }
        implication.filter(|i| matches!(i, TNorm::Minimum | TNorm::Product))
    }

    /// The lengths of the tables a plan of this system needs.
    pub fn plan_sizes(&self) -> PlanSizes {
        let kinks = (0..self.outputs.len())
            .filter(|&o| self.straight(o).is_some())
            .map(|o| {
                self.output_terms(o)
                    .iter()
                    .map(|t| t.kink_count())
                    .sum::<usize>()
            })
            .sum();
        PlanSizes {
            input_terms: self.inputs.iter().map(|v| v.terms as usize).sum(),
            outputs: self.outputs.len(),
            kinks,
        }
    }

    /// Compiles the plan into tables of the lengths [`Fis::plan_sizes`] gives (longer ones
    /// are used in part); `None` if a table is too short or the system does not pass
    /// [`Fis::validate`]. `O(n log n)` in the size of the system.
    pub fn plan<'p>(
        &self,
        input_terms: &'p mut [[u32; 2]],
        outputs: &'p mut [OutputPlan],
        kinks: &'p mut [Kink<F>],
    ) -> Option<Plan<'p, F>> {
        self.validate().ok()?;
        let sizes = self.plan_sizes();
        if input_terms.len() < sizes.input_terms
            || outputs.len() < sizes.outputs
            || kinks.len() < sizes.kinks
        {
            return None;
        }
        let chains = self
            .rules
            .iter()
            .all(|r| range(self.program, r.first_op, r.ops).is_some_and(chain));
        // The input terms the rules name: marked in place, then listed in order.
        let marks = input_terms.get_mut(..sizes.input_terms)?;
        marks.iter_mut().for_each(|m| *m = [0, 0]);
        let mut offsets = 0usize;
        for op in self.program {
            if let Op::Is { input, term, .. } = *op {
                let first: usize = self
                    .inputs
                    .iter()
                    .take(input as usize)
                    .map(|v| v.terms as usize)
                    .sum();
                if let Some(m) = marks.get_mut(first + term as usize) {
                    m[0] = 1;
                }
            }
        }
        let mut used = 0usize;
        for (i, v) in self.inputs.iter().enumerate() {
            for k in 0..v.terms as usize {
                let marked = marks.get(offsets + k).is_some_and(|m| m[0] == 1);
                if marked && let Some(slot) = marks.get_mut(used) {
                    *slot = [i as u32, v.first_term + k as u32];
                    used += 1;
                }
            }
            offsets += v.terms as usize;
        }
        let mut n = 0usize;
        let mut first_level = 0u32;
        for (o, slot) in outputs.iter_mut().take(self.outputs.len()).enumerate() {
            let straight = self.straight(o);
            let start = n;
            if straight.is_some() {
                for (t, term) in self.output_terms(o).iter().enumerate() {
                    term.kinks(self.points, |at| {
                        if let Some(k) = kinks.get_mut(n) {
                            *k = Kink {
                                at,
                                term: t as u32,
                                order: (n - start) as u32,
                            };
                            n += 1;
                        }
                    });
                }
                // Positions are finite (validated): sorted by position, ties in the order the
                // general walk meets them.
                kinks.get_mut(start..n)?.sort_unstable_by(|a, b| {
                    a.at.partial_cmp(&b.at)
                        .unwrap_or(core::cmp::Ordering::Equal)
                        .then(a.order.cmp(&b.order))
                });
            }
            *slot = OutputPlan {
                straight: straight.is_some(),
                implication: straight.unwrap_or(TNorm::Minimum),
                first_kink: start as u32,
                kinks: (n - start) as u32,
                first_level,
            };
            first_level += self.outputs.get(o).map_or(0, |v| v.terms);
        }
        Some(Plan {
            chains,
            input_terms: input_terms.get(..used)?,
            outputs: outputs.get(..self.outputs.len())?,
            kinks: kinks.get(..n)?,
        })
    }
}

impl<F: Float> Planned<'_, F> {
    /// The scratch [`Planned::evaluate`] needs: [`Fis::scratch_len`] and one number per term
    /// of the system (memberships).
    pub fn scratch_len(&self) -> usize {
        self.fis.scratch_len() + self.fis.terms.len()
    }

    /// Evaluates as [`Fis::evaluate`] does (the same results, to the bit), with
    /// `scratch` of [`Planned::scratch_len`] numbers. Never allocates, never panics;
    /// [`Error::Buffers`] if a length is wrong.
    pub fn evaluate(&self, x: &[F], scratch: &mut [F], out: &mut [Option<F>]) -> Result<(), Error> {
        let fis = &self.fis;
        if x.len() != fis.inputs.len()
            || out.len() != fis.outputs.len()
            || scratch.len() != self.scratch_len()
            || self.plan.outputs.len() != fis.outputs.len()
        {
            return Err(Error::Buffers);
        }
        // Checked splits, though the lengths were checked above: the optimiser cannot see
        // that, and a board build links no panic.
        let out_terms: usize = fis.outputs.iter().map(|o| o.terms as usize).sum();
        let Some((values, rest)) = scratch.split_at_mut_checked(fis.inputs.len()) else {
            return Err(Error::Buffers);
        };
        let Some((degrees, rest)) = rest.split_at_mut_checked(fis.conclusions.len()) else {
            return Err(Error::Buffers);
        };
        let Some((levels, mu)) = rest.split_at_mut_checked(out_terms) else {
            return Err(Error::Buffers);
        };
        if self.plan.chains {
            self.fire(x, values, degrees, mu);
        } else {
            fis.fire(x, values, degrees);
        }
        self.collapse(degrees, levels);
        for (o, (slot, p)) in out.iter_mut().zip(self.plan.outputs).enumerate() {
            let levels = levels.get_mut(p.first_level as usize..).unwrap_or(&mut []);
            let y = if p.straight {
                let kinks = range(self.plan.kinks, p.first_kink, p.kinks).unwrap_or(&[]);
                fis.straight_centroid(o, p.implication, levels, kinks)
                    .unwrap_or_else(|| fis.output_y(o, values, degrees, levels))
            } else {
                fis.output_y(o, values, degrees, levels)
            };
            *slot = fis.finish(o, y);
        }
        Ok(())
    }

    /// [`Fis::fire`] for chains: each named input term's membership once, then each rule's
    /// propositions folded left to right.
    fn fire(&self, x: &[F], values: &mut [F], degrees: &mut [F], mu: &mut [F]) {
        let fis = &self.fis;
        for ((v, &xi), input) in values.iter_mut().zip(x).zip(fis.inputs) {
            *v = if input.clamp {
                crate::real::clamp(xi, input.lo, input.hi)
            } else {
                xi
            };
        }
        for &[i, t] in self.plan.input_terms {
            if let (Some(m), Some(term), Some(&xi)) = (
                mu.get_mut(t as usize),
                fis.terms.get(t as usize),
                values.get(i as usize),
            ) {
                *m = term.membership(xi, fis.points, fis.params, values);
            }
        }
        degrees.iter_mut().for_each(|d| *d = F::zero());
        for block in fis.blocks {
            let rules = range(fis.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let ops = range(fis.program, r.first_op, r.ops).unwrap_or(&[]);
                let (mut acc, mut operand) = (F::zero(), F::zero());
                for (k, op) in ops.iter().enumerate() {
                    match *op {
                        Op::Is {
                            input,
                            term,
                            hedges,
                        } => {
                            let g = fis
                                .inputs
                                .get(input as usize)
                                .map_or(usize::MAX, |v| (v.first_term + term) as usize);
                            let m = hedges.apply(mu.get(g).copied().unwrap_or(F::zero()));
                            if k == 0 {
                                acc = m;
                            } else {
                                operand = m;
                            }
                        }
                        Op::And => acc = block.and.apply(acc, operand),
                        Op::Or => acc = block.or.apply(acc, operand),
                    }
                }
                let strength = r.weight * crate::real::clamp01(acc);
                let first = r.first_conclusion as usize;
                let cs = range(fis.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for (k, c) in cs.iter().enumerate() {
                    if let Some(d) = degrees.get_mut(first + k) {
                        *d = crate::real::clamp01(c.hedges.apply(strength));
                    }
                }
            }
        }
    }

    /// The largest degree of each term of every straight output, into its levels.
    fn collapse(&self, degrees: &[F], levels: &mut [F]) {
        let fis = &self.fis;
        for (p, out) in self.plan.outputs.iter().zip(fis.outputs) {
            if p.straight {
                let a = p.first_level as usize;
                if let Some(l) = levels.get_mut(a..a + out.terms as usize) {
                    l.iter_mut().for_each(|l| *l = F::zero());
                }
            }
        }
        for (c, &d) in fis.conclusions.iter().zip(degrees) {
            let Some(p) = self.plan.outputs.get(c.output as usize) else {
                continue;
            };
            if p.straight
                && super::positive(d)
                && let Some(l) = levels.get_mut((p.first_level + c.term) as usize)
            {
                *l = crate::real::max(*l, d);
            }
        }
    }
}
