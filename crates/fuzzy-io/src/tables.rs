//! The engine's tables of a compiled system, owned: what [`Fis`] borrows, and the tables of
//! its [`Plan`] (compiled once, here, so that an evaluation does only the inputs' work).

use twinworm_fuzzy::fis::{
    Block, Conclusion, Fis, FisTerm, Float, Input, Kink, Op, Output, OutputPlan, Plan, Planned,
    Rule,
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
                // Every output on the general path (tables rounded to `f32` may not validate).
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

// The conversion to `f32`: `as` rounds to the nearest `f32` (ties to even).
#[allow(clippy::cast_possible_truncation)]
fn to_f32(x: f64) -> f32 {
    x as f32
}

impl Tables<f64> {
    /// The same tables with every number rounded to the nearest `f32` (the shapes' parameters,
    /// the ranges, the defaults, the points, the coefficients and the rule weights).
    pub fn to_f32(&self) -> Tables<f32> {
        let mut t = Tables {
            inputs: self.inputs.iter().map(|v| v.map(to_f32)).collect(),
            outputs: self.outputs.iter().map(|v| v.map(to_f32)).collect(),
            terms: self.terms.iter().map(|t| t.map(to_f32)).collect(),
            points: self.points.iter().map(|p| p.map(to_f32)).collect(),
            params: self.params.iter().copied().map(to_f32).collect(),
            blocks: self.blocks.clone(),
            rules: self.rules.iter().map(|r| r.map(to_f32)).collect(),
            program: self.program.clone(),
            conclusions: self.conclusions.clone(),
            plan_chains: false,
            plan_input_terms: vec![],
            plan_outputs: vec![],
            plan_kinks: vec![],
        };
        // Rounding may merge kinks: the plan is compiled again from the rounded tables.
        t.plan();
        t
    }
}
