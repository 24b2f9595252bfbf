//! The experiments of the paper's Table 1, on the simulator (std).
//!
//! **Protocol** (`docs/design.md` §5). A move goes from `target − step` (1°, the index step) to the
//! target, at rest at both ends, and the final error is read at the end of a 1.5 s window.
//! Targets come in three position classes picked from the static friction profile `T_s(θ)` of
//! the control worm (see [`classes`]): where friction increases with position, where it
//! decreases, and at random. Each class has `K` targets, each target `M` repeated moves with
//! fresh per-move friction variation. Every controller sees exactly the same moves: the seed of
//! a move depends on the class, target and repeat, never on the controller or the thread.
//!
//! PDF is tuned as in the paper: its pole is chosen at one friction-increase position
//! ([`tune_pdf`]) and then used unchanged everywhere.
//!
//! One concern per file, everything re-exported here:
//!
//! - `kinds`: the vocabulary, [`ControllerKind`], [`PlantModel`], [`FrictionModel`],
//!   [`ComplianceFilter`];
//! - `design`: what is designed from a model, [`Controllers::designed_for`],
//!   [`monitor_model`], [`supervisor`];
//! - `run`: [`Protocol`], one move ([`run_move`], [`run_faulty_move`]) and whole tables
//!   ([`run_table`], [`run_plan`]);
//! - `plan`: the moves of a table ([`plan`], [`MoveSpec`]), the PDF tuning ([`tune_pdf`])
//!   and the jobs in order ([`TablePlan`]).

pub mod classes;
pub mod fault;
pub mod stats;
pub mod table;

mod design;
mod kinds;
mod plan;
mod run;

pub use design::{Controllers, monitor_model, supervisor};
pub use kinds::{ComplianceFilter, ControllerKind, FrictionModel, PlantModel, UnknownName};
pub use plan::{
    MoveSpec, PDF_POLES, TablePlan, mix_seed, move_count, plan, tune_pdf, tune_pdf_with_design,
};
pub use run::{
    ExperimentError, Protocol, run_faulty_move, run_move, run_plan, run_table,
    run_table_with_design,
};
pub use stats::Stats;
pub use table::Table;
