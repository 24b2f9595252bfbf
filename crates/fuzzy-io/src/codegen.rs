//! `no_std` Rust code for a board: a system as `static` tables of `twinworm-fuzzy`'s
//! [`Fis`](twinworm_fuzzy::fis::Fis), its [`Plan`](twinworm_fuzzy::fis::Plan) compiled here
//! rather than on the board, and an `evaluate` function that runs the two
//! ([`Planned::evaluate`]), with no parsing and no allocation on the target.
//!
//! The module uses only `twinworm_fuzzy::fis`; numbers are written with Rust's shortest
//! round-trip formatting, so the tables hold exactly the bits of the host's system and both
//! evaluate to the same bits (the engine's `libm` functions are the same code on both, and a
//! plan gives the bits of the general evaluation).
//!
//! [`rust`] writes the tables in `f64`, [`rust_in`] in either precision: in `f32` each number
//! is the system's `f64` rounded to the nearest `f32` (`x as f32`), and the module then
//! evaluates exactly as [`System::tables_f32`] run by `Fis::<f32>::evaluate` on the host; a
//! system whose numbers do not fit in `f32` is refused, not written.

use std::fmt::{Debug, Write as _};

use twinworm_fuzzy::fis::{
    Block, Conclusion, FisTerm, Float, Hedges, Op, Output, OutputPlan, Planned,
};

use crate::{System, SystemError};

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
    module(system, &system.planned(), about, Precision::F64.name())
}

/// The Rust module for `system` with its numbers in `precision`; in `f32`, an error naming
/// the field if a number does not fit or the rounded system is not valid
/// ([`System::tables_f32`]): a module that evaluates to something else, or to nothing, on the
/// board is never written.
pub fn rust_in(system: &System, about: &str, precision: Precision) -> Result<String, SystemError> {
    Ok(match precision {
        Precision::F64 => module(system, &system.planned(), about, precision.name()),
        Precision::F32 => module(
            system,
            &system.tables_f32()?.planned(),
            about,
            precision.name(),
        ),
    })
}

fn output_plan(p: &OutputPlan) -> String {
    format!(
        "OutputPlan {{ straight: {}, implication: TNorm::{:?}, first_kink: {}, kinks: {}, \
         first_level: {} }}",
        p.straight, p.implication, p.first_kink, p.kinks, p.first_level
    )
}

fn module<F: Float + Debug>(
    system: &System,
    planned: &Planned<'_, F>,
    about: &str,
    ty: &str,
) -> String {
    let (f, plan) = (&planned.fis, &planned.plan);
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
        "use twinworm_fuzzy::fis::{\n    Block, Conclusion, Fis, FisTerm, Hedge, Hedges, Input, Kink, Method, Op, Output, \
         OutputPlan, Plan, Planned, Rule, SNorm, Shape, TNorm,\n};\n\n",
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
    table(
        &mut o,
        "PLAN_INPUT_TERMS",
        "[u32; 2]",
        plan.input_terms,
        |p| format!("[{}, {}]", p[0], p[1]),
    );
    table(
        &mut o,
        "PLAN_OUTPUTS",
        "OutputPlan",
        plan.outputs,
        output_plan,
    );
    table(
        &mut o,
        "PLAN_KINKS",
        &format!("Kink<{ty}>"),
        plan.kinks,
        |k| format!("{k:?}"),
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
    let _ = write!(
        o,
        "/// The system with its plan, compiled where the module was generated: what `evaluate`\n\
         /// runs (the same bits as `SYSTEM.evaluate`, with less work).\n\
         pub static PLANNED: Planned<'static, {ty}> = Planned {{\n    fis: SYSTEM,\n    \
         plan: Plan {{\n        chains: {},\n        input_terms: &PLAN_INPUT_TERMS,\n        \
         outputs: &PLAN_OUTPUTS,\n        kinks: &PLAN_KINKS,\n    }},\n}};\n\n",
        plan.chains
    );
    let (ni, no, ns) = (f.inputs.len(), f.outputs.len(), planned.scratch_len());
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
         [0.0; SCRATCH];\n    let mut out = [None; OUTPUT_COUNT];\n    let _ = PLANNED.evaluate(x, \
         &mut scratch, &mut out);\n    out\n}}\n",
    );
    o
}
