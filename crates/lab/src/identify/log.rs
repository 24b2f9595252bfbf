//! Identification runs in MCAP logs: written as they happen, read back for [`super::analyze`].
//!
//! | topic | one message per |
//! |---|---|
//! | `/twinworm/identify/config` | run: the identification [`Config`], crate version, plant (if simulated) |
//! | `/twinworm/identify/tick` | period: `{index, segment, time, counts, position, torque}`, and `motor_counts` on hardware with a motor encoder |
//! | `/twinworm/identify/segment` | segment: `{index, kind, start, len, ...}` ([`Segment`]) |
//! | `/twinworm/identify/drive/tick` | period of the drive identification's measured run ([`super::compliance`]), as above |
//! | `/twinworm/identify/drive/segment` | segment of that run |
//! | `/twinworm/identify/model` | run: the identified model (informational) |
//!
//! Log time is simulated time: period `k` at `k·T`; the drive run's periods follow the main
//! run's (their `index` starts at 0 again). A log with the drive topics replays the whole
//! identification, drive included ([`read_run`], [`super::analyze_run`]).

use super::{Config, IdentifyError, Segment, Trace, TraceLog};
use crate::{log::params_json, model::IdentifiedModel};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::io::{Seek, Write};
use twinworm_mcap::{
    ChannelId, Log, TelemetryError,
    read::{ReadError, decode, scan},
};

/// Topic of the identification configuration.
pub const CONFIG_TOPIC: &str = "/twinworm/identify/config";
/// Topic of the periods.
pub const TICK_TOPIC: &str = "/twinworm/identify/tick";
/// Topic of the segments.
pub const SEGMENT_TOPIC: &str = "/twinworm/identify/segment";
/// Topic of the identified model.
pub const MODEL_TOPIC: &str = "/twinworm/identify/model";
/// Topic of the drive identification's periods.
pub const DRIVE_TICK_TOPIC: &str = "/twinworm/identify/drive/tick";
/// Topic of the drive identification's segments.
pub const DRIVE_SEGMENT_TOPIC: &str = "/twinworm/identify/drive/segment";

/// One period, as logged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMessage {
    /// Period index from the start of the run.
    pub index: u64,
    /// Segment index.
    pub segment: u32,
    /// Simulated time of the reading, s.
    pub time: f64,
    /// Encoder reading, counts.
    pub counts: i64,
    /// Encoder reading, rad.
    pub position: f64,
    /// Torque commanded, N·m.
    pub torque: f64,
    /// The motor encoder's reading, in its counts (hardware with a motor encoder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_counts: Option<i64>,
}

/// The configuration message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ConfigMessage {
    crate_version: String,
    config: Config,
    #[serde(default)]
    plant: Option<Value>,
}

fn schema(title: &str, properties: Value, required: &[&str]) -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

/// Streams an identification run into an MCAP log (implements [`TraceLog`]).
pub struct McapTraceLog<W: Write + Seek> {
    log: Log<W>,
    tick: ChannelId,
    segment: ChannelId,
    drive_tick: ChannelId,
    drive_segment: ChannelId,
    model: ChannelId,
    period_ns: f64,
    rad_per_count: f64,
    /// Periods logged before the drive run began (`None`: the main run is being logged).
    drive_origin: Option<u64>,
    /// Periods logged so far in the current record.
    periods: u64,
}

impl<W: Write + Seek> core::fmt::Debug for McapTraceLog<W> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("McapTraceLog").finish_non_exhaustive()
    }
}

