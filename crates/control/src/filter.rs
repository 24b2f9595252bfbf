//! Filters on the torque command for a compliant drive: a notch (second-order band-stop) at a
//! known structural resonance, and a first-order lead/lag.
//!
//! Both run as one second-order section [`Biquad`] (transposed direct form II, two states),
//! built once from a validated configuration: no allocation, no panic path. [`TorqueFilter`]
//! is the option the PD family carries (`pd::Config::torque_filter`, off by default).
//!
//! # Notch
//!
//! The continuous notch at `ω₀` (rad/s) with pole damping `ζ_p` and depth `d` is
//!
//! ```text
//! N(s) = (s² + 2·d·ζ_p·ω₀·s + ω₀²) / (s² + 2·ζ_p·ω₀·s + ω₀²)
//! ```
//!
//! unit gain at DC and far above `ω₀`, gain `d` at `ω₀` (`d = 0`: a full notch), −3 dB
//! width about `2ζ_p·ω₀` for a deep notch. It is discretised at the loop period `T` by the
//! bilinear transform prewarped at `ω₀`, `s = K·(z − 1)/(z + 1)` with `K = ω₀ / tan(ω₀T/2)`,
//! so the discrete notch sits exactly at `ω₀`, has exactly unit DC gain and depth `d`, and its
//! response is that of `N` on a warped axis: `N_d(e^{jωT}) = N(j·K·tan(ωT/2))`. That needs
//! `ω₀ < π/T` (below the Nyquist frequency), which [`NotchConfig::validate`] checks.
//!
//! # Lead/lag
//!
//! `L(s) = (s/ω_z + 1) / (s/ω_p + 1)`, unit DC gain, gain `ω_p/ω_z` far above both corners:
//! a lag for `ω_p < ω_z` (less gain at high frequency, the same stiffness at DC). Discretised
//! by the bilinear transform `s = (2/T)·(z − 1)/(z + 1)` (unit DC gain exactly, gain `ω_p/ω_z`
//! exactly at Nyquist).
//!
//! ```
//! use twinworm_control::filter::NotchConfig;
//!
//! let config = NotchConfig { frequency: 1884.0, damping: 0.5, depth: 0.0 };
//! let mut notch = config.build(1e-3)?;
//! let mut y = 0.0;
//! for _ in 0..2000 {
//!     y = notch.update(1.0_f64); // a constant passes unchanged
//! }
//! assert!((y - 1.0).abs() < 1e-9);
//! # Ok::<(), twinworm_control::ConfigError>(())
//! ```

use crate::{
    Real,
    axis::{ConfigError, Problem, non_negative, positive},
};

/// Parameters of a notch filter (see the module docs for the equation).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct NotchConfig<F> {
    /// Notch frequency `ω₀`, rad/s; below the Nyquist frequency `π/T`.
    pub frequency: F,
    /// Damping `ζ_p > 0` of the filter's poles: sets the width (−3 dB band ≈ `2ζ_p·ω₀`).
    pub damping: F,
    /// Gain at `ω₀`, `0 ≤ d < 1` (`0`: full notch; the zeros' damping is `d·ζ_p`).
    pub depth: F,
}

/// The discrete section `(b₀ + b₁z⁻¹ + b₂z⁻²) / (1 + a₁z⁻¹ + a₂z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients<F> {
    /// `b₀`.
    pub b0: F,
    /// `b₁`.
    pub b1: F,
    /// `b₂`.
    pub b2: F,
    /// `a₁`.
    pub a1: F,
    /// `a₂`.
    pub a2: F,
}

