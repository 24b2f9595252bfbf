//! The compliant simulator: actuator, three-body chain with friction per body, encoder.

use super::chain::{self, Coeffs, ROTOR, TERMS, Table, U, WHEEL, WORMS, X};
use super::params::Params;
use crate::actuator::Actuator;
use crate::encoder::Encoder;
use crate::error::ParamError;
use crate::motion::Contact;
use crate::plant::Measurement;
use crate::profile::Local;
use crate::rng::{Rng, splitmix64};
use crate::twin::{Kind, TwinWorm};
use crate::worm::Worm;

mod integrate;

/// Fewest sub-steps per control period (the friction levels use the midpoint rule over one).
const MIN_SUBSTEPS: u32 = 2;
/// Largest `ρ·h`: the fastest mode turns by at most 2 rad in a sub-step, so a velocity cannot
/// change sign twice in one by the oscillation alone (that needs π).
const MAX_RATE_STEP: f64 = 2.0;
/// Most sub-steps per control period (a stiffer chain is refused).
const MAX_SUBSTEPS: u32 = 4096;

/// State of the clutch handover in `Δ = θ_r − θ_k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Clutch {
    /// Engaged with `Δ ≥ b` (worm A's clutch drives) or `Δ ≤ −b` (worm B's).
    Engaged(Worm),
    /// Inside the dead band `|Δ| < b`: no torque passes.
    Gap,
}

/// The compliant twin-worm index table; one [`Plant::step`] is one control period. See the
/// [module docs](super) for the model.
///
/// ```
/// use twinworm_plant::Contact;
/// use twinworm_plant::compliant::{Params, Plant};
/// let mut plant = Plant::new(Params::default(), 42)?;
/// plant.reset_to(0.1);
/// // 5 N·m breaks the rotor away (it carries 10 % of the friction) but only takes up the
/// // dead band and winds the shaft: the wheel stays.
/// let m = plant.step(5.0);
/// assert_eq!(m.contact, Contact::Stuck); // the wheel's; `plant.contacts()` has all three
/// assert_eq!(m.theta, 0.1);
/// // 60 N·m moves everything.
/// for _ in 0..5 {
///     plant.step(60.0);
/// }
/// assert!(plant.velocities()[2] > 0.0);
/// # Ok::<(), twinworm_plant::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    coeffs: Coeffs,
    table: Table,
    substeps: u32,
    substep: f64,
    inv_substep: f64,
    period: f64,
    actuator: Actuator,
    encoder: Encoder,
    /// Worm–wheel contact friction: the rigid profiles scaled by the contact share.
    worms: TwinWorm,
    /// Nominal `[static, dynamic]` Coulomb levels of rotor and wheel (before the move factor).
    levels: [[f64; 2]; 3],
    /// `b`, rad.
    half_band: f64,
    offset: f64,
    cogging: f64,
    /// Cogging order in the wheel-side rotor angle, `P·N`.
    cogging_order: f64,
    /// The motor's encoder and the gear ratio `N` that turns `θ_r` into the motor angle.
    motor_encoder: Option<(Encoder, f64)>,
    /// Angles relative to `reference`, and velocities.
    x: X,
    reference: f64,
    /// Per body: 0 stuck, ±1 sliding direction.
    dir: [f64; 3],
    /// `+1`/`−1` engaged on that side, 0 in the gap.
    side: f64,
    worm: Worm,
    /// Local expansions `[worm][static, dynamic]` of the contact friction.
    locals: [[Option<Local>; 2]; 2],
    /// Scratch: Taylor terms of the current segment.
    terms: [X; TERMS],
    /// The rate `(A·h)x + (B·h)u` at the end of the last segment, with its mode index and
    /// input, while the next segment starts from that state in that mode.
    carried: Option<(usize, U, X)>,
    ticks: u64,
    variation_sigma: f64,
    variation: f64,
    jump: f64,
    counts: i64,
    move_rng: Rng,
    noise_rng: Rng,
}

