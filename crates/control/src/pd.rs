//! PD control with real-axis poles.
//!
//! For the rigid wheel `J·θ'' = τ`, the law `τ = Kp·e − Kd·ω̂` (derivative on the measurement,
//! so a new target gives no derivative kick) places both closed-loop poles on the negative
//! real axis when `Kd = 2ζ·sqrt(J·Kp)` with damping ratio `ζ ≥ 1` (a double pole at `−ωn` for
//! `ζ = 1`). The nominal gain is `Kp0 = J·ωn²`.
//!
//! Under Coulomb friction `T_f` the table sticks where `|Kp·e| ≤ T_s`: the paper's steady-state
//! error `E = T_fric / Kp`. Raising `Kp` (and `Kd` with it, keeping the poles real) shrinks
//! it; this module holds the law, [`crate::fuzzy1`] and [`crate::fuzzy2`] adapt its gain.
//!
//! ```
//! use twinworm_control::{Controller, pd};
//!
//! let mut pd = pd::Config::<f64>::default().build()?;
//! pd.set_target(100);
//! let out = pd.update(90); // 10 counts short, at rest
//! assert!((out.p - pd.kp() * 10.0 * pd.config().axis.rad_per_count).abs() < 1e-9);
//! assert_eq!(out.d, 0.0);
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```

use crate::{
    Real,
    axis::{Axis, ConfigError, Estimator, Problem, at_least_one, positive, saturate},
    controller::{Controller, Output},
    filter::{Biquad, TorqueFilter},
};

/// Configuration of a PD loop with real-axis poles.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<F> {
    /// Inertia at the worm wheel, kg·m² (identified or nominal). Default 1.62.
    pub inertia: F,
    /// Natural frequency of the nominal loop, rad/s: `Kp0 = J·ωn²`. Default 100.
    pub omega_n: F,
    /// Damping ratio `ζ ≥ 1`: `Kd = 2ζ·sqrt(J·Kp)`. Default 1 (critical).
    pub zeta: F,
    /// Timing, resolution and torque range.
    pub axis: Axis<F>,
    /// Optional filter on the torque command `Kp·e − Kd·ω̂`, before saturation (for a
    /// compliant drive, see [`crate::filter`]). Default `None`: the paper's law. Not checked
    /// by the rigid-wheel stability test of [`Config::validate`]. Always serialized (`null`
    /// when off): a compact format such as the board link's postcard has no field names, so
    /// it needs every field written; records without it read back as `None`.
    #[cfg_attr(feature = "serde", serde(default = "no_filter"))]
    pub torque_filter: Option<TorqueFilter<F>>,
}

#[cfg(feature = "serde")]
fn no_filter<F>() -> Option<TorqueFilter<F>> {
    None
}

impl<F: Real> Default for Config<F> {
    fn default() -> Self {
        Self {
            inertia: F::of(1.62),
            omega_n: F::of(100.0),
            zeta: F::one(),
            axis: Axis::default(),
            torque_filter: None,
        }
    }
}

impl<F: Real> Config<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Config<G> {
        Config {
            inertia: G::of(self.inertia.to_f64()),
            omega_n: G::of(self.omega_n.to_f64()),
            zeta: G::of(self.zeta.to_f64()),
            axis: self.axis.cast(),
            torque_filter: self.torque_filter.map(|f| f.cast()),
        }
    }

    /// Nominal proportional gain `Kp0 = J·ωn²`, N·m/rad.
    pub fn kp0(&self) -> F {
        self.inertia * self.omega_n * self.omega_n
    }

    /// Derivative gain that keeps the poles real for `kp`: `Kd = 2ζ·sqrt(J·Kp)`, N·m·s/rad.
    pub fn kd_for(&self, kp: F) -> F {
        self.kd_factor() * kp.sqrt()
    }

    fn kd_factor(&self) -> F {
        (F::one() + F::one()) * self.zeta * self.inertia.sqrt()
    }

    /// Checks every field, and that the discrete loop is stable at `Kp0`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.axis.validate()?;
        positive("inertia", self.inertia)?;
        positive("omega_n", self.omega_n)?;
        at_least_one("zeta", self.zeta)?;
        if let Some(filter) = &self.torque_filter {
            filter.validate(self.axis.period)?;
        }
        self.check_stable("omega_n", self.kp0())
    }

    /// Errs naming `field` when the sampled loop with gain `kp` is unstable (see
    /// [`is_discrete_stable`]).
    pub(crate) fn check_stable(&self, field: &'static str, kp: F) -> Result<(), ConfigError> {
        if is_discrete_stable(self.inertia, kp, self.kd_for(kp), self.axis.period) {
            Ok(())
        } else {
            Err(ConfigError {
                field,
                problem: Problem::Unstable,
            })
        }
    }

    /// Validates and builds the controller.
    pub fn build(self) -> Result<Pd<F>, ConfigError> {
        self.validate()?;
        Ok(Pd {
            law: Law::new(&self),
            config: self,
        })
    }
}

/// Whether the sampled PD loop on the frictionless wheel is stable.
///
/// Plant: `J·θ'' = τ` with the torque held over each period `T` (zero-order hold), exactly
/// discretised: `G(z) = T²(z+1) / (2J(z−1)²)`. Controller: `τ_k = −Kp·θ_k − Kd(θ_k − θ_{k−1})/T`
/// (backward-difference velocity, no filter). With `a = T²/2J`, `c = Kd/T` the closed loop is
/// `z³ + (a(Kp+c) − 2)z² + (1 + a·Kp)z − a·c`; the Jury conditions of a cubic decide whether
/// all its roots lie inside the unit circle.
///
/// ```
/// use twinworm_control::pd::is_discrete_stable;
/// // J = 1.62 kg·m², T = 1 ms, critically damped: stable at 40·Kp0, unstable at 60·Kp0.
/// let kp0 = 1.62 * 100.0 * 100.0;
/// let kd = |kp: f64| 2.0 * (1.62 * kp).sqrt();
/// assert!(is_discrete_stable(1.62, 40.0 * kp0, kd(40.0 * kp0), 1e-3));
/// assert!(!is_discrete_stable(1.62, 60.0 * kp0, kd(60.0 * kp0), 1e-3));
/// ```
pub fn is_discrete_stable<F: Real>(inertia: F, kp: F, kd: F, period: F) -> bool {
    let two = F::one() + F::one();
    let a = period * period / (two * inertia);
    let c = kd / period;
    let (a2, a1, a0) = (a * (kp + c) - two, F::one() + a * kp, -(a * c));
    let p_at_1 = F::one() + a2 + a1 + a0;
    let p_at_minus_1 = F::one() - a2 + a1 - a0;
    p_at_1 > F::zero()
        && p_at_minus_1 > F::zero()
        && a0.abs() < F::one()
        && F::one() - a0 * a0 > (a1 - a0 * a2).abs()
}

