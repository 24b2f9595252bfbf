//! The model-based checks the supervisor runs beside its own rules: the fault
//! [monitor](crate::monitor) and the wheel-against-motor [cross-check](crate::crosscheck).
//!
//! This is the one place where the feature `monitor` decides what a supervisor carries. With
//! it, [`Checks`] holds a monitor (off unless one is given) and an optional cross-check, and
//! `Supervisor::with_monitor` and `Supervisor::with_crosscheck` set them. Without it,
//! [`Checks`] is zero-sized and finds nothing, so a board that does not use the checks carries
//! neither their state nor their code. Both have the same methods, so the supervisor's rules
//! are written once.

#[cfg(feature = "monitor")]
pub(super) use with_monitor::Checks;
#[cfg(not(feature = "monitor"))]
pub(super) use without_monitor::Checks;

#[cfg(feature = "monitor")]
mod with_monitor {
    use crate::{
        Real,
        crosscheck::CrossCheck,
        monitor::{Implausibility, Monitor},
        supervisor::{Limits, Supervisor},
    };

    /// The monitor and the cross-check, if any.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub(in crate::supervisor) struct Checks<F> {
        monitor: Monitor<F>,
        crosscheck: Option<CrossCheck>,
    }

    impl<F: Real> Checks<F> {
        /// No check: the monitor off, no cross-check.
        pub(in crate::supervisor) fn off() -> Self {
            Self {
                monitor: Monitor::off(),
                crosscheck: None,
            }
        }

        /// What the monitor finds implausible in a tick's reading and command.
        pub(in crate::supervisor) fn reading(
            &mut self,
            counts: i64,
            torque: F,
        ) -> Option<Implausibility> {
            self.monitor.check(counts, torque)
        }

        /// Whether the wheel and motor readings of a tick disagree (never without a
        /// cross-check).
        pub(in crate::supervisor) fn motor(
            &mut self,
            wheel: i64,
            motor: i64,
        ) -> Option<Implausibility> {
            self.crosscheck.as_mut().and_then(|c| c.check(wheel, motor))
        }

        /// Forgets the history of both.
        pub(in crate::supervisor) fn reset(&mut self) {
            self.monitor.reset();
            if let Some(c) = self.crosscheck.as_mut() {
                c.reset();
            }
        }
    }

    #[cfg_attr(docsrs, doc(cfg(feature = "monitor")))]
    impl<F: Real> Supervisor<F> {
        /// A healthy supervisor enforcing `limits` with `monitor` (built for the table's model
        /// by [`Monitor::new`]). Needs the feature `monitor` (its state stays out of boards
        /// that do not use it).
        pub const fn with_monitor(limits: Limits<F>, monitor: Monitor<F>) -> Self {
            Self::with_checks(
                limits,
                Checks {
                    monitor,
                    crosscheck: None,
                },
            )
        }

        /// This supervisor with the wheel-against-motor encoder check `crosscheck` (a drive
        /// whose motor has its own encoder; see [`crate::crosscheck`]). Needs the feature
        /// `monitor`.
        #[must_use]
        pub const fn with_crosscheck(mut self, crosscheck: CrossCheck) -> Self {
            self.checks.crosscheck = Some(crosscheck);
            self
        }
    }
}

#[cfg(not(feature = "monitor"))]
mod without_monitor {
    use crate::monitor::Implausibility;
    use core::marker::PhantomData;

    /// No checks: the feature `monitor` is off.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub(in crate::supervisor) struct Checks<F>(PhantomData<F>);

    impl<F> Checks<F> {
        /// No check.
        pub(in crate::supervisor) const fn off() -> Self {
            Self(PhantomData)
        }

        /// Nothing is implausible without the monitor.
        pub(in crate::supervisor) fn reading(
            &mut self,
            _counts: i64,
            _torque: F,
        ) -> Option<Implausibility> {
            None
        }

        /// Nothing disagrees without the cross-check.
        pub(in crate::supervisor) fn motor(
            &mut self,
            _wheel: i64,
            _motor: i64,
        ) -> Option<Implausibility> {
            None
        }

        /// Nothing to forget.
        pub(in crate::supervisor) fn reset(&mut self) {}
    }
}

#[cfg(test)]
mod tests {
    use super::Checks;
    use crate::monitor::Monitor;

    /// Without the feature `monitor` a supervisor carries nothing for the checks; with it, the
    /// monitor's state.
    #[test]
    fn the_checks_take_no_space_without_the_feature() {
        let size = core::mem::size_of::<Checks<f32>>();
        if cfg!(feature = "monitor") {
            assert!(size >= core::mem::size_of::<Monitor<f32>>(), "{size}");
        } else {
            assert_eq!(size, 0);
        }
        let mut off = Checks::<f32>::off();
        assert_eq!((off.reading(0, 1.0), off.motor(0, 1_000_000)), (None, None));
    }
}
