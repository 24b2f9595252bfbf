//! Friction of the twin-worm mechanism: the [`Friction`] trait, the [`Karnopp`] model
//! (default) and an ideal [`Frictionless`] mechanism.

use crate::hybrid::{self, Hybrid};
use crate::motion::{Contact, Motion};
use crate::params::{FrictionParams, Params};
use crate::twin::Kind;
use crate::worm::Worm;

/// A friction law together with the integrator its discontinuities need.
///
/// The plant calls [`Friction::advance`] once per control period with the torque held by the
/// actuator; the model integrates `J·ω' = T_in − T_fric`, `θ' = ω` over that period itself,
/// because where the law is discontinuous (sticking) only the model knows how to step.
/// Implementations must be deterministic: the same calls give the same bits.
pub trait Friction {
    /// The model for `params` (already validated).
    fn from_params(params: &Params) -> Self
    where
        Self: Sized;

    /// Advances `motion` by `dt` s under the constant wheel torque `drive` (N·m).
    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact;

    /// Brings internal friction state to rest (the wheel was placed somewhere).
    fn settle(&mut self);

    /// Sets the move factor `s ≥ 0` multiplying all friction.
    fn set_scale(&mut self, scale: f64);

    /// The control worm (the one that carried the last nonzero torque).
    fn worm(&self) -> Worm;

    /// Effective breakaway friction `T_s,eff(θ)` of `worm`, N·m.
    fn static_friction(&self, worm: Worm, theta: f64) -> f64;

    /// Effective Coulomb (dynamic) friction `T_d,eff(θ)` of `worm`, N·m.
    fn dynamic_friction(&self, worm: Worm, theta: f64) -> f64;

    /// The friction parameters the model uses.
    fn params(&self) -> &FrictionParams;
}

/// Karnopp (1985) stick-slip friction with the zero-velocity band `DV` (default model):
///
/// ```text
/// |ω| <  DV:  T_fric = clamp(T_in, −T_s,eff(θ), +T_s,eff(θ));  ω reset to 0 while |T_in| ≤ T_s,eff
/// |ω| ≥ DV:  T_fric = T_d,eff(θ)·sgn(ω) + B·ω
/// J·ω' = T_in − T_fric,   θ' = ω
/// ```
///
/// The model is integrated event by event (see the crate docs): stuck periods cost no
/// integration at all, band crossings are located inside the period, and `ω` is exactly 0
/// while stuck. [`Plant::new`](crate::Plant::new) uses it.
///
/// ```
/// use twinworm_plant::{Contact, Params, Plant, Worm};
/// let mut plant = Plant::new(Params::default(), 0)?;
/// let ts = plant.nominal_static_friction(Worm::B, 0.0);
/// assert_eq!(plant.step(-(ts - 0.1)).contact, Contact::Stuck);
/// assert_eq!(plant.step(-(ts + 0.1)).contact, Contact::Sliding);
/// # Ok::<(), twinworm_plant::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Karnopp {
    core: Hybrid,
}

/// Sliding law of Karnopp: the Coulomb level `T_d,eff(θ)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coulomb;

impl hybrid::SlidingLaw for Coulomb {
    const USES_STATIC: bool = false;
    #[inline]
    fn magnitude(&self, _ts: f64, td: f64, _speed: f64) -> f64 {
        td
    }
    #[inline]
    fn max_step(&self, _speed: f64, _accel_bound: f64) -> f64 {
        f64::INFINITY
    }
}

