//! One-variable fuzzy adjustable PD: the paper's first controller.
//!
//! The PD runs with fixed gains until the table has been still (the encoder unchanged) for
//! `still_ticks` periods. At such a steady state with `E ≠ 0` (|error| ≥ 1 count) the rules
//! give `δKp = g·Kp0·f(min(|E|/E_max, 1))`: small errors ask for large increases, since
//! `T_fric = Kp·E` needs a large `Kp` to move a small `E`. `Kd = 2ζ·sqrt(J·Kp)` follows. This
//! repeats until `E = 0`, the bound `Kp_max`, or `max_adjustments`. Like the paper's, this
//! controller can limit-cycle: a large `Kp` may push the table past the target, where it sticks
//! again with the opposite error.
//!
//! ```
//! use twinworm_control::{Controller, fuzzy1};
//!
//! let mut c = fuzzy1::Config::<f64>::default().build()?;
//! c.set_target(15);
//! let kp0 = c.kp();
//! for _ in 0..31 {
//!     c.update(0); // stuck 15 counts short
//! }
//! assert!(c.kp() > kp0);
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```

use crate::{
    Real,
    axis::{ConfigError, at_least_one, positive},
    controller::{Controller, Output},
    pd::{self, Law},
    schedule::Schedule1,
};
use twinworm_fuzzy::paper::OneInput;

/// Configuration of the one-variable fuzzy adjustable PD.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config<F, R = OneInput<F>> {
    /// The underlying PD (inertia, `ωn` of `Kp0`, `ζ`, axis).
    pub pd: pd::Config<F>,
    /// Steady-state error that normalises to 1 (`E_max`), counts. Default 20.
    pub error_scale_counts: F,
    /// Gain change per adjustment at full rule output, as a multiple of `Kp0`. Default 0.5.
    pub gain_step: F,
    /// Periods without encoder motion that make a steady state. Default 30.
    pub still_ticks: u32,
    /// Most adjustments per move. Default 200.
    pub max_adjustments: u32,
    /// Upper bound of `Kp` as a multiple of `Kp0`. Default 40 (checked for stability).
    pub kp_max_ratio: F,
    /// The rule base: the paper's 3 rules by default.
    /// Not serialized: a configuration file or log names the paper's rules and reads them back
    /// as the default.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub rules: R,
}

impl<F: Real> Default for Config<F>
where
    OneInput<F>: Default,
{
    fn default() -> Self {
        Self {
            pd: pd::Config::default(),
            error_scale_counts: F::of(20.0),
            gain_step: F::of(0.5),
            still_ticks: 30,
            max_adjustments: 200,
            kp_max_ratio: F::of(40.0),
            rules: OneInput::default(),
        }
    }
}

impl<F: Real> Config<F> {
    /// The same tuning in another float `G`, with the paper's rules (each value rounded to
    /// nearest: exact from `f32` to `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Config<G> {
        Config {
            pd: self.pd.cast(),
            error_scale_counts: G::of(self.error_scale_counts.to_f64()),
            gain_step: G::of(self.gain_step.to_f64()),
            still_ticks: self.still_ticks,
            max_adjustments: self.max_adjustments,
            kp_max_ratio: G::of(self.kp_max_ratio.to_f64()),
            rules: OneInput::default(),
        }
    }
}

impl<F: Real, R: Schedule1<F>> Config<F, R> {
    /// Uses another rule base (or a closure `Fn(F) -> Option<F>`).
    pub fn with_rules<S: Schedule1<F>>(self, rules: S) -> Config<F, S> {
        let Config {
            pd,
            error_scale_counts,
            gain_step,
            still_ticks,
            max_adjustments,
            kp_max_ratio,
            ..
        } = self;
        Config {
            pd,
            error_scale_counts,
            gain_step,
            still_ticks,
            max_adjustments,
            kp_max_ratio,
            rules,
        }
    }

