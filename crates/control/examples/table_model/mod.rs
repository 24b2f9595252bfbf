//! A small stand-in for the index table, behind the crate's `Hardware` trait, as a board
//! support crate would put its encoder and DAC behind it.
//!
//! The wheel is one rigid inertia with Coulomb and viscous friction and stiction:
//! `J·dω/dt = τ − b·ω − τ_f(ω, τ)`, integrated by semi-implicit Euler once per control
//! period (each torque write advances it by one period, as on the crate's simulator). While
//! the wheel is at rest, a torque below the breakaway level `τ_s` does not move it: that is
//! the nonlinear friction that leaves a plain PD short of its target.

use core::convert::Infallible;
use twinworm_control::hw::{Disturb, Disturbance, ErrorType, Hardware};

/// The modelled wheel (SI units at the worm wheel).
#[derive(Debug, Clone, Copy)]
pub struct TableModel {
    /// Inertia, kg·m² (the controllers' default design value).
    pub inertia: f64,
    /// Viscous friction, N·m·s/rad.
    pub viscous: f64,
    /// Coulomb (sliding) friction, N·m.
    pub coulomb: f64,
    /// Breakaway (static) friction, N·m.
    pub breakaway: f64,
    /// Control period, s.
    pub period: f64,
    /// Encoder resolution, rad per count.
    pub rad_per_count: f64,
    /// Wheel angle, rad.
    pub angle: f64,
    /// Wheel velocity, rad/s.
    pub velocity: f64,
    /// The last torque applied, N·m.
    pub torque: f64,
}

impl TableModel {
    /// A wheel at rest at `counts`, with friction of the order of the paper's table.
    pub fn at_counts(counts: i64) -> Self {
        let rad_per_count = core::f64::consts::TAU / 200_000.0;
        Self {
            inertia: 1.62,
            viscous: 2.0,
            coulomb: 4.0,
            breakaway: 6.0,
            period: 1e-3,
            rad_per_count,
            angle: counts as f64 * rad_per_count,
            velocity: 0.0,
            torque: 0.0,
        }
    }

    /// Whole encoder counts of the present angle (the encoder truncates towards −∞).
    pub fn counts(&self) -> i64 {
        (self.angle / self.rad_per_count).floor() as i64
    }

    /// Advances the wheel by one period under `torque` (N·m).
    fn step(&mut self, torque: f64) {
        self.torque = torque;
        // Stiction: at rest, torque under breakaway holds the wheel.
        if self.velocity == 0.0 && torque.abs() <= self.breakaway {
            return;
        }
        let direction = if self.velocity != 0.0 {
            self.velocity.signum()
        } else {
            torque.signum()
        };
        let friction = self.coulomb * direction + self.viscous * self.velocity;
        let next = self.velocity + self.period * (torque - friction) / self.inertia;
        // Friction cannot reverse the motion within a period: it stops the wheel.
        self.velocity = if next * direction < 0.0 { 0.0 } else { next };
        self.angle += self.period * self.velocity;
    }
}

impl ErrorType for TableModel {
    // The model never fails; the crate's fault injector adds failures around it.
    type Error = Infallible;
}

impl Hardware<f32> for TableModel {
    fn read_counts(&mut self) -> Result<i64, Infallible> {
        Ok(self.counts())
    }

    fn write_torque(&mut self, torque_nm: f32) -> Result<(), Infallible> {
        self.step(f64::from(torque_nm));
        Ok(())
    }
}

/// The fault injector's friction jump scales both friction levels.
impl Disturb for TableModel {
    fn disturb(&mut self, disturbance: Disturbance) {
        // `Disturbance` is non-exhaustive: a kind this model does not know changes nothing.
        if let Disturbance::FrictionScale(scale) = disturbance {
            self.coulomb *= scale;
            self.breakaway *= scale;
        }
    }
}
