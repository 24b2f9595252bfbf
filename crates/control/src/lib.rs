//! # twinworm-control
//!
//! Position controllers for the antibacklash twin-worm index table, the [`hw::Hardware`] trait
//! they drive, and the closed loop that runs them under a fault supervisor.
//!
//! - [`pd`]: PD with real-axis poles, `Kd = 2ζ·sqrt(J·Kp)`, `Kp0 = J·ωn²`;
//! - [`fuzzy1`]: the paper's one-variable fuzzy adjustable PD (adjusts `Kp` at steady states);
//! - [`fuzzy2`]: the paper's two-variable fuzzy adjustable PD (adjusts `Kp` every tick);
//! - [`pdf`]: Phelan's PDF with triple-pole tuning, the paper's baseline;
//! - [`hw`]: the hardware boundary, with a mock and a fault injector;
//! - [`run`]: one tick and one move under the [`supervisor`] and its model-based
//!   [`monitor`], recording into a [`telemetry::Sink`].
//!
//! Every controller is `no_std`, allocation-free, generic over `f32`/`f64` ([`Real`]), keeps
//! its validated configuration apart from its state, and returns every term of its law in an
//! [`Output`]. Units are SI at the worm wheel (rad, rad/s, N·m, s); counts appear only at the
//! hardware boundary.
//!
//! ```
//! use twinworm_control::{Controller, fuzzy2, hw::mock::{Mock, Transaction}, run::Runner};
//!
//! let mut controller = fuzzy2::Config::<f32>::default().build()?;
//! controller.set_target(0);
//! // At the target and at rest: no torque, no fault.
//! let expected = [Transaction::read(0), Transaction::write(0.0)];
//! let mut board = Mock::new(&expected);
//! let tick = Runner::default().tick(&mut board, &mut controller);
//! assert_eq!((tick.output.torque, tick.fault), (0.0, None));
//! assert_eq!(board.done(), Ok(()));
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```
#![cfg_attr(not(test), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(feature = "alloc")]
extern crate alloc;

mod axis;
mod controller;
mod real;

pub mod crosscheck;
pub mod filter;
pub mod fuzzy1;
pub mod fuzzy2;
pub mod hash;
pub mod hw;
pub mod job;
pub mod monitor;
pub mod pd;
pub mod pdf;
pub mod primitive;
pub mod run;
pub mod schedule;
#[cfg(feature = "sim")]
#[cfg_attr(docsrs, doc(cfg(feature = "sim")))]
pub mod sim;
pub mod supervisor;
pub mod telemetry;

pub use axis::{Axis, ConfigError, Problem, Saturation};
pub use controller::{Controller, Output};
pub use real::Real;
