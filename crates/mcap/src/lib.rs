//! # twinworm-mcap
//!
//! MCAP telemetry: a [`Sink`] that writes every tick, every move summary and the run's
//! configuration to an MCAP file, and a reader for it. It knows the control loop's samples,
//! not experiments: what a run's configuration holds is the caller's [`RunRecord`] (the
//! laboratory's `RunConfig`).
//!
//! # Format
//!
//! An [MCAP](https://mcap.dev) file. The samples, one per control tick and nearly all of a
//! log, are protobuf (`message_encoding = "protobuf"`, [`proto`]) whose schema is the
//! serialized `FileDescriptorSet` of `twinworm.Sample` (`encoding = "protobuf"`), as Foxglove
//! documents it; Python reads them with `mcap-protobuf-support`. Every other channel is JSON
//! (`message_encoding = "json"`) with a JSON schema (`encoding = "jsonschema"`), read with
//! nothing but `json.loads`. Foxglove lists and plots every field of both.
//! [`SampleEncoding::Json`] writes the samples as JSON too, as every log was written before;
//! the reader reads both. Channels:
//!
//! | topic | schema | one message per |
//! |---|---|---|
//! | `/twinworm/config` | `twinworm.Config` | log ([`RunRecord::to_json`]: plant, controllers, protocol, seed, version) |
//! | `/twinworm/sample` | `twinworm.Sample` | control tick ([`SampleMessage`]) |
//! | `/twinworm/move` | `twinworm.Move` | move ([`MoveMessage`]) |
//! | `/twinworm/log` | `foxglove.Log` | move summary and latched fault, in words ([`LogMessage`]) |
//!
//! (Identification adds its own channels, see the laboratory's `identify::log`.)
//!
//! **Log time is simulated time**, in ns: the moves of a log are laid end to end on one clock
//! that starts at 0, and tick `k` of a move is logged `k·T` after the move's start (the
//! plant's own clock of that move, whose every move starts from a fresh plant at t = 0).
//! Publish time equals log time; sequence numbers count the messages of the log from 0.
//!
//! **Durability.** Messages go into zstd-compressed chunks (1 MiB uncompressed by default).
//! The configuration is flushed in a chunk of its own and every move summary ends a chunk
//! ([`McapSink::end_move`]), so a process killed mid-run leaves a file whose complete chunks —
//! at least every finished move — still read (see [`read::Recording::truncated`]). A log
//! made by [`McapSink::create`] or [`Log::create`] is that file only until it is finished:
//! it is written beside its destination and renamed over it by [`Output::persist`]
//! ([`output`]), so an existing log is replaced by a complete one or not at all, and a killed
//! run's partial log is the `NAME.XXXXXX.part` beside `NAME`.
//!
//! **Errors.** Every write returns a [`TelemetryError`]; the loop keeps controlling and hands
//! it back ([`twinworm_control::run::SinkFailure`]). Nothing is ever dropped silently.
//!
//! ```
//! use twinworm_control::{pd, run::Runner, sim::Sim};
//! use twinworm_mcap::{McapSink, MoveLabel, RunRecord, read};
//! use twinworm_plant::{Params, Plant};
//!
//! /// The configuration of this run: 1 ms period, 200,000 counts per revolution.
//! struct Doc;
//! impl RunRecord for Doc {
//!     fn period(&self) -> f64 { 1e-3 }
//!     fn rad_per_count(&self) -> f64 { std::f64::consts::TAU / 200_000.0 }
//!     fn to_json(&self) -> serde_json::Value { serde_json::json!({ "kind": "doc" }) }
//! }
//! let params = Params::default();
//! let mut sink = McapSink::new(std::io::Cursor::new(Vec::new()), &Doc)?;
//! let mut sim = Sim::new(Plant::new(params, 1)?);
//! let mut controller = pd::Config::default().build()?;
//! sink.begin_move(&MoveLabel::new("pd"));
//! let result = Runner::default().run_move(&mut sim, &mut controller, 100, 50, &mut sink)?;
//! sink.end_move(&result)?;
//! let bytes = sink.finish()?.into_inner();
//! let log = read::Recording::from_bytes(&bytes)?;
//! assert_eq!(log.samples.len(), 50);
//! assert_eq!(log.moves[0].final_error, result.final_error);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod linear;
pub mod output;
pub mod proto;
pub mod read;
pub mod schema;