impl Plant {
    /// The compliant plant of `params`, at rest at θ = 0, t = 0, with its randomness fixed by
    /// `seed` (the same streams as the rigid [`crate::Plant`]).
    ///
    /// The sub-step is `h = period/n` with the least `n ≥ 2` that keeps `ρ·h ≤ 2`, `ρ` a
    /// bound of the chain's fastest rate (≈ `√(2(k₁ + k₂)/J_k)`): 3 sub-steps of 333 µs with
    /// the defaults. The 16 mode transitions are computed here.
    ///
    /// # Errors
    /// The first invalid parameter ([`Params::validate`]); `StepTooLarge("drive.shaft_stiffness")`
    /// if the chain would need more than 4096 sub-steps per period.
    pub fn new(params: Params, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        let rigid = &params.rigid;
        let d = &params.drive;
        let inertia = [d.rotor_inertia, d.worm_inertia, params.wheel_inertia()];
        let (c1, c2) = params.damping();
        let coeffs = Coeffs {
            inertia,
            inv_inertia: inertia.map(|j| 1.0 / j),
            k1: d.shaft_stiffness,
            c1,
            k2: d.mesh_stiffness,
            c2,
            viscous: rigid.friction.viscous,
        };
        let rate = chain::rate_bound(&coeffs);
        let needed = libm::ceil(rate * rigid.period / MAX_RATE_STEP);
        if needed.is_nan() || needed > f64::from(MAX_SUBSTEPS) {
            return Err(ParamError::StepTooLarge("drive.shaft_stiffness"));
        }
        let substeps = (needed as u32).max(MIN_SUBSTEPS);
        let substep = rigid.period / f64::from(substeps);
        // The worm–wheel contact keeps the share of the profiles not given to rotor and wheel;
        // the preload drag (the load worm's clutch) stays whole on the worm group.
        let contact_share = (1.0 - d.rotor_friction - d.wheel_friction).max(0.0);
        let mut contact = rigid.friction;
        for w in [&mut contact.worm_a, &mut contact.worm_b] {
            w.static_friction = w.static_friction.scaled(contact_share);
            w.dynamic_friction = w.dynamic_friction.scaled(contact_share);
        }
        let f = &rigid.friction;
        let mean = |kind: Kind| {
            let m = |w: &crate::WormFriction| match kind {
                Kind::Static => w.static_friction.mean(),
                Kind::Dynamic => w.dynamic_friction.mean(),
            };
            0.5 * (m(&f.worm_a) + m(&f.worm_b))
        };
        let (ms, md) = (mean(Kind::Static), mean(Kind::Dynamic));
        let encoder = Encoder::new(rigid.encoder.counts_per_rev, rigid.encoder.noise);
        // The rigid plant's derivation of the noise stream from the seed.
        let mut noise_seed = seed ^ 0x6A09_E667_F3BC_C909;
        let mut plant = Self {
            table: Table::new(&coeffs, substep),
            coeffs,
            substeps,
            substep,
            inv_substep: 1.0 / substep,
            period: rigid.period,
            actuator: Actuator::new(&rigid.actuator),
            encoder,
            worms: TwinWorm::new(&contact),
            levels: [
                [d.rotor_friction * ms, d.rotor_friction * md],
                [0.0, 0.0],
                [d.wheel_friction * ms, d.wheel_friction * md],
            ],
            half_band: 0.5 * d.dead_band,
            offset: d.amplifier_offset,
            cogging: d.cogging_amplitude,
            cogging_order: f64::from(d.cogging_periods) * rigid.actuator.gear_ratio,
            motor_encoder: (d.motor_counts_per_rev > 0).then(|| {
                (
                    Encoder::new(d.motor_counts_per_rev, 0.0),
                    rigid.actuator.gear_ratio,
                )
            }),
            x: [0.0; 6],
            reference: 0.0,
            dir: [0.0; 3],
            side: 0.0,
            worm: Worm::A,
            locals: [[None; 2]; 2],
            terms: [[0.0; 6]; TERMS],
            carried: None,
            ticks: 0,
            variation_sigma: rigid.friction.variation,
            variation: 1.0,
            jump: 1.0,
            counts: 0,
            move_rng: Rng::new(seed),
            noise_rng: Rng::new(splitmix64(&mut noise_seed)),
        };
        plant.reset_to(0.0);
        Ok(plant)
    }

