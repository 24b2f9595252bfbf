//! Identification runs in MCAP logs: written as they happen, read back for [`super::analyze`].
//!
//! | topic | one message per |
//! |---|---|
//! | `/twinworm/identify/config` | run: the identification [`Config`], crate version, plant (if simulated) |
//! | `/twinworm/identify/tick` | period: `{index, segment, time, counts, position, torque}` |
//! | `/twinworm/identify/segment` | segment: `{index, kind, start, len, ...}` ([`Segment`]) |
//! | `/twinworm/identify/model` | run: the identified model (informational) |
//!
//! Log time is simulated time: period `k` at `k·T`.

use super::{Config, IdentifyError, Segment, Trace, TraceLog};
use crate::{log::params_json, model::Model};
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
    model: ChannelId,
    period_ns: f64,
    rad_per_count: f64,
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
        let tick = log.channel(
            TICK_TOPIC,
            "twinworm.IdentifyTick",
            &schema(
                "twinworm.IdentifyTick",
                json!({
                    "index": int("period index"),
                    "segment": int("segment index"),
                    "time": num("simulated time of the reading, s"),
                    "counts": int("encoder reading, counts"),
                    "position": num("encoder reading, rad"),
                    "torque": num("torque commanded, N.m"),
                }),
                &["index", "segment", "time", "counts", "position", "torque"],
            ),
        )?;
        let segment = log.channel(
            SEGMENT_TOPIC,
            "twinworm.IdentifySegment",
            &schema(
                "twinworm.IdentifySegment",
                json!({
                    "index": int("segment index"),
                    "kind": { "type": "string", "enum": ["other", "pulse", "sweep", "breakaway"] },
                    "start": int("first period"),
                    "len": int("periods"),
                }),
                &["index", "kind", "start", "len"],
            ),
        )?;
        let model = log.channel(
            MODEL_TOPIC,
            "twinworm.IdentifiedModel",
            &schema("twinworm.IdentifiedModel", json!({}), &[]),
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
            model,
            period_ns: config.period * 1e9,
            rad_per_count: config.rad_per_count,
        })
    }

    fn time_ns(&self, index: u64) -> u64 {
        (index as f64 * self.period_ns).round() as u64
    }

    /// Writes the identified model at the end of the run (at `end` periods).
    pub fn write_model(&mut self, end: u64, model: &Model) -> Result<(), TelemetryError> {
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
        };
        self.log.write(self.tick, t, &message)
    }

    fn segment(&mut self, segment: &Segment) -> Result<(), TelemetryError> {
        let t = self.time_ns(segment.start.saturating_add(segment.len));
        self.log.write(self.segment, t, segment)
    }

    fn checkpoint(&mut self) -> Result<(), TelemetryError> {
        self.log.flush()
    }
}

/// Reads an identification run back from the bytes of an MCAP log: its configuration and
/// its record, ready for [`super::analyze`]. A truncated log yields the periods of its
/// complete chunks (the analysis then says which experiment is missing).
///
/// # Errors
/// Not an MCAP file, an identification channel missing (named), a message that does not
/// decode, or an inconsistent record.
pub fn read_trace(bytes: &[u8]) -> Result<(Config, Trace), IdentifyError> {
    read_trace_reporting(bytes).map(|(config, trace, _)| (config, trace))
}

/// [`read_trace`], and why the log stopped early if it did (a truncated or damaged log: the
/// offset and what was wrong), for the caller to warn about.
///
/// # Errors
/// As [`read_trace`].
pub fn read_trace_reporting(
    bytes: &[u8],
) -> Result<(Config, Trace, Option<String>), IdentifyError> {
    let mut config: Option<Config> = None;
    let mut trace = Trace::default();
    let mut segments: Vec<Segment> = Vec::new();
    let mut expected = 0u64;
    let scanned = scan(bytes, |m| {
        match m.topic {
            CONFIG_TOPIC => config = Some(decode::<ConfigMessage>(&m)?.config),
            TICK_TOPIC => {
                let t: TickMessage = decode(&m)?;
                if t.index != expected {
                    return Err(ReadError::Decode {
                        topic: m.topic.to_string(),
                        sequence: m.sequence,
                        error: format!("period {} where {expected} was expected", t.index),
                    });
                }
                expected += 1;
                trace.counts.push(t.counts);
                trace.torque.push(t.torque);
            }
            SEGMENT_TOPIC => segments.push(decode(&m)?),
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
    // Periods after the last complete segment (a cut-short log) are dropped.
    let covered = segments.last().map_or(0, |s| s.start.saturating_add(s.len));
    let keep = usize::try_from(covered).unwrap_or(usize::MAX);
    if keep > trace.counts.len() {
        return Err(IdentifyError::Inconsistent(
            "segments cover periods that are not in the log",
        ));
    }
    trace.counts.truncate(keep);
    trace.torque.truncate(keep);
    trace.period = config.period;
    trace.rad_per_count = config.rad_per_count;
    trace.segments = segments;
    trace.check()?;
    Ok((config, trace, scanned.truncated))
}
