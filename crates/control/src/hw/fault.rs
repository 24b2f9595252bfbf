//! A fault-injecting wrapper around any [`Hardware`], for testing how a control loop fails.
//!
//! The injector counts periods by encoder reads (one read per period) and, from the scheduled
//! period on, applies one [`Fault`]. Seeded faults make test runs repeatable.
//!
//! ```
//! use twinworm_control::hw::{ErrorKind, Error, Hardware, fault::{Fault, FaultInjector}};
//! use twinworm_control::hw::mock::{Mock, Transaction};
//!
//! let expected = [Transaction::read(7)];
//! let mut hw = FaultInjector::new(Mock::<f64>::new(&expected), Fault::ReadError, 1);
//! assert_eq!(hw.read_counts().ok(), Some(7)); // period 0: healthy
//! assert_eq!(hw.read_counts().map_err(|e| e.kind()), Err(ErrorKind::Encoder)); // period 1
//! ```

use super::{Disturb, Disturbance, Error, ErrorKind, ErrorType, Hardware};
use crate::Real;

/// The fault to inject.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Fault {
    /// Every encoder read fails with [`ErrorKind::Encoder`].
    ReadError,
    /// A dead actuator: every torque write, and every stop, fails with
    /// [`ErrorKind::Actuator`], and the table gets no torque (the wrapped hardware is
    /// stopped, so that a simulator's period still passes).
    WriteError,
    /// The encoder freezes at its last good reading (a slipped coupling, a dead counter).
    StuckEncoder,
    /// The command path between controller and DAC corrupts every torque to NaN; the
    /// driver refuses it with [`ErrorKind::InvalidCommand`] and nothing reaches the actuator.
    NanCommand,
    /// Friction jumps by this factor (a seizing bearing, a chip in the mesh), once.
    FrictionJump(f64),
    /// Every torque reaches the actuator negated (swapped motor phases, a sign flipped in
    /// the drive's configuration).
    ReversedMotor,
    /// Every reading is offset by this many counts (a burst of lost or extra counts, a
    /// corrupted counter).
    EncoderJump(i64),
}

impl Fault {
    /// The fault's name (`read-error`, `write-error`, `stuck-encoder`, `nan-command`,
    /// `friction-jump`, `reversed-motor`, `encoder-jump`), as the CLI and Python spell it.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::ReadError => "read-error",
            Self::WriteError => "write-error",
            Self::StuckEncoder => "stuck-encoder",
            Self::NanCommand => "nan-command",
            Self::FrictionJump(_) => "friction-jump",
            Self::ReversedMotor => "reversed-motor",
            Self::EncoderJump(_) => "encoder-jump",
        }
    }
}

/// Error of a [`FaultInjector`]: an injected fault or the wrapped hardware's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultError<E> {
    /// A fault the injector made up.
    Injected(ErrorKind),
    /// An error of the wrapped hardware.
    Inner(E),
}

impl<E: core::fmt::Debug> core::fmt::Display for FaultError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Injected(kind) => write!(f, "injected fault: {kind}"),
            Self::Inner(e) => write!(f, "{e:?}"),
        }
    }
}

impl<E: core::fmt::Debug> core::error::Error for FaultError<E> {}

impl<E: Error> Error for FaultError<E> {
    fn kind(&self) -> ErrorKind {
        match self {
            Self::Injected(kind) => *kind,
            Self::Inner(e) => e.kind(),
        }
    }
}

/// Wraps `H` and injects `fault` from period `at_period` (zero-based) on.
#[derive(Debug, Clone)]
pub struct FaultInjector<H> {
    inner: H,
    fault: Fault,
    at_period: u32,
    period: u32,
    reads: u32,
    last_good_counts: Option<i64>,
    jumped: bool,
}

impl<H> FaultInjector<H> {
    /// Injects `fault` into `inner` from period `at_period` (counted by encoder reads) on.
    pub const fn new(inner: H, fault: Fault, at_period: u32) -> Self {
        Self {
            inner,
            fault,
            at_period,
            period: 0,
            reads: 0,
            last_good_counts: None,
            jumped: false,
        }
    }

    /// Whether the fault is active in the current period.
    pub fn is_active(&self) -> bool {
        self.period >= self.at_period
    }

    /// The wrapped hardware.
    pub fn inner(&self) -> &H {
        &self.inner
    }

    /// Gives the wrapped hardware back.
    pub fn into_inner(self) -> H {
        self.inner
    }
}

impl<H: ErrorType> ErrorType for FaultInjector<H> {
    type Error = FaultError<H::Error>;
}

/// A disturbance from above passes through to the hardware below, so that injectors (and
/// the move's own, `sim::Options::fault`) stack.
impl<H: Disturb> Disturb for FaultInjector<H> {
    fn disturb(&mut self, disturbance: Disturbance) {
        self.inner.disturb(disturbance);
    }
}

