//! Console lines without `core::fmt`.
//!
//! `core::fmt` (the `Formatter`, padding, the integer `Display` impls) and the semihosting
//! macros built on it cost about 4 KB of flash, an eighth of the HIL image's budget and half
//! the controller image's. The firmware prints only text, decimal integers and fixed-width
//! hexadecimal, so it builds each line in a small buffer with [`Line`] and hands it to the
//! host in one semihosting write. Nothing here can panic (no indexing that the compiler
//! cannot prove in bounds): the controller image links with no panic path.

use cortex_m_semihosting::{debug, hio};

/// Longest line: the longest move line with a fault is about 130 bytes.
const CAPACITY: usize = 160;

/// One console line being built; text beyond [`CAPACITY`] is cut off.
pub struct Line {
    buf: [u8; CAPACITY],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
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
        // Least significant digit first; `u64::MAX` has 20 digits, so the loop always ends by
        // `n == 0` before the slots run out. Iterating the slots (instead of indexing them)
        // leaves no bounds check, hence no panic path, behind.
        let mut digits = [0u8; 20];
        let mut len = 0;
        for slot in &mut digits {
            let (q, r) = crate::div::div_rem(n, 10);
            *slot = b'0' + r as u8;
            len += 1;
            n = q;
            if n == 0 {
                break;
            }
        }
        for _ in len..width {
            self.byte(b' ');
        }
        for &d in digits.iter().take(len).rev() {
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
            let nibble = n.checked_shr(4 * i).unwrap_or(0) as usize & 0xf;
            self.byte(b"0123456789abcdef"[nibble]);
        }
        self
    }

    /// Writes the line and a newline to the host's stdout (semihosting). Output is best effort:
    /// there is nowhere else to report a failed write.
    pub fn print(&mut self) {
        self.byte(b'\n');
        if let Ok(mut out) = hio::hstdout() {
            let _ = out.write_all(self.buf.get(..self.len).unwrap_or(&[]));
        }
        self.len = 0;
    }
}

/// Prints `FAILED: why` and ends the QEMU run with failure (semihosting exit; on a board
/// without a debugger attached it waits for interrupts forever).
pub fn fail(why: &str) -> ! {
    Line::new().str("FAILED: ").str(why).print();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
