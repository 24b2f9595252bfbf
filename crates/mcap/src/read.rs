//! Reading twinworm MCAP logs back: every message, in file order, with clear errors.
//!
//! A log that stops short (a killed process, a truncated copy) is not an error: everything
//! in its complete chunks is returned and [`Recording::truncated`] says why reading stopped.
//! A file that is not MCAP at all, or a message that does not decode, is an error that names
//! the problem. No input makes the reader panic.

use super::linear::End;
use super::schema::{CONFIG_TOPIC, MOVE_TOPIC, MoveMessage, SAMPLE_TOPIC, SampleMessage};
use std::io::Read as _;
use std::path::Path;

/// The largest log the reader loads, bytes (4 GiB): it is read into memory whole, so a
/// larger file (or an endless one such as a device) is refused before it is read.
pub const MAX_LOG_BYTES: u64 = 4 << 30;

/// The bytes of the log at `path`: the MCAP magic is checked on the first bytes and the size
/// against [`MAX_LOG_BYTES`] before the rest is read, so neither a huge file nor an endless
/// stream is ever loaded.
///
/// # Errors
/// [`ReadError::Io`] when the file cannot be read, [`ReadError::NotMcap`] when it does not
/// start as MCAP, [`ReadError::TooLarge`] past the limit.
pub fn read_log_file(path: &Path) -> Result<Vec<u8>, ReadError> {
    let file = std::fs::File::open(path)?;
    let declared = file.metadata()?.len();
    if declared > MAX_LOG_BYTES {
        return Err(ReadError::TooLarge {
            limit: MAX_LOG_BYTES,
        });
    }
    let mut bytes = Vec::new();
    let mut reader = file.take(MAX_LOG_BYTES + 1);
    (&mut reader)
        .take(::mcap::MAGIC.len() as u64)
        .read_to_end(&mut bytes)?;
    check_magic(&bytes)?;
    reader.read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_LOG_BYTES {
        return Err(ReadError::TooLarge {
            limit: MAX_LOG_BYTES,
        });
    }
    Ok(bytes)
}

fn check_magic(bytes: &[u8]) -> Result<(), ReadError> {
    if bytes.len() < ::mcap::MAGIC.len() || !bytes.starts_with(::mcap::MAGIC) {
        return Err(ReadError::NotMcap(if bytes.is_empty() {
            "the file is empty".to_string()
        } else {
            "it does not start with the MCAP magic bytes".to_string()
        }));
    }
    Ok(())
}

/// Why a log could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The file could not be read.
    Io(std::io::Error),
    /// The bytes are not an MCAP file (the reason, e.g. a bad magic number).
    NotMcap(String),
    /// The file is larger than the reader loads ([`MAX_LOG_BYTES`]).
    TooLarge {
        /// The limit, bytes.
        limit: u64,
    },
    /// A channel the caller needs is absent (`present` lists the topics that are there).
    MissingChannel {
        /// The topic looked for.
        topic: String,
        /// The topics the log has.
        present: Vec<String>,
    },
    /// A message did not decode as its schema says.
    Decode {
        /// Its topic.
        topic: String,
        /// Its sequence number.
        sequence: u32,
        /// What was wrong.
        error: String,
    },
}

impl core::fmt::Display for ReadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cannot read the log: {e}"),
            Self::NotMcap(why) => write!(f, "not an MCAP file: {why}"),
            Self::TooLarge { limit } => {
                write!(
                    f,
                    "the log is larger than the reader's limit of {limit} bytes"
                )
            }
            Self::MissingChannel { topic, present } => {
                write!(f, "the log has no channel `{topic}`")?;
                if present.is_empty() {
                    write!(f, " (it has no channels at all)")
                } else {
                    write!(f, " (channels present: {})", present.join(", "))
                }
            }
            Self::Decode {
                topic,
                sequence,
                error,
            } => write!(
                f,
                "message {sequence} on `{topic}` does not decode: {error}"
            ),
        }
    }
}

impl std::error::Error for ReadError {}

impl From<std::io::Error> for ReadError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// One channel of a log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSummary {
    /// Topic.
    pub topic: String,
    /// Schema name (empty if none).
    pub schema: String,
    /// Schema encoding (`jsonschema`, or `protobuf` for twinworm's samples).
    pub schema_encoding: String,
    /// Message encoding (`json`, or `protobuf` for twinworm's samples).
    pub message_encoding: String,
    /// Messages read.
    pub messages: u64,
    /// Log time of its first and last message, ns.
    pub span_ns: Option<(u64, u64)>,
}