    /// Holds `command_nm` (N·m at the wheel; NaN counts as 0) through the actuator for one
    /// period and returns the measurement at its end: the wheel's, as the rigid plant's
    /// ([`Measurement`]); the spring torques and every body's contact are
    /// [`Plant::shaft_torque`], [`Plant::mesh_torque`] and [`Plant::contacts`].
    pub fn step(&mut self, command_nm: f64) -> Measurement {
        let drive = self.actuator.drive(command_nm);
        let torque = drive.torque + self.offset;
        self.rebase();
        if !self.held(torque) {
            for _ in 0..self.substeps {
                self.advance(torque);
            }
        }
        self.ticks += 1;
        self.counts = self.encoder.read(self.wheel_angle(), &mut self.noise_rng);
        Measurement {
            time: self.time(),
            counts: self.counts,
            theta: self.wheel_angle(),
            omega: self.x[5],
            torque,
            saturated: drive.saturated,
            worm: self.worm,
            contact: self.contacts()[WHEEL],
        }
    }

    /// Moves the reference to the wheel so that the relative angles stay small (their
    /// rounding then resolves the spring deflections to ~1e-18 rad).
    fn rebase(&mut self) {
        let shift = self.x[WHEEL];
        if shift != 0.0 {
            self.reference += shift;
            for i in 0..3 {
                self.x[i] -= shift;
            }
        }
    }

    /// The last encoder reading (the noiseless count after construction or a reset).
    pub const fn counts(&self) -> i64 {
        self.counts
    }