    /// Checks every field, and that the sampled loop is stable at `Kp_max`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.pd.validate()?;
        positive("error_scale_counts", self.error_scale_counts)?;
        positive("gain_step", self.gain_step)?;
        positive("still_ticks", F::of(f64::from(self.still_ticks)))?;
        at_least_one("kp_max_ratio", self.kp_max_ratio)?;
        self.pd
            .check_stable("kp_max_ratio", self.kp_max_ratio * self.pd.kp0())
    }

    /// Validates and builds the controller.
    pub fn build(self) -> Result<FuzzyPd1<F, R>, ConfigError> {
        self.validate()?;
        let law = Law::new(&self.pd);
        Ok(FuzzyPd1 {
            inv_error_scale: F::one() / (self.error_scale_counts * self.pd.axis.rad_per_count),
            step: self.gain_step * law.kp0,
            kp_max: self.kp_max_ratio * law.kp0,
            law,
            config: self,
            last_counts: None,
            still: 0,
            adjustments: 0,
        })
    }
}

/// The one-variable fuzzy adjustable PD (build it from [`Config`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyPd1<F, R = OneInput<F>> {
    config: Config<F, R>,
    law: Law<F>,
    inv_error_scale: F,
    step: F,
    kp_max: F,
    last_counts: Option<i64>,
    still: u32,
    adjustments: u32,
}

impl<F: Real, R> FuzzyPd1<F, R> {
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
    /// Adjustments made in the current move.
    pub fn adjustments(&self) -> u32 {
        self.adjustments
    }
}

impl<F: Real, R: Schedule1<F>> Controller<F> for FuzzyPd1<F, R> {
    fn set_target(&mut self, target: i64) {
        self.law.set_target(target);
        self.still = 0;
        self.adjustments = 0;
    }

    fn target(&self) -> i64 {
        self.law.target()
    }

    fn update(&mut self, counts: i64) -> Output<F> {
        let (error, velocity) = self.law.measure(counts);
        if self.last_counts == Some(counts) {
            self.still = self.still.saturating_add(1);
        } else {
            self.still = 0;
            self.last_counts = Some(counts);
        }
        let mut delta_kp = F::zero();
        let at_target = counts == self.law.target();
        if self.still >= self.config.still_ticks
            && !at_target
            && self.adjustments < self.config.max_adjustments
            && self.law.kp < self.kp_max
        {
            let e = (error.abs() * self.inv_error_scale).at_most(F::one());
            if let Some(f) = self.config.rules.delta(e) {
                let kp = (self.law.kp + self.step * f).at_most(self.kp_max);
                delta_kp = kp - self.law.kp;
                self.law.set_kp(kp);
            }
            self.adjustments += 1;
            self.still = 0;
        }
        self.law.output(error, velocity, delta_kp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjusts_only_at_a_steady_state_with_error() {
        let mut c = Config::<f64>::default().build().unwrap();
        c.set_target(15);
        let kp0 = c.kp();
        for k in 0..30 {
            assert_eq!(c.update(k).delta_kp, 0.0, "moving: no adjustment");
        }
        for _ in 0..29 {
            assert_eq!(
                c.update(29).delta_kp,
                0.0,
                "still for fewer than 30 periods"
            );
        }
        let out = c.update(29); // the 30th still period
        assert!(out.delta_kp > 0.0 && c.kp() > kp0);
        assert_eq!(c.adjustments(), 1);
    }

    #[test]
    fn no_adjustment_at_the_target() {
        let mut c = Config::<f64>::default().build().unwrap();
        c.set_target(0);
        for _ in 0..100 {
            assert_eq!(c.update(0).delta_kp, 0.0);
        }
    }

    #[test]
    fn small_errors_get_larger_increases() {
        let step = |error_counts: i64| {
            let mut c = Config::<f64>::default().build().unwrap();
            c.set_target(error_counts);
            (0..31).map(|_| c.update(0).delta_kp).sum::<f64>()
        };
        assert!(step(2) > step(10) && step(10) > step(19));
    }
}
