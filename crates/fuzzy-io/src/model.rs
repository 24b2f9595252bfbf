//! The editable description of a system ([`Model`]) and its compiled form ([`System`]).

use std::fmt;

use twinworm_fuzzy::fis::{
    self, Block, Conclusion, Fis, FisTerm, Hedge, Hedges, Input, Method, Op, Output, Planned, Rule,
    SNorm, Shape, TNorm,
};

use crate::tables::{Narrowing, Place, Tables};

/// A term's shape; the ones with tables carry them.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeDef {
    /// A shape without tables (every one but the two below).
    Fixed(Shape<f64>),
    /// Points `(x, y)`, ascending `x`.
    Points(Vec<[f64; 2]>),
    /// Takagi–Sugeno linear output: one coefficient per input, then the constant.
    Linear(Vec<f64>),
}

/// A named term.
#[derive(Debug, Clone, PartialEq)]
pub struct TermDef {
    /// Name.
    pub name: String,
    /// Shape.
    pub shape: ShapeDef,
    /// Height in `[0, 1]`.
    pub height: f64,
}

/// An input variable.
#[derive(Debug, Clone, PartialEq)]
pub struct InputDef {
    /// Name.
    pub name: String,
    /// Range `[lo, hi]`.
    pub range: (f64, f64),
    /// Whether values outside the range are clamped into it.
    pub clamp: bool,
    /// Terms.
    pub terms: Vec<TermDef>,
}

/// An output variable.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDef {
    /// Name.
    pub name: String,
    /// Range `[lo, hi]`.
    pub range: (f64, f64),
    /// Whether the result is clamped into the range.
    pub clamp: bool,
    /// Aggregation.
    pub aggregation: SNorm,
    /// Defuzzifier.
    pub method: Method,
    /// Value when no rule fired (`None`: report it).
    pub default: Option<f64>,
    /// Terms.
    pub terms: Vec<TermDef>,
}

/// An antecedent: propositions joined by AND and OR.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// `input is hedges term` (indices into the model's inputs and that input's terms;
    /// hedges in the order they are applied).
    Is {
        /// Input index.
        input: usize,
        /// Term index.
        term: usize,
        /// Hedges, applied first to last.
        hedges: Vec<Hedge>,
    },
    /// Both.
    And(Box<Expr>, Box<Expr>),
    /// Either.
    Or(Box<Expr>, Box<Expr>),
}

/// `output is term`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConclusionDef {
    /// Output index.
    pub output: usize,
    /// Term index.
    pub term: usize,
    /// Hedges applied to the rule's strength, first to last.
    pub hedges: Vec<Hedge>,
    /// Whether the implied set is the complement of the term.
    pub complement: bool,
}

/// A rule.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleDef {
    /// Antecedent.
    pub antecedent: Expr,
    /// Conclusions.
    pub conclusions: Vec<ConclusionDef>,
    /// Weight in `[0, 1]`.
    pub weight: f64,
}

/// A rule block.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockDef {
    /// Name (may be empty).
    pub name: String,
    /// AND.
    pub and: TNorm,
    /// OR.
    pub or: SNorm,
    /// Implication.
    pub implication: TNorm,
    /// Rules.
    pub rules: Vec<RuleDef>,
}

/// A whole system, as a file describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Name.
    pub name: String,
    /// Inputs.
    pub inputs: Vec<InputDef>,
    /// Outputs.
    pub outputs: Vec<OutputDef>,
    /// Rule blocks.
    pub blocks: Vec<BlockDef>,
}

/// Why a [`Model`] does not make a system.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemError(pub String);

impl fmt::Display for SystemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SystemError {}

/// A checked system: its model and the engine's tables.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    model: Model,
    tables: Tables<f64>,
}

fn u32_of(n: usize, what: &str) -> Result<u32, SystemError> {
    u32::try_from(n).map_err(|_| SystemError(format!("too many {what}")))
}

fn hedges_of(list: &[Hedge]) -> Result<Hedges, SystemError> {
    let mut h = Hedges::NONE;
    for &x in list {
        if !h.push(x) {
            return Err(SystemError(format!(
                "more than {} hedges on one proposition",
                Hedges::CAPACITY
            )));
        }
    }
    Ok(h)
}