pub use schema::{
    CONFIG_TOPIC, LOG_TOPIC, LogLevel, LogMessage, MOVE_TOPIC, MoveMessage, SAMPLE_TOPIC,
    SampleMessage, Saturation, Timestamp, Worm, control_worm,
};

pub use output::Output;
use serde::Serialize;

use std::{
    collections::BTreeMap,
    io::{Seek, Write},
    path::Path,
    sync::Arc,
};
use twinworm_control::{
    run::MoveResult,
    telemetry::{Sample, Sink},
};

/// What a log needs to know of its run: the clock and encoder scale that turn ticks into log
/// times and counts into radians, and the configuration message it opens with.
pub trait RunRecord {
    /// Control period, s.
    fn period(&self) -> f64;
    /// Encoder resolution, rad per count.
    fn rad_per_count(&self) -> f64;
    /// The configuration message (`/twinworm/config`). [`McapSink`] sets its
    /// `rad_per_count` to [`RunRecord::rad_per_count`]: the reader restores the samples'
    /// positions from it.
    fn to_json(&self) -> serde_json::Value;
    /// The plant's friction profiles, for the samples' `friction_level` (N·m, the control
    /// worm's `T_s(θ)` plus the preload drag at the read position); `None` (the default)
    /// writes it as `null`.
    fn friction(&self) -> Option<twinworm_plant::FrictionParams> {
        None
    }
}

/// A failed write of an MCAP log.
///
/// Cheap to clone (the causes are shared), so a sink can keep its first failure and report
/// it again, cause and all, on every later call.
#[derive(Debug, Clone)]
pub enum TelemetryError {
    /// The file could not be created or written.
    Io(Arc<std::io::Error>),
    /// The MCAP writer failed (it wraps I/O errors of chunk writes, too).
    Mcap(Arc<::mcap::McapError>),
    /// A message could not be encoded as JSON.
    Json(Arc<serde_json::Error>),
    /// An earlier write of this log failed (that error); nothing after it was written.
    Earlier(Box<TelemetryError>),
}

impl core::fmt::Display for TelemetryError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cannot write the MCAP log: {e}"),
            Self::Mcap(e) => match &**e {
                ::mcap::McapError::Io(io) => write!(f, "cannot write the MCAP log: {io}"),
                e => {
                    // A record the writer could not write wraps the I/O error that stopped it
                    // (binrw's): name every cause, down to that one.
                    write!(f, "cannot write the MCAP log: {e}")?;
                    let mut cause = std::error::Error::source(e);
                    while let Some(c) = cause {
                        write!(f, ": {c}")?;
                        cause = c.source();
                    }
                    Ok(())
                }
            },
            Self::Json(e) => write!(f, "cannot encode a log message as JSON: {e}"),
            Self::Earlier(e) => write!(f, "{e} (the log is cut short there)"),
        }
    }
}

impl std::error::Error for TelemetryError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(&**e),
            Self::Mcap(e) => Some(&**e),
            Self::Json(e) => Some(&**e),
            Self::Earlier(e) => Some(&**e),
        }
    }
}

impl From<std::io::Error> for TelemetryError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(Arc::new(e))
    }
}

impl From<::mcap::McapError> for TelemetryError {
    fn from(e: ::mcap::McapError) -> Self {
        Self::Mcap(Arc::new(e))
    }
}

impl From<serde_json::Error> for TelemetryError {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(Arc::new(e))
    }
}

/// Chunking, compression and sample encoding of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Uncompressed size at which a chunk is closed, bytes. Default 1 MiB.
    pub chunk_size: u64,
    /// Compress chunks with zstd (default) or store them uncompressed.
    pub compression: Compression,
    /// How [`McapSink`] writes `/twinworm/sample`: protobuf (default) or JSON.
    pub samples: SampleEncoding,
}

