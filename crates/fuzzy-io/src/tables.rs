//! The engine's tables of a compiled system, owned: what [`Fis`] borrows, and the tables of
//! its [`Plan`] (compiled once, here, so that an evaluation does only the inputs' work).

use std::cell::Cell;

use twinworm_fuzzy::fis::{
    self, Block, Conclusion, Fis, FisTerm, Float, Input, Kink, Op, Output, OutputPlan, Plan,
    Planned, Rule,
};

/// Owned tables of a [`Fis`] in `F` ([`crate::System::tables`] in `f64`; [`Tables::to_f32`]
/// for a board with a single-precision FPU).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tables<F> {
    pub(crate) inputs: Vec<Input<F>>,
    pub(crate) outputs: Vec<Output<F>>,
    pub(crate) terms: Vec<FisTerm<F>>,
    pub(crate) points: Vec<[F; 2]>,
    pub(crate) params: Vec<F>,
    pub(crate) blocks: Vec<Block>,
    pub(crate) rules: Vec<Rule<F>>,
    pub(crate) program: Vec<Op>,
    pub(crate) conclusions: Vec<Conclusion>,
    /// The plan's tables ([`Tables::plan`] fills them).
    plan_chains: bool,
    plan_input_terms: Vec<[u32; 2]>,
    plan_outputs: Vec<OutputPlan>,
    plan_kinks: Vec<Kink<F>>,
}

impl<F: Float> Tables<F> {
    /// Compiles the plan of the tables ([`Fis::plan`]); tables that do not validate get a plan
    /// that keeps every output on the general path.
    pub(crate) fn plan(&mut self) {
        let fis = self.fis();
        let sizes = fis.plan_sizes();
        let mut input_terms = vec![[0, 0]; sizes.input_terms];
        let mut outputs = vec![OutputPlan::GENERAL; sizes.outputs];
        let empty = Kink {
            at: F::zero(),
            term: 0,
            order: 0,
        };
        let mut kinks = vec![empty; sizes.kinks];
        let lens = fis
            .plan(&mut input_terms, &mut outputs, &mut kinks)
            .map(|p| (p.chains, p.input_terms.len(), p.kinks.len()));
        match lens {
            Some((chains, used, n)) => {
                input_terms.truncate(used);
                kinks.truncate(n);
                self.plan_chains = chains;
                self.plan_input_terms = input_terms;
                self.plan_outputs = outputs;
                self.plan_kinks = kinks;
            }
            None => {
                // Every output on the general path: the tables do not validate (both callers
                // validate first, so this is the safe answer, never the usual one).
                self.plan_chains = false;
                self.plan_input_terms.clear();
                self.plan_outputs = vec![OutputPlan::GENERAL; self.outputs.len()];
                self.plan_kinks.clear();
            }
        }
    }

    /// The system with its plan: what [`crate::System::evaluate`] runs (the same bits as
    /// [`Fis::evaluate`], faster).
    pub fn planned(&self) -> Planned<'_, F> {
        Planned {
            fis: self.fis(),
            plan: Plan {
                chains: self.plan_chains,
                input_terms: &self.plan_input_terms,
                outputs: &self.plan_outputs,
                kinks: &self.plan_kinks,
            },
        }
    }
}

impl<F> Tables<F> {
    /// The engine's view of the tables.
    pub fn fis(&self) -> Fis<'_, F> {
        Fis {
            inputs: &self.inputs,
            outputs: &self.outputs,
            terms: &self.terms,
            points: &self.points,
            params: &self.params,
            blocks: &self.blocks,
            rules: &self.rules,
            program: &self.program,
            conclusions: &self.conclusions,
        }
    }
}

/// Where a number of the tables is: the index of the entry in its table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// An input's range.
    Input(usize),
    /// An output's range or its default.
    Output(usize),
    /// A term's shape parameters or its height (index in [`Fis::terms`]).
    Term(usize),
    /// A pair of a points shape (index in [`Fis::points`]).
    Point(usize),
    /// A coefficient of a linear Takagi–Sugeno term (index in [`Fis::params`]).
    Param(usize),
    /// A rule's weight (index in [`Fis::rules`]).
    Rule(usize),
}

/// Why tables in `f64` do not make tables in `f32` ([`Tables::to_f32`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Narrowing {
    /// A finite number beyond `f32`'s range (`|x| ≥ 2¹²⁸ − 2¹⁰³`, which rounds to ±∞).
    Overflow {
        /// Where the number is.
        place: Place,
        /// The number.
        value: f64,
    },
    /// The rounded tables fail the engine's checks, for example a range whose two ends round
    /// to one `f32`, or a width that rounds to zero.
    Invalid(fis::Error),
}

/// Rounds `x` to the nearest `f32` (ties to even), noting in `first` the first finite number
/// that overflows to ±∞ (a NaN or an infinity is its own rounding, not an overflow).
#[allow(clippy::cast_possible_truncation)]
fn narrow(x: f64, place: Place, first: &Cell<Option<(Place, f64)>>) -> f32 {
    let y = x as f32;
    if x.is_finite() && !y.is_finite() && first.get().is_none() {
        first.set(Some((place, x)));
    }
    y
}