impl<F: Real> NotchConfig<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> NotchConfig<G> {
        NotchConfig {
            frequency: G::of(self.frequency.to_f64()),
            damping: G::of(self.damping.to_f64()),
            depth: G::of(self.depth.to_f64()),
        }
    }

    /// Checks every field for a loop of period `period` (s); errors name the field as
    /// `notch.frequency`, `notch.damping`, `notch.depth`.
    pub fn validate(&self, period: F) -> Result<(), ConfigError> {
        positive("period", period)?;
        positive("notch.frequency", self.frequency)?;
        if (self.frequency * period).to_f64() >= core::f64::consts::PI {
            return Err(ConfigError {
                field: "notch.frequency",
                problem: Problem::OutOfRange,
            });
        }
        positive("notch.damping", self.damping)?;
        non_negative("notch.depth", self.depth)?;
        if self.depth >= F::one() {
            return Err(ConfigError {
                field: "notch.depth",
                problem: Problem::OutOfRange,
            });
        }
        Ok(())
    }

    /// The discrete coefficients at `period` (s), computed in `f64` (bilinear transform
    /// prewarped at `ω₀`, see the module docs). Meaningful for a validated configuration.
    pub fn coefficients(&self, period: F) -> Coefficients<F> {
        let w0 = self.frequency.to_f64();
        let t = period.to_f64();
        let zp = self.damping.to_f64();
        let zz = self.depth.to_f64() * zp;
        let k = w0 / libm::tan(0.5 * w0 * t);
        let (k2, w2) = (k * k, w0 * w0);
        let den0 = k2 + 2.0 * zp * w0 * k + w2;
        let b1 = 2.0 * (w2 - k2) / den0;
        Coefficients {
            b0: F::of((k2 + 2.0 * zz * w0 * k + w2) / den0),
            b1: F::of(b1),
            b2: F::of((k2 - 2.0 * zz * w0 * k + w2) / den0),
            a1: F::of(b1),
            a2: F::of((k2 - 2.0 * zp * w0 * k + w2) / den0),
        }
    }

    /// Validates and builds the running filter for a loop of period `period` (s), at rest.
    pub fn build(&self, period: F) -> Result<Biquad<F>, ConfigError> {
        self.validate(period)?;
        Ok(Biquad::new(self.coefficients(period)))
    }
}

/// Parameters of a first-order lead/lag `(s/ω_z + 1)/(s/ω_p + 1)` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct LeadLagConfig<F> {
    /// Zero `ω_z`, rad/s, > 0.
    pub zero: F,
    /// Pole `ω_p`, rad/s, > 0 (below `ω_z`: a lag).
    pub pole: F,
}

impl<F: Real> LeadLagConfig<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> LeadLagConfig<G> {
        LeadLagConfig {
            zero: G::of(self.zero.to_f64()),
            pole: G::of(self.pole.to_f64()),
        }
    }

    /// Checks both corners (errors name `lead_lag.zero`, `lead_lag.pole`) and the period.
    pub fn validate(&self, period: F) -> Result<(), ConfigError> {
        positive("period", period)?;
        positive("lead_lag.zero", self.zero)?;
        positive("lead_lag.pole", self.pole)?;
        Ok(())
    }

    /// The discrete coefficients at `period` (s), in `f64` (bilinear transform).
    pub fn coefficients(&self, period: F) -> Coefficients<F> {
        let c = 2.0 / period.to_f64();
        let (z, p) = (self.zero.to_f64(), self.pole.to_f64());
        let (n0, n1) = (c / z + 1.0, 1.0 - c / z);
        let (d0, d1) = (c / p + 1.0, 1.0 - c / p);
        Coefficients {
            b0: F::of(n0 / d0),
            b1: F::of(n1 / d0),
            b2: F::zero(),
            a1: F::of(d1 / d0),
            a2: F::zero(),
        }
    }
}

/// A filter on the torque command of the PD family (`pd::Config::torque_filter`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum TorqueFilter<F> {
    /// A notch at a resonance.
    Notch(NotchConfig<F>),
    /// A first-order lead/lag.
    LeadLag(LeadLagConfig<F>),
}

impl<F: Real> TorqueFilter<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> TorqueFilter<G> {
        match self {
            Self::Notch(c) => TorqueFilter::Notch(c.cast()),
            Self::LeadLag(c) => TorqueFilter::LeadLag(c.cast()),
        }
    }

    /// Checks the parameters for a loop of period `period` (s).
    pub fn validate(&self, period: F) -> Result<(), ConfigError> {
        match self {
            Self::Notch(c) => c.validate(period),
            Self::LeadLag(c) => c.validate(period),
        }
    }

    /// The discrete coefficients at `period` (s).
    pub fn coefficients(&self, period: F) -> Coefficients<F> {
        match self {
            Self::Notch(c) => c.coefficients(period),
            Self::LeadLag(c) => c.coefficients(period),
        }
    }

    /// Validates and builds the running filter, at rest.
    pub fn build(&self, period: F) -> Result<Biquad<F>, ConfigError> {
        self.validate(period)?;
        Ok(Biquad::new(self.coefficients(period)))
    }
}

/// A running second-order section (transposed direct form II), built by
/// [`NotchConfig::build`] or [`TorqueFilter::build`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad<F> {
    c: Coefficients<F>,
    s1: F,
    s2: F,
}

impl<F: Real> Biquad<F> {
    /// The section with coefficients `c`, at rest (zero states).
    pub fn new(c: Coefficients<F>) -> Self {
        Self {
            c,
            s1: F::zero(),
            s2: F::zero(),
        }
    }

