//! Per-tick recording: the [`Sink`] trait the loop writes samples to.
//!
//! A sink may fail (a full disk, a closed socket); the loop keeps controlling the table — the
//! table's safety never depends on logging — and hands the first error back to the caller.
//!
//! Sinks here: [`Discard`] and, with the `alloc` feature, a `Vec` of samples. The
//! `twinworm-mcap` crate adds one that writes MCAP files (Foxglove, Python's `mcap`).

use crate::{controller::Output, supervisor::FaultCause};

/// One control period, as logged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<F> {
    /// Period index within the move, from 0.
    pub tick: u32,
    /// Target, counts.
    pub target: i64,
    /// Encoder reading, counts (the last good one after a read fault).
    pub counts: i64,
    /// What the controller computed (torque zeroed once a fault is latched).
    pub output: Output<F>,
    /// The latched fault, if any.
    pub fault: Option<FaultCause>,
}

/// Receives every sample of a move.
pub trait Sink<F> {
    /// Error of a failed write.
    type Error;
    /// Records one sample.
    fn record(&mut self, sample: &Sample<F>) -> Result<(), Self::Error>;
}

/// A sink that drops everything (the default for fast experiments).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Discard;

impl<F> Sink<F> for Discard {
    type Error = core::convert::Infallible;
    #[inline(always)]
    fn record(&mut self, _: &Sample<F>) -> Result<(), Self::Error> {
        Ok(())
    }
}

impl<F, S: Sink<F> + ?Sized> Sink<F> for &mut S {
    type Error = S::Error;
    fn record(&mut self, sample: &Sample<F>) -> Result<(), Self::Error> {
        S::record(self, sample)
    }
}

/// Keeps every sample in memory.
#[cfg(feature = "alloc")]
#[cfg_attr(docsrs, doc(cfg(feature = "alloc")))]
impl<F: Copy> Sink<F> for alloc::vec::Vec<Sample<F>> {
    type Error = core::convert::Infallible;
    fn record(&mut self, sample: &Sample<F>) -> Result<(), Self::Error> {
        self.push(*sample);
        Ok(())
    }
}
