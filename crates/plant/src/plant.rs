//! The simulator: actuator, mechanism with friction, encoder, and the seeded randomness.

use crate::actuator::Actuator;
use crate::encoder::Encoder;
use crate::error::ParamError;
use crate::friction::{Friction, Karnopp};
use crate::motion::{Contact, Motion};
use crate::params::Params;
use crate::rng::{Rng, splitmix64};
use crate::worm::Worm;

/// Position, velocity and simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Wheel angle `θ`, rad.
    pub theta: f64,
    /// Wheel velocity `ω`, rad/s.
    pub omega: f64,
    /// Simulated time since construction, s.
    pub time: f64,
}

/// What one control period produced, on the rigid plant and on the compliant drive
/// ([`crate::compliant::Plant::step`]) alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Simulated time at the end of the period, s.
    pub time: f64,
    /// Encoder reading at the end of the period (noise included), counts.
    pub counts: i64,
    /// True wheel angle, rad.
    pub theta: f64,
    /// True wheel velocity, rad/s.
    pub omega: f64,
    /// Torque the actuator applied during the period, N·m at the wheel (on the compliant
    /// drive: to the rotor, the amplifier offset included, cogging excluded).
    pub torque: f64,
    /// Whether the command was clipped by the DAC range or the torque limit.
    pub saturated: bool,
    /// The worm that carried the torque (the control worm at the end of the period).
    pub worm: Worm,
    /// The wheel stuck or sliding at the end of the period.
    pub contact: Contact,
}

/// The twin-worm index table: one [`Plant::step`] is one control period.
///
/// `M` is the friction model ([`Friction`]), [`Karnopp`] unless named.
///
/// ```
/// use twinworm_plant::{Contact, Params, Plant};
/// let mut plant = Plant::new(Params::default(), 42)?;
/// plant.reset_to(0.1);
/// // 5 N·m is below the static friction everywhere (≥ 6.98 N·m): nothing moves.
/// let m = plant.step(5.0);
/// assert_eq!(m.contact, Contact::Stuck);
/// assert_eq!(m.omega, 0.0);
/// // 60 N·m breaks away.
/// let m = plant.step(60.0);
/// assert!(m.omega > 0.0);
/// # Ok::<(), twinworm_plant::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Plant<M: Friction = Karnopp> {
    friction: M,
    actuator: Actuator,
    encoder: Encoder,
    motion: Motion,
    ticks: u64,
    period: f64,
    inertia: f64,
    variation_sigma: f64,
    variation: f64,
    jump: f64,
    counts: i64,
    move_rng: Rng,
    noise_rng: Rng,
}

impl Plant<Karnopp> {
    /// The default plant (Karnopp friction) of `params`, at rest at θ = 0, t = 0, with its
    /// randomness fixed by `seed`. The move factor starts at 1 (no variation drawn yet).
    ///
    /// # Errors
    /// The first invalid parameter ([`Params::validate`]).
    pub fn new(params: Params, seed: u64) -> Result<Self, ParamError> {
        Self::with_model(params, seed)
    }
}

impl<M: Friction> Plant<M> {
    /// Like [`Plant::new`] with another friction model, e.g. `Plant::<LuGre>::with_model`.
    ///
    /// ```
    /// use twinworm_plant::{LuGre, Params, Plant};
    /// let mut plant = Plant::<LuGre>::with_model(Params::default(), 1)?;
    /// let m = plant.step(100.0);
    /// assert!(m.omega > 0.0);
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    ///
    /// # Errors
    /// The first invalid parameter ([`Params::validate`]).
    pub fn with_model(params: Params, seed: u64) -> Result<Self, ParamError> {
        Self::with_model_ref(&params, seed)
    }

