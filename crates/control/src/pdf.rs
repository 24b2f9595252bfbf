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
    axis::{Axis, ConfigError, Estimator, Problem, positive, saturate},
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

/// The gains that place a triple closed-loop pole at `−pole` (rad/s) on the wheel
/// `J·θ'' = u` of inertia `inertia` (kg·m²): `Kd = 3Jp`, `Kp = 3Jp²`, `Ki = Jp³` (module
/// docs). PDF's, and those of any PID loop tuned the same way (the laboratory's tracking loop).
///
/// ```
/// let g = twinworm_control::pdf::triple_pole_gains(2.0f64, 10.0);
/// assert_eq!((g.kp, g.kd, g.ki), (600.0, 60.0, 2000.0));
/// ```
pub fn triple_pole_gains<F: Real>(inertia: F, pole: F) -> Gains<F> {
    let three = F::of(3.0);
    let (j, p) = (inertia, pole);
    Gains {
        kp: three * j * p * p,
        kd: three * j * p,
        ki: j * p * p * p,
    }
}

impl<F: Real> Config<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Config<G> {
        Config {
            inertia: G::of(self.inertia.to_f64()),
            pole: G::of(self.pole.to_f64()),
            axis: self.axis.cast(),
        }
    }

    /// Triple-pole gains `Kd = 3Jp`, `Kp = 3Jp²`, `Ki = Jp³` ([`triple_pole_gains`]).
    pub fn gains(&self) -> Gains<F> {
        triple_pole_gains(self.inertia, self.pole)
    }

    /// Checks every field, that the gains are finite, and that the sampled loop is stable
    /// at this pole (see [`is_discrete_stable`]: `pole·period < 0.418`, 418 rad/s at 1 ms).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.axis.validate()?;
        positive("inertia", self.inertia)?;
        positive("pole", self.pole)?;
        if !is_discrete_stable(self.pole, self.axis.period) {
            return Err(ConfigError {
                field: "pole",
                problem: Problem::Unstable,
            });
        }
        let Gains { kp, kd, ki } = self.gains();
        if !(kp.is_finite() && kd.is_finite() && ki.is_finite()) {
            return Err(ConfigError {
                field: "inertia",
                problem: Problem::NotFinite,
            });
        }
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

/// Whether the sampled PDF loop with triple pole `pole` (rad/s) and period `period` (s) is
/// stable on the frictionless wheel.
///
/// Plant: `J·θ'' = τ` under zero-order hold, `θ(z) = a(z)·(z+1) / (2(z−1)²)` with the
/// dimensionless command `a = τ·T²/J`. Controller (backward-difference velocity, no filter):
/// `I_k = I_{k−1} + T·e_k`, `τ_k = Ki·I_k − Kp·θ_k − Kd·(θ_k − θ_{k−1})/T`. With the
/// triple-pole gains and `x = p·T` the command is `a = −C(z)·θ`,
/// `C(z) = x³·z/(z−1) + 3x² + 3x·(z−1)/z`, and `1 + C·G = 0` times `z(z−1)/2` is the quartic
///
/// `z⁴ + ½(x³+3x²+3x−6)·z³ + ½(x³−3x+6)·z² − ½(3x²+3x+2)·z + 3x/2`,
///
/// which depends on `x` alone (the inertia cancels). Its roots are `z(z−1)³` at `x = 0` and
/// stay inside the unit circle up to `x_c = 0.41809`: the loop is stable for
/// `0 < pole < 0.41809 / period` (418 rad/s at 1 ms; the paper's 60 rad/s is `x = 0.06`).
/// The Schur–Cohn reduction decides it. A non-finite or non-positive input is unstable.
///
/// ```
/// use twinworm_control::pdf::is_discrete_stable;
/// assert!(is_discrete_stable(60.0, 1e-3));
/// assert!(is_discrete_stable(410.0, 1e-3));
/// assert!(!is_discrete_stable(430.0, 1e-3));
/// assert!(!is_discrete_stable(5000.0, 1e-3));
/// assert!(!is_discrete_stable(1e103, 1e-3));
/// ```
pub fn is_discrete_stable<F: Real>(pole: F, period: F) -> bool {
    let x = pole.to_f64() * period.to_f64();
    if !(x.is_finite() && x > 0.0) {
        return false;
    }
    let (x2, x3) = (x * x, x * x * x);
    let mut c = [
        1.0,
        0.5 * (x3 + 3.0 * x2 + 3.0 * x - 6.0),
        0.5 * (x3 - 3.0 * x + 6.0),
        -0.5 * (3.0 * x2 + 3.0 * x + 2.0),
        1.5 * x,
    ];
    schur_stable(&mut c)
}

