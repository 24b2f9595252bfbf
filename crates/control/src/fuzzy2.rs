//! Two-variable fuzzy adjustable PD: the paper's second controller.
//!
//! Every tick, the error and the approach velocity are normalised,
//! `ê = min(|e|/E_max, 1)`, `v̂ = clamp(ω̂·sgn(e)/V_max, −1, 1)`, and the rule base gives a
//! normalised change `f(ê, v̂) ∈ [0, 1]` (or no adjustment). The gain grows by
//! `δKp = g·Kp0·f`, is bounded by `Kp_max`, and `Kd = 2ζ·sqrt(J·Kp)` follows it so the poles
//! stay on the real axis. `Kp` is reset to `Kp0` at every new target.
//!
//! Because the rules raise `Kp` while the table creeps towards the target (and not only once it
//! has stopped, as [`crate::fuzzy1`] does), the gain is already large when the table would
//! stick, and the paper's limit cycles of the one-variable controller do not appear.
//!
//! ```
//! use twinworm_control::{Controller, fuzzy2};
//!
//! let mut c = fuzzy2::Config::<f64>::default().build()?;
//! c.set_target(10);
//! let kp0 = c.kp();
//! let out = c.update(0); // 10 counts short (medium error), at rest (velocity S): rule fires
//! assert!(out.delta_kp > 0.0 && out.kp > kp0);
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```

use crate::{
    Real,
    axis::{ConfigError, at_least_one, positive},
    controller::{Controller, Output},
    pd::{self, Law},
    schedule::Schedule2,
};
/// The paper's rule base as a compile-time constant: `Config::default().with_rules(Fixed2)`
/// gives the same bits as the default configuration, with nothing built at run time and its
/// constants folded into the update (on a Cortex-M4F: less than half the instructions per
/// tick and about 2.5 KB less flash).
pub use twinworm_fuzzy::paper::Fixed2;
use twinworm_fuzzy::paper::TwoInput;

/// Configuration of the two-variable fuzzy adjustable PD.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<F, R = TwoInput<F>> {
    /// The underlying PD (inertia, `ωn` of `Kp0`, `ζ`, axis).
    pub pd: pd::Config<F>,
    /// Error that normalises to 1 (`E_max`), counts. Default 20.
    pub error_scale_counts: F,
    /// Approach velocity that normalises to 1 (`V_max`), rad/s. Default 0.02.
    pub velocity_scale: F,
    /// Gain change per tick at full rule output, as a multiple of `Kp0`. Default 0.05.
    pub gain_step: F,
    /// Upper bound of `Kp` as a multiple of `Kp0`. Default 40 (the sampled loop with the
    /// default `J`, 1 ms and `ζ = 1` loses stability near 48; [`Config::validate`] checks it).
    pub kp_max_ratio: F,
    /// The rule base: the paper's 8 rules by default.
    /// Not serialized: a configuration file or log names the paper's rules and reads them back
    /// as the default.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub rules: R,
}

impl<F: Real> Default for Config<F>
where
    TwoInput<F>: Default,
{
    fn default() -> Self {
        Self::tuned(TwoInput::default())
    }
}

impl<F: Real> Config<F, Fixed2> {
    /// The default configuration with the paper's rules as a compile-time constant
    /// ([`Fixed2`]): the same bits as [`Config::default`], and the rule base is never built
    /// (`Config::default().with_rules(Fixed2)` builds the default one first and drops it, which
    /// the optimiser does not always see through).
    ///
    /// ```
    /// use twinworm_control::{Controller, fuzzy2};
    /// let mut fixed = fuzzy2::Config::<f32, fuzzy2::Fixed2>::fixed().build()?;
    /// let mut built = fuzzy2::Config::<f32>::default().build()?;
    /// fixed.set_target(10);
    /// built.set_target(10);
    /// assert_eq!(fixed.update(0), built.update(0));
    /// # Ok::<(), twinworm_control::ConfigError>(())
    /// ```
    pub fn fixed() -> Self {
        Self::tuned(Fixed2)
    }
}

impl<F: Real, R: PaperRules> Config<F, R> {
    /// The same tuning in another float `G`, with the paper's rules as [`Fixed2`] (each value
    /// rounded to nearest: exact from `f32` to `f64`; a board runs the host's `f64` design in
    /// `f32`). Only for the paper's rules, built ([`TwoInput`]) or fixed ([`Fixed2`]): another
    /// rule base cannot change its float this way.
    pub fn cast<G: Real>(&self) -> Config<G, Fixed2> {
        Config {
            pd: self.pd.cast(),
            error_scale_counts: G::of(self.error_scale_counts.to_f64()),
            velocity_scale: G::of(self.velocity_scale.to_f64()),
            gain_step: G::of(self.gain_step.to_f64()),
            kp_max_ratio: G::of(self.kp_max_ratio.to_f64()),
            rules: Fixed2,
        }
    }
}

/// The rule bases that are the paper's (so [`Config::cast`] may give them as [`Fixed2`]).
pub trait PaperRules {}
impl<F> PaperRules for TwoInput<F> {}
impl PaperRules for Fixed2 {}

impl<F: Real, R> Config<F, R> {
    /// The default tuning with `rules`.
    fn tuned(rules: R) -> Self {
        Self {
            pd: pd::Config::default(),
            error_scale_counts: F::of(20.0),
            velocity_scale: F::of(0.02),
            gain_step: F::of(0.05),
            kp_max_ratio: F::of(40.0),
            rules,
        }
    }
}

