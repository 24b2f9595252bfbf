//! `pytwinworm.fuzzy.Mamdani`: Mamdani systems from Python, and the paper's two rule bases.
//!
//! * [`spec`]: the description of a system by names, and its checks (plain Rust);
//! * [`parse`]: Python arguments to a description and back;
//! * [`engine`]: the run-time-sized system over the `twinworm-fuzzy` engine;
//! * [`system`]: which code evaluates a description (the paper's systems or the engine);
//! * [`class`]: the `Mamdani` pyclass and the paper's constructors;
//! * [`file`](mod@file): systems read from FIS, FCL and FLL files (`FuzzySystem`, `load`).

pub mod class;
pub mod engine;
pub mod file;
pub mod parse;
pub mod spec;
pub mod system;

pub use class::{
    PyMamdani, paper_one_input, paper_two_input, reference_paper_one_input,
    reference_paper_two_input,
};
pub use system::{Engine, System};
