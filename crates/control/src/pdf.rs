//! PDF (pseudo-derivative feedback, Phelan) with triple-pole tuning and anti-windup.
//!
//! `u = Ki·∫(r − y)dt − Kp·y − Kd·ω̂`: only the integrator sees the reference, so a step of
//! the target never kicks the proportional or derivative path. On the rigid wheel
//! `J·θ'' = u` the closed loop is `J·s³ + Kd·s² + Kp·s + Ki`; placing a triple real pole at
//! `−p` gives `Kd = 3J·p`, `Kp = 3J·p²`, `Ki = J·p³`.
//!
//! Positions `y` are measured from where the move started, so the integrator starts at zero
//! and holds `Kp·(y − y0)` plus the friction at the end of the move. Anti-windup: the
//! integrator stops while the command is saturated in the direction the error pushes, and
//! `|Ki·∫|` never exceeds `torque_limit + Kp·|r − y0|`, the most the loop can need.
//!
//! ```
//! use twinworm_control::{Controller, pdf};
//! let pdf = pdf::Config::<f64> { pole: 60.0, ..Default::default() }.build()?;
//! let j = pdf.config().inertia;
//! assert!((pdf.gains().kd - 3.0 * j * 60.0).abs() < 1e-9);
//! assert!((pdf.gains().ki - j * 60.0f64.powi(3)).abs() < 1e-6);
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```

use crate::{
    Real,
    axis::{Axis, ConfigError, Estimator, positive, saturate},
    controller::{Controller, Output},
};

/// Configuration of a PDF controller.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<F> {
    /// Inertia at the worm wheel, kg·m². Default 1.62.
    pub inertia: F,
    /// Triple closed-loop pole at `−pole`, rad/s. Default 60.
    pub pole: F,
    /// Timing, resolution and torque range.
    pub axis: Axis<F>,
}

impl<F: Real> Default for Config<F> {
    fn default() -> Self {
        Self {
            inertia: F::of(1.62),
            pole: F::of(60.0),
            axis: Axis::default(),
        }
    }
}

/// The three gains of a PDF loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<F> {
    /// Proportional (feedback) gain, N·m/rad.
    pub kp: F,
    /// Derivative (feedback) gain, N·m·s/rad.
    pub kd: F,
    /// Integral gain, N·m/(rad·s).
    pub ki: F,
}

impl<F: Real> Config<F> {
    /// Triple-pole gains `Kd = 3Jp`, `Kp = 3Jp²`, `Ki = Jp³`.
    pub fn gains(&self) -> Gains<F> {
        let three = F::of(3.0);
        let (j, p) = (self.inertia, self.pole);
        Gains {
            kp: three * j * p * p,
            kd: three * j * p,
            ki: j * p * p * p,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.axis.validate()?;
        positive("inertia", self.inertia)?;
        positive("pole", self.pole)?;
        Ok(())
    }

    /// Validates and builds the controller.
    pub fn build(self) -> Result<Pdf<F>, ConfigError> {
        self.validate()?;
        Ok(Pdf {
            gains: self.gains(),
            estimator: Estimator::new(&self.axis),
            config: self,
            target: 0,
            origin: None,
            integral: F::zero(),
        })
    }
}

/// A PDF controller (build it from [`Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pdf<F> {
    config: Config<F>,
    gains: Gains<F>,
    estimator: Estimator<F>,
    target: i64,
    /// Counts where the current move started (taken at its first update).
    origin: Option<i64>,
    /// `∫(r − y)dt`, rad·s.
    integral: F,
}

impl<F: Real> Pdf<F> {
    /// The configuration it was built from.
    pub fn config(&self) -> &Config<F> {
        &self.config
    }
    /// The gains in force.
    pub fn gains(&self) -> Gains<F> {
        self.gains
    }
}

impl<F: Real> Controller<F> for Pdf<F> {
    fn set_target(&mut self, target: i64) {
        self.target = target;
        self.origin = None;
        self.integral = F::zero();
    }

