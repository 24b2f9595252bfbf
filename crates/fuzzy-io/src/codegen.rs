//! `no_std` Rust code for a board: a system as `static` tables of `twinworm-fuzzy`'s
//! [`Fis`] and an `evaluate` function, with no parsing and no
//! allocation on the target.
//!
//! The module uses only `twinworm_fuzzy::fis`; numbers are written with Rust's shortest
//! round-trip formatting, so the tables hold exactly the bits of the host's system and both
//! evaluate to the same bits (the engine's `libm` functions are the same code on both).
//!
//! [`rust`] writes the tables in `f64`, [`rust_in`] in either precision: in `f32` each number
//! is the system's `f64` rounded to the nearest `f32` (`x as f32`), and the module then
//! evaluates exactly as [`System::fis`]'s tables converted with the types' `map` methods and
//! run by `Fis::<f32>::evaluate` on the host.

use std::fmt::{Debug, Write as _};

use twinworm_fuzzy::fis::{
    Block, Conclusion, Fis, FisTerm, Float, Hedges, Input, Op, Output, Rule,
};

use crate::System;

/// The number type of a generated module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `f64`, the host's: the same bits as the system it was generated from.
    #[default]
    F64,
    /// `f32`, for a board whose floating-point unit is single precision (Cortex-M4F).
    F32,
}

impl Precision {
    /// The Rust type's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::F64 => "f64",
            Self::F32 => "f32",
        }
    }
}

/// A system's tables in `f32`: every number of [`System::fis`] rounded with `x as f32`.
#[derive(Debug, Clone, PartialEq)]
pub struct TablesF32 {
    inputs: Vec<Input<f32>>,
    outputs: Vec<Output<f32>>,
    terms: Vec<FisTerm<f32>>,
    points: Vec<[f32; 2]>,
    params: Vec<f32>,
    rules: Vec<Rule<f32>>,
    blocks: Vec<Block>,
    program: Vec<Op>,
    conclusions: Vec<Conclusion>,
}

// A float's conversion to the module's type; `as` rounds to nearest (even).
#[allow(clippy::cast_possible_truncation)]
fn to_f32(x: f64) -> f32 {
    x as f32
}

impl TablesF32 {
    /// The tables of `system` in `f32`.
    pub fn of(system: &System) -> Self {
        let f = system.fis();
        Self {
            inputs: f.inputs.iter().map(|v| v.map(to_f32)).collect(),
            outputs: f.outputs.iter().map(|v| v.map(to_f32)).collect(),
            terms: f.terms.iter().map(|t| t.map(to_f32)).collect(),
            points: f
                .points
                .iter()
                .map(|p| [to_f32(p[0]), to_f32(p[1])])
                .collect(),
            params: f.params.iter().copied().map(to_f32).collect(),
            rules: f.rules.iter().map(|r| r.map(to_f32)).collect(),
            blocks: f.blocks.to_vec(),
            program: f.program.to_vec(),
            conclusions: f.conclusions.to_vec(),
        }
    }