impl System {
    /// Checks `model` (names, sizes: see [`crate::is_name`], [`crate::MAX_TERMS`]; the
    /// engine's own checks, cost included) and compiles it.
    pub fn new(model: Model) -> Result<Self, SystemError> {
        crate::check::model(&model).map_err(SystemError)?;
        let mut s = Self {
            model: Model {
                name: String::new(),
                inputs: vec![],
                outputs: vec![],
                blocks: vec![],
            },
            tables: Tables::default(),
        };
        for v in &model.inputs {
            let first_term = u32_of(s.tables.terms.len(), "terms")?;
            for t in &v.terms {
                s.push_term(t)?;
            }
            s.tables.inputs.push(Input {
                lo: v.range.0,
                hi: v.range.1,
                first_term,
                terms: u32_of(v.terms.len(), "terms")?,
                clamp: v.clamp,
            });
        }
        for v in &model.outputs {
            let first_term = u32_of(s.tables.terms.len(), "terms")?;
            for t in &v.terms {
                s.push_term(t)?;
            }
            s.tables.outputs.push(Output {
                lo: v.range.0,
                hi: v.range.1,
                first_term,
                terms: u32_of(v.terms.len(), "terms")?,
                aggregation: v.aggregation,
                method: v.method,
                default: v.default,
                clamp: v.clamp,
            });
        }
        for b in &model.blocks {
            let first_rule = u32_of(s.tables.rules.len(), "rules")?;
            for r in &b.rules {
                let first_op = u32_of(s.tables.program.len(), "propositions")?;
                s.compile(&r.antecedent)?;
                let first_conclusion = u32_of(s.tables.conclusions.len(), "conclusions")?;
                for c in &r.conclusions {
                    s.tables.conclusions.push(Conclusion {
                        output: u32_of(c.output, "outputs")?,
                        term: u32_of(c.term, "terms")?,
                        hedges: hedges_of(&c.hedges)?,
                        complement: c.complement,
                    });
                }
                s.tables.rules.push(Rule {
                    first_op,
                    ops: u32_of(s.tables.program.len(), "propositions")? - first_op,
                    first_conclusion,
                    conclusions: u32_of(r.conclusions.len(), "conclusions")?,
                    weight: r.weight,
                });
            }
            s.tables.blocks.push(Block {
                and: b.and,
                or: b.or,
                implication: b.implication,
                first_rule,
                rules: u32_of(b.rules.len(), "rules")?,
            });
        }
        s.model = model;
        s.fis().validate().map_err(|e| s.explain(e))?;
        s.tables.plan();
        Ok(s)
    }

    fn push_term(&mut self, t: &TermDef) -> Result<(), SystemError> {
        let shape = match &t.shape {
            ShapeDef::Fixed(sh) => *sh,
            ShapeDef::Points(p) => {
                let first = u32_of(self.tables.points.len(), "points")?;
                self.tables.points.extend_from_slice(p);
                Shape::Points {
                    first,
                    len: u32_of(p.len(), "points")?,
                }
            }
            ShapeDef::Linear(c) => {
                let first = u32_of(self.tables.params.len(), "coefficients")?;
                self.tables.params.extend_from_slice(c);
                Shape::Linear {
                    first,
                    len: u32_of(c.len(), "coefficients")?,
                }
            }
        };
        self.tables.terms.push(FisTerm {
            shape,
            height: t.height,
        });
        Ok(())
    }

    /// Appends the postfix program of `e` (iteratively: long chains of AND/OR only need a
    /// short evaluation stack, which [`Fis::validate`] checks).
    fn compile(&mut self, e: &Expr) -> Result<(), SystemError> {
        enum Work<'e> {
            Visit(&'e Expr),
            Emit(Op),
        }
        let mut work = vec![Work::Visit(e)];
        while let Some(w) = work.pop() {
            match w {
                Work::Emit(op) => self.tables.program.push(op),
                Work::Visit(Expr::Is {
                    input,
                    term,
                    hedges,
                }) => self.tables.program.push(Op::Is {
                    input: u32_of(*input, "inputs")?,
                    term: u32_of(*term, "terms")?,
                    hedges: hedges_of(hedges)?,
                }),
                Work::Visit(x @ (Expr::And(a, b) | Expr::Or(a, b))) => {
                    work.push(Work::Emit(if matches!(x, Expr::And(..)) {
                        Op::And
                    } else {
                        Op::Or
                    }));
                    work.push(Work::Visit(b));
                    work.push(Work::Visit(a));
                }
            }
        }
        Ok(())
    }

    /// The name of term `index` of the tables, as the model spells it.
    fn term_name(&self, index: usize) -> String {
        let mut k = index;
        for v in &self.model.inputs {
            if let Some(t) = v.terms.get(k) {
                return format!("term `{}` of input `{}`", t.name, v.name);
            }
            k -= v.terms.len();
        }
        for v in &self.model.outputs {
            if let Some(t) = v.terms.get(k) {
                return format!("term `{}` of output `{}`", t.name, v.name);
            }
            k -= v.terms.len();
        }
        format!("term {index}")
    }

    /// The term whose points (`linear: false`) or coefficients (`true`) hold entry `k`.
    fn term_holding(&self, k: usize, linear: bool) -> String {
        let holds =
            |first: u32, len: u32| (first as usize..first as usize + len as usize).contains(&k);
        let found = self.tables.terms.iter().position(|t| match t.shape {
            Shape::Points { first, len } => !linear && holds(first, len),
            Shape::Linear { first, len } => linear && holds(first, len),
            _ => false,
        });
        found.map_or_else(|| format!("entry {k}"), |t| self.term_name(t))
    }