/// One message as the scan hands it out.
#[derive(Debug, Clone, Copy)]
pub struct RawMessage<'a> {
    /// Its channel's topic.
    pub topic: &'a str,
    /// Sequence number.
    pub sequence: u32,
    /// Log time, ns.
    pub log_time: u64,
    /// Its channel's message encoding (`json`, or `protobuf` for twinworm's samples).
    pub encoding: &'a str,
    /// The payload.
    pub data: &'a [u8],
}

/// What a scan saw besides the messages.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Scan {
    /// Channels in order of first appearance.
    pub channels: Vec<ChannelSummary>,
    /// Log time of the first and last message, ns.
    pub span_ns: Option<(u64, u64)>,
    /// Why reading stopped before the end of a complete file, if it did: the byte offset
    /// of the damage and what it was. Every message before that offset was read.
    pub truncated: Option<String>,
    /// The byte offset where reading stopped early, if it did.
    pub damage_offset: Option<u64>,
}

impl Scan {
    /// The channel `topic`, or an error naming it.
    pub fn require(&self, topic: &str) -> Result<&ChannelSummary, ReadError> {
        self.channels
            .iter()
            .find(|c| c.topic == topic)
            .ok_or_else(|| ReadError::MissingChannel {
                topic: topic.to_string(),
                present: self.channels.iter().map(|c| c.topic.clone()).collect(),
            })
    }
}

fn widen(span: &mut Option<(u64, u64)>, t: u64) {
    *span = Some(match *span {
        None => (t, t),
        Some((a, b)) => (a.min(t), b.max(t)),
    });
}

/// Reads every message of `bytes` in file order, handing each to `on_message`.
///
/// # Errors
/// [`ReadError::NotMcap`] when `bytes` do not start as an MCAP file; the first error of
/// `on_message`. A file that ends early or is damaged is not an error: the messages before
/// the damage are handed out and [`Scan::truncated`] says where and why reading stopped.
/// Every length in the file is checked against the bytes present before it is used (see
/// [`crate::linear`]), so no input makes the scan panic, and a chunk never takes more than
/// [`crate::linear::MAX_CHUNK_BYTES`] of memory.
pub fn scan(
    bytes: &[u8],
    mut on_message: impl FnMut(RawMessage<'_>) -> Result<(), ReadError>,
) -> Result<Scan, ReadError> {
    check_magic(bytes)?;
    let mut out = Scan::default();
    let end = super::linear::scan(bytes, |message| {
        let channel = message.channel;
        let index = match out.channels.iter().position(|c| c.topic == channel.topic) {
            Some(i) => i,
            None => {
                out.channels.push(ChannelSummary {
                    topic: channel.topic.clone(),
                    schema: channel.schema.clone(),
                    schema_encoding: channel.schema_encoding.clone(),
                    message_encoding: channel.message_encoding.clone(),
                    messages: 0,
                    span_ns: None,
                });
                out.channels.len() - 1
            }
        };
        let summary = &mut out.channels[index];
        summary.messages += 1;
        widen(&mut summary.span_ns, message.log_time);
        widen(&mut out.span_ns, message.log_time);
        on_message(RawMessage {
            topic: &channel.topic,
            sequence: message.sequence,
            log_time: message.log_time,
            encoding: &channel.message_encoding,
            data: message.data,
        })
    })?;
    if let End::Damaged(damage) = end {
        out.truncated = Some(format!(
            "at byte {} of {}: {}",
            damage.offset,
            bytes.len(),
            damage.why
        ));
        out.damage_offset = Some(damage.offset);
    }
    Ok(out)
}

/// Decodes a JSON message, naming its topic and sequence on failure.
pub fn decode<T: serde::de::DeserializeOwned>(m: &RawMessage<'_>) -> Result<T, ReadError> {
    serde_json::from_slice(m.data).map_err(|e| ReadError::Decode {
        topic: m.topic.to_string(),
        sequence: m.sequence,
        error: e.to_string(),
    })
}

/// Decodes a sample, protobuf ([`crate::proto`]) or JSON by its channel's encoding, naming
/// its topic and sequence on failure.
///
/// A protobuf sample leaves out what the log holds elsewhere: its `time` is the log time,
/// its `position` is `counts · rad_per_count` (the configuration's [`rad_per_count`]; NaN
/// when the log has none).
pub fn decode_sample(m: &RawMessage<'_>, rad_per_count: f64) -> Result<SampleMessage, ReadError> {
    use prost::Message as _;
    if m.encoding != "protobuf" {
        return decode(m);
    }
    let error = |error: String| ReadError::Decode {
        topic: m.topic.to_string(),
        sequence: m.sequence,
        error,
    };
    crate::proto::Sample::decode(m.data)
        .map_err(|e| error(e.to_string()))?
        .into_message(m.log_time, rad_per_count)
        .map_err(error)
}

/// The encoder resolution of a log's configuration message (`rad_per_count`, rad/count),
/// NaN when it states none.
pub fn rad_per_count(config: &serde_json::Value) -> f64 {
    config["rad_per_count"].as_f64().unwrap_or(f64::NAN)
}

/// A twinworm log read back.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// What the scan saw: channels, time span, truncation.
    pub scan: Scan,
    /// The configuration message, if present.
    pub config: Option<serde_json::Value>,
    /// Every sample, in file order (empty when read without `keep_samples`).
    pub samples: Vec<SampleMessage>,
    /// Every move summary, in file order.
    pub moves: Vec<MoveMessage>,
    /// Why reading stopped early, if it did (copied from the scan).
    pub truncated: Option<String>,
}

