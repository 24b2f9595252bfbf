//! Frames on the byte stream: `COBS(payload ‖ CRC-32(payload)) 0x00`.
//!
//! One framing for every transport (a UART, USB CDC, QEMU's TCP serial): a frame is the
//! payload followed by its CRC-32 (ISO-HDLC, the zlib polynomial, little-endian),
//! COBS-encoded so that it holds no zero byte, then one `0x00` that ends it. A receiver that
//! starts in the middle of a frame, or sees garbage, resynchronises at the next `0x00`.
//!
//! [`Decoder`] takes bytes as they come and hands out only payloads whose CRC holds: a
//! corrupted, truncated, oversized or garbage frame is counted ([`Counters`]) and dropped,
//! never passed on. A CRC-32 misses a random corruption with probability `2⁻³²` and every
//! burst of up to 32 bits, so a flipped byte never reaches a handler as a wrong message.
//! [`encode`] writes one frame into a caller's buffer. Neither allocates nor panics.
//!
//! Sizes: a payload has at most [`MAX_PAYLOAD`] bytes, so an encoded frame (COBS adds one
//! byte per 254 and one more, the CRC four, the delimiter one) fits [`MAX_FRAME`].

/// Most payload bytes in one frame.
pub const MAX_PAYLOAD: usize = 2048;

/// Bytes of the CRC that follows the payload.
pub const CRC_LEN: usize = 4;

/// Most bytes of one encoded frame, delimiter included.
pub const MAX_FRAME: usize = cobs::max_encoding_length(MAX_PAYLOAD + CRC_LEN) + 1;

/// The frame check: CRC-32/ISO-HDLC (the polynomial of zlib, Ethernet and PNG).
const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// CRC-32 of `bytes` as [`encode`] appends it.
pub fn checksum(bytes: &[u8]) -> u32 {
    CRC.checksum(bytes)
}

/// Why a frame could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// The payload is longer than [`MAX_PAYLOAD`].
    TooLong,
    /// The output buffer is shorter than the encoded frame.
    NoRoom,
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::TooLong => "payload longer than the frame limit",
            Self::NoRoom => "no room for the frame in the output buffer",
        })
    }
}

impl core::error::Error for EncodeError {}

/// Writes `payload` as one frame into `out` (CRC, COBS, delimiter); returns its length.
///
/// `scratch` holds the payload and its CRC before encoding (at least `payload.len() + 4`
/// bytes; [`MAX_PAYLOAD`]` + 4` always does).
///
/// # Errors
/// [`EncodeError::TooLong`] for a payload above [`MAX_PAYLOAD`], [`EncodeError::NoRoom`]
/// when `scratch` or `out` is too short.
pub fn encode(payload: &[u8], scratch: &mut [u8], out: &mut [u8]) -> Result<usize, EncodeError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(EncodeError::TooLong);
    }
    let n = payload.len() + CRC_LEN;
    let raw = scratch.get_mut(..n).ok_or(EncodeError::NoRoom)?;
    let (body, crc) = raw.split_at_mut(payload.len());
    body.copy_from_slice(payload);
    crc.copy_from_slice(&checksum(payload).to_le_bytes());
    let written = cobs::try_encode(raw, out).map_err(|_| EncodeError::NoRoom)?;
    let end = out.get_mut(written).ok_or(EncodeError::NoRoom)?;
    *end = 0;
    Ok(written + 1)
}

/// What the decoder has seen go wrong, since it was made (saturating counts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
pub struct Counters {
    /// Frames handed out (CRC correct).
    pub frames: u32,
    /// Frames whose CRC did not match (corrupted bytes).
    pub crc_errors: u32,
    /// Frames that were not valid COBS, or too short to hold a CRC (truncated, garbage).
    pub malformed: u32,
    /// Frames longer than [`MAX_FRAME`] (dropped whole, up to the next delimiter).
    pub oversized: u32,
}

impl Counters {
    /// Every rejected frame.
    pub const fn rejected(&self) -> u32 {
        self.crc_errors
            .saturating_add(self.malformed)
            .saturating_add(self.oversized)
    }
}

/// Why a frame was rejected (each also counted in [`Counters`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejected {
    /// The CRC did not match.
    Crc,
    /// Not valid COBS, or shorter than a CRC.
    Malformed,
    /// Longer than [`MAX_FRAME`].
    Oversized,
}

/// What one byte did to the decoder.
#[derive(Debug, PartialEq, Eq)]
pub enum Fed<'a> {
    /// The frame goes on (or the byte was an idle delimiter).
    Pending,
    /// A frame ended and its CRC holds: the payload (valid until the next call).
    Frame(&'a [u8]),
    /// A frame ended and was dropped.
    Rejected(Rejected),
}

/// Collects bytes into frames, checks them, and counts what it drops.
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    /// The frame in progress is already too long: skip to its delimiter.
    overflow: bool,
    counters: Counters,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
            counters: Counters {
                frames: 0,
                crc_errors: 0,
                malformed: 0,
                oversized: 0,
            },
        }
    }

    /// What was counted so far.
    pub const fn counters(&self) -> Counters {
        self.counters
    }

    /// Forgets a partial frame (after a reconnect: its start is gone).
    pub fn reset(&mut self) {
        self.len = 0;
        self.overflow = false;
    }

    /// Takes one byte. A delimiter ends the frame in progress: its payload comes back if
    /// its CRC holds; an empty frame (two delimiters in a row) is idle line, not an error.
    pub fn feed(&mut self, byte: u8) -> Fed<'_> {
        if byte != 0 {
            if self.overflow {
                return Fed::Pending;
            }
            match self.buf.get_mut(self.len) {
                Some(slot) => {
                    *slot = byte;
                    self.len += 1;
                }
                None => self.overflow = true,
            }
            return Fed::Pending;
        }
        let (len, overflow) = (self.len, self.overflow);
        self.reset();
        if overflow {
            self.counters.oversized = self.counters.oversized.saturating_add(1);
            return Fed::Rejected(Rejected::Oversized);
        }
        if len == 0 {
            return Fed::Pending;
        }
        match check(&mut self.buf[..len.min(MAX_FRAME)]) {
            Ok(n) => {
                self.counters.frames = self.counters.frames.saturating_add(1);
                Fed::Frame(&self.buf[..n])
            }
            Err(Rejected::Crc) => {
                self.counters.crc_errors = self.counters.crc_errors.saturating_add(1);
                Fed::Rejected(Rejected::Crc)
            }
            Err(why) => {
                self.counters.malformed = self.counters.malformed.saturating_add(1);
                Fed::Rejected(why)
            }
        }
    }
}

