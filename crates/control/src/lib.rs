//! # twinworm-control
//!
//! Position controllers for the antibacklash twin-worm index table, the [`hw::Hardware`] trait
//! they drive, and the closed loop that runs them under a fault supervisor.
//!
//! Controllers:
//! - [`pd`]: PD with real-axis poles, `Kd = 2ζ·sqrt(J·Kp)`, `Kp0 = J·ωn²`;
//! - [`fuzzy1`]: the paper's one-variable fuzzy adjustable PD (adjusts `Kp` at steady states);
//! - [`fuzzy2`]: the paper's two-variable fuzzy adjustable PD (adjusts `Kp` every tick);
//! - [`schedule`]: the gain schedules the fuzzy adjustable PDs ask for `δKp`;
//! - [`pdf`]: Phelan's PDF with triple-pole tuning, the paper's baseline;
//! - [`filter`]: a notch and a lead/lag on the torque command for a compliant drive.
//!
//! The loop:
//! - [`hw`]: the hardware boundary, with a mock and a fault injector;
//! - [`run`]: one tick and one move under the [`supervisor`], recording into a
//!   [`telemetry::Sink`];
//! - [`supervisor`]: the fault latch (hardware errors, non-finite commands, runaway, stall);
//! - [`monitor`]: the model-based fault monitor the supervisor runs with the feature
//!   `monitor`, and [`crosscheck`]: the wheel encoder against the motor's;
//! - [`profile`]: the friction profile (`twinworm-profile`) of the monitor's bounds and the
//!   breakaway primitive, the same type the plant and the model file use;
//! - [`telemetry`]: the sink a loop records its ticks into;
//! - [`hash`]: a trajectory's fingerprint, to compare runs bit for bit;
//! - `sim` (feature `sim`): the twin-worm simulator as hardware, and the one move protocol.
//!
//! Experiments, one period at a time (what a board runs for the host's laboratory):
//! - [`primitive`]: hold, PD positioning, a torque pulse with brake, a PID track with an
//!   optional multisine, a breakaway ramp;
//! - [`job`]: a primitive or a supervised move, run on the hardware period by period with
//!   every period reported.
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
/// The friction profiles of the monitor's bounds and of the breakaway primitive.
pub use twinworm_profile as profile;

#[cfg(test)]
mod tests {
    /// A design cast to `f32` is the nearest `f32` of each value, and back to `f64` exact.
    #[test]
    fn a_cast_rounds_each_value_and_round_trips_from_f32() {
        let design = crate::fuzzy2::Config::<f64>::default();
        let board = design.cast::<f32>();
        assert_eq!(board.pd.inertia, 1.62f32);
        assert_eq!(board.cast::<f64>().cast::<f32>(), board);
        let monitor = crate::monitor::Bounds::<f64>::default();
        assert_eq!(
            monitor.cast::<f32>().cast::<f64>().cast::<f32>(),
            monitor.cast::<f32>()
        );
    }

    /// The crate docs name every public module: each `pub mod` line of this file has its
    /// entry in the lists above.
    #[test]
    fn the_docs_list_every_public_module() {
        let source = include_str!("lib.rs");
        let docs: String = source
            .lines()
            .filter_map(|line| line.strip_prefix("//!"))
            .collect();
        let modules: Vec<&str> = source
            .lines()
            .filter_map(|line| line.strip_prefix("pub mod ")?.strip_suffix(';'))
            .collect();
        // The scan finds the modules, the feature-gated `sim` among them.
        assert!(
            modules.contains(&"monitor") && modules.contains(&"sim"),
            "{modules:?}"
        );
        for module in modules {
            assert!(
                docs.contains(&format!("- [`{module}`]:"))
                    || docs.contains(&format!("[`{module}`]: "))
                    || docs.contains(&format!("- `{module}` (feature")),
                "the crate docs do not list `{module}`"
            );
        }
    }
}
