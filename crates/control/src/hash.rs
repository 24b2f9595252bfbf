//! A trajectory's fingerprint: FNV-1a 64 over every period's reading and command.
//!
//! Two runs of the same move give the same bits on the host and on a Cortex-M4F (the loop uses
//! only IEEE basic operations and `libm`), so comparing these hashes compares whole
//! trajectories. The hardware-in-the-loop scenario, the board link and the tests all use this
//! one definition.

/// 64-bit FNV-1a (Fowler–Noll–Vo), byte by byte: tiny, allocation-free and the same on every
/// target.
///
/// ```
/// use twinworm_control::hash::Fnv1a;
/// let mut h = Fnv1a::new();
/// h.write(b"a");
/// assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c); // the published test vector
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Fnv1a {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// The hash of nothing (the offset basis).
    pub const fn new() -> Self {
        Self(Self::OFFSET_BASIS)
    }

    /// Hashes `bytes` in.
    #[inline]
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    /// The hash so far.
    pub const fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

/// The hash of a trajectory: per period, the reading (`i64`, little-endian) and the command
/// as written: its `f32` bits (little-endian) when it is an `f32` value, as every command of
/// an `f32` controller is, else its `f64` bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TrajectoryHash(Fnv1a);

impl TrajectoryHash {
    /// The hash of no period.
    pub const fn new() -> Self {
        Self(Fnv1a::new())
    }

    /// Adds one period.
    // Always inlined: a caller that widens an `f32` command to pass it here then sees the
    // narrowing check fold away (no soft-float `f64` conversions on a single-precision FPU).
    #[inline(always)]
    pub fn observe(&mut self, counts: i64, torque: f64) {
        self.0.write(&counts.to_le_bytes());
        let narrow = torque as f32;
        if f64::from(narrow).to_bits() == torque.to_bits() {
            self.0.write(&narrow.to_bits().to_le_bytes());
        } else {
            self.0.write(&torque.to_bits().to_le_bytes());
        }
    }

    /// The hash so far.
    pub const fn finish(&self) -> u64 {
        self.0.finish()
    }
}