/// The encoding of the samples (`/twinworm/sample`); every other channel is JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SampleEncoding {
    /// Protobuf `twinworm.Sample` ([`proto`]), its `FileDescriptorSet` in the schema: about
    /// a third of the JSON's size on disk and much cheaper to write.
    #[default]
    Protobuf,
    /// One JSON object per sample ([`SampleMessage`]) with a JSON schema, as logs were written
    /// before the protobuf samples.
    Json,
}

/// Chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// zstd, default level, single-threaded (Foxglove and Python's `mcap` read it).
    #[default]
    Zstd,
    /// Uncompressed chunks.
    None,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            chunk_size: 1 << 20,
            compression: Compression::Zstd,
            samples: SampleEncoding::Protobuf,
        }
    }
}

/// A channel of a [`Log`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(u16);

/// A general JSON-over-MCAP writer: channels with JSON schemas, messages at given log times.
///
/// [`McapSink`] builds the twinworm channels on it; identification adds its own.
pub struct Log<W: Write + Seek> {
    writer: ::mcap::Writer<W>,
    buf: Vec<u8>,
    sequence: u32,
}

impl<W: Write + Seek> core::fmt::Debug for Log<W> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Log")
            .field("sequence", &self.sequence)
            .finish_non_exhaustive()
    }
}

impl Log<Output> {
    /// A log to be written to `path`: into a partial file beside it, which the
    /// [`Output::persist`] of what [`Log::finish`] returns renames over `path`
    /// ([`output`]), so an existing file is replaced only by a complete log.
    pub fn create(path: &Path, options: &Options) -> Result<Self, TelemetryError> {
        Self::with_options(Output::create(path)?, options)
    }
}

impl<W: Write + Seek> Log<W> {
    /// A log with the default [`Options`] writing into `w`.
    pub fn new(w: W) -> Result<Self, TelemetryError> {
        Self::with_options(w, &Options::default())
    }

    /// A log with `options` writing into `w` (the MCAP header is written at once).
    pub fn with_options(w: W, options: &Options) -> Result<Self, TelemetryError> {
        let compression = match options.compression {
            Compression::Zstd => Some(::mcap::Compression::Zstd),
            Compression::None => None,
        };
        let writer = ::mcap::WriteOptions::new()
            .profile("")
            .library(concat!("twinworm-control/", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            // In-line compression: deterministic cost, no worker threads per file.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size.max(1)))
            .create(w)?;
        Ok(Self {
            writer,
            buf: Vec::with_capacity(1024),
            sequence: 0,
        })
    }

    /// Adds a channel `topic` of JSON messages with the JSON schema `schema` named
    /// `schema_name`.
    pub fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &serde_json::Value,
    ) -> Result<ChannelId, TelemetryError> {
        let schema_bytes = serde_json::to_vec(schema)?;
        self.channel_encoded(topic, schema_name, "jsonschema", &schema_bytes, "json")
    }

    /// Adds a channel `topic` of protobuf messages of type `schema_name` (the message's full
    /// name), its schema the serialized `FileDescriptorSet` `descriptor_set` that declares it.
    pub fn protobuf_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        descriptor_set: &[u8],
    ) -> Result<ChannelId, TelemetryError> {
        self.channel_encoded(topic, schema_name, "protobuf", descriptor_set, "protobuf")
    }

    fn channel_encoded(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        message_encoding: &str,
    ) -> Result<ChannelId, TelemetryError> {
        let schema_id = self
            .writer
            .add_schema(schema_name, schema_encoding, schema)?;
        let id = self
            .writer
            .add_channel(schema_id, topic, message_encoding, &BTreeMap::new())?;
        Ok(ChannelId(id))
    }