/// The PD law with a gain that the fuzzy controllers may change, shared by the PD family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Law<F> {
    pub(crate) kp0: F,
    pub(crate) kp: F,
    pub(crate) kd: F,
    kd_factor: F,
    torque_limit: F,
    target: i64,
    pub(crate) estimator: Estimator<F>,
    filter: Option<Biquad<F>>,
}

impl<F: Real> Law<F> {
    pub(crate) fn new(config: &Config<F>) -> Self {
        let kp0 = config.kp0();
        Self {
            kp0,
            kp: kp0,
            kd: config.kd_for(kp0),
            kd_factor: config.kd_factor(),
            torque_limit: config.axis.torque_limit,
            target: 0,
            estimator: Estimator::new(&config.axis),
            filter: config
                .torque_filter
                .map(|f| Biquad::new(f.coefficients(config.axis.period))),
        }
    }

    pub(crate) fn set_target(&mut self, target: i64) {
        self.target = target;
        self.set_kp(self.kp0);
    }

    pub(crate) fn target(&self) -> i64 {
        self.target
    }

    /// Sets `Kp` and recomputes `Kd = 2ζ·sqrt(J·Kp)`.
    #[inline]
    pub(crate) fn set_kp(&mut self, kp: F) {
        self.kp = kp;
        self.kd = self.kd_factor * kp.sqrt();
    }

    /// Error (rad) and velocity (rad/s) at `counts`.
    #[inline]
    pub(crate) fn measure(&mut self, counts: i64) -> (F, F) {
        self.estimator.update(self.target, counts)
    }

