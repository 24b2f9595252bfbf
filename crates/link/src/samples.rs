//! Samples on the wire: consecutive periods of a job, packed into [`Batch`]es.
//!
//! A board captures every period of a job (`twinworm_control::job::Sample`) at full rate;
//! the link streams them in batches of consecutive periods. Within a batch each sample is a
//! flags byte and the fields it announces, and most fields are sent only when they change:
//!
//! | field | bytes | when |
//! |---|---|---|
//! | flags | 1 | always |
//! | wheel counts | zigzag varint of the change since the previous sample (the first: the value) | always |
//! | motor counts | zigzag varint, likewise | with a motor encoder |
//! | torque | `f32` (4) when the value is an `f32`, else `f64` (8), little-endian | always |
//! | `Kp` | 4 or 8, as the torque | first sample, and when it changes |
//! | phase | 1 | first sample, and when it changes |
//! | fault | postcard `Option<FaultCause>` (1–3) | first sample, and when it changes |
//!
//! A period of a move in `f32` at rest costs 1 + 1 + 4 = 6 bytes, moving 7–9, with a motor
//! encoder 1–3 more. Every value decodes to the same bits it was captured with. The decoder
//! ([`BatchReader`]) never panics on any input and reports a malformed batch instead.

use serde::{Deserialize, Serialize};
use twinworm_control::{job::Sample, primitive::Reading, supervisor::FaultCause};

/// Consecutive samples of one run: what [`crate::wire::Event::Samples`] carries.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Batch<'a> {
    /// The run they belong to.
    pub run: u32,
    /// The job period of the first sample.
    pub first_tick: u32,
    /// Samples in `data`.
    pub count: u16,
    /// The packed samples.
    pub data: &'a [u8],
}

const MOTOR: u8 = 1;
const WIDE_TORQUE: u8 = 1 << 1;
const KP: u8 = 1 << 2;
const WIDE_KP: u8 = 1 << 3;
const PHASE: u8 = 1 << 4;
const FAULT: u8 = 1 << 5;
const KNOWN: u8 = MOTOR | WIDE_TORQUE | KP | WIDE_KP | PHASE | FAULT;

/// Most bytes one sample takes.
pub const MAX_SAMPLE_BYTES: usize = 1 + 10 + 10 + 8 + 8 + 1 + 4;

/// Packs samples into a batch buffer of `N` bytes.
#[derive(Debug, Clone)]
pub struct BatchWriter<const N: usize> {
    buf: [u8; N],
    len: usize,
    count: u16,
    first_tick: u32,
    previous: Option<Sample>,
}

impl<const N: usize> Default for BatchWriter<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> BatchWriter<N> {
    /// An empty batch.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            count: 0,
            first_tick: 0,
            previous: None,
        }
    }

    /// Samples in the batch.
    pub const fn count(&self) -> u16 {
        self.count
    }

    /// Whether the batch is empty.
    pub const fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Adds `sample` if it follows the last one (the next period) and fits; else gives it
    /// back (send this batch, then start the next with it).
    ///
    /// # Errors
    /// The sample, when the batch is full or the sample does not follow the last one.
    pub fn push(&mut self, sample: &Sample) -> Result<(), Sample> {
        if let Some(p) = &self.previous
            && (sample.tick != p.tick.wrapping_add(1) || self.count == u16::MAX)
        {
            return Err(*sample);
        }
        if self.len + MAX_SAMPLE_BYTES > N {
            return Err(*sample);
        }
        let mut out = Cursor {
            buf: &mut self.buf,
            len: self.len,
        };
        let p = self.previous;
        let mut flags = 0u8;
        let narrow = |x: f64| f64::from(x as f32).to_bits() == x.to_bits();
        if sample.reading.motor.is_some() {
            flags |= MOTOR;
        }
        if !narrow(sample.torque) {
            flags |= WIDE_TORQUE;
        }
        let kp = p.is_none_or(|p| p.kp.to_bits() != sample.kp.to_bits());
        if kp {
            flags |= KP;
            if !narrow(sample.kp) {
                flags |= WIDE_KP;
            }
        }
        let phase = p.is_none_or(|p| p.phase != sample.phase);
        if phase {
            flags |= PHASE;
        }
        let fault = p.is_none_or(|p| p.fault != sample.fault);
        if fault {
            flags |= FAULT;
        }
        out.byte(flags);
        let (c0, m0) = p.map_or((0, 0), |p| (p.reading.counts, p.reading.motor.unwrap_or(0)));
        out.varint(zigzag(sample.reading.counts.wrapping_sub(c0)));
        if let Some(m) = sample.reading.motor {
            out.varint(zigzag(m.wrapping_sub(m0)));
        }
        out.float(sample.torque, flags & WIDE_TORQUE != 0);
        if kp {
            out.float(sample.kp, flags & WIDE_KP != 0);
        }
        if phase {
            out.byte(sample.phase);
        }
        if fault {
            let mut tmp = [0u8; 4];
            let used = postcard::to_slice(&sample.fault, &mut tmp)
                .map(|s| s.len())
                .unwrap_or(0);
            for &b in tmp.iter().take(used) {
                out.byte(b);
            }
        }
        self.len = out.len;
        if self.count == 0 {
            self.first_tick = sample.tick;
        }
        self.count += 1;
        self.previous = Some(*sample);
        Ok(())
    }

    /// The batch of run `run` as it stands (to send it).
    pub fn batch(&self, run: u32) -> Batch<'_> {
        Batch {
            run,
            first_tick: self.first_tick,
            count: self.count,
            data: self.buf.get(..self.len).unwrap_or(&[]),
        }
    }

    /// Empties the batch (after sending it).
    pub fn clear(&mut self) {
        self.len = 0;
        self.count = 0;
        self.previous = None;
    }
}

