//! Console lines without `core::fmt`.
//!
//! `core::fmt` (the `Formatter`, padding, the integer `Display` impls) and the semihosting
//! macros built on it cost about 4 KB of flash, an eighth of the budget. The firmware prints
//! only text, decimal integers and fixed-width hexadecimal, so it builds each line in a small
//! buffer with [`Line`] and hands it to the host in one semihosting write.
//!
//! The move and scenario lines must be exactly the text of `hil::MoveReport`'s and
//! `hil::ScenarioReport`'s `Display` impls, which the host prints: `tests/firmware.rs`
//! compares them line by line, so any drift between [`move_line`] / [`scenario_line`] and
//! those impls fails that test.

use cortex_m_semihosting::hio;
use twinworm_control::{hw::ErrorKind, supervisor::FaultCause};
use twinworm_hil as hil;

/// Longest line: the longest move line with a fault is about 130 bytes.
const CAPACITY: usize = 160;

/// One console line being built; text beyond [`CAPACITY`] is cut off.
pub struct Line {
    buf: [u8; CAPACITY],
    len: usize,
}

impl Line {
    /// An empty line.
    pub fn new() -> Self {
        Self {
            buf: [0; CAPACITY],
            len: 0,
        }
    }

    /// Appends `s`.
    pub fn str(&mut self, s: &str) -> &mut Self {
        for &b in s.as_bytes() {
            self.byte(b);
        }
        self
    }

    fn byte(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    /// Appends `n` in decimal, right-aligned in `width` columns (padded with spaces), as
    /// `{:width$}` does.
    pub fn uint_padded(&mut self, mut n: u64, width: usize) -> &mut Self {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            let (q, r) = crate::div::div_rem(n, 10);
            digits[i] = b'0' + r as u8;
            n = q;
            if n == 0 {
                break;
            }
        }
        for _ in digits.len() - i..width {
            self.byte(b' ');
        }
        for &d in &digits[i..] {
            self.byte(d);
        }
        self
    }

    /// Appends `n` in decimal, as `{}` does.
    pub fn uint(&mut self, n: u64) -> &mut Self {
        self.uint_padded(n, 0)
    }

    /// Appends `n` in decimal with a leading `-` when negative, as `{}` does.
    pub fn int(&mut self, n: i64) -> &mut Self {
        if n < 0 {
            self.byte(b'-');
        }
        self.uint(n.unsigned_abs())
    }

    /// Appends `0x` and the low `digits` hexadecimal digits of `n`, lower case, zero-padded:
    /// `{:#010x}` of a `u32` is `hex(n, 8)`, `{:#018x}` of a `u64` is `hex(n, 16)`.
    pub fn hex(&mut self, n: u64, digits: u32) -> &mut Self {
        self.str("0x");
        for i in (0..digits).rev() {
            self.byte(b"0123456789abcdef"[(n >> (4 * i)) as usize & 0xf]);
        }
        self
    }

    /// Writes the line and a newline to the host's stdout (semihosting). Output is best effort:
    /// there is nowhere else to report a failed write.
    pub fn print(&mut self) {
        self.byte(b'\n');
        if let Ok(mut out) = hio::hstdout() {
            let _ = out.write_all(&self.buf[..self.len]);
        }
        self.len = 0;
    }
}

/// `hil::MoveReport`'s `Display`:
/// `move  3 increase target=123456 error=0 kp=0x47a3c000 hash=0x0123456789abcdef fault=none`.
pub fn move_line(report: &hil::MoveReport) {
    let mut line = Line::new();
    line.str("move ")
        .uint_padded(u64::from(report.index), 2)
        .str(" ")
        .str(report.spec.class.word())
        .str(" target=")
        .int(report.spec.target)
        .str(" error=")
        .int(report.final_error)
        .str(" kp=")
        .hex(u64::from(report.final_kp_bits), 8)
        .str(" hash=")
        .hex(report.hash, 16)
        .str(" fault=");
    match report.fault {
        None => line.str("none"),
        Some(cause) => fault(&mut line, cause),
    };
    line.print();
}

/// `FaultCause`'s `Display` (the match is exhaustive: a new cause does not compile until it is
/// written here).
fn fault(line: &mut Line, cause: FaultCause) -> &mut Line {
    match cause {
        FaultCause::Hardware(kind) => line.str("hardware fault: ").str(match kind {
            ErrorKind::Encoder => "encoder read failed",
            ErrorKind::Actuator => "actuator write failed",
            ErrorKind::InvalidCommand => "torque command is not finite",
            // `ErrorKind` is non-exhaustive; `Other` and any later kind.
            _ => "hardware error",
        }),
        FaultCause::NonFinite => line.str("non-finite torque command"),
        FaultCause::Runaway => line.str("runaway: error or velocity out of bounds"),
        FaultCause::Stall => line.str("stall: saturated torque without motion"),
    }
}

/// `hil::ScenarioReport`'s `Display`: `scenario moves=12 faults=0 hash=0x0123456789abcdef`.
pub fn scenario_line(summary: &hil::ScenarioReport) {
    Line::new()
        .str("scenario moves=")
        .uint(u64::from(summary.moves))
        .str(" faults=")
        .uint(u64::from(summary.faults))
        .str(" hash=")
        .hex(summary.hash, 16)
        .print();
}