impl<F: Real, H: Hardware<F> + Disturb> Hardware<F> for FaultInjector<H> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        // The first read is period 0; each further read starts the next period.
        if self.reads > 0 {
            self.period = self.period.saturating_add(1);
        }
        self.reads = self.reads.saturating_add(1);
        let active = self.is_active();
        if active && self.fault == Fault::ReadError {
            return Err(FaultError::Injected(ErrorKind::Encoder));
        }
        if let Fault::FrictionJump(scale) = self.fault
            && active
            && !self.jumped
        {
            self.inner.disturb(Disturbance::FrictionScale(scale));
            self.jumped = true;
        }
        let counts = self.inner.read_counts().map_err(FaultError::Inner)?;
        if active && self.fault == Fault::StuckEncoder {
            return Ok(*self.last_good_counts.get_or_insert(counts));
        }
        self.last_good_counts = Some(counts);
        match self.fault {
            Fault::EncoderJump(by) if active => Ok(counts.saturating_add(by)),
            _ => Ok(counts),
        }
    }

    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error> {
        let active = self.is_active();
        match self.fault {
            Fault::WriteError if active => Err(FaultError::Injected(ErrorKind::Actuator)),
            Fault::NanCommand if active => Err(FaultError::Injected(ErrorKind::InvalidCommand)),
            Fault::ReversedMotor if active => self
                .inner
                .write_torque(-torque_nm)
                .map_err(FaultError::Inner),
            _ => self
                .inner
                .write_torque(torque_nm)
                .map_err(FaultError::Inner),
        }
    }

    /// The stop path is separate from the command path (an amplifier disable): it works under
    /// every fault but a dead actuator, which fails it too, while the wrapped hardware is
    /// stopped all the same (a dead actuator gives no torque).
    fn stop(&mut self) -> Result<(), Self::Error> {
        if self.fault == Fault::WriteError && self.is_active() {
            let _ = self.inner.stop();
            return Err(FaultError::Injected(ErrorKind::Actuator));
        }
        self.inner.stop().map_err(FaultError::Inner)
    }

    fn arm(&mut self) -> Result<(), Self::Error> {
        self.inner.arm().map_err(FaultError::Inner)
    }

    /// The motor encoder is a separate sensor: the injected faults (all on the wheel encoder,
    /// the actuator or the mechanism) leave it alone.
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        self.inner
            .read_motor_counts()
            .map(|r| r.map_err(FaultError::Inner))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::mock::{Mock, Transaction};

    #[test]
    fn stuck_encoder_repeats_the_last_good_reading() {
        let expected = [
            Transaction::read(5),
            Transaction::read(6),
            Transaction::read(9),
        ];
        let mut hw = FaultInjector::new(Mock::<f64>::new(&expected), Fault::StuckEncoder, 1);
        assert_eq!(hw.read_counts(), Ok(5));
        assert_eq!(hw.read_counts(), Ok(5));
        assert_eq!(hw.read_counts(), Ok(5));
        assert_eq!(hw.inner().done(), Ok(()));
    }

    #[test]
    fn nan_command_is_refused_before_the_actuator() {
        let expected = [Transaction::read(0)];
        let mut hw = FaultInjector::new(Mock::new(&expected), Fault::NanCommand, 0);
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(
            hw.write_torque(1.0f32),
            Err(FaultError::Injected(ErrorKind::InvalidCommand))
        );
        assert_eq!(hw.inner().done(), Ok(()));
    }

    #[test]
    fn friction_jump_is_applied_once_at_its_period() {
        let expected = [
            Transaction::read(0),
            Transaction::read(0),
            Transaction::read(0),
        ];
        let mut hw = FaultInjector::new(Mock::<f64>::new(&expected), Fault::FrictionJump(3.0), 1);
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(hw.inner().last_disturbance(), None);
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(
            hw.inner().last_disturbance(),
            Some(Disturbance::FrictionScale(3.0))
        );
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(hw.inner().done(), Ok(()));
    }

    #[test]
    fn a_reversed_motor_negates_every_command_from_its_period() {
        let expected = [
            Transaction::read(0),
            Transaction::write(2.0),
            Transaction::read(0),
            Transaction::write(-3.0),
        ];
        let mut hw = FaultInjector::new(Mock::<f64>::new(&expected), Fault::ReversedMotor, 1);
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(hw.write_torque(2.0), Ok(()));
        assert_eq!(hw.read_counts(), Ok(0));
        assert_eq!(hw.write_torque(3.0), Ok(()));
        assert_eq!(hw.inner().done(), Ok(()));
    }

    #[test]
    fn an_encoder_jump_offsets_every_reading_from_its_period() {
        let expected = [
            Transaction::read(10),
            Transaction::read(11),
            Transaction::read(i64::MAX - 1),
        ];
        let mut hw = FaultInjector::new(Mock::<f64>::new(&expected), Fault::EncoderJump(40), 1);
        assert_eq!(hw.read_counts(), Ok(10));
        assert_eq!(hw.read_counts(), Ok(51));
        // Saturating, never an overflow.
        assert_eq!(hw.read_counts(), Ok(i64::MAX));
        assert_eq!(hw.inner().done(), Ok(()));
    }

    #[test]
    fn write_error_is_an_actuator_fault() {
        // The failed write reaches nothing; the failed stop still stops the hardware.
        let expected = [Transaction::write(0.0)];
        let mut hw = FaultInjector::new(Mock::new(&expected), Fault::WriteError, 0);
        assert_eq!(
            hw.write_torque(1.0f64).map_err(|e| e.kind()),
            Err(ErrorKind::Actuator)
        );
        assert_eq!(
            Hardware::<f64>::stop(&mut hw).map_err(|e| e.kind()),
            Err(ErrorKind::Actuator)
        );
        assert_eq!(hw.inner().done(), Ok(()));
    }
}
