//! Torque command to a 12-bit DAC code.
//!
//! The chain of the plant model (docs/design.md §3.2): torque at the worm wheel `u` (N·m) →
//! amplifier input `V = u / (N·K)` volts → DAC code. A 12-bit DAC behind a bipolar output
//! stage spans `±V_fs` with offset binary: code 0 is `−V_fs`, code 4095 is `+V_fs`, and zero
//! volts falls between 2047 and 2048 (the simulated DAC of the plant model instead puts 0 V
//! exactly at code 2048, one code being 20 V/4096; a real board follows its converter's data
//! sheet, as here). So
//!
//! ```text
//! code = round(2047.5 · (1 + u / (N·K·V_fs)))   clamped into 0..=4095
//! ```
//!
//! With the defaults, `N·K = 18 N·m/V` and `V_fs = 10 V`, the code range spans ±180 N·m, one
//! code is 0.088 N·m, and a command beyond the range saturates at the end code. A non-finite
//! command (NaN or ±∞) is refused: the DAC keeps its previous code and the caller gets
//! [`ErrorKind::InvalidCommand`], which makes the loop's supervisor latch a fault and stop.
//!
//! The arithmetic uses compare-and-select, not `f32::min`/`max`, which on the Cortex-M4F are
//! calls to `fminf`/`fmaxf`.

use twinworm_control::hw::ErrorKind;

/// Largest code of a 12-bit DAC.
pub const MAX_CODE: u16 = 4095;

/// A DAC channel: the one register write the [`TorqueDac`] needs.
///
/// On a real chip, implement it on the PAC, e.g. for DAC channel 1 of an STM32F405 with the
/// `stm32f4` crate:
///
/// ```text
/// struct Dac1(stm32f4::stm32f405::DAC);
/// impl DacOutput for Dac1 {
///     fn write_code(&mut self, code: u16) {
///         self.0.dhr12r1.write(|w| w.dacc1dhr().bits(code));
///     }
/// }
/// ```
pub trait DacOutput {
    /// Outputs `code` (0..=4095, right-aligned 12 bits).
    fn write_code(&mut self, code: u16);
}

/// The analog scale of the actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Torque at the worm wheel per volt at the amplifier input, `N·K`, N·m/V. Default 18
    /// (90:1 gearing × 0.2 N·m/V at the motor).
    pub nm_per_volt: f32,
    /// Voltage at full-scale code, `V_fs` (the range is `±V_fs`), V. Default 10.
    pub full_scale_volts: f32,
}

impl Default for Scale {
    fn default() -> Self {
        Self {
            nm_per_volt: 18.0,
            full_scale_volts: 10.0,
        }
    }
}

/// A [`Scale`] field that is not a finite positive number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScaleError {
    /// The offending field.
    pub field: &'static str,
}

impl core::fmt::Display for ScaleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "`{}` must be finite and positive", self.field)
    }
}

impl core::error::Error for ScaleError {}

/// A validated [`Scale`], ready for the per-tick conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conversion {
    codes_per_nm: f32,
}

impl Scale {
    /// Checks the fields and precomputes the conversion.
    ///
    /// ```
    /// use twinworm_board_example::dac::Scale;
    /// let c = Scale::default().build()?;
    /// assert_eq!(c.code(0.0), 2048);
    /// assert_eq!(c.code(1e6), 4095);
    /// assert!(Scale { nm_per_volt: 0.0, ..Scale::default() }.build().is_err());
    /// # Ok::<(), twinworm_board_example::dac::ScaleError>(())
    /// ```
    pub fn build(self) -> Result<Conversion, ScaleError> {
        for (field, x) in [
            ("nm_per_volt", self.nm_per_volt),
            ("full_scale_volts", self.full_scale_volts),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(ScaleError { field });
            }
        }
        Ok(Conversion {
            codes_per_nm: HALF_RANGE / (self.nm_per_volt * self.full_scale_volts),
        })
    }
}

/// Half the code range: zero volts sits at code 2047.5.
const HALF_RANGE: f32 = MAX_CODE as f32 / 2.0;

