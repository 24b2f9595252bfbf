//! The messages of the link: what the host asks ([`Request`]), what the board answers and
//! reports on its own ([`Message`]). Each is one frame ([`crate::frame`]), its payload the
//! message in postcard (a compact, `no_std` serde format: varints, no field names).
//!
//! **The handshake never changes.** [`Command::Info`] is the first command and
//! [`Reply::Info`] the first reply, inside the first message kind, and [`Info`] keeps its
//! layout in every version, so a host of any version can ask any board what it speaks:
//! [`PROTOCOL_VERSION`] and [`INTERFACE_HASH`], a hash of the layout of every other message.
//! A host refuses a board whose version or hash differs from its own, naming both. The test
//! `interface` (in this crate's `tests/`) traces the layout of every message type and fails
//! when it changes without a new hash: any change to the wire shows up as a breaking change.
//!
//! Every request carries a sequence number that its reply repeats, so a late reply to a
//! timed-out request is recognised and dropped. Events (samples, the end of a job) carry the
//! run they belong to.

use crate::{samples::Batch, settings::Settings};
use serde::{Deserialize, Serialize};
use twinworm_control::{
    Problem,
    job::{End, Job},
    primitive::Reading,
    supervisor::FaultCause,
};

/// The version of this protocol: raised with every change that [`INTERFACE_HASH`] sees.
pub const PROTOCOL_VERSION: u16 = 1;

/// FNV-1a 64 of the traced layout of every message type (the test `interface` recomputes it).
pub const INTERFACE_HASH: u64 = 0x9ec1_b560_ad2b_f711;

/// A request from the host.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Request {
    /// Sequence number, repeated by the reply.
    pub seq: u16,
    /// What to do.
    pub command: Command,
}

/// What the host can ask.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // one request at a time; boards have no allocator
pub enum Command {
    /// What the board is and speaks: [`Reply::Info`]. Always the first command.
    Info,
    /// The board's state: [`Reply::Status`].
    Status,
    /// The host is alive (during a job, the link watchdog needs a frame at least every
    /// [`Settings::watchdog_ms`]). No reply.
    Heartbeat,
    /// The settings in force: [`Reply::Settings`].
    GetSettings,
    /// New settings, in RAM: checked by [`Settings::validate`] on the board, refused with the
    /// field named (the old ones stay), or in force from the next job.
    SetSettings(Settings),
    /// Commits the settings in force to flash (only while no job runs).
    SaveSettings,
    /// Starts a job: [`Reply::Started`], then its samples and its end as events.
    Start(Job),
    /// Ends the running job at once: zero torque, actuator off.
    Stop,
    /// Clears a latched fault (the only way to re-arm after one).
    ClearFault,
    /// A command for the simulated table of a board that stands on a simulator.
    Simulator(SimCommand),
}

/// Commands for a board whose hardware is the simulator ([`Capabilities::simulated`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)]
pub enum SimCommand {
    /// The rigid wheel with these parameters, seeded, at rest at 0.
    Rigid {
        /// Its parameters.
        params: twinworm_plant::Params,
        /// Its seed.
        seed: u64,
    },
    /// The compliant drive with these parameters, seeded, at rest at 0.
    Compliant {
        /// Its parameters.
        params: twinworm_plant::compliant::Params,
        /// Its seed.
        seed: u64,
    },
    /// A fresh table of the selected kind, seeded with `seed`, at rest at `angle` (rad) with
    /// its per-move friction variation drawn: the start of one protocol move.
    Place {
        /// The move's seed.
        seed: u64,
        /// Where it starts, rad.
        angle: f64,
    },
}

/// What the board sends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // one message at a time
pub enum Message<'a> {
    /// The answer to the request `seq`. Always the first kind.
    Reply {
        /// The request's sequence number.
        seq: u16,
        /// The answer.
        #[serde(borrow)]
        reply: Reply<'a>,
    },
    /// Something the board reports on its own.
    #[serde(borrow)]
    Event(Event<'a>),
}

/// An answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)]
pub enum Reply<'a> {
    /// Always the first reply.
    Info(Info),
    /// The board's state.
    Status(Status),
    /// The settings in force.
    Settings(Settings),
    /// Done.
    Done,
    /// The job started as run `run`.
    Started {
        /// The run's number.
        run: u32,
    },
    /// Refused, and why (nothing changed).
    #[serde(borrow)]
    Refused(Refusal<'a>),
}