    fn target(&self) -> i64 {
        self.target
    }

    fn update(&mut self, counts: i64) -> Output<F> {
        let (error, velocity) = self.estimator.update(self.target, counts);
        let q = self.estimator.rad_per_count();
        let origin = *self.origin.get_or_insert(counts);
        let position = F::of_counts(counts.saturating_sub(origin)) * q;
        let Gains { kp, kd, ki } = self.gains;
        let limit = self.config.axis.torque_limit;
        let p = -(kp * position);
        let d = -(kd * velocity);

        // Integrate, but never past the point where the command saturates in the direction
        // the error pushes (clamping anti-windup): the integrator may reach the limit, and
        // unwinds at once when the error changes sign.
        let mut integral = self.integral + error * self.config.axis.period;
        let unclipped = ki * integral + p + d;
        if unclipped > limit && error > F::zero() {
            integral = self
                .integral
                .at_least((limit - p - d) / ki)
                .at_most(integral);
        } else if unclipped < -limit && error < F::zero() {
            integral = self
                .integral
                .at_most((-limit - p - d) / ki)
                .at_least(integral);
        }
        self.integral = integral;
        let reach = F::of_counts(self.target.saturating_sub(origin)).abs() * q;
        let bound = (limit + kp * reach) / ki;
        self.integral = self.integral.within(-bound, bound);

        let i = ki * self.integral;
        let (torque, saturation) = saturate(i + p + d, limit);
        Output {
            torque,
            error,
            velocity,
            p,
            d,
            i,
            delta_kp: F::zero(),
            kp,
            kd,
            saturation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frictionless wheel under PDF, integrated here independently in fine sub-steps.
    fn final_error_counts(pole: f64, target: i64) -> i64 {
        let cfg = Config {
            pole,
            ..Config::<f64>::default()
        };
        let mut pdf = cfg.build().unwrap();
        let q = cfg.axis.rad_per_count;
        let (mut theta, mut omega) = (0.0f64, 0.0f64);
        pdf.set_target(target);
        for _ in 0..3000 {
            let counts = (theta / q).floor() as i64;
            let u = pdf.update(counts).torque;
            for _ in 0..100 {
                let h = 1e-5;
                theta += omega * h + 0.5 * u / cfg.inertia * h * h;
                omega += u / cfg.inertia * h;
            }
        }
        target - (theta / q).floor() as i64
    }

    #[test]
    fn reaches_the_target_without_friction() {
        for target in [555, -555, 20] {
            assert!(
                final_error_counts(60.0, target).abs() <= 1,
                "target {target}"
            );
        }
    }

    #[test]
    fn a_target_step_kicks_neither_p_nor_d() {
        let mut pdf = Config::<f64>::default().build().unwrap();
        pdf.set_target(1000);
        let out = pdf.update(0);
        assert_eq!((out.p, out.d), (0.0, 0.0));
        assert!(out.i > 0.0);
    }

    #[test]
    fn integrator_stops_while_saturated_against_the_error() {
        let mut pdf = Config::<f64>::default().build().unwrap();
        pdf.set_target(10_000_000);
        let mut last = 0.0;
        for _ in 0..5000 {
            let out = pdf.update(0);
            last = out.i;
        }
        // Held at the wall, the integral term stays at the bound it needs, not beyond.
        assert!(last <= 180.0 + pdf.gains().kp * 10_000_000.0 * pdf.config().axis.rad_per_count);
        let out = pdf.update(0);
        assert!((out.torque - 180.0).abs() < 1e-9);
        // The error reverses: the integrator unwinds at once, the command leaves the limit.
        let out = pdf.update(20_000_000);
        assert!(out.torque < 180.0);
    }

    #[test]
    fn bad_pole_is_refused_by_name() {
        let err = Config {
            pole: -1.0,
            ..Config::<f32>::default()
        }
        .build()
        .unwrap_err();
        assert_eq!(err.field, "pole");
    }
}