    /// Writes `message` as JSON on `channel` at `log_time_ns` (ns of simulated time).
    pub fn write<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        log_time_ns: u64,
        message: &T,
    ) -> Result<(), TelemetryError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)?;
        self.write_buf(channel, log_time_ns)
    }

    /// Writes `message` as protobuf on `channel` (a [`Log::protobuf_channel`]) at
    /// `log_time_ns`.
    pub fn write_protobuf<M: prost::Message>(
        &mut self,
        channel: ChannelId,
        log_time_ns: u64,
        message: &M,
    ) -> Result<(), TelemetryError> {
        self.buf.clear();
        // Encoding into a Vec cannot run out of room; the error is kept rather than unwrapped.
        message
            .encode(&mut self.buf)
            .map_err(std::io::Error::other)?;
        self.write_buf(channel, log_time_ns)
    }

    /// Writes the encoded message in `self.buf`.
    fn write_buf(&mut self, channel: ChannelId, log_time_ns: u64) -> Result<(), TelemetryError> {
        let header = ::mcap::records::MessageHeader {
            channel_id: channel.0,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.writer.write_to_known_channel(&header, &self.buf)?;
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    /// Closes the current chunk and flushes it to the underlying writer: everything written so
    /// far survives the process being killed.
    pub fn flush(&mut self) -> Result<(), TelemetryError> {
        self.writer.flush()?;
        Ok(())
    }

    /// Writes the summary, footer and end magic and returns the underlying writer, flushed.
    pub fn finish(self) -> Result<W, TelemetryError> {
        let mut writer = self.writer;
        writer.finish()?;
        let mut w = writer.into_inner();
        w.flush()?;
        Ok(w)
    }
}

/// What a move is, for its summary on `/twinworm/move`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MoveLabel {
    /// Controller name.
    pub controller: String,
    /// Table 1 position class, if any.
    pub class: Option<String>,
    /// Index of the target within its class.
    pub target_index: Option<u32>,
    /// Repeat number.
    pub repeat: Option<u32>,
    /// Plant seed of the move.
    pub seed: Option<u64>,
    /// The simulator of the move when it is not the rigid wheel (`compliant`).
    pub plant: Option<String>,
}

impl MoveLabel {
    /// A move of `controller` with nothing else known.
    pub fn new(controller: &str) -> Self {
        Self {
            controller: controller.to_string(),
            ..Self::default()
        }
    }
}

/// The runner's [`Sink`] writing an MCAP log: samples, move summaries and the configuration.
///
/// Call [`McapSink::begin_move`] before and [`McapSink::end_move`] after each
/// [`twinworm_control::run::Runner::run_move`]; samples recorded without them still get a monotonic log
/// time (a tick index that does not grow starts a new move) but no summary.
pub struct McapSink<W: Write + Seek> {
    log: Log<W>,
    sample: ChannelId,
    /// How `sample` is encoded.
    encoding: SampleEncoding,
    summary: ChannelId,
    /// `/twinworm/log` (`foxglove.Log`).
    text: ChannelId,
    period_ns: u64,
    rad_per_count: f64,
    /// Log time of tick 0 of the current move, ns.
    origin_ns: u64,
    last_tick: Option<u32>,
    move_index: u32,
    label: MoveLabel,
    worm: Option<Worm>,
    ended: bool,
    /// `Kp0` of the current move (tick 0's `kp − delta_kp`), N·m/rad.
    kp0: f64,
    /// Whether the current move's latched fault has been written to `/twinworm/log`.
    fault_logged: bool,
    friction: Option<twinworm_plant::FrictionParams>,
    /// The first failed write: the runner may drop a sink error (the move goes on), so the
    /// sink keeps it for `end_move` and `finish`.
    failed: Option<TelemetryError>,
}

impl<W: Write + Seek> core::fmt::Debug for McapSink<W> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("McapSink")
            .field("move_index", &self.move_index)
            .field("origin_ns", &self.origin_ns)
            .finish_non_exhaustive()
    }
}

impl McapSink<Output> {
    /// A log to be written to `path` (as [`Log::create`]: into a partial file that the
    /// [`Output::persist`] of what [`McapSink::finish`] returns renames over `path`), with
    /// `config` written at once.
    pub fn create(path: &Path, config: &dyn RunRecord) -> Result<Self, TelemetryError> {
        Self::create_with_options(path, config, &Options::default())
    }

    /// [`McapSink::create`] with `options`.
    pub fn create_with_options(
        path: &Path,
        config: &dyn RunRecord,
        options: &Options,
    ) -> Result<Self, TelemetryError> {
        Self::with_options(Output::create(path)?, config, options)
    }
}

