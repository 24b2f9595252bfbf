//! The peripherals' registers: a mock register block, and the set-up a real chip needs.
//!
//! A peripheral access crate (PAC) gives each peripheral as a struct of volatile registers at a
//! fixed address. This module mirrors the few registers of an STM32F4 general-purpose timer
//! (TIM2..TIM5) and of its DAC that the driver touches, as plain [`Cell`]s, so the driver and
//! its set-up compile and run on any host, in tests and CI, without `unsafe`. The register
//! names, the order of the writes and the bit values are the ones of the reference manual
//! (RM0090, §18 "TIM2 to TIM5", §14 "DAC"); port them to your chip's PAC one for one.
//!
//! Not shown, because it is chip-wide rather than driver code: enabling the peripheral clocks
//! (RCC `APB1ENR`: `TIM2EN`, `DACEN`) and routing the pins (encoder A/B to the timer's CH1/CH2
//! in alternate-function mode, the DAC pin in analog mode).

use crate::{dac::DacOutput, encoder::QuadratureCounter};
use core::cell::Cell;

/// One 32-bit memory-mapped register (mock: a [`Cell`]; a PAC uses a volatile cell).
#[derive(Debug, Default)]
pub struct Reg(Cell<u32>);

impl Reg {
    /// A register holding `value`.
    pub const fn new(value: u32) -> Self {
        Self(Cell::new(value))
    }
    /// Reads the register.
    pub fn read(&self) -> u32 {
        self.0.get()
    }
    /// Writes the register.
    pub fn write(&self, value: u32) {
        self.0.set(value);
    }
    /// Read-modify-write.
    pub fn modify(&self, f: impl FnOnce(u32) -> u32) {
        self.write(f(self.read()));
    }
}

/// The registers of a general-purpose timer that encoder mode uses (STM32F4 TIMx subset).
#[derive(Debug, Default)]
pub struct Tim {
    /// Control register 1 (`CEN` starts the counter).
    pub cr1: Reg,
    /// Slave mode control register (`SMS` selects encoder mode).
    pub smcr: Reg,
    /// Capture/compare mode register 1 (input mapping and filters of CH1/CH2).
    pub ccmr1: Reg,
    /// Capture/compare enable register (input polarities).
    pub ccer: Reg,
    /// The counter: the encoder position modulo `2^BITS`.
    pub cnt: Reg,
    /// Auto-reload register: the counter wraps after it.
    pub arr: Reg,
}

/// The registers of DAC channel 1 that the driver uses (STM32F4 DAC subset).
#[derive(Debug, Default)]
pub struct Dac {
    /// Control register (`EN1` enables channel 1).
    pub cr: Reg,
    /// Channel 1 12-bit right-aligned data holding register.
    pub dhr12r1: Reg,
}

/// Bit values used by the set-up (RM0090).
pub mod bits {
    /// `TIMx_CR1.CEN`: counter enable.
    pub const CR1_CEN: u32 = 1 << 0;
    /// `TIMx_SMCR.SMS = 0b011`: encoder mode 3, count on every edge of TI1 and TI2 (×4).
    pub const SMCR_SMS_ENCODER_MODE_3: u32 = 0b011;
    /// `TIMx_CCMR1.CC1S = 0b01`: IC1 mapped on TI1.
    pub const CCMR1_CC1S_TI1: u32 = 0b01 << 0;
    /// `TIMx_CCMR1.CC2S = 0b01`: IC2 mapped on TI2.
    pub const CCMR1_CC2S_TI2: u32 = 0b01 << 8;
    /// `TIMx_CCMR1.IC1F = IC2F = 0b0011`: digital filter, 8 samples at f_CK_INT, against
    /// glitches on long encoder cables.
    pub const CCMR1_IC_FILTER_8: u32 = (0b0011 << 4) | (0b0011 << 12);
    /// `TIMx_CCER`: `CC1P = CC2P = 0`, both inputs non-inverted (swap A/B or set one bit to
    /// reverse the counting direction).
    pub const CCER_NON_INVERTED: u32 = 0;
    /// `DAC_CR.EN1`: channel 1 enable (output buffer on, no trigger: a write to `DHR12R1`
    /// reaches the pin one APB clock later).
    pub const DAC_CR_EN1: u32 = 1 << 0;
}

/// A timer in encoder mode as a [`QuadratureCounter`] of `BITS` bits (32 for TIM2/TIM5,
/// 16 for TIM3/TIM4).
#[derive(Debug, Clone, Copy)]
pub struct TimCounter<'a, const BITS: u32> {
    tim: &'a Tim,
}

impl<'a, const BITS: u32> TimCounter<'a, BITS> {
    /// Puts the timer in quadrature-encoder mode, full range, and starts it.
    ///
    /// ```
    /// use twinworm_board_example::regs::{Tim, TimCounter, bits};
    /// let tim = Tim::default();
    /// let _counter = TimCounter::<16>::init(&tim);
    /// assert_eq!(tim.arr.read(), 0xFFFF);
    /// assert_eq!(tim.smcr.read() & 0b111, bits::SMCR_SMS_ENCODER_MODE_3);
    /// assert_eq!(tim.cr1.read() & bits::CR1_CEN, bits::CR1_CEN);
    /// ```
    pub fn init(tim: &'a Tim) -> Self {
        const { assert!(BITS == 16 || BITS == 32, "STM32 timers have 16 or 32 bits") };
        // Stop the counter while reconfiguring it.
        tim.cr1.modify(|v| v & !bits::CR1_CEN);
        tim.ccmr1
            .write(bits::CCMR1_CC1S_TI1 | bits::CCMR1_CC2S_TI2 | bits::CCMR1_IC_FILTER_8);
        tim.ccer.write(bits::CCER_NON_INVERTED);
        tim.smcr
            .modify(|v| (v & !0b111) | bits::SMCR_SMS_ENCODER_MODE_3);
        // Wrap at the full register width, so that the wrap extension is a plain subtraction.
        tim.arr.write(if BITS == 32 {
            u32::MAX
        } else {
            (1 << BITS) - 1
        });
        tim.cnt.write(0);
        tim.cr1.modify(|v| v | bits::CR1_CEN);
        Self { tim }
    }
}

impl<const BITS: u32> QuadratureCounter for TimCounter<'_, BITS> {
    const BITS: u32 = BITS;
    fn count(&self) -> u32 {
        self.tim.cnt.read()
    }
}

/// DAC channel 1 as a [`DacOutput`].
#[derive(Debug, Clone, Copy)]
pub struct DacChannel1<'a> {
    dac: &'a Dac,
}

impl<'a> DacChannel1<'a> {
    /// Enables channel 1 and sets it to mid-scale (zero volts at the amplifier, zero torque)
    /// before the amplifier is enabled.
    ///
    /// ```
    /// use twinworm_board_example::regs::{Dac, DacChannel1, bits};
    /// let dac = Dac::default();
    /// let _ch1 = DacChannel1::init(&dac);
    /// assert_eq!((dac.cr.read(), dac.dhr12r1.read()), (bits::DAC_CR_EN1, 2048));
    /// ```
    pub fn init(dac: &'a Dac) -> Self {
        dac.dhr12r1.write(2048);
        dac.cr.modify(|v| v | bits::DAC_CR_EN1);
        Self { dac }
    }
}

impl DacOutput for DacChannel1<'_> {
    fn write_code(&mut self, code: u16) {
        self.dac
            .dhr12r1
            .write(u32::from(code & crate::dac::MAX_CODE));
    }
}
