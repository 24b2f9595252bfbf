//! The glue between a Python-described system and the code that evaluates it: the paper's
//! const-generic systems of `twinworm_fuzzy::paper` where the description is theirs, the
//! run-time-sized [`DynMamdani`] otherwise.

use std::sync::Arc;

use super::engine::{self, DynMamdani};
use super::spec::{self, SystemSpec};
use twinworm_control::schedule::{Schedule1, Schedule2};
use twinworm_fuzzy::{Config, paper};

/// Which code evaluates a system (held once per system, so the size spread does not matter).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Engine {
    /// `paper::one_input::<f64>()` (with the chosen options).
    PaperOneInput(paper::OneInput<f64>),
    /// `paper::two_input::<f64>()` (with the chosen options).
    PaperTwoInput(paper::TwoInput<f64>),
    /// The run-time sized engine of [`engine`].
    Dynamic,
}

/// A ready system: the engine that evaluates it and the run-time sized twin that describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// How it is evaluated.
    pub engine: Engine,
    /// The run-time sized system (evaluates [`Engine::Dynamic`]; describes every kind).
    pub dynamic: Arc<DynMamdani>,
    /// Its description by names.
    pub spec: Arc<SystemSpec>,
}

impl System {
    /// Builds a system from its description.
    pub fn from_spec(spec: SystemSpec) -> Result<Self, String> {
        let dynamic = spec::build(&spec)?;
        Ok(Self {
            engine: Engine::Dynamic,
            dynamic: Arc::new(dynamic),
            spec: Arc::new(spec),
        })
    }

    /// The paper's one-input system with `config`.
    pub fn paper_one_input(config: Config<f64>) -> Result<Self, String> {
        let p = paper::OneInput::with_config(config).map_err(|e| e.to_string())?;
        let mut s = Self::from_spec(spec::paper_one_input(config))?;
        s.engine = Engine::PaperOneInput(p);
        Ok(s)
    }

    /// The paper's two-input system with `config`.
    pub fn paper_two_input(config: Config<f64>) -> Result<Self, String> {
        let p = paper::TwoInput::with_config(config).map_err(|e| e.to_string())?;
        let mut s = Self::from_spec(spec::paper_two_input(config))?;
        s.engine = Engine::PaperTwoInput(p);
        Ok(s)
    }

    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        self.spec.inputs.len()
    }

    /// The crisp output for `x` (one value per input).
    #[inline]
    pub fn evaluate(&self, x: &[f64]) -> Option<f64> {
        match (&self.engine, x) {
            (Engine::PaperTwoInput(p), &[e, v]) => p.evaluate(e, v),
            (Engine::PaperOneInput(p), &[e]) => p.evaluate(e),
            _ => self.dynamic.evaluate(x),
        }
    }

    /// Evaluates every row of `columns` into `out` (NaN where no rule fired, no fallback).
    pub fn evaluate_columns(&self, columns: &[&[f64]], out: &mut [f64]) {
        match (&self.engine, columns) {
            // The default system through `Fixed2`'s lanes; the same bits as `evaluate`.
            (Engine::PaperTwoInput(p), &[e, v]) => {
                p.evaluate_batch(e, v, out);
            }
            (Engine::PaperOneInput(p), &[e]) => {
                for (o, &e) in out.iter_mut().zip(e) {
                    *o = p.evaluate(e).unwrap_or(f64::NAN);
                }
            }
            _ => self.dynamic.evaluate_columns(columns, out),
        }
    }

    /// Every intermediate result, from the engine that evaluates the system.
    pub fn trace(&self, x: &[f64]) -> engine::DynTrace {
        match (&self.engine, x) {
            (Engine::PaperTwoInput(p), &[e, v]) => {
                let t = p.trace(e, v);
                // The rules of the description are the table's cells, row-major.
                let mut strengths = Vec::new();
                for (row, srow) in paper::TWO_INPUT_RULES.iter().zip(&t.strengths) {
                    for (cell, &s) in row.iter().zip(srow) {
                        if cell.is_some() {
                            strengths.push(s);
                        }
                    }
                }
                engine::DynTrace {
                    degrees: vec![t.degrees_a.to_vec(), t.degrees_b.to_vec()],
                    strengths,
                    levels: t.levels.to_vec(),
                    output: t.output,
                }
            }
            (Engine::PaperOneInput(p), &[e]) => {
                let t = p.trace(e);
                let strengths = paper::ONE_INPUT_RULES
                    .iter()
                    .zip(&t.strengths)
                    .filter(|(c, _)| c.is_some())
                    .map(|(_, &s)| s)
                    .collect();
                engine::DynTrace {
                    degrees: vec![t.degrees.to_vec()],
                    strengths,
                    levels: t.levels.to_vec(),
                    output: t.output,
                }
            }
            _ => self.dynamic.trace(x),
        }
    }

    /// The paper kind, if any: `"paper_one_input"` or `"paper_two_input"`.
    pub fn paper_kind(&self) -> Option<&'static str> {
        match self.engine {
            Engine::PaperOneInput(_) => Some("paper_one_input"),
            Engine::PaperTwoInput(_) => Some("paper_two_input"),
            Engine::Dynamic => None,
        }
    }
}

/// The controllers' view of a one-input system.
impl Schedule1<f64> for System {
    #[inline]
    fn delta(&self, error: f64) -> Option<f64> {
        match &self.engine {
            Engine::PaperOneInput(p) => p.evaluate(error),
            _ => self.dynamic.evaluate(&[error]),
        }
    }
}

/// The controllers' view of a two-input system.
impl Schedule2<f64> for System {
    #[inline]
    fn delta(&self, error: f64, velocity: f64) -> Option<f64> {
        match &self.engine {
            Engine::PaperTwoInput(p) => p.evaluate(error, velocity),
            _ => self.dynamic.evaluate(&[error, velocity]),
        }
    }
}
