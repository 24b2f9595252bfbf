//! The model-based plausibility monitor: does the motion the encoder reports fit the torque
//! that was commanded, on the identified model of the table?
//!
//! A [`Supervisor`](crate::supervisor::Supervisor) built with one (`Supervisor::with_monitor`,
//! feature `monitor`) runs [`Monitor::check`] every tick after its non-finite check, with the
//! reading and the command about to be written; the default supervisor has it
//! [`Monitor::off`], since its bounds belong to the table. The derivation of every bound, the
//! stated and measured latencies and the board's figures are in docs/design.md §14.
//!
//! # What it checks
//!
//! Against the [`Bounds`] of the table (inertia, breakaway bound, the torque constant's range,
//! command resolution, saturation, period, encoder resolution, compliance and noise
//! allowances, optionally each worm's static-friction profile, [`BreakawayProfile`]):
//! - **jump** ([`Implausibility::Jump`]): a second difference of the readings that the two
//!   commands applied before the reading, each known to within its torque range, and friction
//!   up to the breakaway bound cannot produce;
//! - **no motion**, **motion against the torque** ([`Implausibility::NoMotion`],
//!   [`Implausibility::AgainstTorque`]): over windows of 8 and 16 periods (every tick) and of
//!   128 periods (every 16 ticks) under commands of one sign, the readings curve less than,
//!   or against, the least curvature the net torque forces; the friction is bounded by the
//!   profile over the positions the window can have visited when the model has one
//!   ([`Bounds::breakaway_between`]), by the global bound otherwise.
//!
//! # What it guarantees
//!
//! - No alarm while the table stays within its model: every bound is strict and widened
//!   against the rounding of its arithmetic, in `f32` as in `f64`.
//! - Every jump of at least [`Bounds::least_caught_jump`] counts is caught in its tick, and so
//!   is a reading that stops dead while the table moves that many counts per period.
//! - A frozen encoder or a reversed motor is caught by the end of a window once the command
//!   has held one sign above the window's level through it ([`Bounds::levels`],
//!   [`Bounds::levels_between`]).
//! - Below the local breakaway bound a healthy table may stand still, so a frozen encoder at
//!   rest under a smaller command is not seen: the encoder reports what a table held by its
//!   friction would.
//!
//! # Its cost
//!
//! No allocation, no panic, on any reading and any finite command. Per tick: a few dozen
//! integer operations and the jump check's dozen `F` operations (its constants and the last
//! command's torque range kept from before, its rounding to whole counts through `i32`); for
//! each fast window that one command sign held through, its least command (two or three
//! compares: sliding minima by blocks of 8) and a dozen `F` operations that pass most windows,
//! and only for the rest about a dozen `f64` operations and the window's span (9 or 17
//! compares); every 16 ticks the slow window's eight blocks in `f64`.
//! The friction profile is evaluated (one `cos` per harmonic in use) only for a window whose
//! readings could fail against the least bound any window can have, and not again while a
//! fast window's span and sign stay the same. The state is 656 bytes in `f32`: readings,
//! commands, blocks, thresholds and both worms' profiles.

mod least;
mod model;
#[cfg(test)]
mod tests;
mod thresholds;
mod window;

pub use model::{Bounds, BreakawayProfile};
pub use window::Monitor;

/// What the monitor found implausible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Implausibility {
    /// The reading changed by an amount the commanded torque cannot produce in one period
    /// (a skipped or corrupted count; a reading that stopped dead while the table moved; a
    /// reversed motor under a large command, which accelerates the table the wrong way by
    /// more than any friction allows).
    Jump,
    /// The torque exceeds breakaway, yet the encoder shows less motion than it must cause
    /// (a frozen encoder, a seized mechanism). Three equal readings under a torque that
    /// must move the table within two periods are this too.
    NoMotion,
    /// The torque exceeds breakaway and the encoder moves against it (a reversed motor or
    /// encoder).
    AgainstTorque,
    /// The wheel and motor encoders disagree by more than the drive can deflect (a frozen or
    /// slipping encoder, a slipping coupling; [`crate::crosscheck`]).
    EncodersDisagree,
}

impl core::fmt::Display for Implausibility {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Jump => "encoder jump",
            Self::NoMotion => "no motion under torque",
            Self::AgainstTorque => "motion against torque",
            Self::EncodersDisagree => "wheel and motor encoders disagree",
        })
    }
}
