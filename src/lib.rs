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
//! use twinworm::control::{Controller, fuzzy2, run::Runner, sim::Sim, telemetry::Discard};
//! use twinworm::plant::{Params, Plant};
//!
//! let mut plant = Plant::new(Params::default(), 7)?;          // seeded: bit-reproducible
//! let target = 50_000;                                         // counts (90°)
//! plant.reset_to(target as f64 * plant.rad_per_count() - 1f64.to_radians());
//! let mut controller = fuzzy2::Config::<f64>::default().build()?; // the paper's 8 rules
//! let result = Runner::default()
//!     .run_move(&mut Sim::new(plant), &mut controller, target, 1500, &mut Discard)
//!     .unwrap_or_else(|f| f.result);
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
