//! The board of the controller images: an STM32F4's TIM2 (quadrature encoder) and DAC
//! register blocks, and the board example's `Hardware` over them.
//!
//! QEMU's mps2-an386 has neither an STM32 timer nor a DAC, so the register blocks are statics
//! in RAM laid out like the STM32F4's, and the image moves the encoder counter itself after
//! each tick ([`crate::stimulus`]), as the quadrature decoder would. A real board reads the
//! chip's registers instead: `firmware/stm32f4-rtic` is that application.

use core::sync::atomic::{AtomicU32, Ordering::Relaxed};
use twinworm_board_example::{
    board::Board,
    dac::{DacOutput, Scale, TorqueDac},
    encoder::{Encoder, QuadratureCounter},
    regs::bits,
};

/// One 32-bit register. On QEMU it is RAM; an `AtomicU32` accessed `Relaxed` compiles to one
/// `ldr` or `str`, as a volatile register access does, and can be shared with the interrupt
/// without `unsafe`. A board uses its PAC's registers instead.
#[repr(transparent)]
pub struct Reg(AtomicU32);

impl Reg {
    const fn new(value: u32) -> Self {
        Self(AtomicU32::new(value))
    }
    /// Reads the register.
    #[inline(always)]
    pub fn read(&self) -> u32 {
        self.0.load(Relaxed)
    }
    /// Writes the register.
    #[inline(always)]
    pub fn write(&self, value: u32) {
        self.0.store(value, Relaxed);
    }
    /// Read-modify-write (not atomic as a whole; only the thread writes it, at set-up).
    pub fn modify(&self, f: impl FnOnce(u32) -> u32) {
        self.write(f(self.read()));
    }
}

/// A general-purpose timer, STM32F4 TIM2 layout (RM0090 §18.4, offsets 0x00..=0x2C).
#[repr(C)]
#[allow(missing_docs)]
pub struct Tim {
    pub cr1: Reg,
    pub cr2: Reg,
    pub smcr: Reg,
    pub dier: Reg,
    pub sr: Reg,
    pub egr: Reg,
    pub ccmr1: Reg,
    pub ccmr2: Reg,
    pub ccer: Reg,
    pub cnt: Reg,
    pub psc: Reg,
    pub arr: Reg,
}

/// The DAC, STM32F4 layout up to channel 1's 12-bit right-aligned holding register
/// (RM0090 §14.5, offsets 0x00..=0x08).
#[repr(C)]
#[allow(missing_docs)]
pub struct Dac {
    pub cr: Reg,
    pub swtrigr: Reg,
    pub dhr12r1: Reg,
}

// A constant on purpose: every use is a fresh register (the point of interior mutability
// here is the register, not the constant).
#[allow(clippy::declare_interior_mutable_const)]
const ZERO: Reg = Reg::new(0);

/// TIM2 (32-bit counter) in quadrature-encoder mode.
pub static TIM2: Tim = Tim {
    cr1: ZERO,
    cr2: ZERO,
    smcr: ZERO,
    dier: ZERO,
    sr: ZERO,
    egr: ZERO,
    ccmr1: ZERO,
    ccmr2: ZERO,
    ccer: ZERO,
    cnt: ZERO,
    psc: ZERO,
    arr: ZERO,
};

/// The DAC.
pub static DAC: Dac = Dac {
    cr: ZERO,
    swtrigr: ZERO,
    dhr12r1: ZERO,
};

/// TIM2's counter as the board example's [`QuadratureCounter`].
pub struct Tim2Counter(&'static Tim);

impl Tim2Counter {
    /// The set-up of `twinworm_board_example::regs::TimCounter::init`, on these registers.
    pub fn init(tim: &'static Tim) -> Self {
        tim.cr1.modify(|v| v & !bits::CR1_CEN);
        tim.ccmr1
            .write(bits::CCMR1_CC1S_TI1 | bits::CCMR1_CC2S_TI2 | bits::CCMR1_IC_FILTER_8);
        tim.ccer.write(bits::CCER_NON_INVERTED);
        tim.smcr
            .modify(|v| (v & !0b111) | bits::SMCR_SMS_ENCODER_MODE_3);
        tim.arr.write(u32::MAX);
        tim.cnt.write(0);
        tim.cr1.modify(|v| v | bits::CR1_CEN);
        Self(tim)
    }
}

impl QuadratureCounter for Tim2Counter {
    const BITS: u32 = 32;
    #[inline(always)]
    fn count(&self) -> u32 {
        self.0.cnt.read()
    }
}

/// DAC channel 1 as the board example's [`DacOutput`].
pub struct Dac1(&'static Dac);

impl Dac1 {
    /// Mid-scale (zero torque) first, then the channel on.
    pub fn init(dac: &'static Dac) -> Self {
        dac.dhr12r1.write(2048);
        dac.cr.modify(|v| v | bits::DAC_CR_EN1);
        Self(dac)
    }
}

impl DacOutput for Dac1 {
    #[inline(always)]
    fn write_code(&mut self, code: u16) {
        self.0.dhr12r1.write(u32::from(code & 0x0FFF));
    }
}

/// The board example's `Board` over [`TIM2`] and [`DAC`].
pub type RegisterBoard = Board<Tim2Counter, Dac1>;

/// Sets up [`TIM2`] and [`DAC`] and joins them with the default amplifier scale; `None` if
/// that scale is refused.
pub fn board() -> Option<RegisterBoard> {
    let conversion = Scale::default().build().ok()?;
    Some(Board::new(
        Encoder::new(Tim2Counter::init(&TIM2)),
        TorqueDac::new(Dac1::init(&DAC), conversion),
    ))
}