/// Whether every root of `c[0]·zⁿ + c[1]·zⁿ⁻¹ + … + c[n]` lies strictly inside the unit
/// circle (Schur–Cohn: `|c[n]| < |c[0]|`, then the same for `(c[0]·p(z) − c[n]·p*(z))/z`,
/// `p*` the reversed polynomial). `c` is overwritten.
fn schur_stable(c: &mut [f64]) -> bool {
    let mut n = c.len().saturating_sub(1);
    while n > 0 {
        let (lead, last) = (c[0], c[n]);
        // NaN (an overflowed coefficient) compares as nothing: unstable.
        if last.abs().partial_cmp(&lead.abs()) != Some(core::cmp::Ordering::Less) {
            return false;
        }
        // In pairs from both ends, so each uses the old values; c[n] becomes 0.
        for i in 0..=n / 2 {
            let (a, b) = (c[i], c[n - i]);
            c[i] = lead * a - last * b;
            c[n - i] = lead * b - last * a;
        }
        n -= 1;
    }
    true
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

    /// Largest |θ| over the last of `steps` periods of the linear sampled loop (no
    /// saturation, no quantisation), iterated directly from its recurrences after a unit
    /// disturbance: independent of the characteristic polynomial.
    fn linear_loop_amplitude(pole: f64, period: f64, steps: usize) -> f64 {
        let j = 1.62;
        let Gains { kp, kd, ki } = Config {
            pole,
            inertia: j,
            ..Config::<f64>::default()
        }
        .gains();
        let (mut theta, mut omega, mut previous, mut integral) = (1.0f64, 0.0f64, 1.0f64, 0.0);
        let mut peak = 0.0f64;
        for k in 0..steps {
            integral += -theta * period;
            let u = ki * integral - kp * theta - kd * (theta - previous) / period;
            previous = theta;
            theta += omega * period + u / j * period * period / 2.0;
            omega += u / j * period;
            if theta.is_nan() || theta.abs() >= 1e6 {
                return f64::INFINITY;
            }
            if k + 100 >= steps {
                peak = peak.max(theta.abs());
            }
        }
        peak
    }

    #[test]
    fn the_stability_bound_matches_the_iterated_linear_loop() {
        for period in [1e-3, 2e-4] {
            let critical = 0.41809 / period;
            // Well inside: decays; just past the bound: grows without end.
            for ratio in [0.1, 0.5, 0.9, 0.99] {
                let pole = ratio * critical;
                assert!(is_discrete_stable(pole, period), "{pole}");
                assert!(
                    linear_loop_amplitude(pole, period, 200_000) < 1e-3,
                    "{pole}"
                );
            }
            for ratio in [1.01, 1.2, 3.0, 12.0] {
                let pole = ratio * critical;
                assert!(!is_discrete_stable(pole, period), "{pole}");
                assert!(linear_loop_amplitude(pole, period, 200_000) > 1e3, "{pole}");
            }
        }
    }

    #[test]
    fn validation_refuses_unstable_and_overflowing_poles() {
        for pole in [5000.0, 1e103, 1e300, f64::INFINITY] {
            let err = Config::<f64> {
                pole,
                ..Default::default()
            }
            .validate()
            .unwrap_err();
            assert_eq!(err.field, "pole", "{pole}");
        }
        let err = Config::<f64> {
            // 3·J·p² overflows.
            inertia: 1e305,
            pole: 60.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(err.field, "inertia");
        assert_eq!(err.problem, Problem::NotFinite);
        assert!(Config::<f64>::default().validate().is_ok());
        assert!(
            Config::<f32> {
                pole: 400.0,
                ..Default::default()
            }
            .validate()
            .is_ok()
        );
    }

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
