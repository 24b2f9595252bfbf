//! Real-time primitives: the short experiments a board runs one control period at a time.
//!
//! The identification of `twinworm-lab` is a sequence of these, started one after the other
//! by the host: on the simulator in the same process, or on a board through the link
//! (`twinworm-link`). Each primitive sees one [`Reading`] per period and answers with a
//! [`Step`]: a torque for that period, the end of the primitive, or why it could not be
//! carried out. It keeps its state between periods and never allocates, waits, reads a clock
//! or panics, so the same code runs at 1 kHz on a Cortex-M4F and in a simulation loop, with
//! the same bits.
//!
//! - [`Hold`]: zero torque for a number of periods;
//! - [`Position`]: a speed-limited PD to a target, until still;
//! - [`Pulse`]: a constant torque until the wheel has travelled a distance, then a brake;
//! - [`Track`]: a PID tracking loop along a piecewise constant-acceleration reference (a
//!   constant-velocity sweep), optionally with a periodic multisine on top ([`Multisine`]);
//! - [`Breakaway`]: a torque ramp from rest until the wheel breaks away, then a push on.
//!
//! The arithmetic is `f64` whatever the board's float (on a single-precision FPU the
//! compiler emulates it; these loops are a few dozen operations a period). The commanded
//! torque is then written in the board's float by the caller, [`crate::job`], which also
//! clamps it to the torque limit and refuses a non-finite one.
//!
//! A primitive's periods are cut into numbered **phases** ([`Step::Command`]`.phase`), so the
//! host can label the record (the identification's segments) without knowing how long each
//! data-dependent stretch took.

mod breakaway;
mod multisine;
mod position;
mod pulse;
mod track;

pub use breakaway::{Breakaway, Breaking};
pub use multisine::{Line, MAX_LINES, MAX_MULTISINE_LEN, Multisine};
pub use position::{Position, Positioning};
pub use pulse::{Pulse, Pulsing};
pub use track::{MAX_PHASES, Track, TrackPhase, Tracking};

/// What the encoders read in one period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Reading {
    /// The wheel encoder, counts.
    pub counts: i64,
    /// The motor encoder, in its own counts, on a board that has one.
    pub motor: Option<i64>,
}

/// What a primitive does in one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Command `torque` (N·m at the wheel, before the caller's clamping) for this period,
    /// which belongs to phase `phase`.
    Command {
        /// The torque, N·m.
        torque: f64,
        /// The phase of this period.
        phase: u8,
    },
    /// Finished: nothing is written in this period (its reading is the primitive's last).
    Done,
    /// The primitive could not be carried out; nothing is written in this period.
    Failed(Failure),
}

/// Why a primitive could not be carried out.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Failure {
    /// A [`Pulse`] did not travel its distance within its periods (is the table free to
    /// turn?); it started at `from` counts.
    NoTravel {
        /// The reading the pulse started from, counts.
        from: i64,
    },
    /// A [`Breakaway`] ramp reached the torque limit without motion; the wheel rested at
    /// `at` (mean reading, counts).
    NoBreakaway {
        /// The mean reading at rest, counts.
        at: f64,
    },
    /// A [`Breakaway`] push could not make the wheel slide on from `at` (counts).
    NoSlide {
        /// The reading the push started from, counts.
        at: i64,
    },
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoTravel { from } => write!(
                f,
                "a pulse from {from} counts did not travel its distance in time"
            ),
            Self::NoBreakaway { at } => {
                write!(f, "no breakaway below the torque limit at {at} counts")
            }
            Self::NoSlide { at } => write!(f, "the wheel does not slide on at {at} counts"),
        }
    }
}

/// A primitive's parameters are out of their domain: the field, named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InvalidPrimitive {
    /// The field, as written in the primitive's struct.
    pub field: &'static str,
}

impl core::fmt::Display for InvalidPrimitive {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "invalid primitive parameter `{}`", self.field)
    }
}

impl core::error::Error for InvalidPrimitive {}

/// Most periods any primitive may last: 10⁷, under three hours at 1 kHz.
pub const MAX_TICKS: u32 = 10_000_000;

/// `Ok` for a finite `x` with `lo ≤ x ≤ hi`, else the field's error.
pub(crate) fn within(
    x: f64,
    lo: f64,
    hi: f64,
    field: &'static str,
) -> Result<(), InvalidPrimitive> {
    if x.is_finite() && x >= lo && x <= hi {
        Ok(())
    } else {
        Err(InvalidPrimitive { field })
    }
}

/// `Ok` for `1 ≤ n ≤ MAX_TICKS`, else the field's error.
pub(crate) fn ticks(n: u32, field: &'static str) -> Result<(), InvalidPrimitive> {
    if (1..=MAX_TICKS).contains(&n) {
        Ok(())
    } else {
        Err(InvalidPrimitive { field })
    }
}

/// `x` clamped into `[lo, hi]` as `f64::clamp` does (NaN stays NaN), without its panic path
/// for `lo > hi` (callers pass ordered bounds).
#[inline]
pub(crate) fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Zero torque for `ticks` periods, in phase 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Hold {
    /// Periods, at least 1.
    pub ticks: u32,
}

impl Hold {
    /// Checks the parameters.
    ///
    /// # Errors
    /// `ticks` outside `1..=MAX_TICKS`.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        ticks(self.ticks, "ticks")
    }
}

/// A [`Hold`] under way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Holding {
    left: u32,
}

impl Holding {
    /// Starts `hold`.
    pub const fn new(hold: &Hold) -> Self {
        Self { left: hold.ticks }
    }

    /// One period.
    pub fn step(&mut self) -> Step {
        if self.left == 0 {
            return Step::Done;
        }
        self.left -= 1;
        Step::Command {
            torque: 0.0,
            phase: 0,
        }
    }
}