impl<W: Write + Seek> McapTraceLog<W> {
    /// Adds the identification channels to `log` and writes `config` (and the simulated
    /// `plant`, if any) on it.
    pub fn new(
        mut log: Log<W>,
        config: &Config,
        plant: Option<&twinworm_plant::Params>,
    ) -> Result<Self, TelemetryError> {
        let num = |d: &str| json!({ "type": ["number", "null"], "description": d });
        let int = |d: &str| json!({ "type": "integer", "description": d });
        let cfg = log.channel(
            CONFIG_TOPIC,
            "twinworm.IdentifyConfig",
            &schema(
                "twinworm.IdentifyConfig",
                json!({
                    "crate_version": { "type": "string" },
                    "config": { "type": "object" },
                    "plant": { "type": ["object", "null"] },
                }),
                &["crate_version", "config"],
            ),
        )?;
        let tick_schema = schema(
            "twinworm.IdentifyTick",
            json!({
                "index": int("period index"),
                "segment": int("segment index"),
                "time": num("simulated time of the reading, s"),
                "counts": int("encoder reading, counts"),
                "position": num("encoder reading, rad"),
                "torque": num("torque commanded, N.m"),
                "motor_counts": {
                    "type": ["integer", "null"],
                    "description": "motor encoder reading, its counts (if the hardware has one)"
                },
            }),
            &["index", "segment", "time", "counts", "position", "torque"],
        );
        let segment_schema = schema(
            "twinworm.IdentifySegment",
            json!({
                "index": int("segment index"),
                "kind": { "type": "string", "enum": ["other", "pulse", "sweep", "breakaway"] },
                "start": int("first period"),
                "len": int("periods"),
            }),
            &["index", "kind", "start", "len"],
        );
        let tick = log.channel(TICK_TOPIC, "twinworm.IdentifyTick", &tick_schema)?;
        let segment = log.channel(SEGMENT_TOPIC, "twinworm.IdentifySegment", &segment_schema)?;
        let drive_tick = log.channel(DRIVE_TICK_TOPIC, "twinworm.IdentifyTick", &tick_schema)?;
        let drive_segment = log.channel(
            DRIVE_SEGMENT_TOPIC,
            "twinworm.IdentifySegment",
            &segment_schema,
        )?;
        let model = log.channel(
            MODEL_TOPIC,
            "twinworm.Model",
            &schema("twinworm.Model", json!({}), &[]),
        )?;
        let message = ConfigMessage {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            config: *config,
            plant: plant.map(params_json),
        };
        log.write(cfg, 0, &message)?;
        log.flush()?;
        Ok(Self {
            log,
            tick,
            segment,
            drive_tick,
            drive_segment,
            model,
            period_ns: config.period * 1e9,
            rad_per_count: config.rad_per_count,
            drive_origin: None,
            periods: 0,
        })
    }

    /// Log time of period `index` of the current record, ns.
    fn time_ns(&self, index: u64) -> u64 {
        let k = index.saturating_add(self.drive_origin.unwrap_or(0));
        (k as f64 * self.period_ns).round() as u64
    }

    /// Writes the identified model at the end of the run (at `end` periods).
    pub fn write_model(&mut self, end: u64, model: &IdentifiedModel) -> Result<(), TelemetryError> {
        let t = self.time_ns(end);
        self.log.write(self.model, t, model)?;
        self.log.flush()
    }

    /// Writes the summary and footer and returns the writer.
    pub fn finish(self) -> Result<W, TelemetryError> {
        self.log.finish()
    }
}

impl<W: Write + Seek> TraceLog for McapTraceLog<W> {
    fn tick(
        &mut self,
        index: u64,
        segment: u32,
        counts: i64,
        motor_counts: Option<i64>,
        torque: f64,
    ) -> Result<(), TelemetryError> {
        let t = self.time_ns(index);
        let message = TickMessage {
            index,
            segment,
            time: t as f64 * 1e-9,
            counts,
            position: counts as f64 * self.rad_per_count,
            torque,
            motor_counts,
        };
        self.periods = self.periods.max(index.saturating_add(1));
        let channel = if self.drive_origin.is_some() {
            self.drive_tick
        } else {
            self.tick
        };
        self.log.write(channel, t, &message)
    }

    fn segment(&mut self, segment: &Segment) -> Result<(), TelemetryError> {
        let t = self.time_ns(segment.start.saturating_add(segment.len));
        let channel = if self.drive_origin.is_some() {
            self.drive_segment
        } else {
            self.segment
        };
        self.log.write(channel, t, segment)
    }

    fn begin_drive(&mut self) -> Result<(), TelemetryError> {
        self.drive_origin = Some(self.drive_origin.unwrap_or(0).saturating_add(self.periods));
        self.periods = 0;
        self.log.flush()
    }