/// Seconds to integer nanoseconds (non-finite or negative: 0).
fn nanos(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * 1e9).round() as u64
    } else {
        0
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// A sink writing into `w` with the default [`Options`]; writes `config` at once.
    pub fn new(w: W, config: &dyn RunRecord) -> Result<Self, TelemetryError> {
        Self::with_options(w, config, &Options::default())
    }

    /// A sink writing into `w` with `options`; writes `config` in a chunk of its own, and
    /// the samples in `options.samples`' encoding.
    ///
    /// The period and encoder resolution of `config` turn ticks into log times and counts
    /// into radians.
    pub fn with_options(
        w: W,
        config: &dyn RunRecord,
        options: &Options,
    ) -> Result<Self, TelemetryError> {
        let mut log = Log::with_options(w, options)?;
        let cfg = log.channel(
            CONFIG_TOPIC,
            schema::CONFIG_SCHEMA,
            &schema::config_schema(),
        )?;
        let sample = match options.samples {
            SampleEncoding::Protobuf => log.protobuf_channel(
                SAMPLE_TOPIC,
                schema::SAMPLE_SCHEMA,
                &proto::file_descriptor_set(),
            )?,
            SampleEncoding::Json => log.channel(
                SAMPLE_TOPIC,
                schema::SAMPLE_SCHEMA,
                &schema::sample_schema(),
            )?,
        };
        let summary = log.channel(MOVE_TOPIC, schema::MOVE_SCHEMA, &schema::move_schema())?;
        let text = log.channel(LOG_TOPIC, schema::LOG_SCHEMA, &schema::log_schema())?;
        let mut record = config.to_json();
        if let Some(object) = record.as_object_mut() {
            // The scale the samples' positions are restored with (protobuf samples carry
            // counts only) is the one this sink uses, whatever `to_json` said.
            object.insert("rad_per_count".into(), config.rad_per_count().into());
        }
        log.write(cfg, 0, &record)?;
        log.flush()?;
        Ok(Self {
            log,
            sample,
            encoding: options.samples,
            summary,
            text,
            period_ns: nanos(config.period()).max(1),
            rad_per_count: config.rad_per_count(),
            origin_ns: 0,
            last_tick: None,
            move_index: 0,
            label: MoveLabel::default(),
            worm: None,
            ended: true,
            kp0: f64::NAN,
            fault_logged: false,
            friction: config.friction(),
            failed: None,
        })
    }

    /// The underlying log, to add channels of one's own.
    pub fn log_mut(&mut self) -> &mut Log<W> {
        &mut self.log
    }

    /// Log time of the next move's first tick, ns of simulated time.
    pub fn clock_ns(&self) -> u64 {
        self.next_origin()
    }

    fn next_origin(&self) -> u64 {
        match self.last_tick {
            Some(t) => self
                .origin_ns
                .saturating_add((u64::from(t) + 1).saturating_mul(self.period_ns)),
            None => self.origin_ns,
        }
    }

    /// Starts a move labelled `label`: its ticks follow the previous move's on the log clock.
    pub fn begin_move(&mut self, label: &MoveLabel) {
        if !self.ended {
            // The previous move had no summary: count it anyway so indices stay unique.
            self.move_index = self.move_index.saturating_add(1);
        }
        self.origin_ns = self.next_origin();
        self.last_tick = None;
        self.label = label.clone();
        self.worm = None;
        self.ended = false;
        self.kp0 = f64::NAN;
        self.fault_logged = false;
    }

    /// Writes the summary of the move that just ran and flushes its chunk to the file.
    ///
    /// # Errors
    /// The first write error of the move (or of this call).
    pub fn end_move(&mut self, result: &MoveResult<f64>) -> Result<(), TelemetryError> {
        self.check()?;
        let period = self.period_ns as f64 * 1e-9;
        let end_ns = self
            .origin_ns
            .saturating_add(u64::from(result.ticks).saturating_mul(self.period_ns));
        let message = MoveMessage {
            move_index: self.move_index,
            controller: self.label.controller.clone(),
            class: self.label.class.clone(),
            target_index: self.label.target_index,
            repeat: self.label.repeat,
            seed: self.label.seed,
            plant: self.label.plant.clone(),
            start_time: self.origin_ns as f64 * 1e-9,
            target: result.target,
            final_counts: result.final_counts,
            final_error: result.final_error,
            settling_tick: result.settling_tick,
            settling_time: result.settling_tick.map(|t| f64::from(t) * period),
            overshoot: result.overshoot,
            limit_cycle: result.limit_cycle,
            final_kp: result.final_kp,
            fault: result.fault.map(|(_, cause)| cause.to_string()),
            fault_tick: result.fault.map(|(tick, _)| tick),
            ticks: result.ticks,
        };
        let line = self.log_message(end_ns, move_summary_level(&message), move_summary(&message));
        let written = self
            .log
            .write(self.summary, end_ns, &message)
            .and_then(|()| self.log.write(self.text, end_ns, &line))
            .and_then(|()| self.log.flush());
        self.remember(written)?;
        // The next move starts where this window ended.
        self.last_tick = result.ticks.checked_sub(1).or(self.last_tick);
        self.move_index = self.move_index.saturating_add(1);
        self.ended = true;
        Ok(())
    }

    /// Writes the summary and footer and returns the writer, flushed.
    ///
    /// # Errors
    /// The first write error of the log, or of this call.
    pub fn finish(self) -> Result<W, TelemetryError> {
        self.check()?;
        self.log.finish()
    }

    /// A `foxglove.Log` line of the current move at log time `ns`.
    fn log_message(&self, ns: u64, level: LogLevel, message: String) -> LogMessage {
        LogMessage {
            timestamp: Timestamp::from_nanos(ns),
            level: level as u8,
            message,
            name: format!("twinworm/{}", self.label.controller),
            file: String::new(),
            line: self.move_index,
        }
    }

    /// The first write error so far, if any.
    pub fn error(&self) -> Option<&TelemetryError> {
        self.failed.as_ref()
    }

    fn check(&self) -> Result<(), TelemetryError> {
        match &self.failed {
            Some(e) => Err(TelemetryError::Earlier(Box::new(e.clone()))),
            None => Ok(()),
        }
    }

    fn remember(&mut self, r: Result<(), TelemetryError>) -> Result<(), TelemetryError> {
        if let Err(e) = &r {
            self.failed.get_or_insert_with(|| e.clone());
        }
        r
    }
}

