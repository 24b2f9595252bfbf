//! A linear MCAP reader that trusts no length it reads.
//!
//! Every length inside the file (a record's, a string's, a chunk's compressed and
//! uncompressed sizes) is checked against the bytes that actually remain before anything is
//! allocated or sliced, and a chunk is decompressed into a buffer that only grows as real
//! output arrives, up to the smaller of its declared size and [`MAX_CHUNK_BYTES`]. A chunk
//! whose CRC-32 does not match is refused as a whole. The first damage ends the scan: the
//! caller keeps every message before it and learns the byte offset where reading stopped.
//!
//! The data section is read in file order (header, schemas, channels, messages and chunks);
//! it ends at the data-end record. The summary, when the file has one, is only checked
//! against what was read (every chunk it indexes, its message count): a file cut short has
//! none, and the messages alone are what a log is for.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read as _;

/// The largest uncompressed chunk the reader accepts, bytes (256 MiB, 256 times the
/// writer's default chunk size): a larger declared size is reported as damage.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Record opcodes of the MCAP format.
mod op {
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const DATA_END: u8 = 0x0F;
}

/// Where and why reading stopped before the end of the data section.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    /// Byte offset in the file of the record that could not be read (for damage inside a
    /// chunk, the chunk record's offset: nothing of that chunk is kept after the damage).
    pub offset: u64,
    /// What was wrong.
    pub why: String,
}

/// A channel as its record declares it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    /// Topic.
    pub topic: String,
    /// Schema name (empty if none).
    pub schema: String,
    /// Schema encoding (empty if none).
    pub schema_encoding: String,
    /// Message encoding.
    pub message_encoding: String,
}

/// One message record.
#[derive(Debug, Clone, Copy)]
pub struct Message<'a> {
    /// Its channel.
    pub channel: &'a Channel,
    /// Sequence number.
    pub sequence: u32,
    /// Log time, ns.
    pub log_time: u64,
    /// Payload.
    pub data: &'a [u8],
}

/// A cursor over a byte range that refuses to read past its end.
struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn new(buf: &'a [u8]) -> Self {
        Self { buf, pos: 0 }
    }

    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], String> {
        let left = self.remaining();
        match usize::try_from(n) {
            Ok(n) if n <= left => {
                let out = &self.buf[self.pos..self.pos + n];
                self.pos += n;
                Ok(out)
            }
            _ => Err(format!(
                "{what} claims {n} bytes where {left} remain in its record"
            )),
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let bytes = self.take(N as u64, what)?;
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u16(&mut self, what: &str) -> Result<u16, String> {
        self.array(what).map(u16::from_le_bytes)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        self.array(what).map(u32::from_le_bytes)
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        self.array(what).map(u64::from_le_bytes)
    }

    /// A string prefixed by its u32 byte length.
    fn string(&mut self, what: &str) -> Result<String, String> {
        let n = self.u32(what)?;
        let bytes = self.take(u64::from(n), what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }

    /// Bytes prefixed by their u32 length.
    fn bytes32(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = self.u32(what)?;
        self.take(u64::from(n), what)
    }

    fn rest(&mut self) -> &'a [u8] {
        let out = &self.buf[self.pos..];
        self.pos = self.buf.len();
        out
    }
}

/// The next record of a byte range, `(opcode, content)`, or why it does not fit.
fn next_record<'a>(cur: &mut Cursor<'a>) -> Result<(u8, &'a [u8]), String> {
    let opcode = cur.u8("record opcode")?;
    let len = cur.u64("record length")?;
    let content = cur.take(len, &format!("record 0x{opcode:02x}"))?;
    Ok((opcode, content))
}

/// The state of a linear scan: the schemas and channels seen so far.
#[derive(Default)]
struct Scanner {
    schemas: BTreeMap<u16, (String, String)>,
    channels: BTreeMap<u16, Channel>,
    /// Messages handed out.
    messages: u64,
    /// File offsets of the chunks read.
    chunks: BTreeSet<u64>,
}

/// What a record said about the end of the data.
enum Flow {
    Continue,
    DataEnd,
}