    /// `τ = Kp·e − Kd·ω̂` (through the torque filter, if any), saturated, with the current
    /// gains.
    #[inline]
    pub(crate) fn output(&mut self, error: F, velocity: F, delta_kp: F) -> Output<F> {
        let p = self.kp * error;
        let d = -(self.kd * velocity);
        let command = match &mut self.filter {
            Some(filter) => filter.update(p + d),
            None => p + d,
        };
        let (torque, saturation) = saturate(command, self.torque_limit);
        Output {
            torque,
            error,
            velocity,
            p,
            d,
            i: F::zero(),
            delta_kp,
            kp: self.kp,
            kd: self.kd,
            saturation,
        }
    }
}

/// A fixed-gain PD controller (build it from [`Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd<F> {
    config: Config<F>,
    law: Law<F>,
}

impl<F: Real> Pd<F> {
    /// The configuration it was built from.
    pub fn config(&self) -> &Config<F> {
        &self.config
    }
    /// Proportional gain, N·m/rad.
    pub fn kp(&self) -> F {
        self.law.kp
    }
    /// Derivative gain, N·m·s/rad.
    pub fn kd(&self) -> F {
        self.law.kd
    }
}

impl<F: Real> Controller<F> for Pd<F> {
    fn set_target(&mut self, target: i64) {
        self.law.set_target(target);
    }
    fn target(&self) -> i64 {
        self.law.target()
    }
    #[inline]
    fn update(&mut self, counts: i64) -> Output<F> {
        let (error, velocity) = self.law.measure(counts);
        self.law.output(error, velocity, F::zero())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis::Saturation;

    /// Simulates the sampled linear loop of `is_discrete_stable` directly, independently of
    /// the Jury conditions, and says whether an initial error decays.
    fn simulated_decays(j: f64, kp: f64, kd: f64, t: f64) -> bool {
        let (mut theta, mut omega, mut previous) = (1.0f64, 0.0f64, 1.0f64);
        for _ in 0..20_000 {
            let u = -kp * theta - kd * (theta - previous) / t;
            previous = theta;
            theta += t * omega + t * t / (2.0 * j) * u;
            omega += t / j * u;
        }
        theta.abs() < 1e-6
    }

    #[test]
    fn jury_test_agrees_with_direct_simulation() {
        let cfg = Config::<f64>::default();
        for ratio in [0.5, 1.0, 5.0, 13.0, 30.0, 40.0, 45.0, 52.0, 60.0, 100.0] {
            for zeta in [1.0, 1.5, 3.0] {
                let c = Config { zeta, ..cfg };
                let kp = ratio * c.kp0();
                let kd = c.kd_for(kp);
                assert_eq!(
                    is_discrete_stable(c.inertia, kp, kd, c.axis.period),
                    simulated_decays(c.inertia, kp, kd, c.axis.period),
                    "ratio {ratio}, zeta {zeta}"
                );
            }
        }
    }

    #[test]
    fn gains_follow_the_pole_placement_formulas() {
        let pd = Config::<f64>::default().build().unwrap();
        assert!((pd.kp() - 1.62 * 100.0 * 100.0).abs() < 1e-9);
        assert!((pd.kd() - 2.0 * (1.62f64 * 16_200.0).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn derivative_acts_on_the_measurement_only() {
        let mut pd = Config::<f64>::default().build().unwrap();
        pd.set_target(0);
        pd.update(0);
        pd.set_target(1000); // a new target must not kick the derivative
        let out = pd.update(0);
        assert_eq!(out.d, 0.0);
        let out = pd.update(10); // moving towards the target: the derivative brakes
        assert!(out.d < 0.0);
    }

    #[test]
    fn command_saturates_at_the_torque_limit() {
        let mut pd = Config::<f32>::default().build().unwrap();
        pd.set_target(1_000_000);
        let out = pd.update(0);
        assert_eq!(out.torque, 180.0);
        assert_eq!(out.saturation, Saturation::Upper);
    }

    #[test]
    fn zeta_below_one_is_refused_by_name() {
        let err = Config {
            zeta: 0.7,
            ..Config::<f64>::default()
        }
        .build()
        .unwrap_err();
        assert_eq!(
            err,
            ConfigError {
                field: "zeta",
                problem: Problem::BelowOne
            }
        );
    }

    #[test]
    fn an_unstable_sampled_loop_is_refused() {
        let err = Config {
            omega_n: 900.0,
            ..Config::<f64>::default()
        }
        .build()
        .unwrap_err();
        assert_eq!(
            err,
            ConfigError {
                field: "omega_n",
                problem: Problem::Unstable
            }
        );
    }
}
