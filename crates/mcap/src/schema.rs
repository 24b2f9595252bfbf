//! The messages of a twinworm MCAP log and their JSON schemas.
//!
//! Every message is one JSON object; its channel carries a JSON schema (draft 2020-12) so that
//! Foxglove can list and plot the fields. Units are SI at the worm wheel (rad, rad/s, N·m, s);
//! positions also appear in encoder counts where the hardware boundary counts them.
//!
//! Non-finite floats cannot be written in JSON: `serde_json` writes them as `null`, the schemas
//! allow `null` for every float, and the reader turns `null` back into NaN.

use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{Value, json};

/// Topic of the per-tick samples ([`SampleMessage`]).
pub const SAMPLE_TOPIC: &str = "/twinworm/sample";
/// Topic of the per-move summaries ([`MoveMessage`]).
pub const MOVE_TOPIC: &str = "/twinworm/move";
/// Topic of the run configuration (one JSON object: plant, controllers, protocol, seed,
/// crate version).
pub const CONFIG_TOPIC: &str = "/twinworm/config";

/// Topic of the [`LogMessage`]s (schema `foxglove.Log`): one per move summary and one per
/// latched fault, where Foxglove's Log panel finds them.
pub const LOG_TOPIC: &str = "/twinworm/log";

/// Schema name of [`SampleMessage`].
pub const SAMPLE_SCHEMA: &str = "twinworm.Sample";
/// Schema name of [`MoveMessage`].
pub const MOVE_SCHEMA: &str = "twinworm.Move";
/// Schema name of the configuration.
pub const CONFIG_SCHEMA: &str = "twinworm.Config";
/// Schema name of [`LogMessage`]: Foxglove's well-known log schema.
pub const LOG_SCHEMA: &str = "foxglove.Log";

pub use twinworm_control::Saturation;
pub use twinworm_plant::Worm;

/// The control worm after commanding `torque` (N·m), as the twin-worm power flow has it
/// ([`Worm::carrying`]: A if positive, B if negative, `previous` at zero or NaN); `None` until
/// a torque with a sign has been commanded.
pub fn control_worm(torque: f64, previous: Option<Worm>) -> Option<Worm> {
    match previous {
        Some(worm) => Some(Worm::carrying(torque, worm)),
        // Before the first torque with a sign there is no control worm yet.
        None if torque.abs() > 0.0 => Some(Worm::carrying(torque, Worm::A)),
        None => None,
    }
}

/// One control period (`/twinworm/sample`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleMessage {
    /// Index of the move within the log, from 0.
    #[serde(rename = "move")]
    pub move_index: u32,
    /// Period index within the move, from 0.
    pub tick: u32,
    /// Simulated time of the encoder read, s (the MCAP log time, in s).
    #[serde(deserialize_with = "nan_if_null")]
    pub time: f64,
    /// Target, counts.
    pub target: i64,
    /// Encoder reading, counts.
    pub counts: i64,
    /// Encoder reading, rad (`counts · rad_per_count`).
    #[serde(deserialize_with = "nan_if_null")]
    pub position: f64,
    /// `target − counts`, counts.
    pub error_counts: i64,
    /// Position error, rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub error: f64,
    /// Velocity estimate, rad/s.
    #[serde(deserialize_with = "nan_if_null")]
    pub velocity: f64,
    /// Torque command after saturation (0 under a fault), N·m.
    #[serde(deserialize_with = "nan_if_null")]
    pub torque: f64,
    /// Proportional term, N·m.
    #[serde(deserialize_with = "nan_if_null")]
    pub p: f64,
    /// Derivative term, N·m.
    #[serde(deserialize_with = "nan_if_null")]
    pub d: f64,
    /// Integral term, N·m.
    #[serde(deserialize_with = "nan_if_null")]
    pub i: f64,
    /// Proportional gain in force, N·m/rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub kp: f64,
    /// Derivative gain in force, N·m·s/rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub kd: f64,
    /// Change of `Kp` made by the fuzzy rules in this tick, N·m/rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub delta_kp: f64,
    /// `Kp/Kp0`: the gain over the one the move started from (`Kp0`, that of tick 0 before
    /// its fuzzy change, `kp − delta_kp` at tick 0); 1 for PD and PDF. `None` when not
    /// finite, and in logs written before the field existed.
    #[serde(default)]
    pub kp_ratio: Option<f64>,
    /// Nominal static friction of the control worm at `position`, N·m (its profile `T_s(θ)`
    /// with the preload drag, without the move's random variation): the friction level the
    /// controller works against. `None` when the log has no plant or no worm is in mesh yet.
    #[serde(default)]
    pub friction_level: Option<f64>,
    /// Which limit clipped the command.
    pub saturation: Saturation,
    /// Control worm implied by the commands of this move so far (`null` until the first
    /// nonzero command).
    pub worm: Option<Worm>,
    /// The latched fault, if any (its description).
    pub fault: Option<String>,
}

