//! A Stribeck curve with the Karnopp band: friction that falls from the static to the Coulomb
//! level as the speed rises.
//!
//! ```text
//! |ω| <  DV:  as Karnopp (stuck / breakaway against T_s,eff(θ))
//! |ω| ≥ DV:  T_fric = F(θ, ω)·sgn(ω) + B·ω,
//!             F(θ, ω) = T_d,eff(θ) + (T_s,eff(θ) − T_d,eff(θ))·exp(−(ω/v_s)²)
//! ```
//!
//! Integrated by the same event-driven scheme as [`Karnopp`](crate::Karnopp). Below `7·v_s`
//! the RK4 step is also limited so that the speed changes by at most `v_s/5` per step (the
//! curve is resolved); above, the speed stays beyond `6·v_s`, where `exp(−36) < 3e-16`
//! leaves the Coulomb level, and the step is limited by the friction expansion only. For
//! `(ω/v_s)² > 40` the exponential is skipped (`exp(−40) ≈ 4e-18`, below an ulp of `F`).

use crate::friction::{Contact, Friction, Kind, Motion, Worm};
use crate::hybrid::{Hybrid, SlidingLaw};
use crate::params::{FrictionParams, Params};

/// The Stribeck-curve model (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Stribeck {
    core: Hybrid,
    curve: Curve,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Curve {
    vs: f64,
    inv_vs: f64,
}

impl Curve {
    /// Fraction of `v_s` the speed may change in one step in the curved region.
    const RESOLUTION: f64 = 0.2;
}

impl SlidingLaw for Curve {
    const USES_STATIC: bool = true;

    #[inline]
    fn magnitude(&self, ts: f64, td: f64, omega: f64) -> f64 {
        let r = omega * self.inv_vs;
        let r2 = r * r;
        if r2 > 40.0 {
            td
        } else {
            td + (ts - td) * libm::exp(-r2)
        }
    }

    #[inline]
    fn max_step(&self, speed: f64, accel_bound: f64) -> f64 {
        if accel_bound <= 0.0 {
            f64::INFINITY
        } else if speed >= 7.0 * self.vs {
            (speed - 6.0 * self.vs) / accel_bound
        } else {
            Self::RESOLUTION * self.vs / accel_bound
        }
    }
}

impl Stribeck {
    /// Sliding friction magnitude `F(θ, ω)` of `worm` (viscous term excluded), N·m.
    pub fn curve(&self, worm: Worm, theta: f64, omega: f64) -> f64 {
        let ts = self.core.worms.value(worm, Kind::Static, theta);
        let td = self.core.worms.value(worm, Kind::Dynamic, theta);
        self.curve.magnitude(ts, td, omega)
    }
}

impl Friction for Stribeck {
    fn from_params(params: &Params) -> Self {
        let vs = params.stribeck.stribeck_velocity;
        Self {
            core: Hybrid::new(params),
            curve: Curve {
                vs,
                inv_vs: 1.0 / vs,
            },
        }
    }
    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact {
        self.core.advance(&self.curve, motion, drive, dt)
    }
    fn settle(&mut self) {}
    fn set_scale(&mut self, scale: f64) {
        self.core.set_scale(scale);
    }
    fn worm(&self) -> Worm {
        self.core.worm()
    }
    fn static_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.core.worms.value(worm, Kind::Static, theta)
    }
    fn dynamic_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.core.worms.value(worm, Kind::Dynamic, theta)
    }
    fn params(&self) -> &FrictionParams {
        &self.core.worms.params
    }
}
