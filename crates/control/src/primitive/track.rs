//! [`Track`]: a PID loop tracking a piecewise constant-acceleration reference, optionally
//! with a multisine on top.

use super::{InvalidPrimitive, Multisine, Reading, Step, clamp, ticks, within};

/// Most phases of one [`Track`].
pub const MAX_PHASES: usize = 10;

/// One stretch of a [`Track`]: `ticks` periods at reference acceleration `accel` (rad/s²),
/// with the multisine added while `excite` holds.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TrackPhase {
    /// Periods (0: the phase is skipped).
    pub ticks: u32,
    /// Reference acceleration, rad/s².
    pub accel: f64,
    /// Whether the multisine is added.
    pub excite: bool,
}

/// A PID loop that tracks a reference starting at rest at the first reading, through
/// `phases` of constant acceleration (phase `i` of the primitive is `phases[i]`):
///
/// ```text
/// ω̂ ← ω̂ + β·((n − n₋₁)·q/T − ω̂)              first-order velocity filter
/// e  = θ_ref − n·q
/// I  ← clamp(I + Ki·e·T, ±I_max)
/// u  = Kp·e + Kd·(ω_ref − ω̂) + I + J·a (+ s_k while exciting)
/// θ_ref ← θ_ref + ω_ref·T + ½a·T²,   ω_ref ← ω_ref + a·T
/// ```
///
/// The identification's constant-velocity sweeps are a ramp up, a settling stretch, the
/// measured stretch and a ramp down; its drive identification adds the multisine `s_k`
/// ([`Multisine`], one value per excited period, `k` counting them
/// from 0) on the measured stretch. The gains come from the triple-pole design for the
/// identified inertia (the caller computes them, so a board and the host use the same bits).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Track {
    /// Proportional gain, N·m/rad.
    pub kp: f64,
    /// Derivative gain, N·m·s/rad.
    pub kd: f64,
    /// Integral gain, N·m/(rad·s).
    pub ki: f64,
    /// Feed-forward inertia `J`, kg·m².
    pub inertia: f64,
    /// Velocity filter coefficient `β ∈ (0, 1]`.
    pub beta: f64,
    /// Integrator bound `I_max`, N·m.
    pub integral_limit: f64,
    /// The phases, in order.
    pub phases: heapless::Vec<TrackPhase, MAX_PHASES>,
    /// The multisine added in the excited phases, if any (the runner of the job tabulates one
    /// period of it before the first period: [`Multisine::fill`]).
    pub multisine: Option<Multisine>,
}

impl Track {
    /// A track through `phases` (at most [`MAX_PHASES`]; the rest are ignored).
    pub fn new(
        gains: [f64; 3],
        inertia: f64,
        beta: f64,
        integral_limit: f64,
        phases: &[TrackPhase],
        multisine: Option<Multisine>,
    ) -> Self {
        Self {
            kp: gains[0],
            kd: gains[1],
            ki: gains[2],
            inertia,
            beta,
            integral_limit,
            phases: phases.iter().take(MAX_PHASES).copied().collect(),
            multisine,
        }
    }

    /// Periods of all phases together.
    pub fn ticks(&self) -> u64 {
        self.phases.iter().map(|p| u64::from(p.ticks)).sum()
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        within(self.kp, 0.0, 1e12, "kp")?;
        within(self.kd, 0.0, 1e12, "kd")?;
        within(self.ki, 0.0, 1e15, "ki")?;
        within(self.inertia, 0.0, 1e6, "inertia")?;
        within(self.beta, f64::MIN_POSITIVE, 1.0, "beta")?;
        within(self.integral_limit, 0.0, 1e6, "integral_limit")?;
        if self.phases.is_empty() {
            return Err(InvalidPrimitive { field: "phases" });
        }
        for p in &self.phases {
            within(p.accel, -1e6, 1e6, "phases.accel")?;
        }
        let total = self.ticks();
        if total == 0 || total > u64::from(super::MAX_TICKS) {
            return Err(InvalidPrimitive {
                field: "phases.ticks",
            });
        }
        if let Some(m) = &self.multisine {
            m.validate()?;
        }
        ticks(total as u32, "phases.ticks")
    }
}

/// A [`Track`] under way.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    spec: Track,
    q: f64,
    period: f64,
    started: bool,
    theta_ref: f64,
    omega_ref: f64,
    integral: f64,
    velocity: f64,
    previous: i64,
    /// Phase in progress, and its periods done.
    phase: usize,
    done: u32,
    /// Excited periods so far (the multisine's index).
    excited: usize,
}

impl Tracking {
    /// Starts `spec` at period `period` (s) and encoder resolution `q` (rad per count).
    pub fn new(spec: &Track, period: f64, q: f64) -> Self {
        Self {
            spec: spec.clone(),
            q,
            period,
            started: false,
            theta_ref: 0.0,
            omega_ref: 0.0,
            integral: 0.0,
            velocity: 0.0,
            previous: 0,
            phase: 0,
            done: 0,
            excited: 0,
        }
    }

    /// One period; `excitation(k)` is the multisine's `k`-th value, N·m (called only in
    /// excited phases of a track with a multisine).
    pub fn step(&mut self, reading: &Reading, excitation: impl FnOnce(usize) -> f64) -> Step {
        let (q, t) = (self.q, self.period);
        let c = reading.counts;
        if !self.started {
            self.started = true;
            self.theta_ref = c as f64 * q;
            self.previous = c;
        }
        // Skip finished (and empty) phases.
        let phases = &self.spec.phases;
        while phases.get(self.phase).is_some_and(|p| self.done >= p.ticks) {
            self.phase += 1;
            self.done = 0;
        }
        let Some(&TrackPhase { accel, excite, .. }) = phases.get(self.phase) else {
            return Step::Done;
        };
        self.done += 1;
        let s = &self.spec;
        self.velocity += s.beta * ((c - self.previous) as f64 * q / t - self.velocity);
        self.previous = c;
        let e = self.theta_ref - c as f64 * q;
        self.integral = clamp(
            self.integral + s.ki * e * t,
            -s.integral_limit,
            s.integral_limit,
        );
        let pid =
            s.kp * e + s.kd * (self.omega_ref - self.velocity) + self.integral + s.inertia * accel;
        let torque = if s.multisine.is_some() {
            let extra = if excite {
                let k = self.excited;
                self.excited += 1;
                excitation(k)
            } else {
                0.0
            };
            pid + extra
        } else {
            pid
        };
        self.theta_ref += self.omega_ref * t + 0.5 * accel * t * t;
        self.omega_ref += accel * t;
        Step::Command {
            torque,
            phase: self.phase as u8,
        }
    }
}