    /// The system over these tables, evaluated by `twinworm_fuzzy` in `f32`.
    pub fn fis(&self) -> Fis<'_, f32> {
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

fn hedges(h: &Hedges) -> String {
    let list: Vec<String> = h.list.iter().map(|x| format!("Hedge::{x:?}")).collect();
    format!("Hedges {{ list: [{}], len: {} }}", list.join(", "), h.len)
}

fn output<F: Debug>(v: &Output<F>) -> String {
    format!(
        "Output {{ lo: {:?}, hi: {:?}, first_term: {}, terms: {}, aggregation: SNorm::{:?}, \
         method: Method::{:?}, default: {:?}, clamp: {} }}",
        v.lo, v.hi, v.first_term, v.terms, v.aggregation, v.method, v.default, v.clamp
    )
}

fn term<F: Debug>(t: &FisTerm<F>) -> String {
    format!(
        "FisTerm {{ shape: Shape::{:?}, height: {:?} }}",
        t.shape, t.height
    )
}

fn block(b: &Block) -> String {
    format!(
        "Block {{ and: TNorm::{:?}, or: SNorm::{:?}, implication: TNorm::{:?}, first_rule: {}, \
         rules: {} }}",
        b.and, b.or, b.implication, b.first_rule, b.rules
    )
}

fn op(o: &Op) -> String {
    match o {
        Op::Is {
            input,
            term,
            hedges: h,
        } => {
            format!(
                "Op::Is {{ input: {input}, term: {term}, hedges: {} }}",
                hedges(h)
            )
        }
        Op::And => "Op::And".into(),
        Op::Or => "Op::Or".into(),
    }
}

fn conclusion(c: &Conclusion) -> String {
    format!(
        "Conclusion {{ output: {}, term: {}, hedges: {}, complement: {} }}",
        c.output,
        c.term,
        hedges(&c.hedges),
        c.complement
    )
}

fn table<T>(out: &mut String, name: &str, ty: &str, items: &[T], f: impl Fn(&T) -> String) {
    let _ = writeln!(out, "static {name}: [{ty}; {}] = [", items.len());
    for x in items {
        let _ = writeln!(out, "    {},", f(x));
    }
    let _ = writeln!(out, "];");
}

fn names<'a>(it: impl Iterator<Item = (&'a str, (f64, f64))>) -> String {
    it.map(|(n, r)| format!("`{n}` [{}, {}]", r.0, r.1))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The Rust module for `system` in `f64`. `about` becomes the first line of its documentation.
pub fn rust(system: &System, about: &str) -> String {
    rust_in(system, about, Precision::F64)
}

/// The Rust module for `system` with its numbers in `precision`.
pub fn rust_in(system: &System, about: &str, precision: Precision) -> String {
    match precision {
        Precision::F64 => module(system, &system.fis(), about, "f64"),
        Precision::F32 => module(system, &TablesF32::of(system).fis(), about, "f32"),
    }
}

fn module<F: Float + Debug>(system: &System, f: &Fis<'_, F>, about: &str, ty: &str) -> String {
    let m = system.model();
    let mut o = String::new();
    let _ = writeln!(o, "//! {about}");
    let _ = writeln!(o, "//!");
    let _ = writeln!(
        o,
        "//! Inputs, in order: {}.",
        names(m.inputs.iter().map(|v| (v.name.as_str(), v.range)))
    );
    let _ = writeln!(
        o,
        "//! Outputs, in order: {}.",
        names(m.outputs.iter().map(|v| (v.name.as_str(), v.range)))
    );
    let _ = writeln!(
        o,
        "//! Generated by `twinworm fuzzy codegen`; edit the source file instead."
    );
    o.push_str(
        "#![allow(unused_imports, clippy::approx_constant, clippy::excessive_precision)]\n\n",
    );
    o.push_str(
        "use twinworm_fuzzy::fis::{\n    Block, Conclusion, Fis, FisTerm, Hedge, Hedges, Input, Method, Op, Output, Rule, \
         SNorm, Shape, TNorm,\n};\n\n",
    );
    table(&mut o, "INPUTS", &format!("Input<{ty}>"), f.inputs, |v| {
        format!("{v:?}")
    });
    table(
        &mut o,
        "OUTPUTS",
        &format!("Output<{ty}>"),
        f.outputs,
        output,
    );
    table(&mut o, "TERMS", &format!("FisTerm<{ty}>"), f.terms, term);
    table(&mut o, "POINTS", &format!("[{ty}; 2]"), f.points, |p| {
        format!("[{:?}, {:?}]", p[0], p[1])
    });
    table(&mut o, "PARAMS", ty, f.params, |p| format!("{p:?}"));
    table(&mut o, "BLOCKS", "Block", f.blocks, block);
    table(&mut o, "RULES", &format!("Rule<{ty}>"), f.rules, |r| {
        format!("{r:?}")
    });
    table(&mut o, "PROGRAM", "Op", f.program, op);
    table(
        &mut o,
        "CONCLUSIONS",
        "Conclusion",
        f.conclusions,
        conclusion,
    );
    let _ = write!(
        o,
        "\n/// The system.\npub static SYSTEM: Fis<'static, {ty}> = "
    );
    o.push_str(
        "Fis {\n    inputs: &INPUTS,\n    \
         outputs: &OUTPUTS,\n    terms: &TERMS,\n    points: &POINTS,\n    params: &PARAMS,\n    \
         blocks: &BLOCKS,\n    rules: &RULES,\n    program: &PROGRAM,\n    conclusions: \
         &CONCLUSIONS,\n};\n\n",
    );
    let (ni, no, ns) = (f.inputs.len(), f.outputs.len(), f.scratch_len());
    let _ = writeln!(
        o,
        "/// Number of inputs.\npub const INPUT_COUNT: usize = {ni};"
    );
    let _ = writeln!(
        o,
        "/// Number of outputs.\npub const OUTPUT_COUNT: usize = {no};"
    );
    let _ = writeln!(
        o,
        "/// Scratch the evaluation needs (on the stack).\npub const SCRATCH: usize = {ns};\n"
    );
    let _ = write!(
        o,
        "/// The outputs for the inputs `x` (`None`: no rule fired and no default).\npub fn \
         evaluate(x: &[{ty}; INPUT_COUNT]) -> [Option<{ty}>; OUTPUT_COUNT] {{\n    let mut scratch = \
         [0.0; SCRATCH];\n    let mut out = [None; OUTPUT_COUNT];\n    let _ = SYSTEM.evaluate(x, \
         &mut scratch, &mut out);\n    out\n}}\n",
    );
    o
}
