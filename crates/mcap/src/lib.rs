//! # twinworm-mcap
//!
//! MCAP telemetry: a [`Sink`](twinworm_control::telemetry::Sink) ([`McapSink`]) that writes
//! every tick, every move summary and the run's configuration to an MCAP file, and a reader
//! for it. It knows the control loop's samples, not experiments: what a run's configuration
//! holds is the caller's [`RunRecord`] (the laboratory's `RunConfig`).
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
mod sink;

pub use sink::{McapSink, MoveLabel};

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

#[cfg(test)]
mod tests;

#[cfg(test)]
mod log_tests;