/// Summary of one move (`/twinworm/move`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoveMessage {
    /// Index of the move within the log, from 0.
    #[serde(rename = "move")]
    pub move_index: u32,
    /// Controller name (`pd`, `fuzzy1`, `fuzzy2`, `pdf`, or the caller's label).
    pub controller: String,
    /// Table 1 position class (`friction-increase`, ...), if the move belongs to one.
    pub class: Option<String>,
    /// Index of the target within its class.
    pub target_index: Option<u32>,
    /// Repeat number at that target.
    pub repeat: Option<u32>,
    /// Seed of the plant for this move.
    pub seed: Option<u64>,
    /// The simulator the move ran on when it is not the rigid wheel (`compliant`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
    /// Simulated time of the first tick, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub start_time: f64,
    /// Target, counts.
    pub target: i64,
    /// Encoder reading at the end of the window, counts.
    pub final_counts: i64,
    /// `target − final_counts`, counts.
    pub final_error: i64,
    /// First tick from which `|e| ≤ 1` count held to the end; `null` if never.
    pub settling_tick: Option<u32>,
    /// Settling time, s; `null` if the move never settled.
    pub settling_time: Option<f64>,
    /// Largest travel past the target, counts.
    pub overshoot: i64,
    /// Whether the limit cycle rule fired.
    pub limit_cycle: bool,
    /// Proportional gain at the end, N·m/rad.
    #[serde(deserialize_with = "nan_if_null")]
    pub final_kp: f64,
    /// The first latched fault, if any.
    pub fault: Option<String>,
    /// Tick of the first latched fault.
    pub fault_tick: Option<u32>,
    /// Ticks run.
    pub ticks: u32,
}

/// Foxglove's log severity (`foxglove.Log.level`, an integer on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// A move that settled without a limit cycle or fault.
    Info = 2,
    /// A move that ended in a limit cycle or never settled.
    Warning = 3,
    /// A latched fault.
    Error = 4,
}

/// Log time in Foxglove's form: whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timestamp {
    /// Seconds.
    pub sec: u32,
    /// Nanoseconds, `0..1_000_000_000`.
    pub nsec: u32,
}

impl Timestamp {
    /// `ns` nanoseconds as seconds and nanoseconds (seconds saturate at `u32::MAX`).
    pub fn from_nanos(ns: u64) -> Self {
        Self {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// One line of Foxglove's Log panel (`/twinworm/log`, schema `foxglove.Log`): a move
/// summary or a fault, in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogMessage {
    /// Log time of the event (the move's end, or the tick the fault latched).
    pub timestamp: Timestamp,
    /// Severity, [`LogLevel`] as its integer.
    pub level: u8,
    /// What happened.
    pub message: String,
    /// Where: `twinworm/<controller>`.
    pub name: String,
    /// Unused (Foxglove shows it beside the name); empty.
    pub file: String,
    /// The move's index within the log.
    pub line: u32,
}

/// `null` (how JSON writes a non-finite float) reads as NaN.
pub(crate) fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

fn number(description: &str) -> Value {
    json!({ "type": ["number", "null"], "description": description })
}

fn integer(description: &str) -> Value {
    json!({ "type": "integer", "description": description })
}

fn nullable(kind: &str, description: &str) -> Value {
    json!({ "type": [kind, "null"], "description": description })
}

/// JSON schema of [`SampleMessage`].
pub fn sample_schema() -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": SAMPLE_SCHEMA,
        "description": "One control period of the twin-worm index table (SI units at the wheel)",
        "type": "object",
        "properties": {
            "move": integer("index of the move within the log"),
            "tick": integer("period index within the move"),
            "time": number("simulated time of the encoder read, s"),
            "target": integer("target, counts"),
            "counts": integer("encoder reading, counts"),
            "position": number("encoder reading, rad"),
            "error_counts": integer("target - counts, counts"),
            "error": number("position error, rad"),
            "velocity": number("velocity estimate, rad/s"),
            "torque": number("torque command after saturation, N.m"),
            "p": number("proportional term, N.m"),
            "d": number("derivative term, N.m"),
            "i": number("integral term, N.m"),
            "kp": number("proportional gain, N.m/rad"),
            "kd": number("derivative gain, N.m.s/rad"),
            "delta_kp": number("fuzzy change of Kp in this tick, N.m/rad"),
            "kp_ratio": nullable("number", "Kp / Kp0, Kp0 the gain the move started from"),
            "friction_level": nullable("number", "nominal static friction of the control worm \
                                                  at the position, N.m"),
            "saturation": { "type": "string", "enum": ["none", "upper", "lower"] },
            "worm": { "type": ["string", "null"], "enum": ["A", "B", null],
                      "description": "control worm implied by the commands" },
            "fault": nullable("string", "latched fault"),
        },
        "required": ["move", "tick", "time", "target", "counts", "position", "error_counts",
                     "error", "velocity", "torque", "p", "d", "i", "kp", "kd", "delta_kp",
                     "kp_ratio", "friction_level", "saturation", "worm", "fault"],
    })
}