impl Tables<f64> {
    /// The same tables with every number rounded to the nearest `f32` (the shapes' parameters,
    /// the ranges, the defaults, the points, the coefficients and the rule weights), checked
    /// as the engine checks a system: an error rather than tables that would evaluate to
    /// something else, or to nothing, on the board.
    pub fn to_f32(&self) -> Result<Tables<f32>, Narrowing> {
        let (mut t, overflow) = self.rounded();
        if let Some((place, value)) = overflow {
            return Err(Narrowing::Overflow { place, value });
        }
        t.fis().validate().map_err(Narrowing::Invalid)?;
        // Rounding may merge kinks: the plan is compiled again from the rounded tables.
        t.plan();
        Ok(t)
    }

    /// Every number rounded to `f32`, unchecked and with no plan, and the first finite number
    /// that overflowed. The engine must end on such tables too (a `no_std` user can build
    /// them): the tests run it on them.
    pub(crate) fn rounded(&self) -> (Tables<f32>, Option<(Place, f64)>) {
        let first = &Cell::new(None);
        let at = |place: Place| move |x: f64| narrow(x, place, first);
        let t = Tables {
            inputs: (self.inputs.iter().enumerate())
                .map(|(i, v)| v.map(at(Place::Input(i))))
                .collect(),
            outputs: (self.outputs.iter().enumerate())
                .map(|(i, v)| v.map(at(Place::Output(i))))
                .collect(),
            terms: (self.terms.iter().enumerate())
                .map(|(i, v)| v.map(at(Place::Term(i))))
                .collect(),
            points: (self.points.iter().enumerate())
                .map(|(i, p)| p.map(at(Place::Point(i))))
                .collect(),
            params: (self.params.iter().enumerate())
                .map(|(i, &p)| at(Place::Param(i))(p))
                .collect(),
            blocks: self.blocks.clone(),
            rules: (self.rules.iter().enumerate())
                .map(|(i, r)| r.map(at(Place::Rule(i))))
                .collect(),
            program: self.program.clone(),
            conclusions: self.conclusions.clone(),
            plan_chains: false,
            plan_input_terms: vec![],
            plan_outputs: vec![],
            plan_kinks: vec![],
        };
        (t, first.get())
    }
}

#[cfg(test)]
mod tests {
    use super::{Narrowing, Place};
    use crate::{System, fll};

    fn system(text: &str) -> System {
        System::new(fll::parse("t.fll", text).unwrap()).unwrap()
    }

    const BASE: &str = "Engine: e\nInputVariable: x\n  range: 0 1\n  term: low Triangle 0 0 1\n\
                        term: high Triangle 0 1 1\nOutputVariable: y\n  range: 0 1\n\
                        term: small Triangle 0 0 1\n  term: large Triangle 0 1 1\n\
                        RuleBlock: r\n  rule: if x is low then y is small\n\
                        rule: if x is high then y is large\n";

    #[test]
    fn every_number_is_its_nearest_f32() {
        let s = system(&BASE.replace("0 1 1\nRuleBlock", "0.1 0.7 1\nRuleBlock"));
        let t = s.tables().to_f32().unwrap();
        #[allow(clippy::cast_possible_truncation)]
        let near = |x: f64| x as f32;
        let (wide, narrow) = (s.fis(), t.fis());
        for (a, b) in wide.terms.iter().zip(narrow.terms) {
            assert_eq!(a.map(near), *b);
        }
        for (a, b) in wide.outputs.iter().zip(narrow.outputs) {
            assert_eq!(a.map(near), *b);
        }
        assert_eq!(
            narrow.terms[3].shape,
            twinworm_fuzzy::fis::Shape::Triangle(0.1, 0.7, 1.0)
        );
    }

    #[test]
    fn a_number_beyond_f32_is_refused_where_it_is() {
        // 2¹²⁸ − 2¹⁰³ is halfway between f32::MAX and 2¹²⁸: it rounds away (to ∞), the
        // number just below it to f32::MAX.
        let edge = 2f64.powi(128) - 2f64.powi(103);
        let below = f64::from_bits(edge.to_bits() - 1);
        let at =
            |x: f64| BASE.replace("large Triangle 0 1 1", &format!("large Triangle 0 1 {x:e}"));
        let s = system(&at(edge));
        assert_eq!(
            s.tables().to_f32(),
            Err(Narrowing::Overflow {
                place: Place::Term(3),
                value: edge
            })
        );
        let why = s.tables_f32().unwrap_err().to_string();
        assert!(why.contains("term `large` of output `y`"), "{why}");
        let fine = system(&at(below)).tables().to_f32().unwrap();
        assert_eq!(
            fine.fis().terms[3].shape,
            twinworm_fuzzy::fis::Shape::Triangle(0.0, 1.0, f32::MAX)
        );
        let wide_output = system(&BASE.replace(
            "OutputVariable: y\n  range: 0 1",
            "OutputVariable: y\n  range: -1e300 1",
        ));
        let why = wide_output.tables_f32().unwrap_err().to_string();
        assert!(
            why.contains("output `y`") && why.contains("-1e300"),
            "{why}"
        );
    }

    #[test]
    fn a_range_that_rounding_empties_is_refused() {
        let s = system(
            &BASE
                .replace(
                    "range: 0 1\n  term: low Triangle 0 0 1\n",
                    "range: 1 1.000000000001\n  term: low Triangle 1 1 1.000000000001\n",
                )
                .replace(
                    "term: high Triangle 0 1 1\n",
                    "term: high Triangle 1 1.000000000001 1.000000000001\n",
                ),
        );
        assert!(matches!(s.tables().to_f32(), Err(Narrowing::Invalid(_))));
        let why = s.tables_f32().unwrap_err().to_string();
        assert!(why.contains("in f32") && why.contains("input `x`"), "{why}");
    }
}
