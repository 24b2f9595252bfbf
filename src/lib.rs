//! # twinworm
//!
//! Fuzzy adjustable PD control of an antibacklash twin-worm index table, after *A Fuzzy
//! Adjustable Controller for an Antibacklash Twin Worm Index Mechanism*. This facade re-exports
//! the workspace crates so that one dependency gives the whole library:
//!
//! - [`fuzzy`]: `no_std` Mamdani inference with the exact centroid, and the paper's rule bases;
//! - [`plant`]: the deterministic simulator of the twin-worm index mechanism;
//! - [`control`]: the board's crate: the controllers, the `Hardware` trait, the supervised
//!   loop, the telemetry `Sink` and (feature `sim`) the simulator behind `Hardware` with the
//!   one move protocol;
//! - [`lab`]: the host laboratory: Table 1 and the other experiments, identification, the
//!   model file;
//! - [`mcap`]: MCAP telemetry, written and read;
//! - [`link`]: the board link: the protocol, the board's service and the host's client;
//! - [`surface`]: the paper's fuzzy rule surfaces as text tables (`twinworm surface`).
//!
//! One move of the two-variable fuzzy adjustable PD on the simulated table (the README's
//! example):
//!
//! ```
//! use twinworm::control::{fuzzy2, sim::{self, Move, Options, Sim}, telemetry::Discard};
//! use twinworm::plant::{Karnopp, Params};
//!
//! // 90° (50 000 counts), from the paper's 1° before it, for its 1.5 s window.
//! let one = Move { target: 50_000, step: sim::PAPER_STEP, ticks: sim::PAPER_WINDOW_TICKS, seed: 7 };
//! let mut plant = one.fresh_plant::<Karnopp>(&Params::default())?; // seeded: bit-reproducible
//! let mut controller = fuzzy2::Config::<f64>::default().build()?; // the paper's 8 rules
//! let result = one.drive(&mut Sim::new(&mut plant), &mut controller, &mut Discard, Options::default());
//! assert!(result.final_error.abs() <= 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use twinworm_control as control;
pub use twinworm_fuzzy as fuzzy;
pub use twinworm_lab as lab;
pub use twinworm_link as link;
pub use twinworm_mcap as mcap;
pub use twinworm_plant as plant;

pub mod surface;