impl Scanner {
    /// Handles one record of the data section or of a chunk. `Err(Ok(why))` is damage,
    /// `Err(Err(e))` the caller's own error.
    fn record<E>(
        &mut self,
        opcode: u8,
        content: &[u8],
        on_message: &mut impl FnMut(Message<'_>) -> Result<(), E>,
    ) -> Result<Flow, Result<String, E>> {
        let mut cur = Cursor::new(content);
        match opcode {
            op::SCHEMA => {
                let id = cur.u16("schema id").map_err(Ok)?;
                let name = cur.string("schema name").map_err(Ok)?;
                let encoding = cur.string("schema encoding").map_err(Ok)?;
                cur.bytes32("schema data").map_err(Ok)?;
                self.schemas.insert(id, (name, encoding));
            }
            op::CHANNEL => {
                let id = cur.u16("channel id").map_err(Ok)?;
                let schema_id = cur.u16("channel schema id").map_err(Ok)?;
                let topic = cur.string("channel topic").map_err(Ok)?;
                let message_encoding = cur.string("channel message encoding").map_err(Ok)?;
                let (schema, schema_encoding) = if schema_id == 0 {
                    (String::new(), String::new())
                } else {
                    self.schemas.get(&schema_id).cloned().ok_or_else(|| {
                        Ok(format!(
                            "channel `{topic}` names schema {schema_id}, never defined"
                        ))
                    })?
                };
                self.channels.insert(
                    id,
                    Channel {
                        topic,
                        schema,
                        schema_encoding,
                        message_encoding,
                    },
                );
            }
            op::MESSAGE => {
                let channel_id = cur.u16("message channel id").map_err(Ok)?;
                let sequence = cur.u32("message sequence").map_err(Ok)?;
                let log_time = cur.u64("message log time").map_err(Ok)?;
                cur.u64("message publish time").map_err(Ok)?;
                let data = cur.rest();
                let channel = self.channels.get(&channel_id).ok_or_else(|| {
                    Ok(format!(
                        "a message names channel {channel_id}, never defined"
                    ))
                })?;
                on_message(Message {
                    channel,
                    sequence,
                    log_time,
                    data,
                })
                .map_err(Err)?;
                self.messages += 1;
            }
            op::DATA_END => return Ok(Flow::DataEnd),
            op::FOOTER => return Ok(Flow::DataEnd),
            // Header, indexes, attachments, metadata: nothing a message needs.
            _ => {}
        }
        Ok(Flow::Continue)
    }
}

/// The uncompressed records of a chunk record's content, checked against its CRC.
fn chunk_records(content: &[u8]) -> Result<Vec<u8>, String> {
    let mut cur = Cursor::new(content);
    cur.u64("chunk start time")?;
    cur.u64("chunk end time")?;
    let size = cur.u64("chunk uncompressed size")?;
    let crc = cur.u32("chunk CRC")?;
    let compression = cur.string("chunk compression")?;
    let n = cur.u64("chunk records length")?;
    let compressed = cur.take(n, "chunk records")?;
    if size > MAX_CHUNK_BYTES {
        return Err(format!(
            "a chunk claims {size} uncompressed bytes, more than the reader's limit of \
             {MAX_CHUNK_BYTES}"
        ));
    }
    let records = match compression.as_str() {
        "" => {
            if compressed.len() as u64 != size {
                return Err(format!(
                    "an uncompressed chunk claims {size} bytes and holds {}",
                    compressed.len()
                ));
            }
            compressed.to_vec()
        }
        "zstd" => {
            let decoder = zstd::stream::read::Decoder::with_buffer(compressed)
                .map_err(|e| format!("zstd: {e}"))?;
            // Grows only as real output arrives; one byte more than declared tells a lie.
            let mut out = Vec::new();
            decoder
                .take(size + 1)
                .read_to_end(&mut out)
                .map_err(|e| format!("the chunk does not decompress: {e}"))?;
            if out.len() as u64 != size {
                return Err(format!(
                    "a chunk claims {size} uncompressed bytes and decompresses to {}",
                    if out.len() as u64 > size {
                        "more".to_string()
                    } else {
                        out.len().to_string()
                    }
                ));
            }
            out
        }
        other => return Err(format!("unsupported chunk compression `{other}`")),
    };
    if crc != 0 && crc32fast::hash(&records) != crc {
        return Err("the chunk's CRC does not match its content".to_string());
    }
    Ok(records)
}

/// Checks the end of a file whose data section was read whole: the footer and closing
/// magic must be there, and the summary (when the footer points to one) must agree with what
/// was read: every chunk it indexes was read, and its message count is the number of
/// messages read. A flip that turns a chunk into a record of another kind, which the data
/// section alone cannot tell, is found here.
fn check_end(bytes: &[u8], chunks: &BTreeSet<u64>, messages: u64) -> Option<Damage> {
    // Opcode, length 20, summary start, summary offset start, summary CRC; then the magic.
    const FOOTER_RECORD: usize = 1 + 8 + 20;
    let magic = ::mcap::MAGIC;
    let damage = |offset: usize, why: String| {
        Some(Damage {
            offset: offset as u64,
            why,
        })
    };
    let footer = match bytes.len().checked_sub(FOOTER_RECORD + magic.len()) {
        Some(at) if bytes.ends_with(magic) && bytes[at] == op::FOOTER => at,
        _ => {
            return damage(
                bytes.len(),
                "the file ends after its data section without a complete footer".to_string(),
            );
        }
    };
    let mut cur = Cursor::new(&bytes[footer + 9..]);
    let summary_start = cur.u64("footer summary start").unwrap_or(0);
    if summary_start == 0 {
        return None;
    }
    let Some(summary) = usize::try_from(summary_start)
        .ok()
        .and_then(|s| bytes.get(s..footer))
    else {
        return damage(
            footer,
            format!("the footer points to a summary at byte {summary_start}, outside the file"),
        );
    };
    let summary_at = summary_start as usize;
    let mut cur = Cursor::new(summary);
    while cur.remaining() > 0 {
        let at = summary_at + cur.pos;
        let (opcode, content) = match next_record(&mut cur) {
            Ok(r) => r,
            Err(why) => return damage(at, format!("the summary section is damaged: {why}")),
        };
        let mut fields = Cursor::new(content);
        match opcode {
            op::CHUNK_INDEX => {
                let offset = fields
                    .u64("chunk index start time")
                    .and_then(|_| fields.u64("chunk index end time"))
                    .and_then(|_| fields.u64("chunk index offset"));
                match offset {
                    Ok(o) if chunks.contains(&o) => {}
                    Ok(o) => {
                        return damage(
                            usize::try_from(o).unwrap_or(at),
                            format!(
                                "the summary indexes a chunk at byte {o} that the data section \
                                 does not hold (a damaged record header)"
                            ),
                        );
                    }
                    Err(why) => {
                        return damage(at, format!("the summary section is damaged: {why}"));
                    }
                }
            }
            op::STATISTICS => match fields.u64("statistics message count") {
                Ok(n) if n == messages => {}
                Ok(n) => {
                    return damage(
                        at,
                        format!(
                            "the summary counts {n} messages where the data section holds {messages}"
                        ),
                    );
                }
                Err(why) => return damage(at, format!("the summary section is damaged: {why}")),
            },
            _ => {}
        }
    }
    None
}

/// How a scan ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum End {
    /// At the data-end record: the data section is complete.
    Complete,
    /// Early: damage, or the end of the bytes before the data-end record.
    Damaged(Damage),
}

