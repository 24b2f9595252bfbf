//! The engine's tables of a compiled system, owned: what [`Fis`] borrows.

use twinworm_fuzzy::fis::{Block, Conclusion, Fis, FisTerm, Input, Op, Output, Rule};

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
        Tables {
            inputs: self.inputs.iter().map(|v| v.map(to_f32)).collect(),
            outputs: self.outputs.iter().map(|v| v.map(to_f32)).collect(),
            terms: self.terms.iter().map(|t| t.map(to_f32)).collect(),
            points: self.points.iter().map(|p| p.map(to_f32)).collect(),
            params: self.params.iter().copied().map(to_f32).collect(),
            blocks: self.blocks.clone(),
            rules: self.rules.iter().map(|r| r.map(to_f32)).collect(),
            program: self.program.clone(),
            conclusions: self.conclusions.clone(),
        }
    }
}