impl Conversion {
    /// The saturated DAC code for a finite torque `torque_nm` (N·m at the wheel).
    ///
    /// A NaN maps to the mid-scale code; [`TorqueDac::write`] refuses it before calling this.
    pub fn code(&self, torque_nm: f32) -> u16 {
        let x = torque_nm * self.codes_per_nm + HALF_RANGE;
        let x = if x > MAX_CODE as f32 {
            MAX_CODE as f32
        } else {
            x
        };
        let x = if x < 0.0 { 0.0 } else { x };
        // Round half up; `as` saturates, and `x + 0.5` is within 0.5..=4095.5.
        (x + 0.5) as u16
    }
}

/// The torque actuator: a DAC channel and the scale of the analog chain behind it.
#[derive(Debug, Clone)]
pub struct TorqueDac<D> {
    dac: D,
    conversion: Conversion,
}

impl<D: DacOutput> TorqueDac<D> {
    /// Wraps a DAC channel (already enabled, e.g. by [`crate::regs::DacChannel1::init`]).
    pub fn new(dac: D, conversion: Conversion) -> Self {
        Self { dac, conversion }
    }

    /// Commands `torque_nm` (N·m at the wheel), saturating to the DAC's range.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidCommand`] for NaN or ±∞; the DAC keeps its previous code.
    pub fn write(&mut self, torque_nm: f32) -> Result<u16, ErrorKind> {
        if !torque_nm.is_finite() {
            return Err(ErrorKind::InvalidCommand);
        }
        let code = self.conversion.code(torque_nm);
        self.dac.write_code(code);
        Ok(code)
    }

    /// The conversion in force.
    pub fn conversion(&self) -> &Conversion {
        &self.conversion
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Last(Option<u16>);
    impl DacOutput for &mut Last {
        fn write_code(&mut self, code: u16) {
            self.0 = Some(code);
        }
    }

    fn conversion() -> Conversion {
        Scale::default().build().unwrap()
    }

    #[test]
    fn zero_torque_is_mid_scale_and_the_ends_are_the_full_range() {
        let c = conversion();
        assert_eq!(c.code(0.0), 2048);
        assert_eq!(c.code(180.0), 4095);
        assert_eq!(c.code(-180.0), 0);
    }

    #[test]
    fn codes_are_symmetric_about_zero_volts() {
        // Zero volts lies between codes 2047 and 2048, so ±u land on codes that add to 4095.
        let c = conversion();
        for u in [0.1, 1.0, 50.0, 179.0] {
            assert_eq!(c.code(u) + c.code(-u), MAX_CODE, "u = {u}");
        }
        assert_eq!(c.code(0.1), 2049); // one code is 180/2047.5 = 0.088 N·m
    }

    #[test]
    fn commands_beyond_the_range_saturate() {
        let c = conversion();
        assert_eq!(c.code(1_000.0), 4095);
        assert_eq!(c.code(f32::MAX), 4095);
        assert_eq!(c.code(-1_000.0), 0);
    }

    #[test]
    fn nan_and_infinity_are_refused_and_the_dac_keeps_its_code() {
        let mut last = Last::default();
        let mut dac = TorqueDac::new(&mut last, conversion());
        assert_eq!(dac.write(90.0), Ok(3071));
        assert_eq!(dac.write(f32::NAN), Err(ErrorKind::InvalidCommand));
        assert_eq!(dac.write(f32::INFINITY), Err(ErrorKind::InvalidCommand));
        assert_eq!(dac.write(f32::NEG_INFINITY), Err(ErrorKind::InvalidCommand));
        drop(dac);
        assert_eq!(last.0, Some(3071));
    }

    #[test]
    fn codes_are_monotonic_in_the_torque() {
        let c = conversion();
        let mut previous = 0;
        for k in -2_000..=2_000 {
            let code = c.code(k as f32 * 0.1);
            assert!(code >= previous);
            previous = code;
        }
    }

    #[test]
    fn invalid_scales_name_the_field() {
        let bad = Scale {
            full_scale_volts: f32::NAN,
            ..Scale::default()
        };
        assert_eq!(
            bad.build(),
            Err(ScaleError {
                field: "full_scale_volts"
            })
        );
        let bad = Scale {
            nm_per_volt: -1.0,
            ..Scale::default()
        };
        assert_eq!(
            bad.build(),
            Err(ScaleError {
                field: "nm_per_volt"
            })
        );
    }
}