/// JSON schema of [`MoveMessage`].
pub fn move_schema() -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": MOVE_SCHEMA,
        "description": "Summary of one move of the twin-worm index table",
        "type": "object",
        "properties": {
            "move": integer("index of the move within the log"),
            "controller": { "type": "string" },
            "class": nullable("string", "Table 1 position class"),
            "target_index": nullable("integer", "index of the target within its class"),
            "repeat": nullable("integer", "repeat number"),
            "seed": nullable("integer", "plant seed of the move"),
            "plant": nullable("string", "simulator of the move when not the rigid wheel"),
            "start_time": number("simulated time of the first tick, s"),
            "target": integer("target, counts"),
            "final_counts": integer("encoder reading at the end of the window, counts"),
            "final_error": integer("target - final counts, counts"),
            "settling_tick": nullable("integer", "first tick of |e| <= 1 count to the end"),
            "settling_time": nullable("number", "settling time, s"),
            "overshoot": integer("largest travel past the target, counts"),
            "limit_cycle": { "type": "boolean" },
            "final_kp": number("proportional gain at the end, N.m/rad"),
            "fault": nullable("string", "first latched fault"),
            "fault_tick": nullable("integer", "tick of the first fault"),
            "ticks": integer("ticks run"),
        },
        "required": ["move", "controller", "start_time", "target", "final_counts",
                     "final_error", "overshoot", "limit_cycle", "final_kp", "ticks"],
    })
}

/// JSON schema of [`LogMessage`]: Foxglove's `foxglove.Log` for JSON messages.
pub fn log_schema() -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": LOG_SCHEMA,
        "description": "A log message",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object",
                "title": "time",
                "description": "Timestamp of the log message",
                "properties": {
                    "sec": { "type": "integer", "minimum": 0 },
                    "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 },
                },
            },
            "level": {
                "title": "foxglove.LogLevel",
                "description": "Log level",
                "oneOf": [
                    { "title": "UNKNOWN", "const": 0 },
                    { "title": "DEBUG", "const": 1 },
                    { "title": "INFO", "const": 2 },
                    { "title": "WARNING", "const": 3 },
                    { "title": "ERROR", "const": 4 },
                    { "title": "FATAL", "const": 5 },
                ],
            },
            "message": { "type": "string", "description": "Log message" },
            "name": { "type": "string", "description": "Process or node name" },
            "file": { "type": "string", "description": "Filename" },
            "line": { "type": "integer", "minimum": 0, "description": "Line number in the file" },
        },
    })
}

/// JSON schema of the configuration message.
pub fn config_schema() -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": CONFIG_SCHEMA,
        "description": "Configuration of a twinworm run: plant and controller parameters, \
                        protocol, seed, crate version",
        "type": "object",
        "properties": {
            "crate_version": { "type": "string" },
            "kind": { "type": "string", "description": "what produced the log" },
            "seed": nullable("integer", "seed of the run"),
            "period": number("control period, s"),
            "rad_per_count": number("encoder resolution, rad/count"),
            "plant": { "type": ["object", "null"] },
            "design": { "type": ["object", "null"] },
            "controllers": { "type": ["object", "null"] },
            "protocol": { "type": ["object", "null"] },
        },
        "required": ["crate_version", "kind", "period", "rad_per_count"],
    })
}