    /// [`Plant::with_model`] from borrowed parameters: the same plant, without a copy of the
    /// parameters (about 600 B) on the way. Out of line, so that the temporaries of the
    /// construction do not stay in the caller's stack frame while the plant runs (on a
    /// Cortex-M4F the construction inlined into the firmware's scenario loop cost 0.7 KB of
    /// stack).
    ///
    /// # Errors
    /// The first invalid parameter ([`Params::validate`]).
    #[inline(never)]
    pub fn with_model_ref(params: &Params, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        let encoder = Encoder::new(params.encoder.counts_per_rev, params.encoder.noise);
        let mut noise_seed = seed ^ 0x6A09_E667_F3BC_C909;
        Ok(Self {
            friction: M::from_params(params),
            actuator: Actuator::new(&params.actuator),
            encoder,
            motion: Motion::default(),
            ticks: 0,
            period: params.period,
            inertia: params.inertia,
            variation_sigma: params.friction.variation,
            variation: 1.0,
            jump: 1.0,
            counts: encoder.counts(0.0),
            move_rng: Rng::new(seed),
            noise_rng: Rng::new(splitmix64(&mut noise_seed)),
        })
    }

    /// Holds `command_nm` (N·m at the wheel; NaN counts as 0) through the actuator for one
    /// period and returns the measurement at its end.
    pub fn step(&mut self, command_nm: f64) -> Measurement {
        let drive = self.actuator.drive(command_nm);
        let contact = self
            .friction
            .advance(&mut self.motion, drive.torque, self.period);
        self.ticks += 1;
        self.counts = self.encoder.read(self.motion.theta, &mut self.noise_rng);
        Measurement {
            time: self.time(),
            counts: self.counts,
            theta: self.motion.theta,
            omega: self.motion.omega,
            torque: drive.torque,
            saturated: drive.saturated,
            worm: self.friction.worm(),
            contact,
        }
    }

    /// The last encoder reading (the noiseless count after construction or a reset).
    pub const fn counts(&self) -> i64 {
        self.counts
    }

    /// True angle, velocity and time.
    pub fn state(&self) -> State {
        State {
            theta: self.motion.theta,
            omega: self.motion.omega,
            time: self.time(),
        }
    }

