//! [`Multisine`]: a periodic sum of sines on the DFT grid of its period.

use super::InvalidPrimitive;
use core::f64::consts::TAU;

/// Most lines of one multisine.
pub const MAX_LINES: usize = 48;

/// The longest multisine period a board holds, control periods (its table: 8 KB of `f64`).
pub const MAX_MULTISINE_LEN: usize = 1024;

/// One line `a·sin(2π·h·k/N + φ)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Line {
    /// Harmonic `h`: cycles per multisine period.
    pub harmonic: u16,
    /// Amplitude `a`, N·m.
    pub amplitude: f64,
    /// Phase `φ`, rad.
    pub phase: f64,
}

/// The periodic excitation `s_k = Σ_m a_m·sin(2π·h_m·k/N + φ_m)`, `N` periods long.
///
/// Its values are computed once per period index into a table ([`Multisine::fill`]) before
/// the run that uses them, never in the control loop (a sine in `f64` is a few thousand
/// instructions on a single-precision FPU). The identification uses Schroeder phases
/// `φ_m = −π·m(m+1)/M` for `M` lines, which keep the crest factor low.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Multisine {
    /// Period `N`, control periods.
    pub len: u32,
    /// The lines.
    pub lines: heapless::Vec<Line, MAX_LINES>,
}

impl Multisine {
    /// A multisine of period `len` with `lines` (at most [`MAX_LINES`]; the rest are ignored).
    pub fn new(len: u32, lines: &[Line]) -> Self {
        Self {
            len,
            lines: lines.iter().take(MAX_LINES).copied().collect(),
        }
    }

    /// Checks the parameters: `N` in `2..=`[`MAX_MULTISINE_LEN`], harmonics below `N/2`,
    /// finite amplitudes and phases.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        if !(2..=MAX_MULTISINE_LEN as u32).contains(&self.len) {
            return Err(InvalidPrimitive {
                field: "multisine.len",
            });
        }
        for line in &self.lines {
            if line.harmonic == 0 || 2 * u32::from(line.harmonic) >= self.len {
                return Err(InvalidPrimitive {
                    field: "multisine.lines.harmonic",
                });
            }
            super::within(line.amplitude, -1e6, 1e6, "multisine.lines.amplitude")?;
            super::within(line.phase, -1e6, 1e6, "multisine.lines.phase")?;
        }
        Ok(())
    }

    /// `s_k` (`k` taken modulo `N`), with `libm`'s sine: the same bits on every target. The
    /// angle `h·k` is reduced modulo `N` in integers first, so the sine's argument stays below
    /// `2π + |φ|` and no large-argument reduction is needed.
    pub fn value(&self, k: usize) -> f64 {
        let len = u64::from(self.len.max(1));
        let k = k as u64 % len;
        let n = len as f64;
        self.lines.iter().fold(-0.0, |sum, line| {
            let turns = u64::from(line.harmonic) * k % len;
            sum + line.amplitude * libm::sin(TAU * turns as f64 / n + line.phase)
        })
    }

    /// Writes `s_k` for `k` in `from..from + table.len()` into `table` (the table of one
    /// period is filled in chunks this way, between control periods).
    pub fn fill(&self, from: usize, table: &mut [f64]) {
        for (i, slot) in table.iter_mut().enumerate() {
            *slot = self.value(from + i);
        }
    }
}