struct Cursor<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl Cursor<'_> {
    fn byte(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    fn varint(&mut self, mut v: u64) {
        loop {
            let low = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.byte(low);
                return;
            }
            self.byte(low | 0x80);
        }
    }

    fn float(&mut self, x: f64, wide: bool) {
        if wide {
            for b in x.to_bits().to_le_bytes() {
                self.byte(b);
            }
        } else {
            for b in (x as f32).to_bits().to_le_bytes() {
                self.byte(b);
            }
        }
    }
}

const fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

const fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// A batch that does not decode: where, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Malformed {
    /// The sample that failed, from 0.
    pub sample: u16,
    /// What was wrong.
    pub why: &'static str,
}

impl core::fmt::Display for Malformed {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "malformed sample batch at sample {}: {}",
            self.sample, self.why
        )
    }
}

impl core::error::Error for Malformed {}

/// Reads a [`Batch`]'s samples back, in order.
#[derive(Debug, Clone)]
pub struct BatchReader<'a> {
    data: &'a [u8],
    at: usize,
    index: u16,
    count: u16,
    first_tick: u32,
    previous: Option<Sample>,
    failed: bool,
}

impl<'a> BatchReader<'a> {
    /// A reader of `batch`.
    pub fn new(batch: &Batch<'a>) -> Self {
        Self {
            data: batch.data,
            at: 0,
            index: 0,
            count: batch.count,
            first_tick: batch.first_tick,
            previous: None,
            failed: false,
        }
    }

    fn byte(&mut self) -> Option<u8> {
        let b = *self.data.get(self.at)?;
        self.at += 1;
        Some(b)
    }

    fn varint(&mut self) -> Option<u64> {
        let mut v = 0u64;
        for shift in (0..70).step_by(7) {
            let b = self.byte()?;
            if shift == 63 && b > 1 {
                return None;
            }
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Some(v);
            }
        }
        None
    }

    fn float(&mut self, wide: bool) -> Option<f64> {
        if wide {
            let mut b = [0u8; 8];
            for slot in &mut b {
                *slot = self.byte()?;
            }
            Some(f64::from_bits(u64::from_le_bytes(b)))
        } else {
            let mut b = [0u8; 4];
            for slot in &mut b {
                *slot = self.byte()?;
            }
            Some(f64::from(f32::from_bits(u32::from_le_bytes(b))))
        }
    }

    fn sample(&mut self) -> Result<Sample, &'static str> {
        let flags = self.byte().ok_or("cut short")?;
        if flags & !KNOWN != 0 {
            return Err("unknown flags");
        }
        let p = self.previous;
        if p.is_none() && flags & (KP | PHASE | FAULT) != (KP | PHASE | FAULT) {
            return Err("the first sample lacks a field");
        }
        let (c0, m0) = p.map_or((0, 0), |p| (p.reading.counts, p.reading.motor.unwrap_or(0)));
        let counts = c0.wrapping_add(unzigzag(self.varint().ok_or("bad counts")?));
        let motor = if flags & MOTOR != 0 {
            Some(m0.wrapping_add(unzigzag(self.varint().ok_or("bad motor counts")?)))
        } else {
            None
        };
        let torque = self.float(flags & WIDE_TORQUE != 0).ok_or("cut short")?;
        let kp = if flags & KP != 0 {
            self.float(flags & WIDE_KP != 0).ok_or("cut short")?
        } else {
            p.map_or(0.0, |p| p.kp)
        };
        let phase = if flags & PHASE != 0 {
            self.byte().ok_or("cut short")?
        } else {
            p.map_or(0, |p| p.phase)
        };
        let fault = if flags & FAULT != 0 {
            let rest = self.data.get(self.at..).unwrap_or(&[]);
            let (fault, left) =
                postcard::take_from_bytes::<Option<FaultCause>>(rest).map_err(|_| "bad fault")?;
            self.at = self.data.len() - left.len();
            fault
        } else {
            p.and_then(|p| p.fault)
        };
        Ok(Sample {
            tick: self.first_tick.wrapping_add(u32::from(self.index)),
            reading: Reading { counts, motor },
            torque,
            kp,
            phase,
            fault,
        })
    }
}