    fn checkpoint(&mut self) -> Result<(), TelemetryError> {
        self.log.flush()
    }
}

/// An identification run read back from a log ([`read_run`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedRun {
    /// The run's configuration.
    pub config: Config,
    /// The record of the three experiments.
    pub trace: Trace,
    /// The record of the drive identification's measured run, when the log has one (a run on
    /// hardware with a motor encoder).
    pub drive: Option<Trace>,
    /// Why the log stopped early, if it did (a truncated or damaged log: the offset and what
    /// was wrong), for the caller to warn about.
    pub truncated: Option<String>,
}

/// Reads an identification run back from the bytes of an MCAP log: its configuration and
/// the record of its experiments, ready for [`super::analyze`].
///
/// # Errors
/// As [`read_run`].
pub fn read_trace(bytes: &[u8]) -> Result<(Config, Trace), IdentifyError> {
    read_run(bytes).map(|run| (run.config, run.trace))
}

/// The periods and segments of one record as they are read.
#[derive(Default)]
struct Record {
    trace: Trace,
    expected: u64,
}

impl Record {
    fn tick(&mut self, t: &TickMessage, topic: &str, sequence: u32) -> Result<(), ReadError> {
        if t.index != self.expected {
            return Err(ReadError::Decode {
                topic: topic.to_string(),
                sequence,
                error: format!("period {} where {} was expected", t.index, self.expected),
            });
        }
        self.expected += 1;
        self.trace.counts.push(t.counts);
        self.trace.motor_counts.extend(t.motor_counts);
        self.trace.torque.push(t.torque);
        Ok(())
    }

    /// The record with the periods after its last complete segment (a cut-short log)
    /// dropped, checked.
    fn finish(mut self, config: &Config) -> Result<Trace, IdentifyError> {
        let t = &mut self.trace;
        let covered = t
            .segments
            .last()
            .map_or(0, |s| s.start.saturating_add(s.len));
        let keep = usize::try_from(covered).unwrap_or(usize::MAX);
        if keep > t.counts.len() {
            return Err(IdentifyError::Inconsistent(
                "segments cover periods that are not in the log",
            ));
        }
        t.counts.truncate(keep);
        t.torque.truncate(keep);
        t.motor_counts.truncate(keep);
        t.period = config.period;
        t.rad_per_count = config.rad_per_count;
        t.motor_rad_per_count = config.motor_rad_per_count;
        t.check()?;
        Ok(self.trace)
    }
}

/// Reads an identification run back from the bytes of an MCAP log: its configuration, the
/// record of its experiments and, when logged, of the drive identification. A truncated log
/// yields the periods of its complete chunks (the analysis then says which experiment is
/// missing).
///
/// # Errors
/// Not an MCAP file, an identification channel missing (named), a message that does not
/// decode, or an inconsistent record.
pub fn read_run(bytes: &[u8]) -> Result<LoggedRun, IdentifyError> {
    let mut config: Option<Config> = None;
    let mut main = Record::default();
    let mut drive = Record::default();
    let scanned = scan(bytes, |m| {
        match m.topic {
            CONFIG_TOPIC => config = Some(decode::<ConfigMessage>(&m)?.config),
            TICK_TOPIC => main.tick(&decode(&m)?, m.topic, m.sequence)?,
            SEGMENT_TOPIC => main.trace.segments.push(decode(&m)?),
            DRIVE_TICK_TOPIC => drive.tick(&decode(&m)?, m.topic, m.sequence)?,
            DRIVE_SEGMENT_TOPIC => drive.trace.segments.push(decode(&m)?),
            _ => {}
        }
        Ok(())
    })?;
    for topic in [CONFIG_TOPIC, TICK_TOPIC, SEGMENT_TOPIC] {
        scanned.require(topic)?;
    }
    let config = config.ok_or(IdentifyError::Inconsistent(
        "no identification configuration",
    ))?;
    let drive = if drive.trace.segments.is_empty() {
        None
    } else {
        Some(drive.finish(&config)?).filter(|t| !t.counts.is_empty())
    };
    Ok(LoggedRun {
        trace: main.finish(&config)?,
        drive,
        config,
        truncated: scanned.truncated,
    })
}
