//! # twinworm
//!
//! Fuzzy adjustable PD control of an antibacklash twin-worm index table, after *A Fuzzy
//! Adjustable Controller for an Antibacklash Twin Worm Index Mechanism*. This facade re-exports
//! the workspace crates so that one dependency gives the whole library.

pub use twinworm_control as control;
pub use twinworm_fuzzy as fuzzy;
pub use twinworm_plant as plant;

pub mod surface;