    /// Simulated time, s: periods stepped × period (resets do not rewind it).
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.period
    }

    /// Places the wheel at rest at `theta_rad` (friction state settled, encoder read without
    /// noise). A non-finite angle is ignored.
    ///
    /// ```
    /// use twinworm_plant::{Params, Plant, RAD_PER_COUNT};
    /// let mut plant = Plant::new(Params::default(), 0)?;
    /// plant.reset_to(-2.5 * RAD_PER_COUNT);
    /// assert_eq!(plant.counts(), -3); // the encoder floors towards −∞
    /// assert_eq!(plant.state().omega, 0.0);
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn reset_to(&mut self, theta_rad: f64) {
        self.set_motion(theta_rad, 0.0);
    }

    /// Places the wheel at `theta_rad` moving at `omega_rad_s`, as [`Plant::reset_to`].
    /// Non-finite values are ignored.
    pub fn set_motion(&mut self, theta_rad: f64, omega_rad_s: f64) {
        if theta_rad.is_finite() && omega_rad_s.is_finite() {
            self.motion = Motion {
                theta: theta_rad,
                omega: omega_rad_s,
            };
            self.friction.settle();
            self.counts = self.encoder.counts(theta_rad);
        }
    }

    /// Starts a move: draws the per-move friction factor `1 + σ·N(0,1)` (clamped at 0) from
    /// the seeded generator.
    ///
    /// ```
    /// use twinworm_plant::{Params, Plant, Worm};
    /// let mut plant = Plant::new(Params::default(), 3)?;
    /// plant.begin_move();
    /// let s = plant.variation();
    /// assert!(s != 1.0 && (s - 1.0).abs() < 0.1); // σ = 2 %
    /// let nominal = plant.nominal_static_friction(Worm::A, 0.5);
    /// assert!((plant.static_friction_at(0.5) - s * nominal).abs() < 1e-12);
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn begin_move(&mut self) {
        let g = self.move_rng.gaussian();
        self.variation = (1.0 + self.variation_sigma * g).max(0.0);
        self.apply_scale();
    }

    /// Injects a sudden friction change: all friction is multiplied by `factor` (1 = none) on
    /// top of the move variation, from the next period on, until changed again. Negative
    /// factors count as 0; NaN is ignored.
    ///
    /// ```
    /// use twinworm_plant::{Params, Plant};
    /// let mut plant = Plant::new(Params::default(), 0)?;
    /// let before = plant.static_friction_at(0.3);
    /// plant.scale_friction(2.0);
    /// assert_eq!(plant.static_friction_at(0.3), 2.0 * before);
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn scale_friction(&mut self, factor: f64) {
        if !factor.is_nan() {
            self.jump = factor.max(0.0);
            self.apply_scale();
        }
    }

    fn apply_scale(&mut self) {
        self.friction.set_scale(self.variation * self.jump);
    }

    /// The per-move factor drawn by the last [`Plant::begin_move`] (1 before any).
    pub const fn variation(&self) -> f64 {
        self.variation
    }

    /// Total friction factor now: variation × injected factor.
    pub fn friction_scale(&self) -> f64 {
        self.variation * self.jump
    }

    /// Control period, s.
    pub const fn period(&self) -> f64 {
        self.period
    }

    /// Inertia `J`, kg·m².
    pub const fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Wheel angle of one encoder count, rad.
    pub const fn rad_per_count(&self) -> f64 {
        self.encoder.rad_per_count()
    }

    /// Encoder counts per revolution.
    pub const fn counts_per_rev(&self) -> u32 {
        self.encoder.counts_per_rev()
    }

    /// The encoder.
    pub const fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// The actuator (DAC step, limits).
    pub const fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The friction model.
    pub const fn friction(&self) -> &M {
        &self.friction
    }

    /// The worm that carried the last nonzero torque.
    pub fn worm(&self) -> Worm {
        self.friction.worm()
    }

    /// Effective static friction at `theta` for the current worm (variation and injected
    /// factor included), N·m: the torque the wheel breaks away above.
    pub fn static_friction_at(&self, theta: f64) -> f64 {
        self.friction.static_friction(self.friction.worm(), theta)
    }

    /// Effective dynamic (Coulomb) friction at `theta` for the current worm, N·m.
    pub fn dynamic_friction_at(&self, theta: f64) -> f64 {
        self.friction.dynamic_friction(self.friction.worm(), theta)
    }

    /// Nominal static friction `T_s,w(θ) + T_pre` of `worm` (no variation, no injected
    /// factor), N·m.
    pub fn nominal_static_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.friction.params().static_friction(worm, theta)
    }

    /// Its slope `dT_s,w/dθ`, N·m/rad: where it is positive, "friction increases".
    pub fn nominal_static_slope(&self, worm: Worm, theta: f64) -> f64 {
        self.friction.params().static_slope(worm, theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DacResolution, Frictionless, LuGre, RAD_PER_COUNT, Stribeck};

    fn ideal() -> Params {
        let mut p = Params::DEFAULT;
        p.actuator.dac = DacResolution::Continuous;
        p
    }

    #[test]
    fn torque_step_without_friction_is_a_parabola() {
        let p = ideal();
        let mut plant = Plant::<Frictionless>::with_model(p, 0).unwrap();
        let torque = 10.0;
        for n in 1..=1000u32 {
            let m = plant.step(torque);
            let t = f64::from(n) * p.period;
            let theta = torque * t * t / (2.0 * p.inertia);
            assert!((m.theta - theta).abs() <= 1e-9 * theta, "{n}");
            assert!((m.omega - torque * t / p.inertia).abs() <= 1e-9 * m.omega);
            assert!((m.time - t).abs() < 1e-15);
        }
    }

    /// `u = −Kp·θ − Kd·ω` sampled every `T` and held (zero-order hold) gives
    /// `x_{k+1} = A·x_k`, `A = [[1 − KpT²/2J, T − KdT²/2J], [−KpT/J, 1 − KdT/J]]`; with complex
    /// eigenvalues `ρe^{±iφ}`, `θ_k = ρᵏ(θ0 cos kφ + β sin kφ)`. Closed form, std math.
    #[test]
    fn sampled_linear_feedback_matches_its_closed_form() {
        let p = ideal();
        let (kp, kd, j, t) = (1000.0, 20.0, p.inertia, p.period);
        let a11 = 1.0 - kp * t * t / (2.0 * j);
        let a12 = t - kd * t * t / (2.0 * j);
        let a21 = -kp * t / j;
        let a22 = 1.0 - kd * t / j;
        let (tr, det) = (a11 + a22, a11 * a22 - a12 * a21);
        let rho = det.sqrt();
        let phi = (det - tr * tr / 4.0).sqrt().atan2(tr / 2.0);
        let theta0 = 0.01;
        let beta = (a11 * theta0 - rho * phi.cos() * theta0) / (rho * phi.sin());
        let mut plant = Plant::<Frictionless>::with_model(p, 0).unwrap();
        plant.reset_to(theta0);
        let mut s = plant.state();
        for k in 1..=800 {
            let m = plant.step(-kp * s.theta - kd * s.omega);
            s = plant.state();
            let kf = f64::from(k);
            let theta = rho.powf(kf) * (theta0 * (kf * phi).cos() + beta * (kf * phi).sin());
            assert!(
                (m.theta - theta).abs() < 1e-9 * theta0,
                "{k}: {} vs {theta}",
                m.theta
            );
        }
    }

    /// With a 1 µs period the sampled loop approaches the continuous response
    /// `θ(t) = θ0·e^{−ζωn t}(cos ωd t + ζωn/ωd sin ωd t)` to `O(ωn·T)`.
    #[test]
    fn fast_sampled_feedback_approaches_the_continuous_response() {
        let mut p = ideal();
        p.period = 1e-6;
        let (kp, kd, j) = (1000.0, 20.0, p.inertia);
        let wn = (kp / j).sqrt();
        let zeta = kd / (2.0 * (kp * j).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let theta0 = 0.01;
        let mut plant = Plant::<Frictionless>::with_model(p, 0).unwrap();
        plant.reset_to(theta0);
        for k in 1..=500_000u32 {
            let s = plant.state();
            let m = plant.step(-kp * s.theta - kd * s.omega);
            if k % 10_000 == 0 {
                let t = m.time;
                let theta = theta0
                    * (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
                assert!(
                    (m.theta - theta).abs() < 1e-4 * theta0,
                    "t = {t}: {} vs {theta}",
                    m.theta
                );
            }
        }
    }

    /// A few PD moves with variation and encoder noise, as `(bits of θ, ω, time), counts`.
    fn trace<M: Friction>(seed: u64) -> Vec<(u64, u64, u64, i64)> {
        let mut p = Params::DEFAULT;
        p.encoder.noise = 0.4;
        let mut plant = Plant::<M>::with_model(p, seed).unwrap();
        let q = plant.rad_per_count();
        let mut out = Vec::new();
        for mv in 0..3 {
            plant.reset_to(0.2 * f64::from(mv));
            plant.begin_move();
            let target = 0.2 * f64::from(mv) + 1f64.to_radians();
            let (mut c, mut last) = (plant.counts(), plant.counts());
            for _ in 0..300 {
                let om = (c - last) as f64 * q / p.period;
                let m = plant.step(16_200.0 * (target - c as f64 * q) - 324.0 * om);
                (last, c) = (c, m.counts);
                out.push((
                    m.theta.to_bits(),
                    m.omega.to_bits(),
                    m.time.to_bits(),
                    m.counts,
                ));
            }
        }
        out
    }

    #[test]
    fn same_seed_is_bit_identical_and_seeds_differ() {
        assert_eq!(trace::<Karnopp>(9), trace::<Karnopp>(9));
        assert_ne!(trace::<Karnopp>(9), trace::<Karnopp>(10));
        assert_eq!(trace::<Stribeck>(9), trace::<Stribeck>(9));
        assert_eq!(trace::<LuGre>(9), trace::<LuGre>(9));
        assert_ne!(trace::<LuGre>(9), trace::<LuGre>(10));
    }

    #[test]
    fn clones_continue_identically() {
        let mut a = Plant::new(Params::DEFAULT, 3).unwrap();
        a.begin_move();
        for _ in 0..50 {
            a.step(40.0);
        }
        let mut b = a.clone();
        for i in 0..200 {
            let u = if i % 7 < 3 { -30.0 } else { 25.0 };
            assert_eq!(a.step(u), b.step(u));
        }
    }

    #[test]
    fn per_move_variation_has_the_requested_spread() {
        let mut plant = Plant::new(Params::DEFAULT, 1).unwrap();
        assert_eq!(plant.variation(), 1.0);
        let n = 4000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            plant.begin_move();
            let v = plant.variation();
            assert_eq!(plant.friction_scale(), v);
            sum += v;
            sq += v * v;
        }
        let mean = sum / f64::from(n);
        let sd = (sq / f64::from(n) - mean * mean).sqrt();
        assert!((mean - 1.0).abs() < 0.0015, "{mean}");
        assert!((sd - 0.02).abs() < 0.0015, "{sd}");
        assert!(
            (plant.static_friction_at(0.1)
                - plant.variation() * plant.nominal_static_friction(Worm::A, 0.1))
            .abs()
                < 1e-12
        );
    }

    #[test]
    fn encoder_noise_does_not_change_the_friction_drawn() {
        let mut noisy = Params::DEFAULT;
        noisy.encoder.noise = 1.0;
        let (mut a, mut b) = (
            Plant::new(Params::DEFAULT, 5).unwrap(),
            Plant::new(noisy, 5).unwrap(),
        );
        for _ in 0..10 {
            a.begin_move();
            b.begin_move();
            assert_eq!(a.variation(), b.variation());
            for _ in 0..20 {
                a.step(1.0);
                b.step(1.0);
            }
        }
    }

    #[test]
    fn reset_places_the_wheel_at_rest_without_rewinding_time() {
        let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
        plant.step(100.0);
        plant.step(100.0);
        plant.reset_to(-0.5 * RAD_PER_COUNT);
        let s = plant.state();
        assert_eq!((s.theta, s.omega), (-0.5 * RAD_PER_COUNT, 0.0));
        assert!((s.time - 2e-3).abs() < 1e-18);
        assert_eq!(plant.counts(), -1);
        plant.reset_to(f64::NAN);
        assert_eq!(plant.state().theta, -0.5 * RAD_PER_COUNT, "NaN is ignored");
        plant.set_motion(1.0, f64::INFINITY);
        assert_eq!(
            plant.state().theta,
            -0.5 * RAD_PER_COUNT,
            "infinite velocity is ignored"
        );
    }

    #[test]
    fn measurement_reports_the_actuator_and_contact() {
        let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
        let m = plant.step(1000.0);
        assert!(m.saturated);
        assert_eq!(m.torque, 180.0 - 0.087890625);
        assert_eq!((m.worm, m.contact), (Worm::A, Contact::Sliding));
        assert_eq!(m.counts, plant.counts());
        let m = plant.step(f64::NAN);
        assert_eq!((m.torque, m.saturated), (0.0, false));
        assert_eq!(plant.period(), 1e-3);
        assert_eq!(plant.inertia(), 1.62);
        assert_eq!(plant.counts_per_rev(), 200_000);
    }

    #[test]
    fn invalid_parameters_are_refused() {
        let mut p = Params::DEFAULT;
        p.period = -1.0;
        assert_eq!(
            Plant::new(p, 0).unwrap_err(),
            ParamError::NotPositive("period")
        );
        assert!(Plant::<LuGre>::with_model(p, 0).is_err());
    }

    #[test]
    fn public_types_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Plant>();
        check::<Plant<LuGre>>();
        check::<Params>();
        check::<ParamError>();
        check::<Measurement>();
    }
}