impl Friction for Karnopp {
    fn from_params(params: &Params) -> Self {
        Self {
            core: Hybrid::new(params),
        }
    }
    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact {
        self.core.advance(&Coulomb, motion, drive, dt)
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

/// An ideal mechanism without friction: `J·ω' = T_in`, integrated exactly
/// (`θ += ω·dt + T_in·dt²/(2J)`). For tests and inertia identification.
#[derive(Debug, Clone, PartialEq)]
pub struct Frictionless {
    params: FrictionParams,
    inv_inertia: f64,
    worm: Worm,
}

impl Friction for Frictionless {
    fn from_params(params: &Params) -> Self {
        Self {
            params: params.friction,
            inv_inertia: 1.0 / params.inertia,
            worm: Worm::A,
        }
    }
    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact {
        self.worm = Worm::carrying(drive, self.worm);
        let a = drive * self.inv_inertia;
        motion.theta += dt * (motion.omega + 0.5 * a * dt);
        motion.omega += a * dt;
        if motion.omega == 0.0 {
            Contact::Stuck
        } else {
            Contact::Sliding
        }
    }
    fn settle(&mut self) {}
    fn set_scale(&mut self, _scale: f64) {}
    fn worm(&self) -> Worm {
        self.worm
    }
    fn static_friction(&self, _worm: Worm, _theta: f64) -> f64 {
        0.0
    }
    fn dynamic_friction(&self, _worm: Worm, _theta: f64) -> f64 {
        0.0
    }
    fn params(&self) -> &FrictionParams {
        &self.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{design_static, flat};
    use crate::{Plant, RAD_PER_COUNT};
    use proptest::prelude::{prop_assert, prop_assert_eq, proptest};

    const STEP: f64 = 0.087890625;

    /// 20 angles spread over a revolution, away from any special point.
    fn angles() -> impl Iterator<Item = f64> {
        (0..20).map(|i| 0.0123 + f64::from(i) * core::f64::consts::TAU / 20.0)
    }

    #[test]
    fn torque_below_static_friction_never_moves_the_wheel() {
        for theta in angles() {
            for (sign, worm) in [(1.0, Worm::A), (-1.0, Worm::B)] {
                let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
                plant.reset_to(theta);
                let c0 = plant.counts();
                // The DAC rounds to the nearest level: this applies at most T_s − STEP/2.
                let u = sign * (design_static(worm, theta) - STEP);
                for _ in 0..10_000 {
                    let m = plant.step(u);
                    assert!(m.torque.abs() < design_static(worm, theta));
                    assert_eq!((m.contact, m.omega, m.theta), (Contact::Stuck, 0.0, theta));
                }
                assert_eq!(
                    plant.counts(),
                    c0,
                    "θ = {theta}, {worm:?}: moved after 10 s"
                );
                assert_eq!(plant.worm(), worm);
            }
        }
    }

    #[test]
    fn torque_just_above_static_friction_breaks_away() {
        for theta in angles() {
            for (sign, worm) in [(1.0, Worm::A), (-1.0, Worm::B)] {
                let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
                plant.reset_to(theta);
                // Applies the first or second DAC level above T_s.
                let m = plant.step(sign * (design_static(worm, theta) + STEP));
                assert!(m.torque.abs() > design_static(worm, theta));
                assert!(m.torque.abs() <= design_static(worm, theta) + 1.5 * STEP);
                assert_eq!(m.contact, Contact::Sliding);
                assert!(
                    sign * m.omega > 0.0 && sign * (m.theta - theta) > 0.0,
                    "θ = {theta}"
                );
            }
        }
    }

    /// From rest under `T > T_s` (flat profiles): the band phase accelerates at
    /// `(T − T_s)/J` until `ω = DV`, then the slide at `(T − T_d)/J`. Closed form in the test.
    #[test]
    fn breakaway_then_slide_follow_the_closed_form() {
        let (ts, td, t_in) = (9.0, 7.2, 20.0);
        let p = flat(ts, td);
        let (j, dv) = (p.inertia, p.friction.zero_velocity_band);
        let mut plant = Plant::new(p, 0).unwrap();
        let (a_band, a_slide) = ((t_in - ts) / j, (t_in - td) / j);
        let t_b = dv / a_band;
        let theta_b = 0.5 * a_band * t_b * t_b;
        for n in 1..=500 {
            let m = plant.step(t_in);
            let t = f64::from(n) * 1e-3;
            let s = t - t_b;
            let (theta, omega) = (theta_b + dv * s + 0.5 * a_slide * s * s, dv + a_slide * s);
            assert!(
                (m.theta - theta).abs() <= 1e-13 + 1e-12 * theta,
                "{n}: {} vs {theta}",
                m.theta
            );
            assert!((m.omega - omega).abs() <= 1e-12 * omega, "{n}");
        }
    }

    #[test]
    fn sliding_acceleration_is_torque_minus_dynamic_friction_over_inertia() {
        let (ts, td) = (9.0, 7.2);
        for t_in in [7.5, 9.5, 30.0, -12.0] {
            let mut plant = Plant::new(flat(ts, td), 0).unwrap();
            let sign: f64 = if t_in > 0.0 { 1.0 } else { -1.0 };
            plant.set_motion(0.0, sign * 0.3);
            let w0 = plant.step(t_in).omega;
            for _ in 0..99 {
                plant.step(t_in);
            }
            let w1 = plant.step(t_in).omega;
            let a = (w1 - w0) / 0.1;
            let expected = (t_in - sign * td) / plant.inertia();
            assert!(
                (a - expected).abs() < 1e-9 * expected.abs(),
                "{t_in}: {a} vs {expected}"
            );
        }
    }

    /// A slide decelerating under `T < T_d` stops where the closed form says (ω reaches `DV`
    /// at `t* = (ω0 − DV)/a`), then holds `ω = 0` exactly: no chattering through zero.
    #[test]
    fn decelerating_slide_stops_at_the_located_event_and_stays_stuck() {
        let (ts, td, t_in, w0) = (9.0, 7.2, 3.0, 0.05);
        let p = flat(ts, td);
        let (j, dv) = (p.inertia, p.friction.zero_velocity_band);
        let mut plant = Plant::new(p, 0).unwrap();
        plant.set_motion(0.0, w0);
        let a = (td - t_in) / j;
        let t_stop = (w0 - dv) / a;
        let theta_stop = w0 * t_stop - 0.5 * a * t_stop * t_stop;
        let stop_period = (t_stop / 1e-3).ceil() as u32;
        for n in 1..=2000u32 {
            let m = plant.step(t_in);
            if n < stop_period {
                assert_eq!(m.contact, Contact::Sliding, "{n}");
            } else {
                assert_eq!((m.contact, m.omega), (Contact::Stuck, 0.0), "{n}");
                assert!(
                    (m.theta - theta_stop).abs() < 1e-15,
                    "{n}: {} vs {theta_stop}",
                    m.theta
                );
            }
        }
    }

    /// Sliding forward under a strong reverse torque: decelerate at `(T + T_d)/J` down to `DV`,
    /// cross the band at `(T + T_s)/J`, slide back at `(T + T_d)/J`. Closed form in the test.
    #[test]
    fn reversal_crosses_the_band_and_slides_back() {
        let (ts, td, t_in, w0) = (9.0, 7.2, -20.0, 0.01);
        let p = flat(ts, td);
        let (j, dv) = (p.inertia, p.friction.zero_velocity_band);
        let mut plant = Plant::new(p, 0).unwrap();
        plant.set_motion(0.0, w0);
        // Band: the clamp holds against the drive, T_fric = sgn(T)·T_s = −T_s.
        let (a1, a2) = ((t_in - td) / j, (t_in + ts) / j);
        let t1 = (dv - w0) / a1;
        let th1 = w0 * t1 + 0.5 * a1 * t1 * t1;
        let t2 = -2.0 * dv / a2;
        let th2 = th1 + dv * t2 + 0.5 * a2 * t2 * t2;
        let a3 = (t_in + td) / j;
        for n in 1..=50 {
            let m = plant.step(t_in);
            let s = f64::from(n) * 1e-3 - t1 - t2;
            assert!(s > 0.0);
            let theta = th2 - dv * s + 0.5 * a3 * s * s;
            assert!(
                (m.theta - theta).abs() < 1e-15 + 1e-12 * theta.abs(),
                "{n}: {} vs {theta}",
                m.theta
            );
            assert_eq!(m.worm, Worm::B);
        }
    }

    /// Slow ramps from rest at 100 angles: the torque at which the wheel first moves is the
    /// first DAC level above the default static profile (within one DAC step), both worms.
    #[test]
    fn breakaway_torque_from_slow_ramps_matches_the_static_profile() {
        for i in 0..100 {
            let theta = 0.0371 + f64::from(i) * core::f64::consts::TAU / 100.0;
            for (sign, worm) in [(1.0, Worm::A), (-1.0, Worm::B)] {
                let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
                plant.reset_to(theta);
                let ts = design_static(worm, theta);
                // A quarter of a DAC step per period: each level is held for ~4 periods.
                let mut u = ts - 10.0 * STEP;
                let breakaway = loop {
                    let m = plant.step(sign * u);
                    if m.omega != 0.0 {
                        break m.torque.abs();
                    }
                    assert_eq!(m.theta, theta);
                    u += 0.25 * STEP;
                };
                let excess = breakaway - ts;
                assert!(
                    excess > 0.0 && excess <= STEP,
                    "θ = {theta} {worm:?}: {breakaway} vs {ts}"
                );
            }
        }
    }

    /// The textbook discrete Karnopp scheme written out in the test: 1 µs sub-steps, the band
    /// test and clamp per sub-step, `ω` reset while stuck, std `cos` for the profile (worm by the sign of
    /// the torque). `DV = 1e-3 ≥ h·T_max/J`, as that scheme needs. Returns `(θ, ω)`.
    fn design_discrete_period(theta: &mut f64, omega: &mut f64, torque: f64, worm: Worm, dv: f64) {
        let (h, j) = (1e-6, 1.62);
        for _ in 0..1000 {
            let f = if omega.abs() < dv {
                let ts = design_static(worm, *theta);
                if torque.abs() <= ts {
                    *omega = 0.0;
                    continue;
                }
                ts * torque.signum()
            } else {
                crate::testing::design_dynamic(worm, *theta) * omega.signum()
            };
            let a = (torque - f) / j;
            *theta += *omega * h + 0.5 * a * h * h;
            *omega += a * h;
        }
    }

    /// PD moves (on the true state, ideal DAC) through breakaway, saturated acceleration,
    /// slide, stop and stuck tail agree with the naive 1 µs discrete form to 1e-8 rad (3e-4
    /// counts). With light damping they also overshoot, brake on worm B and reverse; there
    /// the naive form mis-times each band crossing by up to a sub-step while the friction
    /// jumps by `T_s + T_d` (from opposing the motion to opposing the drive), ~1e-5 rad/s per
    /// reversal, which the loop carries on: agreement to 5e-7 rad (0.016 counts).
    #[test]
    fn pd_moves_match_the_design_discrete_form_with_tiny_substeps() {
        let mut p = Params::DEFAULT;
        p.actuator.dac = crate::DacResolution::Continuous;
        p.friction.zero_velocity_band = 1e-3;
        for (kp, kd, tolerance) in [(16_200.0, 324.0, 1e-8), (16_200.0, 40.0, 5e-7)] {
            let mut worst: f64 = 0.0;
            for start in [0.2, 1.9, 3.3, 5.0] {
                let target = start + 1f64.to_radians();
                let mut plant = Plant::new(p, 0).unwrap();
                plant.reset_to(start);
                let (mut th, mut om, mut worm) = (start, 0.0, Worm::A);
                let (mut on_b, mut backwards) = (false, false);
                for _ in 0..400 {
                    let s = plant.state();
                    let m = plant.step(kp * (target - s.theta) - kd * s.omega);
                    // The actuator saturates at ±180 N·m.
                    let u = (kp * (target - th) - kd * om).clamp(-180.0, 180.0);
                    worm = Worm::carrying(u, worm);
                    design_discrete_period(
                        &mut th,
                        &mut om,
                        u,
                        worm,
                        p.friction.zero_velocity_band,
                    );
                    worst = worst.max((m.theta - th).abs());
                    on_b |= m.worm == Worm::B && m.contact == Contact::Sliding;
                    backwards |= m.omega < 0.0;
                }
                assert_eq!(plant.state().omega, 0.0, "the move ends stuck");
                assert_eq!(
                    on_b && backwards,
                    kd < 100.0,
                    "light damping overshoots, stiff does not"
                );
            }
            assert!(
                worst < tolerance,
                "Kd = {kd}: largest difference {worst} rad"
            );
        }
    }

    #[test]
    fn worms_follow_the_sign_of_the_torque_and_differ() {
        let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
        plant.reset_to(0.2);
        assert_eq!(plant.step(1.0).worm, Worm::A);
        let a = plant.static_friction_at(0.2);
        assert_eq!(
            plant.step(0.0).worm,
            Worm::A,
            "zero torque keeps the last worm"
        );
        assert_eq!(plant.step(-1.0).worm, Worm::B);
        let b = plant.static_friction_at(0.2);
        assert!((a - design_static(Worm::A, 0.2)).abs() < 1e-12);
        assert!((b - design_static(Worm::B, 0.2)).abs() < 1e-12);
        assert!((a - b).abs() > 0.1);
        assert_eq!(plant.step(0.0).worm, Worm::B);
    }

    #[test]
    fn injected_friction_jump_holds_a_wheel_that_would_move() {
        let theta = 1.0;
        let u = 1.5 * design_static(Worm::A, theta);
        let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
        plant.reset_to(theta);
        plant.scale_friction(2.0);
        assert_eq!(plant.friction_scale(), 2.0);
        assert_eq!(plant.step(u).contact, Contact::Stuck);
        plant.scale_friction(1.0);
        assert_eq!(plant.step(u).contact, Contact::Sliding);
        plant.scale_friction(f64::NAN);
        assert_eq!(plant.friction_scale(), 1.0, "NaN is ignored");
    }

    #[test]
    fn zero_friction_karnopp_is_frictionless_while_driven() {
        let p = Params {
            friction: FrictionParams::NONE,
            ..flat(0.0, 0.0)
        };
        let mut plant = Plant::new(p, 0).unwrap();
        for _ in 0..100 {
            plant.step(3.0);
        }
        let t: f64 = 0.1;
        let theta = 3.0 * t * t / (2.0 * p.inertia);
        assert!((plant.state().theta - theta).abs() < 1e-12 * theta);
    }

    #[test]
    fn frictionless_model_reports_no_friction() {
        let mut plant = Plant::<Frictionless>::with_model(Params::DEFAULT, 0).unwrap();
        assert_eq!(plant.static_friction_at(0.3), 0.0);
        assert_eq!(plant.step(-1.0).worm, Worm::B);
        assert_eq!(plant.step(0.0).contact, Contact::Sliding);
    }

    proptest! {
        /// With zero input the kinetic energy never grows, and the wheel ends exactly stuck
        /// (the slowest deceleration is `min T_d,eff / J` ≥ 3.5 rad/s²).
        #[test]
        fn zero_input_never_increases_energy(theta in 0.0f64..6.3, omega in -2.0f64..2.0) {
            let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
            plant.set_motion(theta, omega);
            let mut energy = omega * omega;
            for _ in 0..700 {
                let m = plant.step(0.0);
                prop_assert!(m.omega * m.omega <= energy);
                energy = m.omega * m.omega;
            }
            prop_assert_eq!(plant.state().omega, 0.0);
        }

        /// Any torque below the local static friction leaves a resting wheel exactly where it is.
        #[test]
        fn resting_wheel_holds_below_breakaway(theta in -20.0f64..20.0, frac in -0.99f64..0.99) {
            let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
            plant.reset_to(theta);
            let worm = Worm::carrying(frac, Worm::A);
            let u = frac * (design_static(worm, theta) - STEP);
            for _ in 0..50 {
                let m = plant.step(u);
                prop_assert_eq!(m.theta, theta);
                prop_assert_eq!(m.omega, 0.0);
            }
            prop_assert_eq!(plant.counts(), crate::Encoder::new(200_000, 0.0).counts(theta));
            prop_assert!(RAD_PER_COUNT > 0.0);
        }
    }
}