/// Reads the data section of `bytes` (which start with the MCAP magic, checked by the
/// caller) and hands every message to `on_message`, in file order. The first error of
/// `on_message` is returned as is.
pub fn scan<E>(
    bytes: &[u8],
    mut on_message: impl FnMut(Message<'_>) -> Result<(), E>,
) -> Result<End, E> {
    let magic = ::mcap::MAGIC.len();
    let mut file = Cursor::new(bytes);
    file.pos = magic.min(bytes.len());
    let mut scanner = Scanner::default();
    let damage = |offset: usize, why: String| {
        Ok(End::Damaged(Damage {
            offset: offset as u64,
            why,
        }))
    };
    loop {
        let offset = file.pos;
        if file.remaining() == 0 {
            return damage(
                offset,
                "the file ends before its data-end record (no footer: the writer was \
                 probably killed)"
                    .to_string(),
            );
        }
        let (opcode, content) = match next_record(&mut file) {
            Ok(r) => r,
            Err(why) => return damage(offset, format!("the file is cut short: {why}")),
        };
        let flow = if opcode == op::CHUNK {
            let records = match chunk_records(content) {
                Ok(r) => r,
                Err(why) => return damage(offset, why),
            };
            scanner.chunks.insert(offset as u64);
            let mut inner = Cursor::new(&records);
            let mut flow = Flow::Continue;
            while inner.remaining() > 0 {
                let at = inner.pos;
                let (opcode, content) = match next_record(&mut inner) {
                    Ok(r) => r,
                    Err(why) => {
                        return damage(offset, format!("inside the chunk at byte {at}: {why}"));
                    }
                };
                match scanner.record(opcode, content, &mut on_message) {
                    Ok(Flow::Continue) => {}
                    Ok(Flow::DataEnd) => {
                        flow = Flow::DataEnd;
                        break;
                    }
                    Err(Ok(why)) => {
                        return damage(offset, format!("inside the chunk at byte {at}: {why}"));
                    }
                    Err(Err(e)) => return Err(e),
                }
            }
            flow
        } else {
            match scanner.record(opcode, content, &mut on_message) {
                Ok(flow) => flow,
                Err(Ok(why)) => return damage(offset, why),
                Err(Err(e)) => return Err(e),
            }
        };
        if let Flow::DataEnd = flow {
            return Ok(match check_end(bytes, &scanner.chunks, scanner.messages) {
                None => End::Complete,
                Some(damage) => End::Damaged(damage),
            });
        }
    }
}
