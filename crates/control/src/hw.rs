//! The hardware boundary: read encoder counts, write a torque command.
//!
//! Modelled on `embedded-hal`: an [`ErrorType`] supertrait whose error reports an
//! [`ErrorKind`], two required methods, and a forwarding implementation for `&mut T`, so a
//! controller loop can borrow a board as well as own it. One controller code path drives the
//! simulator (with `Error = Infallible`), a mock in tests, and a real board.
//!
//! Semantics of one control period, the same for every implementation:
//! 1. [`Hardware::read_counts`] samples the encoder (counts, multi-turn, `i64`);
//! 2. the controller computes a torque;
//! 3. [`Hardware::write_torque`] applies it (N·m at the worm wheel) and holds it until the next
//!    write. On the simulator this write advances the plant by one period.
//!
//! ```
//! use core::convert::Infallible;
//! use twinworm_control::hw::{ErrorType, Hardware};
//!
//! /// A board whose encoder always reads 42 and whose DAC is a variable.
//! struct Board { dac: f32 }
//! impl ErrorType for Board { type Error = Infallible; }
//! impl Hardware<f32> for Board {
//!     fn read_counts(&mut self) -> Result<i64, Infallible> { Ok(42) }
//!     fn write_torque(&mut self, torque_nm: f32) -> Result<(), Infallible> {
//!         self.dac = torque_nm;
//!         Ok(())
//!     }
//! }
//! let mut board = Board { dac: 1.0 };
//! assert_eq!(board.read_counts()?, 42);
//! board.stop()?;
//! assert_eq!(board.dac, 0.0);
//! # Ok::<(), Infallible>(())
//! ```

pub mod fault;
pub mod mock;

use crate::Real;
use core::convert::Infallible;

/// What went wrong at the hardware boundary, independent of the board.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ErrorKind {
    /// The encoder could not be read (bus error, counter fault, lost index).
    Encoder,
    /// The actuator refused or failed the command (DAC bus error, amplifier fault).
    Actuator,
    /// The command was not a finite torque (NaN or infinity) and was refused.
    InvalidCommand,
    /// Any other failure.
    Other,
}

impl core::fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Encoder => "encoder read failed",
            Self::Actuator => "actuator write failed",
            Self::InvalidCommand => "torque command is not finite",
            Self::Other => "hardware error",
        })
    }
}

impl core::error::Error for ErrorKind {}

/// A hardware error: anything that can say which [`ErrorKind`] it is.
pub trait Error: core::fmt::Debug {
    /// The board-independent kind of this error.
    fn kind(&self) -> ErrorKind;
}

impl Error for Infallible {
    fn kind(&self) -> ErrorKind {
        match *self {}
    }
}

impl Error for ErrorKind {
    fn kind(&self) -> ErrorKind {
        *self
    }
}

/// The error type of a piece of hardware.
pub trait ErrorType {
    /// Error returned by every fallible operation.
    type Error: Error;
}

impl<T: ErrorType + ?Sized> ErrorType for &mut T {
    type Error = T::Error;
}

/// An index table as the controller sees it: an encoder and a torque actuator.
///
/// `F` is the float type of the torque command (`f32` on a microcontroller, `f64` on a host).
pub trait Hardware<F: Real>: ErrorType {
    /// Reads the encoder position in counts (multi-turn, monotonic with the wheel angle).
    fn read_counts(&mut self) -> Result<i64, Self::Error>;

    /// Applies `torque_nm` (N·m at the worm wheel) until the next write.
    ///
    /// Implementations refuse a non-finite command with an error of kind
    /// [`ErrorKind::InvalidCommand`]; they may saturate finite commands to their range.
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error>;

    /// Brings the actuator to zero torque by the most direct means the board has.
    ///
    /// The loop calls it on every fault. A board with an amplifier enable line should drop
    /// it here, so the stop does not depend on the command path that may have failed; the
    /// default writes a zero command.
    ///
    /// **Zero torque is not a brake.** With no torque the wheel keeps its momentum and coasts
    /// until friction stops it: on the simulated table, a read error 10 ms into a 1° move
    /// leaves the wheel running on for more than a thousand counts, past its target. This
    /// method is also the braking path: a board with a holding brake, or an amplifier that
    /// can short the motor windings (dynamic braking), should engage it here, after removing
    /// the drive torque, and say so in its documentation. It must not fail on a board whose
    /// command path is already broken, so prefer a separate output line to the torque DAC.
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.write_torque(F::zero())
    }

    /// Enables the actuator again after [`Hardware::stop`] (the amplifier enable, a released
    /// brake), before a new job commands torque. The default does nothing (hardware whose
    /// stop only writes zero). Never called while a fault is latched: a board re-arms only
    /// when the application clears it.
    fn arm(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Reads the motor-side encoder, for a board that has one (most servo motors carry an
    /// encoder on their shaft): its position in its own counts, multi-turn, increasing with
    /// the wheel angle. `None`, the default, for a table read at the wheel only.
    ///
    /// The controllers never use it; the laboratory's drive identification does, to see the
    /// rotor move against the wheel (the chain's stiffness, inertia split and clutch dead band
    /// are not observable from the wheel encoder alone). Read it in the same period as
    /// [`Hardware::read_counts`], before the torque is written.
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        None
    }
}

impl<F: Real, T: Hardware<F> + ?Sized> Hardware<F> for &mut T {
    #[inline]
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        T::read_counts(self)
    }
    #[inline]
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error> {
        T::write_torque(self, torque_nm)
    }
    #[inline]
    fn stop(&mut self) -> Result<(), Self::Error> {
        T::stop(self)
    }
    #[inline]
    fn arm(&mut self) -> Result<(), Self::Error> {
        T::arm(self)
    }
    #[inline]
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        T::read_motor_counts(self)
    }
}

/// A disturbance that test hardware can apply to the mechanism it stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Disturbance {
    /// Multiply every friction level (static and dynamic) by this factor from now on.
    FrictionScale(f64),
}

/// Hardware that can be disturbed on purpose (simulator, mock): used by
/// [`fault::FaultInjector`] to inject a sudden friction jump.
pub trait Disturb {
    /// Applies `disturbance` from the next period on.
    fn disturb(&mut self, disturbance: Disturbance);
}

impl<T: Disturb + ?Sized> Disturb for &mut T {
    fn disturb(&mut self, disturbance: Disturbance) {
        T::disturb(self, disturbance);
    }
}