impl<W: Write + Seek> Sink<f64> for McapSink<W> {
    type Error = TelemetryError;

    fn record(&mut self, s: &Sample<f64>) -> Result<(), TelemetryError> {
        if self.ended {
            // Samples outside begin_move/end_move: an unlabelled move.
            self.begin_move(&MoveLabel::default());
        } else if self.last_tick.is_some_and(|last| s.tick <= last) {
            // The tick index restarted: a new move without begin_move.
            let label = self.label.clone();
            self.begin_move(&label);
        }
        let time_ns = self
            .origin_ns
            .saturating_add(u64::from(s.tick).saturating_mul(self.period_ns));
        self.last_tick = Some(s.tick);
        let o = &s.output;
        self.worm = control_worm(o.torque, self.worm);
        if s.tick == 0 || self.kp0.is_nan() {
            self.kp0 = o.kp - o.delta_kp;
        }
        let position = s.counts as f64 * self.rad_per_count;
        let friction_level = match (&self.friction, self.worm) {
            (Some(f), Some(worm)) => Some(f.static_friction(worm, position)),
            _ => None,
        }
        .filter(|x| x.is_finite());
        let kp_ratio = Some(o.kp / self.kp0).filter(|x| x.is_finite());
        if self.failed.is_some() {
            // Keep the log a clean prefix: nothing after the first failure.
            return self.check();
        }
        let error_counts = s.target.saturating_sub(s.counts);
        let mut written = match self.encoding {
            SampleEncoding::Protobuf => {
                use proto::Derived;
                let message = proto::Sample {
                    move_index: self.move_index,
                    tick: s.tick,
                    counts: s.counts,
                    error_counts,
                    error: Derived::unless(
                        o.error,
                        Derived::error(error_counts, self.rad_per_count),
                    ),
                    velocity: o.velocity,
                    torque: o.torque,
                    p: Derived::unless(o.p, Derived::p(o.kp, o.error)),
                    d: Derived::unless(o.d, Derived::d(o.kd, o.velocity)),
                    i: o.i,
                    kp: o.kp,
                    kd: o.kd,
                    delta_kp: o.delta_kp,
                    kp_ratio,
                    friction_level,
                    saturation: proto::SaturationCode::from(o.saturation) as i32,
                    worm: proto::worm_code(self.worm) as i32,
                    fault: s.fault.map(|f| f.to_string()).unwrap_or_default(),
                    target: proto::target_field(s.target, s.counts, error_counts),
                };
                self.log.write_protobuf(self.sample, time_ns, &message)
            }
            SampleEncoding::Json => {
                let message = SampleRef {
                    move_index: self.move_index,
                    tick: s.tick,
                    time: time_ns as f64 * 1e-9,
                    target: s.target,
                    counts: s.counts,
                    position,
                    error_counts,
                    error: o.error,
                    velocity: o.velocity,
                    torque: o.torque,
                    p: o.p,
                    d: o.d,
                    i: o.i,
                    kp: o.kp,
                    kd: o.kd,
                    delta_kp: o.delta_kp,
                    kp_ratio,
                    friction_level,
                    saturation: o.saturation,
                    worm: self.worm,
                    fault: s.fault.map(FaultText),
                };
                self.log.write(self.sample, time_ns, &message)
            }
        };
        if let (Some(cause), false, Ok(())) = (s.fault, self.fault_logged, &written) {
            self.fault_logged = true;
            let text = format!(
                "move {}: fault latched at tick {}: {cause}",
                self.move_index, s.tick
            );
            let line = self.log_message(time_ns, LogLevel::Error, text);
            written = self.log.write(self.text, time_ns, &line);
        }
        self.remember(written)
    }
}

