//! The PID tracking loop of the identification's constant-velocity sweeps (the friction
//! sweeps of experiment 2 and the drive's multisine sweep).
//!
//! The reference `θ_ref` follows a constant-acceleration profile; the loop is
//! `u = Kp·e + Kd·(ω_ref − ω̂) + I + J·a`, `e = θ_ref − θ`, `I = clamp(I + Ki·e·T, ±I_max)`,
//! with the gains of a triple pole ([`pdf::triple_pole_gains`]) designed for the inertia `J`
//! and the acceleration fed forward. The velocity estimate `ω̂` is the count difference
//! through a first-order filter of [`VELOCITY_FILTER`], well above the loop's bandwidth.

use twinworm_control::pdf;

/// Time constant of the velocity estimate's first-order filter, s.
pub(super) const VELOCITY_FILTER: f64 = 2e-3;

/// The loop's state between periods.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tracking {
    gains: pdf::Gains<f64>,
    /// `J`, kg·m² (the feed-forward of the reference's acceleration).
    inertia: f64,
    /// `1 − e^{−T/τ}` of the velocity filter.
    beta: f64,
    /// Wheel angle of a count, rad.
    q: f64,
    /// Control period, s.
    t: f64,
    /// `I_max`, N·m.
    integral_limit: f64,
    theta_ref: f64,
    omega_ref: f64,
    integral: f64,
    velocity: f64,
    previous: i64,
}

impl Tracking {
    /// At rest at the reading `counts`, with a triple pole at `−pole` (rad/s) for inertia
    /// `inertia`, on an encoder of `q` rad per count at period `t` (s), the integral bounded
    /// by `integral_limit` (N·m).
    pub(super) fn new(
        inertia: f64,
        pole: f64,
        q: f64,
        t: f64,
        integral_limit: f64,
        counts: i64,
    ) -> Self {
        Self {
            gains: pdf::triple_pole_gains(inertia, pole),
            inertia,
            beta: 1.0 - (-t / VELOCITY_FILTER).exp(),
            q,
            t,
            integral_limit,
            theta_ref: counts as f64 * q,
            omega_ref: 0.0,
            integral: 0.0,
            velocity: 0.0,
            previous: counts,
        }
    }

    /// The command for the reading `counts` while the reference accelerates at `accel`
    /// (rad/s²), N·m; the reference then advances by one period.
    pub(super) fn command(&mut self, counts: i64, accel: f64) -> f64 {
        let (q, t) = (self.q, self.t);
        let pdf::Gains { kp, kd, ki } = self.gains;
        self.velocity += self.beta * ((counts - self.previous) as f64 * q / t - self.velocity);
        self.previous = counts;
        let e = self.theta_ref - counts as f64 * q;
        self.integral =
            (self.integral + ki * e * t).clamp(-self.integral_limit, self.integral_limit);
        let u =
            kp * e + kd * (self.omega_ref - self.velocity) + self.integral + self.inertia * accel;
        self.theta_ref += self.omega_ref * t + 0.5 * accel * t * t;
        self.omega_ref += accel * t;
        u
    }
}
