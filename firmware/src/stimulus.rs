//! What moves the encoder counter of the controller images after each tick, as the
//! quadrature decoder would on a board: a scripted trajectory ([`Script`]), or a rigid body
//! that the commanded torque drives ([`Table`]), with the model the fault monitor holds it to
//! ([`monitor_model`], feature `monitor`).
//!
//! The script is not a model of the table. The counter approaches each move's target by 1/64
//! of the remaining distance per tick with ±1 count of jitter (a deterministic xorshift), so
//! the controller sees large, small and never-quite-zero errors and velocities, as during real
//! moves, and the supervisor's runaway and stall checks stay quiet (at most ~70 counts per
//! tick, about 2 rad/s). A scripted motion does not obey the torque, so the monitor would
//! rightly refuse it: the monitored images run on the [`Table`].

#[cfg(feature = "monitor")]
use twinworm_control::{
    monitor::{Bounds, BreakawayProfile},
    profile::{Harmonic, Profile},
};

/// The trajectory's state.
pub struct Script {
    position: i64,
    rng: u32,
}

impl Script {
    /// At rest at 0.
    pub const fn new() -> Self {
        Self {
            position: 0,
            rng: 0x9E37_79B9,
        }
    }

    /// Moves one tick towards `target` (the torque is ignored); returns the new position
    /// (counts).
    pub fn step(&mut self, target: i64, _torque: f32) -> i64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 17;
        self.rng ^= self.rng << 5;
        let jitter = i64::from(self.rng % 3) - 1;
        // `>> 6`, not `/ 64`: at opt-level "z" the division is a call to `__aeabi_ldivmod`.
        self.position += ((target - self.position) >> 6) + jitter;
        self.position
    }
}

impl Default for Script {
    fn default() -> Self {
        Self::new()
    }
}

/// The monitored image's table: a rigid body `J·θ'' = T − T_f` under the commanded torque
/// `T`, with Coulomb friction `T_c` = 6 N·m (below the lowest breakaway bound the
/// monitor allows, 8.2 N·m) that also holds it at rest while `|T| ≤ T_c`. Integrated in
/// closed form over each period with the torque held, in counts:
/// `θ'' = (T − T_f)·T_s²/(J·q)` counts per period² (`T_s` = 1 ms, `J` = 1.62 kg·m²,
/// `q = 2π/200 000` rad). The monitor's model holds exactly (`κ` = 1, `|T_f| ≤ T_c`), so
/// a fault latched here is a false alarm and fails the run.
pub struct Table {
    position: f32,
    speed: f32,
}

impl Table {
    /// Counts per period² per N·m: `T_s²/(J·q)`.
    const PER_NM: f32 = 1e-6 / (1.62 * (core::f32::consts::TAU / 200_000.0));
    /// `T_c`, N·m.
    const COULOMB: f32 = 6.0;

    /// At rest at 0.
    pub const fn new() -> Self {
        Self {
            position: 0.0,
            speed: 0.0,
        }
    }

    /// One period under `torque` (N·m); returns the reading `⌊θ⌋` (counts).
    pub fn step(&mut self, _target: i64, torque: f32) -> i64 {
        let (mut left, mut position, mut speed) = (1.0f32, self.position, self.speed);
        if speed != 0.0 {
            let a = (torque - Self::COULOMB.copysign(speed)) * Self::PER_NM;
            // Friction against the motion may stop the body within the period.
            let stop = -speed / a;
            if stop > 0.0 && stop < 1.0 {
                position += speed * stop + 0.5 * a * stop * stop;
                speed = 0.0;
                left = 1.0 - stop;
            } else {
                position += speed + 0.5 * a;
                speed += a;
                left = 0.0;
            }
        }
        if speed == 0.0 && left > 0.0 && torque.abs() > Self::COULOMB {
            let a = (torque - Self::COULOMB.copysign(torque)) * Self::PER_NM;
            position += 0.5 * a * left * left;
            speed = a * left;
        }
        self.position = position;
        self.speed = speed;
        // `⌊θ⌋` without libm: truncate, then step down for a negative fraction.
        let truncated = position as i64;
        if (truncated as f32) > position {
            truncated - 1
        } else {
            truncated
        }
    }
}

impl Default for Table {
    fn default() -> Self {
        Self::new()
    }
}

/// The nominal table's bounds (`Bounds::default`) with its static-friction profile: both worms
/// `9·[1 + 0.15 cos(θ − φ₁) + 0.10 cos(90θ − φ₉₀) + 0.03 cos(180θ − φ₁₈₀)]` N·m, preload
/// 0.5 N·m, 10 % variation, 0.45 N·m profile error.
#[cfg(feature = "monitor")]
pub fn monitor_model() -> Bounds<f32> {
    let worm = |phases: [f32; 3]| {
        Profile::new(
            9.0,
            [
                Harmonic::new(1, 1.35, phases[0]),
                Harmonic::new(90, 0.9, phases[1]),
                Harmonic::new(180, 0.27, phases[2]),
            ],
        )
    };
    Bounds {
        breakaway_profile: Some(BreakawayProfile {
            worm_a: worm([0.5, 1.2, 2.6]),
            worm_b: worm([3.64, 2.9, 0.4]),
            preload: 0.5,
            variation: 0.1,
            profile_error: 0.45,
        }),
        ..Bounds::default()
    }
}