impl Iterator for BatchReader<'_> {
    type Item = Result<Sample, Malformed>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        if self.index >= self.count {
            if self.at != self.data.len() {
                self.failed = true;
                return Some(Err(Malformed {
                    sample: self.index,
                    why: "bytes after the last sample",
                }));
            }
            return None;
        }
        match self.sample() {
            Ok(s) => {
                self.previous = Some(s);
                self.index += 1;
                Some(Ok(s))
            }
            Err(why) => {
                self.failed = true;
                Some(Err(Malformed {
                    sample: self.index,
                    why,
                }))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use twinworm_control::hw::ErrorKind;

    fn sample(tick: u32, counts: i64, motor: Option<i64>, torque: f64, kp: f64) -> Sample {
        Sample {
            tick,
            reading: Reading { counts, motor },
            torque,
            kp,
            phase: 0,
            fault: None,
        }
    }

    fn round_trip(samples: &[Sample]) -> Vec<Sample> {
        let mut w = BatchWriter::<4096>::new();
        for s in samples {
            w.push(s).unwrap();
        }
        let batch = w.batch(7);
        BatchReader::new(&batch).map(Result::unwrap).collect()
    }

    #[test]
    fn a_move_period_at_rest_is_six_bytes() {
        let mut w = BatchWriter::<4096>::new();
        w.push(&sample(0, 1000, None, 1.5, 16_200.0)).unwrap();
        let first = w.batch(0).data.len();
        w.push(&sample(1, 1000, None, 1.25, 16_200.0)).unwrap();
        assert_eq!(w.batch(0).data.len() - first, 6);
    }

    #[test]
    fn a_gap_in_the_periods_ends_the_batch() {
        let mut w = BatchWriter::<4096>::new();
        w.push(&sample(3, 0, None, 0.0, 0.0)).unwrap();
        assert!(w.push(&sample(5, 0, None, 0.0, 0.0)).is_err());
    }

    #[test]
    fn faults_and_phases_survive() {
        let mut a = sample(0, -5, Some(9), 0.1, 2.0);
        a.phase = 3;
        let mut b = sample(1, -4, Some(12), 0.0, 2.0);
        b.fault = Some(FaultCause::Hardware(ErrorKind::Encoder));
        assert_eq!(round_trip(&[a, b]), vec![a, b]);
    }

    proptest! {
        /// Any samples come back with the same bits.
        #[test]
        fn samples_round_trip_bit_for_bit(
            raw in proptest::collection::vec((any::<i64>(), proptest::option::of(any::<i64>()), any::<u64>(), any::<bool>(), any::<u8>()), 1..80)
        ) {
            let samples: Vec<Sample> = raw.iter().enumerate().map(|(i, &(c, m, bits, narrow, phase))| {
                let torque = if narrow { f64::from(f32::from_bits(bits as u32)) } else { f64::from_bits(bits) };
                Sample { tick: 100 + i as u32, reading: Reading { counts: c, motor: m }, torque, kp: torque, phase: phase % 4, fault: None }
            }).collect();
            let back = round_trip(&samples);
            prop_assert_eq!(back.len(), samples.len());
            for (a, b) in samples.iter().zip(&back) {
                prop_assert_eq!(a.tick, b.tick);
                prop_assert_eq!(a.reading, b.reading);
                prop_assert_eq!(a.torque.to_bits(), b.torque.to_bits());
                prop_assert_eq!(a.kp.to_bits(), b.kp.to_bits());
                prop_assert_eq!(a.phase, b.phase);
            }
        }

        /// Garbage never panics the reader: it yields at most `count` samples, then stops.
        #[test]
        fn garbage_never_panics(data in proptest::collection::vec(any::<u8>(), 0..400), count in any::<u16>()) {
            let batch = Batch { run: 0, first_tick: u32::MAX - 3, count, data: &data };
            let n = BatchReader::new(&batch).count();
            prop_assert!(n <= usize::from(count) + 1);
        }
    }
}
