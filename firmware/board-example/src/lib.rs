//! # Implementing twinworm's `Hardware` for a board
//!
//! A worked example of the one thing a user writes to run the controllers of
//! `twinworm-control` on their own board: an implementation of
//! [`Hardware<f32>`](twinworm_control::hw::Hardware) that reads the table's encoder and commands
//! its torque. It is split the way a real driver is:
//!
//! - [`encoder`]: a hardware timer in **quadrature-encoder mode** counts the encoder edges in a
//!   16- or 32-bit register that wraps; [`encoder::Encoder`] extends it to the multi-turn `i64`
//!   counts the controllers expect;
//! - [`dac`]: a **12-bit DAC** drives the servo amplifier; [`dac::TorqueDac`] turns N·m at the
//!   worm wheel into volts and then into a saturated code, and refuses NaN or infinite commands
//!   with [`ErrorKind::InvalidCommand`](twinworm_control::hw::ErrorKind::InvalidCommand);
//! - [`board::Board`]: the two together, implementing the trait;
//! - [`regs`]: the register block of the peripherals and their set-up. Here it is a **mock**
//!   made of plain cells (so it compiles and is tested on any host, without `unsafe`); on a real
//!   microcontroller the same two small traits, [`encoder::QuadratureCounter`] and
//!   [`dac::DacOutput`], are implemented on the chip's peripheral access crate (PAC) instead —
//!   three lines each, shown in their docs.
//!
//! The register layout and bit values follow the STM32F4 (TIM2..TIM5, DAC channel 1), a common
//! Cortex-M4F; other chips differ only in [`regs`].
//!
//! ```
//! use twinworm_board_example::{board::Board, dac::{Scale, TorqueDac}, encoder::Encoder, regs};
//! use twinworm_control::{Controller, fuzzy2, hw::Hardware, run::Runner};
//!
//! // The peripherals (a mock here; `pac::Peripherals::take()` on a real chip).
//! let tim = regs::Tim::default();
//! let dac = regs::Dac::default();
//!
//! // A 32-bit timer (TIM2) in encoder mode; DAC channel 1 behind an amplifier of
//! // 18 N·m per volt over ±10 V.
//! let encoder = Encoder::new(regs::TimCounter::<32>::init(&tim));
//! let torque = TorqueDac::new(regs::DacChannel1::init(&dac), Scale::default().build()?);
//! let mut board = Board::new(encoder, torque);
//!
//! // The table sits 50 counts short of the target: the controller pushes forward.
//! tim.cnt.write(u32::MAX - 49); // the counter wrapped below zero: −50 counts
//! let mut controller = fuzzy2::Config::<f32>::default().build().expect("default config is valid");
//! controller.set_target(0);
//! let tick = Runner::default().tick(&mut board, &mut controller);
//! assert_eq!((tick.counts, tick.fault), (-50, None));
//! assert!(dac.dhr12r1.read() > 2048, "positive torque: DAC code above mid-scale");
//! # Ok::<(), twinworm_board_example::dac::ScaleError>(())
//! ```
#![cfg_attr(not(test), no_std)]

pub mod board;
pub mod dac;
pub mod encoder;
pub mod regs;