impl<F: Real, R: Schedule2<F>> Config<F, R> {
    /// Uses another rule base (or a closure `Fn(F, F) -> Option<F>`).
    pub fn with_rules<S: Schedule2<F>>(self, rules: S) -> Config<F, S> {
        let Config {
            pd,
            error_scale_counts,
            velocity_scale,
            gain_step,
            kp_max_ratio,
            ..
        } = self;
        Config {
            pd,
            error_scale_counts,
            velocity_scale,
            gain_step,
            kp_max_ratio,
            rules,
        }
    }

    /// Checks every field, and that the sampled loop is stable at `Kp_max`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.pd.validate()?;
        positive("error_scale_counts", self.error_scale_counts)?;
        positive("velocity_scale", self.velocity_scale)?;
        positive("gain_step", self.gain_step)?;
        at_least_one("kp_max_ratio", self.kp_max_ratio)?;
        self.pd
            .check_stable("kp_max_ratio", self.kp_max_ratio * self.pd.kp0())
    }

    /// Validates and builds the controller.
    pub fn build(self) -> Result<FuzzyPd2<F, R>, ConfigError> {
        self.validate()?;
        let law = Law::new(&self.pd);
        Ok(FuzzyPd2 {
            inv_error_scale: F::one() / (self.error_scale_counts * self.pd.axis.rad_per_count),
            inv_velocity_scale: F::one() / self.velocity_scale,
            step: self.gain_step * law.kp0,
            kp_max: self.kp_max_ratio * law.kp0,
            law,
            config: self,
        })
    }
}

/// The two-variable fuzzy adjustable PD (build it from [`Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyPd2<F, R = TwoInput<F>> {
    config: Config<F, R>,
    law: Law<F>,
    inv_error_scale: F,
    inv_velocity_scale: F,
    step: F,
    kp_max: F,
}

impl<F: Real, R> FuzzyPd2<F, R> {
    /// The configuration it was built from.
    pub fn config(&self) -> &Config<F, R> {
        &self.config
    }
    /// Proportional gain in force, N·m/rad.
    pub fn kp(&self) -> F {
        self.law.kp
    }
    /// Derivative gain in force, N·m·s/rad.
    pub fn kd(&self) -> F {
        self.law.kd
    }
}

impl<F: Real, R: Schedule2<F>> Controller<F> for FuzzyPd2<F, R> {
    fn set_target(&mut self, target: i64) {
        self.law.set_target(target);
    }

    fn target(&self) -> i64 {
        self.law.target()
    }

    #[inline]
    fn update(&mut self, counts: i64) -> Output<F> {
        let (error, velocity) = self.law.measure(counts);
        let e = (error.abs() * self.inv_error_scale).at_most(F::one());
        let v =
            (velocity * error.sign_or_zero() * self.inv_velocity_scale).within(-F::one(), F::one());
        let mut delta_kp = F::zero();
        if let Some(f) = self.config.rules.delta(e, v)
            && f > F::zero()
            && self.law.kp < self.kp_max
        {
            let kp = (self.law.kp + self.step * f).at_most(self.kp_max);
            delta_kp = kp - self.law.kp;
            self.law.set_kp(kp);
        }
        self.law.output(error, velocity, delta_kp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kp_is_reset_at_each_target_and_bounded() {
        let mut c = Config::<f64>::default().build().unwrap();
        c.set_target(10);
        for _ in 0..10_000 {
            c.update(0); // held 10 counts short: the rules keep raising Kp
        }
        let kp0 = c.config().pd.kp0();
        assert!((c.kp() - 40.0 * kp0).abs() < 1e-6 * kp0);
        assert!((c.kd() - c.config().pd.kd_for(c.kp())).abs() < 1e-9);
        c.set_target(20);
        assert_eq!(c.kp(), kp0);
    }

    #[test]
    fn no_adjustment_where_no_rule_fires() {
        let mut c = Config::<f64>::default().build().unwrap();
        c.set_target(0);
        let out = c.update(0); // zero error, zero velocity: (small, S) has no rule
        assert_eq!(out.delta_kp, 0.0);
        assert_eq!(out.kp, c.config().pd.kp0());
    }

    #[test]
    fn a_custom_rule_base_is_used() {
        let c = Config::<f64>::default().with_rules(|_e: f64, _v: f64| Some(1.0));
        let mut c = c.build().unwrap();
        c.set_target(0);
        let out = c.update(0);
        assert!((out.delta_kp - 0.05 * c.config().pd.kp0()).abs() < 1e-9);
    }

    #[test]
    fn fixed_rules_give_the_default_bits() {
        let mut a = Config::<f32>::default().build().unwrap();
        let mut b = Config::<f32, Fixed2>::fixed().build().unwrap();
        for (k, target) in [(0, 40i64), (3000, -25), (6000, 7)] {
            a.set_target(target);
            b.set_target(target);
            for i in 0..3000i64 {
                let counts = (i * 37 + k) % 61 - 30;
                let (x, y) = (a.update(counts), b.update(counts));
                assert_eq!(x.torque.to_bits(), y.torque.to_bits());
                assert_eq!(x.kp.to_bits(), y.kp.to_bits());
                assert_eq!(x.delta_kp.to_bits(), y.delta_kp.to_bits());
            }
        }
    }

    #[test]
    fn an_unstable_gain_bound_is_refused() {
        let cfg = Config {
            kp_max_ratio: 60.0,
            ..Config::<f64>::default()
        };
        assert_eq!(cfg.validate().unwrap_err().field, "kp_max_ratio");
    }
}