impl Recording {
    /// Reads the log at `path`, samples included.
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        Self::from_bytes(&read_log_file(path)?)
    }

    /// Reads the log at `path` without decoding the samples (they are still counted): enough
    /// for [`Recording::render`], and much faster on long logs.
    pub fn open_summary(path: &Path) -> Result<Self, ReadError> {
        Self::parse(&read_log_file(path)?, false)
    }

    /// Reads a log held in memory, samples included.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ReadError> {
        Self::parse(bytes, true)
    }

    /// Reads a log; with `keep_samples = false` the samples are counted but not decoded.
    pub fn parse(bytes: &[u8], keep_samples: bool) -> Result<Self, ReadError> {
        let mut config = None;
        let mut resolution = f64::NAN;
        let mut samples = Vec::new();
        let mut moves = Vec::new();
        let scan = scan(bytes, |m| {
            match m.topic {
                SAMPLE_TOPIC if keep_samples => samples.push(decode_sample(&m, resolution)?),
                MOVE_TOPIC => moves.push(decode(&m)?),
                CONFIG_TOPIC => {
                    let value = decode(&m)?;
                    resolution = rad_per_count(&value);
                    config = Some(value);
                }
                _ => {}
            }
            Ok(())
        })?;
        let truncated = scan.truncated.clone();
        Ok(Self {
            scan,
            config,
            samples,
            moves,
            truncated,
        })
    }

    /// Checks that the three twinworm channels are present.
    pub fn require_run_channels(&self) -> Result<(), ReadError> {
        for topic in [CONFIG_TOPIC, SAMPLE_TOPIC, MOVE_TOPIC] {
            self.scan.require(topic)?;
        }
        Ok(())
    }

    /// A text summary: channels, message counts, time span, per-move results.
    ///
    /// Moves are listed one per line up to `max_moves`, and always grouped by controller and
    /// position class.
    pub fn render(&self, max_moves: usize) -> String {
        use core::fmt::Write as _;
        let mut out = String::new();
        let secs = |ns: u64| ns as f64 * 1e-9;
        if let Some(c) = &self.config {
            let _ = writeln!(
                out,
                "run: {} (twinworm {}), seed {}",
                c["kind"].as_str().unwrap_or("?"),
                c["crate_version"].as_str().unwrap_or("?"),
                c["seed"]
                    .as_u64()
                    .map_or("-".to_string(), |s| s.to_string())
            );
        } else {
            let _ = writeln!(out, "run: no configuration message");
        }
        let _ = writeln!(
            out,
            "{:<32} {:<26} {:>9} {:>12} {:>12}",
            "channel", "schema", "messages", "first s", "last s"
        );
        for c in &self.scan.channels {
            let (a, b) = c.span_ns.map_or(("-".into(), "-".into()), |(a, b)| {
                (format!("{:.3}", secs(a)), format!("{:.3}", secs(b)))
            });
            let _ = writeln!(
                out,
                "{:<32} {:<26} {:>9} {:>12} {:>12}",
                c.topic, c.schema, c.messages, a, b
            );
        }
        match self.scan.span_ns {
            Some((a, b)) => {
                let _ = writeln!(
                    out,
                    "time span: {:.3} s to {:.3} s of simulated time ({:.3} s)",
                    secs(a),
                    secs(b),
                    secs(b - a)
                );
            }
            None => {
                let _ = writeln!(out, "time span: no messages");
            }
        }
        if let Some(why) = &self.truncated {
            let messages: u64 = self.scan.channels.iter().map(|c| c.messages).sum();
            let _ = writeln!(
                out,
                "TRUNCATED: reading stopped early ({why}); recovered {messages} messages and \
                 {} moves written before it (the channels above)",
                self.moves.len()
            );
        }
        let _ = writeln!(out, "moves: {}", self.moves.len());
        if !self.moves.is_empty() && self.moves.len() <= max_moves {
            let _ = writeln!(
                out,
                "{:>5} {:<8} {:<18} {:>10} {:>6} {:>9} {:>6} {:>5}  fault",
                "move", "ctrl", "class", "target", "error", "settle s", "overs", "cycle"
            );
            for m in &self.moves {
                let _ = writeln!(
                    out,
                    "{:>5} {:<8} {:<18} {:>10} {:>6} {:>9} {:>6} {:>5}  {}",
                    m.move_index,
                    m.controller,
                    m.class.as_deref().unwrap_or("-"),
                    m.target,
                    m.final_error,
                    m.settling_time.map_or("-".into(), |t| format!("{t:.3}")),
                    m.overshoot,
                    if m.limit_cycle { "yes" } else { "no" },
                    m.fault.as_deref().unwrap_or("-")
                );
            }
        }
        // One block per plant when the log holds moves of several (`reproduce` runs both
        // plants into one log): the compliant drive's moves are never summed with the rigid
        // wheel's.
        let mut plants: Vec<Option<&str>> = Vec::new();
        for m in &self.moves {
            if !plants.contains(&m.plant.as_deref()) {
                plants.push(m.plant.as_deref());
            }
        }
        for plant in &plants {
            if plants.len() > 1 {
                // The writer labels only the moves that did not run on the rigid wheel.
                let _ = writeln!(out, "plant: {}", plant.unwrap_or(RIGID_PLANT));
            }
            let moves = self.moves.iter().filter(|m| m.plant.as_deref() == *plant);
            render_groups(&mut out, moves);
        }
        out
    }
}