/// [`SampleMessage`] as written in JSON: no allocation per tick.
#[derive(Serialize)]
struct SampleRef {
    #[serde(rename = "move")]
    move_index: u32,
    tick: u32,
    time: f64,
    target: i64,
    counts: i64,
    position: f64,
    error_counts: i64,
    error: f64,
    velocity: f64,
    torque: f64,
    p: f64,
    d: f64,
    i: f64,
    kp: f64,
    kd: f64,
    delta_kp: f64,
    kp_ratio: Option<f64>,
    friction_level: Option<f64>,
    saturation: Saturation,
    worm: Option<Worm>,
    fault: Option<FaultText>,
}

/// The severity of a move summary: error on a fault, warning on a limit cycle or a move that
/// never settled, else info.
fn move_summary_level(m: &MoveMessage) -> LogLevel {
    if m.fault.is_some() {
        LogLevel::Error
    } else if m.limit_cycle || m.settling_time.is_none() {
        LogLevel::Warning
    } else {
        LogLevel::Info
    }
}

/// A move summary in words: controller, class, target, final error, settling, overshoot,
/// limit cycle and fault.
fn move_summary(m: &MoveMessage) -> String {
    use core::fmt::Write as _;
    let mut out = format!("move {} {}", m.move_index, m.controller);
    if let Some(class) = &m.class {
        let _ = write!(out, " {class}");
    }
    if let Some(plant) = &m.plant {
        let _ = write!(out, " ({plant})");
    }
    let _ = write!(
        out,
        ": target {} counts, final error {} counts, ",
        m.target, m.final_error
    );
    match m.settling_time {
        Some(t) => {
            let _ = write!(out, "settled in {t:.3} s");
        }
        None => out.push_str("never settled"),
    }
    let _ = write!(out, ", overshoot {} counts", m.overshoot);
    if m.limit_cycle {
        out.push_str(", limit cycle");
    }
    if let Some(fault) = &m.fault {
        let _ = write!(out, ", fault: {fault}");
    }
    out
}

/// A fault cause serialised through its `Display`.
struct FaultText(twinworm_control::supervisor::FaultCause);

impl Serialize for FaultText {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod log_tests;
