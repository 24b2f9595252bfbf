//! The Stribeck-curve model: see [`Stribeck`].

use crate::friction::Friction;
use crate::hybrid::{Hybrid, SlidingLaw};
use crate::motion::{Contact, Motion};
use crate::params::{FrictionParams, Params};
use crate::twin::Kind;
use crate::worm::Worm;

/// A Stribeck curve with the Karnopp band: friction that falls from the static to the Coulomb
/// level as the speed rises.
///
/// ```text
/// |ω| <  DV:  as Karnopp (stuck / breakaway against T_s,eff(θ))
/// |ω| ≥ DV:  T_fric = F(θ, ω)·sgn(ω) + B·ω,
///             F(θ, ω) = T_d,eff(θ) + (T_s,eff(θ) − T_d,eff(θ))·exp(−(ω/v_s)²)
/// ```
///
/// Integrated by the same event-driven scheme as [`Karnopp`](crate::Karnopp). Below `7·v_s`
/// the RK4 step is also limited so that the speed changes by at most `v_s/10` per step (the
/// curve is resolved); above, the speed stays beyond `6·v_s`, where `exp(−36) < 3e-16`
/// leaves the Coulomb level, and the step is limited by the friction expansion only. For
/// `(ω/v_s)² > 40` the exponential is skipped (`exp(−40) ≈ 4e-18`, below an ulp of `F`).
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
    const RESOLUTION: f64 = 0.1;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plant;
    use crate::testing::flat;

    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: u32) -> f64 {
        let h = (b - a) / f64::from(n);
        let inner: f64 = (1..n)
            .map(|i| f(a + f64::from(i) * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(a) + inner + f(b)) * h / 3.0
    }

    /// Coasting from `ω0` with no torque on flat profiles: `J·ω' = −F(ω)` until `ω = DV`, so
    /// the stop takes `∫ J/F dω` and travels `∫ Jω/F dω` over `[DV, ω0]` (Simpson in the test).
    #[test]
    fn coasting_stop_matches_the_quadrature_of_the_curve() {
        let (ts, td, vs, w0) = (9.0, 7.2, 0.01, 0.1);
        let p = flat(ts, td);
        let (j, dv) = (p.inertia, p.friction.zero_velocity_band);
        let curve = |w: f64| td + (ts - td) * (-(w / vs) * (w / vs)).exp();
        let t_stop = simpson(|w| j / curve(w), dv, w0, 200_000);
        let distance = simpson(|w| j * w / curve(w), dv, w0, 200_000);
        let mut plant = Plant::<Stribeck>::with_model(p, 0).unwrap();
        plant.set_motion(0.0, w0);
        let stop_period = (t_stop / p.period).ceil() as u32;
        for n in 1..=stop_period + 100 {
            let m = plant.step(0.0);
            assert_eq!(m.contact == Contact::Stuck, n >= stop_period, "{n}");
        }
        let theta = plant.state().theta;
        assert!(
            (theta - distance).abs() < 1e-9 * distance,
            "{theta} vs {distance}"
        );
    }

    #[test]
    fn curve_falls_from_static_to_coulomb() {
        let p = Params::DEFAULT;
        let s = Stribeck::from_params(&p);
        let (ts, td) = (
            s.static_friction(Worm::A, 0.4),
            s.dynamic_friction(Worm::A, 0.4),
        );
        assert!((s.curve(Worm::A, 0.4, 0.0) - ts).abs() < 1e-12);
        assert!(
            (s.curve(Worm::A, 0.4, -0.01) - (td + (ts - td) / core::f64::consts::E)).abs() < 1e-12
        );
        assert_eq!(s.curve(Worm::A, 0.4, 1.0), td);
    }

    #[test]
    fn breakaway_is_at_the_static_level_as_in_karnopp() {
        let p = flat(9.0, 7.2);
        let mut plant = Plant::<Stribeck>::with_model(p, 0).unwrap();
        assert_eq!(plant.step(8.99).contact, Contact::Stuck);
        assert_eq!(plant.step(9.01).contact, Contact::Sliding);
    }
}