/// Decodes a frame's COBS in place and checks its CRC; returns the payload's length.
fn check(frame: &mut [u8]) -> Result<usize, Rejected> {
    let n = cobs::decode_in_place(frame).map_err(|_| Rejected::Malformed)?;
    let body = n.checked_sub(CRC_LEN).ok_or(Rejected::Malformed)?;
    let (payload, crc) = frame.get(..n).ok_or(Rejected::Malformed)?.split_at(body);
    let mut sent = [0u8; CRC_LEN];
    sent.copy_from_slice(crc);
    if checksum(payload) == u32::from_le_bytes(sent) {
        Ok(body)
    } else {
        Err(Rejected::Crc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn framed(payload: &[u8]) -> Vec<u8> {
        let mut scratch = [0u8; MAX_PAYLOAD + CRC_LEN];
        let mut out = [0u8; MAX_FRAME];
        let n = encode(payload, &mut scratch, &mut out).unwrap();
        out[..n].to_vec()
    }

    fn frames(decoder: &mut Decoder, bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut got = Vec::new();
        for &b in bytes {
            if let Fed::Frame(p) = decoder.feed(b) {
                got.push(p.to_vec());
            }
        }
        got
    }

    #[test]
    fn a_frame_round_trips_and_holds_no_zero_before_its_end() {
        let payload = [0u8, 1, 0, 255, 0, 0, 7];
        let wire = framed(&payload);
        assert_eq!(wire.last(), Some(&0));
        assert!(!wire[..wire.len() - 1].contains(&0));
        let mut d = Decoder::new();
        assert_eq!(frames(&mut d, &wire), vec![payload.to_vec()]);
        assert_eq!(d.counters().frames, 1);
    }

    #[test]
    fn the_largest_payload_fits_and_one_more_byte_does_not() {
        let big = vec![0xA5u8; MAX_PAYLOAD];
        let wire = framed(&big);
        assert!(wire.len() <= MAX_FRAME);
        assert_eq!(frames(&mut Decoder::new(), &wire), vec![big]);
        let mut scratch = [0u8; MAX_PAYLOAD + CRC_LEN + 1];
        let mut out = [0u8; MAX_FRAME + 8];
        assert_eq!(
            encode(&[1u8; MAX_PAYLOAD + 1], &mut scratch, &mut out),
            Err(EncodeError::TooLong)
        );
    }

    #[test]
    fn an_oversized_frame_is_dropped_and_the_next_one_decodes() {
        let mut wire = vec![7u8; MAX_FRAME + 10];
        wire.push(0);
        wire.extend(framed(b"next"));
        let mut d = Decoder::new();
        assert_eq!(frames(&mut d, &wire), vec![b"next".to_vec()]);
        assert_eq!((d.counters().oversized, d.counters().frames), (1, 1));
    }

    #[test]
    fn a_truncated_frame_is_counted_and_resynchronised() {
        let whole = framed(b"hello board");
        let mut wire = whole[..5].to_vec();
        wire.push(0); // the line dropped the rest, then a delimiter
        wire.extend(&whole);
        let mut d = Decoder::new();
        assert_eq!(frames(&mut d, &wire), vec![b"hello board".to_vec()]);
        assert_eq!(d.counters().rejected(), 1);
    }

    proptest! {
        /// Any single bit flipped anywhere in a frame: neither the frame nor a piece of it
        /// passes (a flip that makes a zero splits it in two, each rejected), and the frame
        /// after it decodes.
        #[test]
        fn a_flipped_bit_never_passes(payload in proptest::collection::vec(any::<u8>(), 0..300),
                                      at in any::<usize>(), bit in 0u8..8) {
            let mut wire = framed(&payload);
            let i = at % wire.len();
            wire[i] ^= 1 << bit;
            wire.push(0); // a flipped delimiter leaves the frame open: the next one closes it
            wire.extend(framed(b"after"));
            let got = frames(&mut Decoder::new(), &wire);
            prop_assert_eq!(got, vec![b"after".to_vec()]);
        }

        /// Garbage never panics the decoder and never yields a frame whose CRC is wrong.
        #[test]
        fn garbage_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..5000)) {
            let mut d = Decoder::new();
            for p in frames(&mut d, &bytes) {
                prop_assert!(p.len() <= MAX_PAYLOAD);
            }
        }

        /// Frames split across arbitrary reads decode the same.
        #[test]
        fn frames_survive_any_split(a in proptest::collection::vec(any::<u8>(), 0..200),
                                    b in proptest::collection::vec(any::<u8>(), 0..200)) {
            let mut wire = framed(&a);
            wire.extend(framed(&b));
            prop_assert_eq!(frames(&mut Decoder::new(), &wire), vec![a, b]);
        }
    }
}
