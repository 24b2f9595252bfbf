//! The interface every controller implements, and the output of one tick.

use crate::{Real, axis::Saturation};

/// Everything one control tick computed, for logs, plots and tests.
///
/// `torque = p + d + i` before saturation (and before the PD family's optional torque
/// filter, which makes `torque` the filtered command); the saturated command is `torque`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output<F> {
    /// Torque command after saturation, N·m at the wheel.
    pub torque: F,
    /// Position error `target − position`, rad.
    pub error: F,
    /// Velocity estimate, rad/s.
    pub velocity: F,
    /// Proportional term, N·m.
    pub p: F,
    /// Derivative term (on the measurement), N·m.
    pub d: F,
    /// Integral term, N·m (0 for the PD family).
    pub i: F,
    /// Change of `Kp` made by the fuzzy rules in this tick, N·m/rad (0 when none).
    pub delta_kp: F,
    /// Proportional gain in force after this tick, N·m/rad.
    pub kp: F,
    /// Derivative gain in force after this tick, N·m·s/rad.
    pub kd: F,
    /// Whether the torque limit clipped the command.
    pub saturation: Saturation,
}

/// A position controller ticked once per control period.
///
/// Implementations are allocation-free and never panic; a NaN can only come out of
/// [`Controller::update`] if the configuration was built unchecked with NaN in it, and the
/// supervisor of [`crate::run`] latches a fault on it.
pub trait Controller<F: Real> {
    /// Starts a move to `target` counts. Gains adapted during the previous move are reset;
    /// the velocity estimate carries over (the table does not stop between calls).
    fn set_target(&mut self, target: i64);

    /// The target of the current move, counts.
    fn target(&self) -> i64;

    /// One control period: the encoder reads `counts`; returns the torque and its terms.
    fn update(&mut self, counts: i64) -> Output<F>;
}

impl<F: Real, C: Controller<F> + ?Sized> Controller<F> for &mut C {
    fn set_target(&mut self, target: i64) {
        C::set_target(self, target);
    }
    fn target(&self) -> i64 {
        C::target(self)
    }
    fn update(&mut self, counts: i64) -> Output<F> {
        C::update(self, counts)
    }
}