/// Why a request was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Refusal<'a> {
    /// A job is running.
    Busy,
    /// A fault is latched: clear it first ([`Command::ClearFault`]).
    Faulted,
    /// A field is out of its domain (the settings' or the job's, by name).
    Invalid {
        /// The part it belongs to (`controller`, `limits`, `monitor`, `job`, …).
        section: &'a str,
        /// The field, as named in its configuration struct.
        field: &'a str,
        /// What is wrong with it.
        problem: Problem,
    },
    /// Saving while a job runs.
    Armed,
    /// The flash write failed.
    Storage,
    /// A simulator command to a board without one.
    NotSimulated,
    /// The request's body could not be decoded (a host of another version?).
    Undecodable,
}

impl core::fmt::Display for Refusal<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Busy => f.write_str("a job is running"),
            Self::Faulted => f.write_str("a fault is latched (clear it first)"),
            Self::Invalid {
                section,
                field,
                problem,
            } => write!(f, "`{section}.{field}` {}", problem.describe()),
            Self::Armed => f.write_str("the settings are saved only while no job runs"),
            Self::Storage => f.write_str("the flash write failed"),
            Self::NotSimulated => f.write_str("this board is not a simulator"),
            Self::Undecodable => f.write_str("the request could not be decoded"),
        }
    }
}

/// Something the board reports on its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Event<'a> {
    /// Samples of a running job.
    #[serde(borrow)]
    Samples(Batch<'a>),
    /// A job ended.
    Finished(Finished),
}

/// What the board is: the answer to [`Command::Info`]. Its layout never changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// [`PROTOCOL_VERSION`] of the board.
    pub protocol: u16,
    /// [`INTERFACE_HASH`] of the board.
    pub interface: u64,
    /// The firmware's name and version, ASCII, padded with zeros.
    pub firmware: [u8; 24],
    /// What the board has.
    pub capabilities: Capabilities,
}

impl Info {
    /// The firmware's name, up to the first zero.
    pub fn firmware_name(&self) -> &str {
        let end = self
            .firmware
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(self.firmware.len());
        self.firmware
            .get(..end)
            .and_then(|b| core::str::from_utf8(b).ok())
            .unwrap_or("?")
    }

    /// `name` as a firmware field (cut at 24 bytes).
    pub fn firmware_field(name: &str) -> [u8; 24] {
        let mut out = [0u8; 24];
        for (slot, b) in out.iter_mut().zip(name.bytes()) {
            *slot = b;
        }
        out
    }
}

/// The float type of a board's controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Float {
    /// `f32` (a single-precision FPU).
    F32,
    /// `f64`.
    F64,
}

/// What a board has. Part of [`Info`]: its layout never changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Capabilities {
    /// The controllers' float.
    pub float: Float,
    /// Control period, ns.
    pub period_ns: u32,
    /// Wheel encoder counts per revolution.
    pub counts_per_rev: u32,
    /// Motor encoder counts per revolution of the wheel (its counts per motor turn times the
    /// gear ratio); 0 without a motor encoder.
    pub motor_counts_per_rev: u64,
    /// The torque limit of its actuator, N·m at the wheel.
    pub torque_limit: f64,
    /// Whether its hardware is the simulator (it serves [`Command::Simulator`]).
    pub simulated: bool,
    /// Samples its buffer holds between the control loop and the link.
    pub sample_capacity: u32,
}

impl Capabilities {
    /// The period, s.
    pub fn period(&self) -> f64 {
        f64::from(self.period_ns) / 1e9
    }

    /// The wheel encoder's resolution, rad per count.
    pub fn rad_per_count(&self) -> f64 {
        core::f64::consts::TAU / f64::from(self.counts_per_rev.max(1))
    }

    /// The wheel-side angle of one motor-encoder count, rad, if there is a motor encoder.
    pub fn motor_rad_per_count(&self) -> Option<f64> {
        (self.motor_counts_per_rev > 0)
            .then(|| core::f64::consts::TAU / self.motor_counts_per_rev as f64)
    }
}

/// What the board is doing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum State {
    /// No job: zero torque.
    Idle,
    /// Running job `run` (of kind `job`), at period `tick` of it.
    Running {
        /// The run's number.
        run: u32,
        /// What it runs (the job's name).
        job: JobKind,
        /// Periods so far.
        tick: u32,
    },
}