/// How [`Recording::render`] names the plant of moves without a `plant` label.
pub const RIGID_PLANT: &str = "rigid";

/// The summary rows of `moves` grouped by controller and position class: count, average,
/// mean and largest |final error| (counts), share within one count.
fn render_groups<'a>(out: &mut String, moves: impl Iterator<Item = &'a MoveMessage>) {
    use core::fmt::Write as _;
    let _ = writeln!(
        out,
        "{:<8} {:<18} {:>6} {:>9} {:>9} {:>7} {:>7}",
        "ctrl", "class", "moves", "average", "mean|e|", "max|e|", "<=1 %"
    );
    let mut groups: Vec<(&str, &str, Vec<i64>)> = Vec::new();
    for m in moves {
        let class = m.class.as_deref().unwrap_or("-");
        match groups
            .iter_mut()
            .find(|(c, k, _)| *c == m.controller && *k == class)
        {
            Some(g) => g.2.push(m.final_error),
            None => groups.push((&m.controller, class, vec![m.final_error])),
        }
    }
    for (controller, class, errors) in groups {
        let n = errors.len() as f64;
        let _ = writeln!(
            out,
            "{:<8} {:<18} {:>6} {:>9.2} {:>9.2} {:>7} {:>7.1}",
            controller,
            class,
            errors.len(),
            errors.iter().map(|&e| e as f64).sum::<f64>() / n,
            errors.iter().map(|e| e.unsigned_abs() as f64).sum::<f64>() / n,
            errors.iter().map(|e| e.unsigned_abs()).max().unwrap_or(0),
            100.0 * errors.iter().filter(|e| e.unsigned_abs() <= 1).count() as f64 / n
        );
    }
}