    /// Simulated time, s: periods stepped × period (resets do not rewind it).
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.period
    }

    /// Places the chain at rest at `theta_rad`, springs relaxed (the clutch in the middle of
    /// its dead band), every body stuck; the encoder is read without noise. A non-finite angle
    /// is ignored.
    pub fn reset_to(&mut self, theta_rad: f64) {
        self.set_bodies([theta_rad; 3], [0.0; 3]);
    }

    /// Places rotor, worm group and wheel at `angles` (rad) moving at `velocities` (rad/s): a
    /// body at rest counts as stuck (it breaks away at the next step if its net torque exceeds
    /// its static friction), a moving one slides. The clutch state follows `θ_r − θ_k`.
    /// Non-finite values are ignored.
    ///
    /// ```
    /// use twinworm_plant::compliant::{Clutch, Params, Plant};
    /// let mut plant = Plant::new(Params::default(), 0)?;
    /// plant.set_bodies([1e-3, 0.0, 0.0], [0.0; 3]);
    /// assert_eq!(plant.clutch(), Clutch::Engaged(twinworm_plant::Worm::A));
    /// let t1 = 5e6 * (1e-3 - 1.5 * plant.rad_per_count()); // k₁(Δ − b)
    /// assert!((plant.shaft_torque() - t1).abs() < 1e-6 * t1);
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn set_bodies(&mut self, angles: [f64; 3], velocities: [f64; 3]) {
        if !(angles.iter().chain(&velocities).all(|v| v.is_finite())) {
            return;
        }
        self.reference = angles[WHEEL];
        self.carried = None;
        for i in 0..3 {
            self.x[i] = angles[i] - self.reference;
            self.x[3 + i] = velocities[i];
            self.dir[i] = if velocities[i] > 0.0 {
                1.0
            } else if velocities[i] < 0.0 {
                -1.0
            } else {
                0.0
            };
        }
        let delta = self.x[0] - self.x[1];
        self.side = if delta >= self.half_band && delta > 0.0 {
            1.0
        } else if delta <= -self.half_band && delta < 0.0 {
            -1.0
        } else if self.half_band == 0.0 {
            // No dead band: the coupling is a plain spring, always engaged.
            1.0
        } else {
            0.0
        };
        self.update_worm();
        self.counts = self.encoder.counts(self.wheel_angle());
    }

    /// Starts a move: draws the per-move friction factor `1 + σ·N(0,1)` (clamped at 0), as the
    /// rigid plant does from the same stream.
    pub fn begin_move(&mut self) {
        let g = self.move_rng.gaussian();
        self.variation = (1.0 + self.variation_sigma * g).max(0.0);
        self.apply_scale();
    }

    /// Multiplies all friction by `factor` (1 = none) on top of the move variation, until
    /// changed again. Negative factors count as 0; NaN is ignored.
    pub fn scale_friction(&mut self, factor: f64) {
        if !factor.is_nan() {
            self.jump = factor.max(0.0);
            self.apply_scale();
        }
    }

    fn apply_scale(&mut self) {
        self.worms.scale = self.scale();
        self.locals = [[None; 2]; 2];
    }

    /// The per-move factor drawn by the last [`Plant::begin_move`] (1 before any).
    pub const fn variation(&self) -> f64 {
        self.variation
    }

    /// Control period, s.
    pub const fn period(&self) -> f64 {
        self.period
    }

    /// Integration sub-step `h`, s (a divisor of the period).
    pub const fn substep(&self) -> f64 {
        self.substep
    }

    /// Wheel angle of one encoder count, rad.
    pub const fn rad_per_count(&self) -> f64 {
        self.encoder.rad_per_count()
    }

    /// The actuator (DAC step, limits).
    pub const fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// Wheel angle `θ_w`, rad (the encoder's).
    pub fn wheel_angle(&self) -> f64 {
        self.reference + self.x[WHEEL]
    }

    /// Worm-group angle `θ_k` (at the wheel), rad.
    pub fn worm_angle(&self) -> f64 {
        self.reference + self.x[WORMS]
    }

    /// Rotor angle `θ_r` (at the wheel), rad.
    pub fn rotor_angle(&self) -> f64 {
        self.reference + self.x[ROTOR]
    }

    /// The motor encoder's reading of the rotor, `⌊N·θ_r/q_m⌋` counts of the motor encoder
    /// (`q_m = 2π/motor_counts_per_rev`, `N` the gear ratio); `None` when the drive has no
    /// motor encoder. One count is `2π/(N·motor_counts_per_rev)` rad at the wheel
    /// ([`Plant::motor_rad_per_count`]).
    ///
    /// ```
    /// use twinworm_plant::compliant::{Params, Plant};
    /// let mut plant = Plant::new(Params::default(), 0)?;
    /// plant.reset_to(0.01);
    /// let q = plant.motor_rad_per_count().expect("the default motor has an encoder");
    /// assert_eq!(plant.motor_counts(), Some((0.01 / q).floor() as i64));
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn motor_counts(&self) -> Option<i64> {
        self.motor_encoder
            .map(|(encoder, ratio)| encoder.counts(ratio * self.rotor_angle()))
    }

    /// The wheel-side angle of one motor-encoder count, `2π/(N·motor_counts_per_rev)` rad;
    /// `None` without a motor encoder.
    pub fn motor_rad_per_count(&self) -> Option<f64> {
        self.motor_encoder
            .map(|(encoder, ratio)| encoder.rad_per_count() / ratio)
    }

    /// `[θ_r, θ_k, θ_w]`, rad.
    pub fn angles(&self) -> [f64; 3] {
        [self.rotor_angle(), self.worm_angle(), self.wheel_angle()]
    }

    /// `[ω_r, ω_k, ω_w]`, rad/s.
    pub fn velocities(&self) -> [f64; 3] {
        [self.x[3], self.x[4], self.x[5]]
    }

    /// Inertias `[J_r, J_k, J_w]`, kg·m².
    pub const fn inertias(&self) -> [f64; 3] {
        self.coeffs.inertia
    }

    /// Shaft torque `T₁ = k₁·dz(θ_r − θ_k, b) + c₁(ω_r − ω_k)` (0 in the gap), N·m.
    pub fn shaft_torque(&self) -> f64 {
        if self.side == 0.0 {
            0.0
        } else {
            self.coeffs.shaft(&self.x) - self.side * self.coeffs.k1 * self.half_band
        }
    }

    /// Mesh torque `T₂ = k₂(θ_k − θ_w) + c₂(ω_k − ω_w)`, N·m.
    pub fn mesh_torque(&self) -> f64 {
        self.coeffs.mesh(&self.x)
    }

    /// The control worm: the engaged clutch's (A on the side `θ_r − θ_k ≥ b`), kept in the
    /// gap; without a dead band, the sign of `θ_r − θ_k`.
    pub const fn worm(&self) -> Worm {
        self.worm
    }

    /// The clutch handover state.
    pub fn clutch(&self) -> Clutch {
        if self.side > 0.0 {
            Clutch::Engaged(Worm::A)
        } else if self.side < 0.0 {
            Clutch::Engaged(Worm::B)
        } else {
            Clutch::Gap
        }
    }

    /// Stuck or sliding, per body (rotor, worm group, wheel).
    pub fn contacts(&self) -> [Contact; 3] {
        self.dir.map(|d| {
            if d == 0.0 {
                Contact::Stuck
            } else {
                Contact::Sliding
            }
        })
    }
}
