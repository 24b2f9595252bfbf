//! [`Simulator`]: what the rigid and the compliant plant have in common, so that a controller
//! harness (a `Hardware` implementation, a benchmark loop) is written once for both.

use crate::compliant;
use crate::friction::Friction;
use crate::plant::Plant;

/// A simulated index table driven one control period at a time.
///
/// ```
/// use twinworm_plant::{Params, Plant, Simulator, compliant};
/// fn hold<S: Simulator>(sim: &mut S, torque: f64, periods: u32) -> i64 {
///     for _ in 0..periods {
///         Simulator::step(sim, torque);
///     }
///     sim.counts()
/// }
/// let mut rigid = Plant::new(Params::default(), 0)?;
/// let mut soft = compliant::Plant::new(compliant::Params::default(), 0)?;
/// assert!(hold(&mut rigid, 60.0, 20) > 0);
/// assert!(hold(&mut soft, 60.0, 20) > 0);
/// assert_eq!(rigid.time(), Simulator::time(&soft));
/// # Ok::<(), twinworm_plant::ParamError>(())
/// ```
pub trait Simulator {
    /// Holds `torque_nm` (N·m at the wheel, through the DAC and amplifier; NaN counts as 0)
    /// for one control period.
    fn step(&mut self, torque_nm: f64);
    /// The encoder reading at the end of the last period, counts.
    fn counts(&self) -> i64;
    /// Places the mechanism at rest at the wheel angle `theta_rad` (non-finite: ignored).
    fn reset_to(&mut self, theta_rad: f64);
    /// Starts a move: draws the per-move friction variation.
    fn begin_move(&mut self);
    /// Multiplies all friction by `factor` on top of the move variation.
    fn scale_friction(&mut self, factor: f64);
    /// Control period, s.
    fn period(&self) -> f64;
    /// Wheel angle of one encoder count, rad.
    fn rad_per_count(&self) -> f64;
    /// True wheel angle, rad.
    fn wheel_angle(&self) -> f64;
    /// True wheel velocity, rad/s.
    fn wheel_velocity(&self) -> f64;
    /// Simulated time, s.
    fn time(&self) -> f64;
    /// The motor-side encoder's reading and the wheel angle of one of its counts (rad), for a
    /// drive that has one; `None` (the default) for a table read at the wheel only.
    fn motor_counts(&self) -> Option<(i64, f64)> {
        None
    }
}

/// A simulator borrowed: drives the plant where it lies (for example inside the `Result` it
/// was built in), without moving it; on a microcontroller each move of a plant is a plant-sized
/// stack slot.
impl<S: Simulator + ?Sized> Simulator for &mut S {
    #[inline]
    fn step(&mut self, torque_nm: f64) {
        (**self).step(torque_nm);
    }
    #[inline]
    fn counts(&self) -> i64 {
        (**self).counts()
    }
    #[inline]
    fn reset_to(&mut self, theta_rad: f64) {
        (**self).reset_to(theta_rad);
    }
    #[inline]
    fn begin_move(&mut self) {
        (**self).begin_move();
    }
    #[inline]
    fn scale_friction(&mut self, factor: f64) {
        (**self).scale_friction(factor);
    }
    #[inline]
    fn period(&self) -> f64 {
        (**self).period()
    }
    #[inline]
    fn rad_per_count(&self) -> f64 {
        (**self).rad_per_count()
    }
    #[inline]
    fn wheel_angle(&self) -> f64 {
        (**self).wheel_angle()
    }
    #[inline]
    fn wheel_velocity(&self) -> f64 {
        (**self).wheel_velocity()
    }
    #[inline]
    fn time(&self) -> f64 {
        (**self).time()
    }
    #[inline]
    fn motor_counts(&self) -> Option<(i64, f64)> {
        (**self).motor_counts()
    }
}

impl<F: Friction> Simulator for Plant<F> {
    fn step(&mut self, torque_nm: f64) {
        Plant::step(self, torque_nm);
    }
    fn counts(&self) -> i64 {
        Plant::counts(self)
    }
    fn reset_to(&mut self, theta_rad: f64) {
        Plant::reset_to(self, theta_rad);
    }
    fn begin_move(&mut self) {
        Plant::begin_move(self);
    }
    fn scale_friction(&mut self, factor: f64) {
        Plant::scale_friction(self, factor);
    }
    fn period(&self) -> f64 {
        Plant::period(self)
    }
    fn rad_per_count(&self) -> f64 {
        Plant::rad_per_count(self)
    }
    fn wheel_angle(&self) -> f64 {
        self.state().theta
    }
    fn wheel_velocity(&self) -> f64 {
        self.state().omega
    }
    fn time(&self) -> f64 {
        Plant::time(self)
    }
}

impl Simulator for compliant::Plant {
    fn step(&mut self, torque_nm: f64) {
        compliant::Plant::step(self, torque_nm);
    }
    fn counts(&self) -> i64 {
        compliant::Plant::counts(self)
    }
    fn reset_to(&mut self, theta_rad: f64) {
        compliant::Plant::reset_to(self, theta_rad);
    }
    fn begin_move(&mut self) {
        compliant::Plant::begin_move(self);
    }
    fn scale_friction(&mut self, factor: f64) {
        compliant::Plant::scale_friction(self, factor);
    }
    fn period(&self) -> f64 {
        compliant::Plant::period(self)
    }
    fn rad_per_count(&self) -> f64 {
        compliant::Plant::rad_per_count(self)
    }
    fn wheel_angle(&self) -> f64 {
        compliant::Plant::wheel_angle(self)
    }
    fn wheel_velocity(&self) -> f64 {
        self.velocities()[2]
    }
    fn time(&self) -> f64 {
        compliant::Plant::time(self)
    }
    fn motor_counts(&self) -> Option<(i64, f64)> {
        compliant::Plant::motor_counts(self).zip(self.motor_rad_per_count())
    }
}
