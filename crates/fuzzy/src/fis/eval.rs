//! Evaluation of a [`Fis`]: fuzzification, the rule programs, and the outputs.

use super::integrate::{self, Contribution};
use super::{Error, Fis, Float, Op, STACK, positive, range};
use crate::real::{clamp, clamp01};

impl<F: Float> Fis<'_, F> {
    /// Evaluates the system at `x` (one value per input), writing one result per output into
    /// `out` (`None`: no rule fired and no default). `scratch` must hold
    /// [`Fis::scratch_len`] numbers; its contents do not matter. Never allocates, never
    /// panics; [`Error::Buffers`] if a length is wrong.
    pub fn evaluate(&self, x: &[F], scratch: &mut [F], out: &mut [Option<F>]) -> Result<(), Error> {
        if x.len() != self.inputs.len()
            || out.len() != self.outputs.len()
            || scratch.len() != self.scratch_len()
        {
            return Err(Error::Buffers);
        }
        // Checked splits, though the lengths were checked above: the optimiser cannot always
        // prove it, and a board image must link no panic path.
        let Some((values, rest)) = scratch.split_at_mut_checked(self.inputs.len()) else {
            return Err(Error::Buffers);
        };
        let Some((degrees, levels)) = rest.split_at_mut_checked(self.conclusions.len()) else {
            return Err(Error::Buffers);
        };
        self.fire(x, values, degrees);
        for (o, slot) in out.iter_mut().enumerate() {
            *slot = self.output_value(o, values, degrees, levels);
        }
        Ok(())
    }

    /// The degree of every conclusion at `x` (rule order, then conclusion order), in the
    /// part of `scratch` this returns; [`Error::Buffers`] if a length is wrong.
    pub fn degrees<'s>(&self, x: &[F], scratch: &'s mut [F]) -> Result<&'s [F], Error> {
        if x.len() != self.inputs.len() || scratch.len() != self.scratch_len() {
            return Err(Error::Buffers);
        }
        let Some((values, rest)) = scratch.split_at_mut_checked(self.inputs.len()) else {
            return Err(Error::Buffers);
        };
        let Some((degrees, _)) = rest.split_at_mut_checked(self.conclusions.len()) else {
            return Err(Error::Buffers);
        };
        self.fire(x, values, degrees);
        Ok(degrees)
    }

    /// Evaluates a system with one output; `None` if no rule fired (or the buffers are
    /// wrong, see [`Fis::evaluate`]).
    pub fn evaluate1(&self, x: &[F], scratch: &mut [F]) -> Option<F> {
        let mut out = [None];
        self.evaluate(x, scratch, &mut out).ok()?;
        out[0]
    }

    /// Fuzzifies `x` into `values` (clamped where the input says so) and computes the degree
    /// of every conclusion into `degrees`.
    pub(crate) fn fire(&self, x: &[F], values: &mut [F], degrees: &mut [F]) {
        for ((v, &xi), input) in values.iter_mut().zip(x).zip(self.inputs) {
            *v = if input.clamp {
                clamp(xi, input.lo, input.hi)
            } else {
                xi
            };
        }
        degrees.iter_mut().for_each(|d| *d = F::zero());
        for block in self.blocks {
            let rules = range(self.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let ops = range(self.program, r.first_op, r.ops).unwrap_or(&[]);
                let mut stack = [F::zero(); STACK];
                let mut depth = 0usize;
                for op in ops {
                    match *op {
                        Op::Is {
                            input,
                            term,
                            hedges,
                        } => {
                            let i = input as usize;
                            let mu = match (self.input_terms(i).get(term as usize), values.get(i)) {
                                (Some(t), Some(&xi)) => {
                                    t.membership(xi, self.points, self.params, values)
                                }
                                _ => F::zero(),
                            };
                            if let Some(s) = stack.get_mut(depth) {
                                *s = hedges.apply(mu);
                                depth += 1;
                            }
                        }
                        Op::And | Op::Or => {
                            if depth >= 2
                                && let (Some(&a), Some(&b)) =
                                    (stack.get(depth - 2), stack.get(depth - 1))
                            {
                                let c = if *op == Op::And {
                                    block.and.apply(a, b)
                                } else {
                                    block.or.apply(a, b)
                                };
                                if let Some(s) = stack.get_mut(depth - 2) {
                                    *s = c;
                                }
                                depth -= 1;
                            }
                        }
                    }
                }
                let antecedent = if depth >= 1 {
                    stack.first().copied().unwrap_or(F::zero())
                } else {
                    F::zero()
                };
                let strength = r.weight * clamp01(antecedent);
                let first = r.first_conclusion as usize;
                let cs = range(self.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for (k, c) in cs.iter().enumerate() {
                    if let Some(d) = degrees.get_mut(first + k) {
                        *d = clamp01(c.hedges.apply(strength));
                    }
                }
            }
        }
    }

    /// Calls `f` for every conclusion of output `o` with a positive degree.
    pub(crate) fn contributions(
        &self,
        o: usize,
        degrees: &[F],
        mut f: impl FnMut(Contribution<'_, F>),
    ) {
        let terms = self.output_terms(o);
        for block in self.blocks {
            let rules = range(self.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let first = r.first_conclusion as usize;
                let cs = range(self.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for (k, c) in cs.iter().enumerate() {
                    let degree = degrees.get(first + k).copied().unwrap_or(F::zero());
                    if c.output as usize != o || !positive(degree) {
                        continue;
                    }
                    if let Some(term) = terms.get(c.term as usize) {
                        f(Contribution {
                            term,
                            index: c.term as usize,
                            degree,
                            implication: block.implication,
                            complement: c.complement,
                        });
                    }
                }
            }
        }
    }

    fn output_value(&self, o: usize, values: &[F], degrees: &[F], levels: &mut [F]) -> Option<F> {
        self.finish(o, self.output_y(o, values, degrees, levels))
    }

    /// The value of output `o` before [`Fis::finish`].
    pub(crate) fn output_y(
        &self,
        o: usize,
        values: &[F],
        degrees: &[F],
        levels: &mut [F],
    ) -> Option<F> {
        let out = self.outputs.get(o)?;
        if out.method.is_sugeno() {
            self.sugeno(o, values, degrees, levels)
        } else {
            integrate::defuzzify(self, o, degrees, levels)
        }
    }

    /// Output `o`'s result from its value `y`: the default if there is none (or it is not
    /// finite), clamped if the output says so.
    pub(crate) fn finish(&self, o: usize, y: Option<F>) -> Option<F> {
        let out = self.outputs.get(o)?;
        let y = y.filter(|v| v.is_finite()).or(out.default)?;
        Some(if out.clamp {
            clamp(y, out.lo, out.hi)
        } else {
            y
        })
    }

    /// `Σ αₖ zₖ / Σ αₖ` (or the sum), the degrees of each term aggregated first.
    fn sugeno(&self, o: usize, values: &[F], degrees: &[F], levels: &mut [F]) -> Option<F> {
        let out = self.outputs.get(o)?;
        let terms = self.output_terms(o);
        let levels = levels.get_mut(..terms.len())?;
        levels.iter_mut().for_each(|l| *l = F::zero());
        for block in self.blocks {
            let rules = range(self.rules, block.first_rule, block.rules).unwrap_or(&[]);
            for r in rules {
                let first = r.first_conclusion as usize;
                let cs = range(self.conclusions, r.first_conclusion, r.conclusions).unwrap_or(&[]);
                for (k, c) in cs.iter().enumerate() {
                    if c.output as usize != o {
                        continue;
                    }
                    let d = degrees.get(first + k).copied().unwrap_or(F::zero());
                    if let Some(l) = levels.get_mut(c.term as usize) {
                        *l = out.aggregation.apply(*l, d);
                    }
                }
            }
        }
        let (mut sum, mut weights) = (F::zero(), F::zero());
        for (t, &w) in terms.iter().zip(levels.iter()) {
            if w > F::zero() {
                let z = t.sugeno_value(self.params, values)?;
                sum = sum + w * z;
                weights = weights + w;
            }
        }
        if !positive(weights) {
            return None;
        }
        match out.method {
            super::Method::WeightedSum => Some(sum),
            _ => Some(sum / weights),
        }
    }
}