    /// Rule `r` of the tables (the rules of all blocks in order), as the model numbers it.
    fn rule_name(&self, r: usize) -> String {
        let mut k = r;
        for b in &self.model.blocks {
            if k < b.rules.len() {
                return format!("the weight of rule {} of block `{}`", k + 1, b.name);
            }
            k -= b.rules.len();
        }
        format!("the weight of rule {}", r + 1)
    }

    /// The tables in `f32` ([`Tables::to_f32`]), or why they cannot be, with the names of the
    /// model: a number beyond `f32`'s range, or a system that rounding makes invalid.
    pub fn tables_f32(&self) -> Result<Tables<f32>, SystemError> {
        let name = |list: &[String], i: usize| list.get(i).map_or("?".into(), |n| format!("`{n}`"));
        let inputs: Vec<String> = self.model.inputs.iter().map(|v| v.name.clone()).collect();
        let outputs: Vec<String> = self.model.outputs.iter().map(|v| v.name.clone()).collect();
        self.tables.to_f32().map_err(|e| match e {
            Narrowing::Invalid(e) => {
                let SystemError(why) = self.explain(e);
                SystemError(format!("in f32: {why}"))
            }
            Narrowing::Overflow { place, value } => {
                let owner = match place {
                    Place::Input(i) => format!("input {}", name(&inputs, i)),
                    Place::Output(i) => {
                        format!("output {} (its range or default)", name(&outputs, i))
                    }
                    Place::Term(t) => self.term_name(t),
                    Place::Point(k) => format!("a point of {}", self.term_holding(k, false)),
                    Place::Param(k) => format!("a coefficient of {}", self.term_holding(k, true)),
                    Place::Rule(r) => self.rule_name(r),
                };
                SystemError(format!(
                    "{owner}: {value:e} is beyond the range of f32 (±{:e})",
                    f32::MAX
                ))
            }
        })
    }

    /// The engine's error, with the names of the model.
    fn explain(&self, e: fis::Error) -> SystemError {
        let term_name = |index: usize| self.term_name(index);
        SystemError(match e {
            fis::Error::Term { index, reason } => format!("{}: {reason}", term_name(index)),
            fis::Error::Range { input: true, index } => format!(
                "input `{}`: the range needs finite lo < hi",
                self.model.inputs.get(index).map_or("?", |v| &v.name)
            ),
            fis::Error::Range {
                input: false,
                index,
            } => format!(
                "output `{}`: the range needs finite lo < hi (and a finite default)",
                self.model.outputs.get(index).map_or("?", |v| &v.name)
            ),
            fis::Error::Cost { output, steps } => format!(
                "output `{}`: {}",
                self.model.outputs.get(output).map_or("?", |v| &v.name),
                fis::cost::explain(steps)
            ),
            fis::Error::OutputKind { output } => format!(
                "output `{}`: a weighted-average/sum defuzzifier needs constant or linear \
                 terms, the others membership shapes",
                self.model.outputs.get(output).map_or("?", |v| &v.name)
            ),
            other => other.to_string(),
        })
    }

    /// The model the system was built from.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The engine's view of the tables.
    pub fn fis(&self) -> Fis<'_, f64> {
        self.tables.fis()
    }

    /// The engine's view of the tables with their plan: what [`System::evaluate`] runs (the
    /// same bits as [`System::fis`], faster).
    pub fn planned(&self) -> Planned<'_, f64> {
        self.tables.planned()
    }

    /// The engine's tables, owned (for example to convert them: [`Tables::to_f32`]).
    pub fn tables(&self) -> &Tables<f64> {
        &self.tables
    }

    /// Evaluates at `x` (one value per input, in order); one result per output (`None`: no
    /// rule fired and no default). A wrong number of inputs gives `None` everywhere.
    pub fn evaluate(&self, x: &[f64]) -> Vec<Option<f64>> {
        let f = self.planned();
        let mut scratch = vec![0.0; f.scratch_len()];
        let mut out = vec![None; self.tables.outputs.len()];
        if f.evaluate(x, &mut scratch, &mut out).is_err() {
            out.iter_mut().for_each(|o| *o = None);
        }
        out
    }

    /// The degree of every conclusion at `x`, in rule order (blocks in order), then
    /// conclusion order; empty for a wrong number of inputs.
    pub fn conclusion_degrees(&self, x: &[f64]) -> Vec<f64> {
        let f = self.fis();
        let mut scratch = vec![0.0; f.scratch_len()];
        f.degrees(x, &mut scratch)
            .map(<[f64]>::to_vec)
            .unwrap_or_default()
    }

    /// Evaluates with a scratch buffer the caller keeps (no allocation per call).
    pub fn evaluate_into(&self, x: &[f64], scratch: &mut Vec<f64>, out: &mut [Option<f64>]) {
        let f = self.planned();
        scratch.resize(f.scratch_len(), 0.0);
        if f.evaluate(x, scratch, out).is_err() {
            out.iter_mut().for_each(|o| *o = None);
        }
    }
}
