//! An in-memory expectation mock of [`Hardware`]: the test lists the transactions it expects,
//! the controller runs, and [`Mock::done`] says whether every expectation was met.
//!
//! Nothing here panics: an unexpected call returns an error to the code under test and is
//! remembered, so `done()` reports the first mismatch.
//!
//! ```
//! use twinworm_control::hw::{Hardware, mock::{Mock, Transaction}};
//!
//! let expected = [Transaction::read(100), Transaction::write(2.5f64)];
//! let mut hw = Mock::new(&expected);
//! assert_eq!(hw.read_counts()?, 100);
//! hw.write_torque(2.5)?;
//! hw.done()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::{Disturb, Disturbance, ErrorKind, ErrorType, Hardware};
use crate::Real;

/// One expected call and the answer the mock gives to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transaction<F> {
    /// Expect `read_counts`; answer with this result.
    Read(Result<i64, ErrorKind>),
    /// Expect `write_torque` with a command within `tolerance` of `torque` (N·m); answer
    /// with `result`.
    Write {
        /// Expected command, N·m.
        torque: F,
        /// Accepted absolute deviation, N·m.
        tolerance: F,
        /// Answer to the call.
        result: Result<(), ErrorKind>,
    },
}

impl<F: Real> Transaction<F> {
    /// A successful read returning `counts`.
    pub const fn read(counts: i64) -> Self {
        Self::Read(Ok(counts))
    }
    /// A successful write of exactly `torque` N·m.
    pub fn write(torque: F) -> Self {
        Self::Write {
            torque,
            tolerance: F::zero(),
            result: Ok(()),
        }
    }
    /// A successful write of `torque` N·m within `tolerance`.
    pub fn write_near(torque: F, tolerance: F) -> Self {
        Self::Write {
            torque,
            tolerance,
            result: Ok(()),
        }
    }
}

/// What did not go as expected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mismatch<F> {
    /// Call number `index` was a read, but a write was expected (or nothing).
    UnexpectedRead {
        /// Zero-based index of the call.
        index: usize,
    },
    /// Call number `index` wrote `torque`, which was not expected there.
    UnexpectedWrite {
        /// Zero-based index of the call.
        index: usize,
        /// The command written, N·m.
        torque: F,
    },
    /// Only `consumed` of `expected` transactions happened.
    Unfinished {
        /// Transactions that happened.
        consumed: usize,
        /// Transactions expected.
        expected: usize,
    },
}

impl<F: core::fmt::Debug> core::fmt::Display for Mismatch<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::UnexpectedRead { index } => write!(f, "call {index}: unexpected read"),
            Self::UnexpectedWrite { index, torque } => {
                write!(f, "call {index}: unexpected write of {torque:?} N·m")
            }
            Self::Unfinished { consumed, expected } => {
                write!(f, "only {consumed} of {expected} expected calls happened")
            }
        }
    }
}

impl<F: core::fmt::Debug> core::error::Error for Mismatch<F> {}

/// Expectation mock over a borrowed list of transactions (no allocation).
#[derive(Debug, Clone)]
pub struct Mock<'a, F> {
    expected: &'a [Transaction<F>],
    next: usize,
    mismatch: Option<Mismatch<F>>,
    last_disturbance: Option<Disturbance>,
}

impl<'a, F: Real> Mock<'a, F> {
    /// A mock that expects exactly `expected`, in order.
    pub const fn new(expected: &'a [Transaction<F>]) -> Self {
        Self {
            expected,
            next: 0,
            mismatch: None,
            last_disturbance: None,
        }
    }

    /// `Ok` when every expected transaction happened and nothing else did.
    pub fn done(&self) -> Result<(), Mismatch<F>> {
        if let Some(m) = self.mismatch {
            return Err(m);
        }
        if self.next != self.expected.len() {
            return Err(Mismatch::Unfinished {
                consumed: self.next,
                expected: self.expected.len(),
            });
        }
        Ok(())
    }

    /// The last disturbance applied through [`Disturb`], if any.
    pub fn last_disturbance(&self) -> Option<Disturbance> {
        self.last_disturbance
    }

    fn fail(&mut self, m: Mismatch<F>) -> ErrorKind {
        self.mismatch.get_or_insert(m);
        ErrorKind::Other
    }
}

impl<F: Real> ErrorType for Mock<'_, F> {
    type Error = ErrorKind;
}

impl<F: Real> Hardware<F> for Mock<'_, F> {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        let index = self.next;
        match self.expected.get(index) {
            Some(Transaction::Read(answer)) if self.mismatch.is_none() => {
                self.next += 1;
                *answer
            }
            _ => Err(self.fail(Mismatch::UnexpectedRead { index })),
        }
    }

    fn write_torque(&mut self, torque_nm: F) -> Result<(), ErrorKind> {
        let index = self.next;
        match self.expected.get(index) {
            Some(&Transaction::Write {
                torque,
                tolerance,
                result,
            }) if self.mismatch.is_none() && (torque_nm - torque).abs() <= tolerance => {
                self.next += 1;
                result
            }
            _ => Err(self.fail(Mismatch::UnexpectedWrite {
                index,
                torque: torque_nm,
            })),
        }
    }
}

impl<F> Disturb for Mock<'_, F> {
    fn disturb(&mut self, disturbance: Disturbance) {
        self.last_disturbance = Some(disturbance);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_an_unexpected_write_with_its_value() {
        let expected = [Transaction::read(1)];
        let mut hw = Mock::new(&expected);
        assert_eq!(hw.read_counts(), Ok(1));
        assert_eq!(hw.write_torque(3.0f64), Err(ErrorKind::Other));
        assert_eq!(
            hw.done(),
            Err(Mismatch::UnexpectedWrite {
                index: 1,
                torque: 3.0
            })
        );
    }

    #[test]
    fn reports_unfinished_expectations() {
        let expected = [Transaction::read(1), Transaction::<f32>::write(0.0)];
        let mut hw = Mock::new(&expected);
        assert_eq!(hw.read_counts(), Ok(1));
        assert_eq!(
            hw.done(),
            Err(Mismatch::Unfinished {
                consumed: 1,
                expected: 2
            })
        );
    }

    #[test]
    fn write_tolerance_is_absolute() {
        let expected = [Transaction::write_near(1.0f64, 0.01)];
        let mut hw = Mock::new(&expected);
        assert_eq!(hw.write_torque(1.005), Ok(()));
        assert_eq!(hw.done(), Ok(()));
    }

    #[test]
    fn scripted_errors_reach_the_caller() {
        let expected = [Transaction::<f64>::Read(Err(ErrorKind::Encoder))];
        let mut hw = Mock::new(&expected);
        assert_eq!(hw.read_counts(), Err(ErrorKind::Encoder));
        assert_eq!(hw.done(), Ok(()));
    }
}
