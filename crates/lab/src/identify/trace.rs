//! The record of an identification run.
//!
//! Every control period `k` of an identification run is one read of the encoder (`counts[k]`)
//! followed by one torque command (`torque[k]`, N·m, held until the next period). The run is
//! cut into labelled [`Segment`]s; the analysis looks only at the labelled pulses, sweeps and
//! ramps, and needs nothing but this record — so it gives the same result live and replayed
//! from an MCAP log.

use super::IdentifyError;
use serde::{Deserialize, Serialize};
use twinworm_mcap::TelemetryError;

/// Largest encoder reading accepted, counts (±2⁵²: any difference of two readings, and its
/// product with a direction, stays exact in `i64` and `f64`).
pub const MAX_COUNTS: i64 = 1 << 52;

/// What a stretch of the run was doing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SegmentKind {
    /// Positioning, braking, waiting: not analysed.
    Other,
    /// A constant torque `amplitude` (N·m, signed) from rest; pulses of the same `pair` start
    /// from the same position in the same direction.
    Pulse {
        /// Pair index.
        pair: u32,
        /// Torque, N·m (its sign is the direction).
        amplitude: f64,
    },
    /// Tracking at the constant velocity `velocity` (rad/s, signed).
    Sweep {
        /// Reference velocity, rad/s.
        velocity: f64,
    },
    /// `rest` periods at zero torque, then a torque ramp in `direction` (±1) until the wheel
    /// breaks away; the segment ends at the reading that detected the motion.
    Breakaway {
        /// `+1` (worm A) or `−1` (worm B).
        direction: i8,
        /// Periods at rest before the ramp.
        rest: u32,
    },
}

/// A labelled stretch of periods `start..start + len`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Index of the segment in the run.
    pub index: u32,
    /// What it was doing.
    #[serde(flatten)]
    pub kind: SegmentKind,
    /// First period.
    pub start: u64,
    /// Periods.
    pub len: u64,
}

/// The whole record of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Control period, s.
    pub period: f64,
    /// Encoder resolution, rad per count.
    pub rad_per_count: f64,
    /// The motor encoder's resolution, wheel-side rad per count, when it was read.
    pub motor_rad_per_count: Option<f64>,
    /// Encoder reading of each period, counts.
    pub counts: Vec<i64>,
    /// The motor encoder's reading of each period, in its counts, when the hardware has one
    /// ([`Hardware::read_motor_counts`](twinworm_control::hw::Hardware::read_motor_counts));
    /// empty otherwise.
    pub motor_counts: Vec<i64>,
    /// Torque commanded in each period, N·m.
    pub torque: Vec<f64>,
    /// The segments, in order, covering every period.
    pub segments: Vec<Segment>,
}

impl Trace {
    /// The readings of `seg`, plus the one that follows it when there is one, counts.
    pub fn readings(&self, seg: &Segment) -> &[i64] {
        span(&self.counts, seg, 1)
    }

    /// The motor encoder's readings of `seg`, plus the one that follows it when there is one
    /// (as [`Trace::readings`]; empty without motor readings).
    pub fn motor_readings(&self, seg: &Segment) -> &[i64] {
        span(&self.motor_counts, seg, 1)
    }

    /// The torques commanded during `seg`, N·m.
    pub fn torques(&self, seg: &Segment) -> &[f64] {
        span(&self.torque, seg, 0)
    }

    /// Checks that the segments tile the periods and that the arrays agree.
    pub fn check(&self) -> Result<(), IdentifyError> {
        let bad = |why: &'static str| Err(IdentifyError::Inconsistent(why));
        if self.counts.len() != self.torque.len() {
            return bad("readings and torques differ in number");
        }
        if !self.motor_counts.is_empty() && self.motor_counts.len() != self.counts.len() {
            return bad("the motor encoder was read in some periods only");
        }
        if let Some(q) = self.motor_rad_per_count
            && !(q.is_finite() && q > 0.0)
        {
            return bad("motor_rad_per_count is not a positive number");
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return bad("period is not a positive number");
        }
        if !(self.rad_per_count.is_finite() && self.rad_per_count > 0.0) {
            return bad("rad_per_count is not a positive number");
        }
        let mut next = 0u64;
        for s in &self.segments {
            if s.start != next || s.len == 0 {
                return bad("segments do not tile the periods");
            }
            next = s.start.saturating_add(s.len);
        }
        if next != self.counts.len() as u64 {
            return bad("segments do not cover every period");
        }
        if self.torque.iter().any(|u| !u.is_finite()) {
            return bad("a torque is not finite");
        }
        if self
            .counts
            .iter()
            .chain(&self.motor_counts)
            .any(|c| c.unsigned_abs() > MAX_COUNTS as u64)
        {
            return bad("an encoder reading is out of range");
        }
        Ok(())
    }
}

/// The values of `seg`'s periods in `all` and `extra` more after it, clipped to what `all`
/// holds (never a panic: a segment past the end gives an empty slice).
fn span<'a, T>(all: &'a [T], seg: &Segment, extra: u64) -> &'a [T] {
    let a = usize::try_from(seg.start)
        .unwrap_or(usize::MAX)
        .min(all.len());
    let b = usize::try_from(seg.start.saturating_add(seg.len).saturating_add(extra))
        .unwrap_or(usize::MAX)
        .min(all.len());
    &all[a..b.max(a)]
}

/// Receives the run as it happens (an MCAP log, see [`super::log`]).
pub trait TraceLog {
    /// Period `index` of segment `segment`: the wheel reading, the motor encoder's (when the
    /// hardware has one) and the command.
    fn tick(
        &mut self,
        index: u64,
        segment: u32,
        counts: i64,
        motor_counts: Option<i64>,
        torque: f64,
    ) -> Result<(), TelemetryError>;
    /// The drive identification's measured run starts ([`super::compliance`]): its periods
    /// and segments, numbered from 0 again, are a record of their own from here on.
    fn begin_drive(&mut self) -> Result<(), TelemetryError>;
    /// A segment has ended.
    fn segment(&mut self, segment: &Segment) -> Result<(), TelemetryError>;
    /// An experiment has ended (a good moment to make the log durable).
    fn checkpoint(&mut self) -> Result<(), TelemetryError>;
}