/// A job's kind, for the status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JobKind {
    /// [`Job::Hold`].
    Hold,
    /// [`Job::Position`].
    Position,
    /// [`Job::Pulse`].
    Pulse,
    /// [`Job::Track`].
    Track,
    /// [`Job::Breakaway`].
    Breakaway,
    /// [`Job::Move`].
    Move,
}

impl JobKind {
    /// The kind of `job`.
    pub const fn of(job: &Job) -> Self {
        match job {
            Job::Hold(_) => Self::Hold,
            Job::Position(_) => Self::Position,
            Job::Pulse(_) => Self::Pulse,
            Job::Track(_) => Self::Track,
            Job::Breakaway(_) => Self::Breakaway,
            Job::Move(_) => Self::Move,
        }
    }
}

/// A fault the board latched: it stopped the table, and only [`Command::ClearFault`] re-arms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Fault {
    /// The control loop's supervisor or the hardware (see [`FaultCause`]).
    Loop(FaultCause),
    /// The link watchdog: no frame from the host for `timeout_ms` during a job.
    LinkLost {
        /// The board's period count when the last frame arrived.
        last_heard: u32,
        /// The watchdog's time, ms.
        timeout_ms: u32,
    },
}

impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Loop(cause) => cause.fmt(f),
            Self::LinkLost { timeout_ms, .. } => {
                write!(
                    f,
                    "link lost: no frame from the host for {timeout_ms} ms during a job"
                )
            }
        }
    }
}

/// A latched fault and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Latched {
    /// The fault.
    pub fault: Fault,
    /// The board's period count when it latched.
    pub at: u32,
}

/// Where the settings in force come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Source {
    /// The firmware's defaults (nothing saved).
    Defaults,
    /// The record in flash.
    Flash,
    /// Set by the host since, not saved.
    Host,
}

/// What the link has seen go wrong (saturating counts since boot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LinkCounters {
    /// Frames received whose CRC held.
    pub frames: u32,
    /// Frames dropped for a CRC mismatch.
    pub crc_errors: u32,
    /// Frames dropped as malformed (bad COBS, truncated).
    pub malformed: u32,
    /// Frames dropped as longer than the limit.
    pub oversized: u32,
    /// Frames whose CRC held but whose request could not be decoded.
    pub undecodable: u32,
    /// Messages the board could not send for want of room (dropped whole).
    pub unsent: u32,
}

/// The board's state: the answer to [`Command::Status`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// What it is doing.
    pub state: State,
    /// A latched fault, if any.
    pub fault: Option<Latched>,
    /// The link's counters.
    pub link: LinkCounters,
    /// Samples dropped since boot (the buffer to the link was full).
    pub samples_dropped: u32,
    /// Where the settings in force come from.
    pub settings: Source,
    /// Periods since boot.
    pub ticks: u32,
    /// The torque last written to the amplifier, N·m: 0 after a stop (a watchdog's, a
    /// fault's, the end of a move), NaN when a stop failed.
    pub torque: f32,
}

/// A job ended: [`Event::Finished`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Finished {
    /// The run.
    pub run: u32,
    /// Periods that wrote a command.
    pub ticks: u32,
    /// The reading of the period that ended it.
    pub last: Reading,
    /// How it ended.
    pub end: Ending,
    /// A move's summary.
    pub summary: Option<Summary>,
    /// The trajectory's hash (`twinworm_control::hash::TrajectoryHash`).
    pub hash: u64,
    /// Samples the board captured, and those it dropped (its buffer was full).
    pub samples: u32,
    /// Samples dropped.
    pub dropped: u32,
}

/// How a job ended on the board.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Ending {
    /// As the job itself ended.
    Job(End),
    /// The host stopped it.
    Stopped,
    /// The link watchdog stopped it (a [`Fault::LinkLost`] is latched).
    LinkLost,
}

/// A move's summary on the board (`twinworm_control::run::MoveResult` in the board's float).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Target, counts.
    pub target: i64,
    /// Final reading, counts.
    pub final_counts: i64,
    /// First period from which `|e| ≤ 1` held to the end.
    pub settling_tick: Option<u32>,
    /// Largest travel past the target, counts.
    pub overshoot: i64,
    /// Whether the limit-cycle rule fired.
    pub limit_cycle: bool,
    /// Final `Kp`, N·m/rad.
    pub final_kp: f64,
    /// The first latched fault and its period.
    pub fault: Option<(u32, FaultCause)>,
    /// Periods run.
    pub ticks: u32,
}
