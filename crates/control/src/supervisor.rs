//! The fault latch: hardware errors, non-finite commands, runaway and stall.
//!
//! Once a fault is latched the loop commands zero torque in the same tick and every tick
//! after, until [`Supervisor::clear`] is called by the application. Detection rules:
//! - **hardware**: any error of `read_counts` or `write_torque` (kind kept);
//! - **non-finite**: the controller produced NaN or ±∞ (never written to the actuator);
//! - **runaway**: `|target − counts|` above `max_error_counts`, or `|ω̂|` above `max_velocity`;
//! - **stall**: the command sits at the torque limit while the encoder has not moved for
//!   `stall_ticks` periods (a jammed mechanism, a seized bearing, or a frozen encoder);
//! - **implausible** (with a [monitor](crate::monitor) for the table's model,
//!   `Supervisor::with_monitor`, feature `monitor`):
//!   the monitor finds the reading inconsistent with the commanded
//!   torque on the table's model (a jump, too little motion, motion against the torque;
//!   see [`crate::monitor`] for the bounds and latencies), or the wheel encoder
//!   disagrees with the motor's (`Supervisor::with_crosscheck`, [`crate::crosscheck`]).

mod checks;

use crate::{Real, axis::Saturation, controller::Output, hw::ErrorKind, monitor::Implausibility};
use checks::Checks;

/// Why the loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum FaultCause {
    /// The hardware reported an error.
    Hardware(ErrorKind),
    /// The controller computed a NaN or infinite torque.
    NonFinite,
    /// The error or the velocity left its bound.
    Runaway,
    /// Saturated torque without encoder motion for too long.
    Stall,
    /// The reading does not fit the commanded torque on the table's model.
    Implausible(Implausibility),
}

impl core::fmt::Display for FaultCause {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Hardware(kind) => write!(f, "hardware fault: {kind}"),
            Self::NonFinite => f.write_str("non-finite torque command"),
            Self::Runaway => f.write_str("runaway: error or velocity out of bounds"),
            Self::Stall => f.write_str("stall: saturated torque without motion"),
            Self::Implausible(what) => write!(f, "implausible: {what}"),
        }
    }
}

/// Bounds the supervisor enforces.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Limits<F> {
    /// Largest tolerated `|target − counts|`, counts. Default 20 000 (≈ 36°).
    pub max_error_counts: i64,
    /// Largest tolerated `|ω̂|`, rad/s. Default 10.
    pub max_velocity: F,
    /// Periods at the torque limit without encoder motion before a stall fault. Default 50:
    /// at the limit (≫ breakaway torque) a healthy table moves a count within a period or two.
    pub stall_ticks: u32,
}

impl<F: Real> Limits<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Limits<G> {
        Limits {
            max_error_counts: self.max_error_counts,
            max_velocity: G::of(self.max_velocity.to_f64()),
            stall_ticks: self.stall_ticks,
        }
    }
}

impl<F: Real> Default for Limits<F> {
    fn default() -> Self {
        Self {
            max_error_counts: 20_000,
            max_velocity: F::of(10.0),
            stall_ticks: 50,
        }
    }
}

/// Latches the first fault and keeps it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervisor<F> {
    /// The bounds in force.
    pub limits: Limits<F>,
    fault: Option<FaultCause>,
    stalled_for: u32,
    last_counts: Option<i64>,
    /// The monitor and the cross-check (zero-sized without the feature `monitor`).
    checks: Checks<F>,
}

impl<F: Real> Default for Supervisor<F> {
    fn default() -> Self {
        Self::new(Limits::default())
    }
}

impl<F: Real> Supervisor<F> {
    /// A healthy supervisor enforcing `limits`, without the model-based monitor
    /// (`Monitor::off`, see [`crate::monitor`]; `Supervisor::with_monitor`, feature
    /// `monitor`, adds one for the table's model).
    pub fn new(limits: Limits<F>) -> Self {
        Self::with_checks(limits, Checks::off())
    }

    /// A healthy supervisor enforcing `limits` with `checks`.
    const fn with_checks(limits: Limits<F>, checks: Checks<F>) -> Self {
        Self {
            limits,
            fault: None,
            stalled_for: 0,
            last_counts: None,
            checks,
        }
    }

    /// Checks a tick's wheel reading against the motor encoder's (when the loop's hardware
    /// has one); latches and returns a fault if they disagree. Without a cross-check (or
    /// without the feature `monitor`) it checks nothing.
    pub fn check_motor(&mut self, wheel: i64, motor: i64) -> Option<FaultCause> {
        let what = self.checks.motor(wheel, motor)?;
        Some(self.latch(FaultCause::Implausible(what)))
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<FaultCause> {
        self.fault
    }

    /// Latches `cause` unless a fault is latched already; returns the latched one.
    pub fn latch(&mut self, cause: FaultCause) -> FaultCause {
        *self.fault.get_or_insert(cause)
    }

    /// Forgets the fault (the operator has fixed the cause).
    pub fn clear(&mut self) {
        self.fault = None;
        self.stalled_for = 0;
        self.checks.reset();
    }

    /// Checks a tick's reading and command; latches and returns a fault if one shows.
    pub fn check(&mut self, target: i64, counts: i64, out: &Output<F>) -> Option<FaultCause> {
        if !out.torque.is_finite() {
            return Some(self.latch(FaultCause::NonFinite));
        }
        if let Some(what) = self.checks.reading(counts, out.torque) {
            return Some(self.latch(FaultCause::Implausible(what)));
        }
        let runaway = target.saturating_sub(counts).unsigned_abs()
            > self.limits.max_error_counts.unsigned_abs()
            // A NaN velocity is a runaway too: it is not within the bound.
            || !matches!(
                out.velocity.abs().partial_cmp(&self.limits.max_velocity),
                Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
            );
        if runaway {
            return Some(self.latch(FaultCause::Runaway));
        }
        let moved = self.last_counts != Some(counts);
        self.last_counts = Some(counts);
        if out.saturation != Saturation::None && !moved {
            self.stalled_for = self.stalled_for.saturating_add(1);
        } else {
            self.stalled_for = 0;
        }
        if self.stalled_for >= self.limits.stall_ticks {
            return Some(self.latch(FaultCause::Stall));
        }
        None
    }
}