    /// Its coefficients.
    pub fn coefficients(&self) -> &Coefficients<F> {
        &self.c
    }

    /// One sample: `y = b₀x + s₁`, `s₁ ← b₁x − a₁y + s₂`, `s₂ ← b₂x − a₂y`.
    #[inline]
    pub fn update(&mut self, x: F) -> F {
        let c = &self.c;
        let y = c.b0 * x + self.s1;
        self.s1 = c.b1 * x - c.a1 * y + self.s2;
        self.s2 = c.b2 * x - c.a2 * y;
        y
    }

    /// Clears the states (the filter at rest).
    pub fn reset(&mut self) {
        self.s1 = F::zero();
        self.s2 = F::zero();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type C = (f64, f64);
    fn mul(a: C, b: C) -> C {
        (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
    }
    fn div(a: C, b: C) -> C {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    }
    fn abs(a: C) -> f64 {
        a.0.hypot(a.1)
    }

    /// The continuous notch `N(jω)`, from the equation of the module docs.
    fn analytic(cfg: &NotchConfig<f64>, w: f64) -> C {
        let (w0, zp) = (cfg.frequency, cfg.damping);
        let zz = cfg.depth * zp;
        let num = (w0 * w0 - w * w, 2.0 * zz * w0 * w);
        let den = (w0 * w0 - w * w, 2.0 * zp * w0 * w);
        div(num, den)
    }

    /// The discrete section's `H(e^{jωT})` from its coefficients.
    fn discrete(c: &Coefficients<f64>, w: f64, t: f64) -> C {
        let z1 = ((w * t).cos(), -(w * t).sin());
        let z2 = mul(z1, z1);
        let num = (c.b0 + c.b1 * z1.0 + c.b2 * z2.0, c.b1 * z1.1 + c.b2 * z2.1);
        let den = (1.0 + c.a1 * z1.0 + c.a2 * z2.0, c.a1 * z1.1 + c.a2 * z2.1);
        div(num, den)
    }

    /// The gain of the running filter at `w`, measured on a long sine.
    fn measured_gain(cfg: &NotchConfig<f64>, w: f64, t: f64) -> f64 {
        let mut n = cfg.build(t).unwrap();
        let (mut peak, total) = (0.0f64, 40_000);
        for k in 0..total {
            let y = n.update((w * t * k as f64).sin());
            if k > total / 2 {
                peak = peak.max(y.abs());
            }
        }
        peak
    }

    const T: f64 = 1e-3;
    const CFG: NotchConfig<f64> = NotchConfig {
        frequency: 1884.0,
        damping: 0.4,
        depth: 0.05,
    };

    #[test]
    fn notch_has_unit_dc_gain_and_its_depth_at_the_notch() {
        for depth in [0.0, 0.05, 0.3] {
            let cfg = NotchConfig { depth, ..CFG };
            let c = cfg.coefficients(T);
            let dc = (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
            assert!((dc - 1.0).abs() < 1e-12, "{dc}");
            let at = abs(discrete(&c, cfg.frequency, T));
            assert!((at - depth).abs() < 1e-9, "depth {depth}: {at}");
            // Nyquist: the bilinear transform maps s = ∞ to z = −1, where N = 1.
            let ny = abs(discrete(&c, core::f64::consts::PI / T, T));
            assert!((ny - 1.0).abs() < 1e-9, "{ny}");
        }
    }

    #[test]
    fn notch_response_is_the_continuous_one_on_the_warped_axis() {
        let c = CFG.coefficients(T);
        let k = CFG.frequency / (0.5 * CFG.frequency * T).tan();
        for w in [
            10.0, 100.0, 500.0, 1000.0, 1500.0, 1884.0, 2200.0, 2800.0, 3100.0,
        ] {
            let d = discrete(&c, w, T);
            let warped = analytic(&CFG, k * (0.5 * w * T).tan());
            assert!(
                (d.0 - warped.0).abs() < 1e-9 && (d.1 - warped.1).abs() < 1e-9,
                "ω {w}: {d:?} vs {warped:?}"
            );
            // Against the unwarped continuous notch: the warp moves ω to ω' = K·tan(ωT/2)
            // (ω₀T = 1.88 here, so ω' ≈ 0.69ω at low frequency). Below the notch
            // N(jω) ≈ 1 − j·2ζ_p(1 − d)·ω/ω₀, so the responses differ by about
            // 2ζ_p(1 − d)·|ω' − ω|/ω₀: the discretisation's known error.
            let a = analytic(&CFG, w);
            let err = abs((d.0 - a.0, d.1 - a.1));
            let wp = k * (0.5 * w * T).tan();
            let known = 2.0 * CFG.damping * (1.0 - CFG.depth) * (wp - w).abs() / CFG.frequency;
            if w <= 0.2 * CFG.frequency {
                assert!(err < 1.2 * known + 1e-4, "ω {w}: |Δ| {err}, known {known}");
            }
        }
        // The warp is the identity at ω₀ exactly.
        let d = discrete(&c, CFG.frequency, T);
        let a = analytic(&CFG, CFG.frequency);
        assert!(abs((d.0 - a.0, d.1 - a.1)) < 1e-9);
    }

    #[test]
    fn running_filter_has_the_designed_gain() {
        let c = CFG.coefficients(T);
        for w in [50.0, 600.0, 1884.0, 2500.0] {
            let want = abs(discrete(&c, w, T));
            let got = measured_gain(&CFG, w, T);
            assert!((got - want).abs() < 2e-3, "ω {w}: {got} vs {want}");
        }
    }

    #[test]
    fn f32_filter_follows_the_f64_one() {
        let cfg32 = NotchConfig::<f32> {
            frequency: 1884.0,
            damping: 0.4,
            depth: 0.05,
        };
        let (mut a, mut b) = (cfg32.build(1e-3).unwrap(), CFG.build(T).unwrap());
        for k in 0..5000 {
            let x = ((k as f64) * 0.37).sin() + 0.5;
            let (ya, yb) = (a.update(x as f32), b.update(x));
            assert!((f64::from(ya) - yb).abs() < 1e-4, "{k}: {ya} vs {yb}");
        }
    }

    #[test]
    fn invalid_parameters_are_refused_by_name() {
        let bad = |cfg: NotchConfig<f64>| cfg.validate(T).unwrap_err();
        let e = bad(NotchConfig {
            frequency: 3200.0,
            ..CFG
        });
        assert_eq!(
            (e.field, e.problem),
            ("notch.frequency", Problem::OutOfRange)
        );
        let e = bad(NotchConfig {
            frequency: f64::NAN,
            ..CFG
        });
        assert_eq!(
            (e.field, e.problem),
            ("notch.frequency", Problem::NotFinite)
        );
        let e = bad(NotchConfig {
            damping: 0.0,
            ..CFG
        });
        assert_eq!(
            (e.field, e.problem),
            ("notch.damping", Problem::NotPositive)
        );
        let e = bad(NotchConfig { depth: 1.0, ..CFG });
        assert_eq!((e.field, e.problem), ("notch.depth", Problem::OutOfRange));
        let e = bad(NotchConfig { depth: -0.1, ..CFG });
        assert_eq!((e.field, e.problem), ("notch.depth", Problem::Negative));
        assert_eq!(CFG.validate(0.0).unwrap_err().field, "period");
    }

    #[test]
    fn lead_lag_has_unit_dc_gain_and_its_high_frequency_gain() {
        let cfg = LeadLagConfig {
            zero: 500.0,
            pole: 150.0,
        };
        let c = cfg.coefficients(T);
        assert!(((c.b0 + c.b1) / (1.0 + c.a1) - 1.0).abs() < 1e-12);
        let ny = abs(discrete(&c, core::f64::consts::PI / T, T));
        assert!((ny - 0.3).abs() < 1e-9, "{ny}");
        // Tustin: the continuous lag on the axis ω' = (2/T)·tan(ωT/2).
        for w in [10.0, 150.0, 500.0, 2000.0] {
            let wp = 2.0 / T * (0.5 * w * T).tan();
            let want = div((1.0, wp / cfg.zero), (1.0, wp / cfg.pole));
            let d = discrete(&c, w, T);
            assert!(
                (d.0 - want.0).abs() < 1e-9 && (d.1 - want.1).abs() < 1e-9,
                "ω {w}"
            );
        }
        let e = TorqueFilter::LeadLag(LeadLagConfig {
            zero: 0.0,
            pole: 1.0,
        })
        .validate(T)
        .unwrap_err();
        assert_eq!(
            (e.field, e.problem),
            ("lead_lag.zero", Problem::NotPositive)
        );
    }

    #[test]
    fn reset_clears_the_states() {
        let mut n = CFG.build(T).unwrap();
        let first = n.update(1.0);
        n.update(-3.0);
        n.reset();
        assert_eq!(n.update(1.0), first);
    }
}
