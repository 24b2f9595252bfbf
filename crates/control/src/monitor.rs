//! The model-based plausibility monitor: does the motion the encoder reports fit the torque
//! that was commanded, on the identified model of the table?
//!
//! A [`Supervisor`](crate::supervisor::Supervisor) built with one (`Supervisor::with_monitor`,
//! feature `monitor`) runs it every
//! tick after its non-finite check; the default supervisor has it [`Monitor::off`], since its
//! bounds belong to the table. It needs nothing but the readings and the commands; no
//! allocation, no panic; per tick a few dozen integer operations and seven float operations
//! (the previous command's sign and magnitude, four level compares).
//!
//! # Model and notation
//!
//! [`Model`] bounds the table (SI at the wheel): inertia `J` (kg·m²), the largest breakaway
//! friction `T_s⁺` (N·m: the static friction's upper bound over position, preload and per-move
//! variation included), the torque constant's relative range `[κ⁻, κ⁺]` (actual wheel torque
//! per commanded N·m), the command resolution `δ` (N·m: DAC step, amplifier offset), the
//! actuator's saturation `T_max` (N·m), the period `T` (s), the encoder's `q` (rad/count) and
//! the compliance allowance `ε` (counts, below). `n_k` is the reading of tick `k`; `u_k` the
//! command written in tick `k`, applied from that read to the next.
//!
//! The mechanism's centre of mass `θ_c` obeys `J·θ_c'' = T_in − T_f` with `|T_f| ≤ T_s⁺`
//! (friction never exceeds breakaway: it is `T_d ≤ T_s` while sliding and the reaction to the
//! net torque while stuck), and `κ⁻|u| − δ ≤ |T_in| ≤ κ⁺|u| + δ`, `|T_in| ≤ T_max`. The
//! encoder reads `n = ⌊(θ_c + e)/q⌋` with an excursion `|e| ≤ ε·q`: the elastic one of a
//! compliant drive (0 on a rigid wheel) plus the read noise `ν` (below, `ε` stands for
//! `ε + ν`). Rounding down adds `r ∈ [0, 1)` count per reading, so a combination
//! `n_a + n_b − 2n_m` of three readings differs from the same combination of `(θ_c + e)/q` by
//! less than 2 counts, and the excursions contribute at most `4ε`.
//!
//! # Checks
//!
//! 1. **Jump** (detected in the tick it happens). Over one period the acceleration is at most
//!    `A = (T_max + T_s⁺)/J`, so the second difference of three consecutive readings obeys
//!    `|n_k − 2n_{k−1} + n_{k−2}| < A·T²/q + 2 + 4ε =: D_jump`. A reading beyond it is a jump
//!    the dynamics cannot produce. A jump of `s` counts moves that second difference by `s`,
//!    so every jump with `|s| ≥ 2·(A·T²/q + 2 + 4ε)` is caught in its tick: 12 counts on the
//!    default rigid model (`A·T²/q = 3.80` counts, alarm above 5), within the 10 counts
//!    beyond the one-period reach `A·T²/q` asked of it.
//! 2. **Too little motion, motion against the torque** (a frozen encoder, a reversed motor,
//!    a seized mechanism). While the last `W` commands all had the same sign `σ` and
//!    `σu ≥ L`, the net torque in direction `σ` was at least `J·a` with
//!    `a = (κ⁻L − δ − T_s⁺)/J > 0` throughout, so `σθ_c` is convex with curvature `≥ a` and
//!    the chord between the readings `W` and `0` periods ago lies above the middle reading by
//!    at least `a·(WT)²/8`:
//!    `σ·(n_k + n_{k−W} − 2n_{k−W/2}) > G − 2 − 4ε`, `G = a·W²T²/(4q)` counts.
//!    A reading pattern at or below that bound is implausible: the encoder shows too little
//!    motion ([`Implausibility::NoMotion`], a frozen encoder gives 0) or motion against the
//!    torque ([`Implausibility::AgainstTorque`], a reversed motor gives `≈ −G`). The velocity
//!    at the window's start does not enter: the test is on curvature, so it holds whether
//!    the table was at rest, coasting or braking.
//!
//!    The levels are derived from the model: `a₁` is the least curvature at which a frozen
//!    encoder fails the 16-period window (`G = 2 + 4ε`, so `a₁ = (2 + 4ε)·4q/(256T²)`),
//!    `a₂ = 4a₁` (frozen fails the 8-period window) and `a₃ = 16a₁`; each level is
//!    `L_i = (J·a_i + T_s⁺ + δ)/κ⁻` (one the drive cannot reach, `κ⁻L_i > T_max`, is never
//!    used). Windows of 8 and 16 periods are checked every tick against the highest level
//!    whose run they span. A slow window of 128 periods, sampled every 16 ticks, uses
//!    `a₀ = (2 + 4ε)·4q/(128²T²)`: torques just above breakaway (default model: 0.03 N·m
//!    of curvature torque `J·a₀` above it) that hold a frozen reading for 128 periods.
//!
//! # Stated latencies (`T = 1 ms`; the nominal table's bounds as the laboratory derives them,
//! `δ = 0.098` N·m; compliant: `ε = 5.90` counts)
//!
//! | fault | condition | detected | rigid | compliant |
//! |---|---|---|---|---|
//! | jump of `s` counts | `\|s\| ≥ 2(A·T²/q + 2 + 4ε)` | in its tick | 12 counts | 59 counts |
//! | frozen encoder | 16 ticks of `\|u\| ≥ L₁`, one sign | by their end | 15.70 N·m | 35.46 N·m |
//! | frozen encoder | 8 ticks of `\|u\| ≥ L₂` | by their end | 20.72 N·m | 99.80 N·m |
//! | frozen encoder | 128 ticks of `\|u\| ≥ L₀` | ≤ 16 ticks after | 14.05 N·m | 14.36 N·m |
//! | reversed motor | 8 ticks of `\|u\| ≥ L₂` | by their end | 20.72 N·m | 99.80 N·m |
//!
//! The breakaway bound of the default model is 13.22 N·m. A frozen reading while the table
//! travels stops it dead, which is a jump (caught in its tick).
//! Below breakaway no motion is required of a healthy table, so a frozen encoder at rest is
//! indistinguishable from a table at rest (and harmless: nothing moves).
//!
//! # The compliant drive
//!
//! On a drive with elastic couplings the wheel (where the encoder sits) lags or leads the
//! centre of mass of rotor, worms and wheel by the couplings' deflection. Under a torque `T`
//! passing the chain, the mesh spring `k₂` deflects `T/k₂` between worms and wheel, and the
//! shaft spring `k₁` with the clutch dead band `2b` deflects `T/k₁ + b` between rotor and
//! worms; the wheel's offset from the centre of mass is then
//! `e = ((J_r + J_k)/J)·T/k₂ + (J_r/J)·(T/k₁ + b)` rad. With `T = T_max` this is the
//! allowance `ε = e/q` (default drive: 5.90 counts). It widens the jump bound by `4ε` and
//! raises the levels through `a₁`; the checks stay sound as long as the excursion stays
//! within `ε`, which holds for the deflection under any torque the drive can pass statically
//! (its dynamic overshoot is not bounded by this argument; the fault-monitor tests run every
//! Table 1 move and 10 000 random moves on both drives without a false alarm).

use crate::{ConfigError, Problem, Real};

/// What the monitor found implausible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Implausibility {
    /// The reading changed by more than any torque can move the table in one period.
    Jump,
    /// The torque exceeds breakaway, yet the encoder shows less motion than it must cause
    /// (a frozen encoder, a seized mechanism).
    NoMotion,
    /// The torque exceeds breakaway and the encoder moves against it (a reversed motor or
    /// encoder).
    AgainstTorque,
}

impl core::fmt::Display for Implausibility {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Jump => "encoder jump",
            Self::NoMotion => "no motion under torque",
            Self::AgainstTorque => "motion against torque",
        })
    }
}

/// Bounds of the table the monitor checks against (SI at the wheel); see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Model<F> {
    /// `J`, kg·m². Default 1.62 (the nominal table).
    pub inertia: F,
    /// `T_s⁺`: upper bound of the breakaway friction over all positions, preload and per-move
    /// variation included, N·m. Default 13.22: `(9·1.28 + 0.5)·(1 + 5·0.02)`, the nominal
    /// profile's peak and preload with five standard deviations of the 2 % move variation.
    pub breakaway: F,
    /// `κ⁻`: least actual wheel torque per commanded N·m. Default 0.95.
    pub torque_gain_min: F,
    /// `κ⁺`: largest actual wheel torque per commanded N·m. Default 1.05.
    pub torque_gain_max: F,
    /// `δ`: command resolution and offset, N·m (a DAC step, an amplifier offset). Default 0.1.
    pub torque_resolution: F,
    /// `T_max`: saturation of the actuator, N·m. Default 180.
    pub max_torque: F,
    /// `T`: control period, s. Default 1 ms.
    pub period: F,
    /// `q`: encoder resolution, rad per count. Default `2π/200 000`.
    pub rad_per_count: F,
    /// `ε`: largest elastic excursion of the encoder from the centre of mass, counts.
    /// Default 0 (a rigid wheel). Range `[0, 10⁶]`.
    pub compliance_counts: F,
    /// `ν`: largest read noise of the encoder, counts (for Gaussian noise of `σ` counts the
    /// laboratory takes `5σ`). It adds to `ε` wherever the excursion enters. Default 0.
    /// Range `[0, 10⁶]`.
    pub noise_counts: F,
}

impl<F: Real> Default for Model<F> {
    fn default() -> Self {
        Self {
            inertia: F::of(1.62),
            breakaway: F::of((9.0 * 1.28 + 0.5) * 1.1),
            torque_gain_min: F::of(0.95),
            torque_gain_max: F::of(1.05),
            torque_resolution: F::of(0.1),
            max_torque: F::of(180.0),
            period: F::of(1e-3),
            rad_per_count: F::of(core::f64::consts::TAU / 200_000.0),
            compliance_counts: F::zero(),
            noise_counts: F::zero(),
        }
    }
}

fn field_error(field: &'static str, problem: Problem) -> ConfigError {
    ConfigError { field, problem }
}

impl<F: Real> Model<F> {
    /// Checks every field: all finite; `J`, `κ⁻`, `T_max`, `T`, `q` > 0; `T_s⁺`, `δ`, `ε`
    /// ≥ 0; `κ⁺ ≥ κ⁻`; `ε ≤ 10⁶` counts; and every derived threshold finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = [
            ("inertia", self.inertia),
            ("torque_gain_min", self.torque_gain_min),
            ("max_torque", self.max_torque),
            ("period", self.period),
            ("rad_per_count", self.rad_per_count),
        ];
        for (field, x) in positive {
            crate::axis::positive(field, x)?;
        }
        crate::axis::non_negative("breakaway", self.breakaway)?;
        crate::axis::non_negative("torque_resolution", self.torque_resolution)?;
        crate::axis::non_negative("compliance_counts", self.compliance_counts)?;
        crate::axis::non_negative("noise_counts", self.noise_counts)?;
        crate::axis::positive("torque_gain_max", self.torque_gain_max)?;
        if self.torque_gain_max < self.torque_gain_min {
            return Err(field_error("torque_gain_max", Problem::OutOfRange));
        }
        if self.compliance_counts > F::of(1e6) {
            return Err(field_error("compliance_counts", Problem::OutOfRange));
        }
        if self.noise_counts > F::of(1e6) {
            return Err(field_error("noise_counts", Problem::OutOfRange));
        }
        let t = Thresholds::of(self);
        if !(t.levels.iter().all(|l| !l.is_nan()) && t.jump < i32::MAX) {
            return Err(field_error("inertia", Problem::OutOfRange));
        }
        Ok(())
    }

    /// `A·T²/q`: the most the table can change its per-period motion in one period, counts.
    pub fn reach_counts(&self) -> F {
        (self.max_torque + self.breakaway) / self.inertia * self.period * self.period
            / self.rad_per_count
    }

    /// The command levels `[L₀, L₁, L₂, L₃]` of the module docs, N·m (`∞`: unreachable).
    pub fn levels(&self) -> [F; 4] {
        Thresholds::of(self).levels
    }
}

/// Fast windows, periods (even; the middle reading is `W/2` back).
const FAST: [usize; 2] = [8, 16];
/// Readings kept for the fast windows: the longest window and its start.
const FAST_LEN: usize = 17;
/// The slow window is sampled every `SLOW_STRIDE` ticks.
const SLOW_STRIDE: u16 = 16;
/// Slow samples kept: a window of `8·SLOW_STRIDE` periods.
const SLOW_LEN: usize = 9;
/// Periods spanned by the slow window.
const SLOW_WINDOW: u16 = (SLOW_LEN as u16 - 1) * SLOW_STRIDE;
/// Runs are counted up to here (beyond every window).
const RUN_CAP: u16 = 1024;

/// Thresholds derived once from a [`Model`], in counts and command N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Thresholds<F> {
    /// Alarm when `|n_k − 2n_{k−1} + n_{k−2}|` exceeds this.
    jump: i32,
    /// `[L₀, L₁, L₂, L₃]`, N·m of command.
    levels: [F; 4],
    /// `fast[w][i]`: alarm when `σ·D ≤` this for window `FAST[w]` at level `L_{i+1}`.
    fast: [[i32; 3]; 2],
    /// The slow window's bound at level `L₀`.
    slow: i32,
}

/// `⌊x⌋` as `i32`, saturating (NaN: `i32::MIN`, which never alarms).
fn floor_i32<F: Real>(x: F) -> i32 {
    if x.is_nan() {
        i32::MIN
    } else if x >= F::of(2_147_483_647.0) {
        i32::MAX
    } else if x <= F::of(-2_147_483_648.0) {
        i32::MIN
    } else {
        x.floor().to_i32().unwrap_or(i32::MIN)
    }
}

impl<F: Real> Thresholds<F> {
    fn of(m: &Model<F>) -> Self {
        let two = F::of(2.0);
        let slack = two + F::of(4.0) * (m.compliance_counts + m.noise_counts);
        let jump = floor_i32(m.reach_counts() + slack);
        // G = a·W²T²/(4q); the curvature a at which a frozen reading fails window W is
        // slack·4q/(W²T²).
        let per_g =
            |w: usize| F::of((w * w) as f64) * m.period * m.period / (F::of(4.0) * m.rad_per_count);
        let a1 = slack / per_g(16);
        let curvatures = [slack / per_g(128), a1, a1 * F::of(4.0), a1 * F::of(16.0)];
        let mut levels = [F::infinity(); 4];
        for (level, a) in levels.iter_mut().zip(curvatures) {
            let l = (m.inertia * a + m.breakaway + m.torque_resolution) / m.torque_gain_min;
            if m.torque_gain_min * l <= m.max_torque {
                *level = l;
            }
        }
        let mut fast = [[i32::MIN; 3]; 2];
        for (row, &w) in fast.iter_mut().zip(FAST.iter()) {
            for (bound, &a) in row.iter_mut().zip(&curvatures[1..]) {
                *bound = floor_i32(a * per_g(w) - slack);
            }
        }
        let slow = floor_i32(curvatures[0] * per_g(128) - slack);
        Self {
            jump,
            levels,
            fast,
            slow,
        }
    }
}

/// The monitor's state: recent readings, the previous command and how long it has held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monitor<F> {
    thresholds: Thresholds<F>,
    /// Last readings (low 32 bits; window differences are far below 2³¹).
    fast: [i32; FAST_LEN],
    slow: [i32; SLOW_LEN],
    head: u8,
    slow_head: u8,
    readings: u16,
    slow_readings: u8,
    slow_phase: u16,
    last: [i64; 2],
    previous_command: Option<F>,
    run_sign: i8,
    runs: [u16; 4],
    enabled: bool,
}

impl<F: Real> Default for Monitor<F> {
    /// The monitor of the nominal rigid table ([`Model::default`]).
    fn default() -> Self {
        Self::build(&Model::default())
    }
}

impl<F: Real> Monitor<F> {
    /// A monitor for `model`, after [`Model::validate`].
    pub fn new(model: &Model<F>) -> Result<Self, ConfigError> {
        model.validate()?;
        Ok(Self::build(model))
    }

    fn build(model: &Model<F>) -> Self {
        Self::fresh(Thresholds::of(model))
    }

    fn fresh(thresholds: Thresholds<F>) -> Self {
        Self {
            thresholds,
            fast: [0; FAST_LEN],
            slow: [0; SLOW_LEN],
            head: 0,
            slow_head: 0,
            readings: 0,
            slow_readings: 0,
            slow_phase: 0,
            last: [0; 2],
            previous_command: None,
            run_sign: 0,
            runs: [0; 4],
            enabled: true,
        }
    }

    /// A monitor that checks nothing (the supervisor's default: the bounds belong to the
    /// table, so a loop opts in with [`Monitor::new`]).
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }

    /// Whether this monitor checks anything.
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// Forgets the history (after a fault is cleared or the loop was stopped): the checks
    /// start again from the next reading.
    pub fn reset(&mut self) {
        *self = Self {
            enabled: self.enabled,
            ..Self::fresh(self.thresholds)
        };
    }

    /// The reading `back` ticks before the newest one (`back < FAST_LEN`).
    fn fast_back(&self, back: usize) -> i32 {
        let i = (usize::from(self.head) + FAST_LEN * 2 - 1 - back) % FAST_LEN;
        self.fast.get(i).copied().unwrap_or(0)
    }

    fn slow_back(&self, back: usize) -> i32 {
        let i = (usize::from(self.slow_head) + SLOW_LEN * 2 - 1 - back) % SLOW_LEN;
        self.slow.get(i).copied().unwrap_or(0)
    }

    /// One tick: the reading `counts` and the command `torque` about to be written (finite).
    /// Returns what is implausible, if anything.
    pub fn check(&mut self, counts: i64, torque: F) -> Option<Implausibility> {
        if !self.enabled {
            return None;
        }
        let t = &self.thresholds;
        if self.readings >= 2 {
            let d2 = counts
                .saturating_sub(self.last[0])
                .saturating_sub(self.last[0].saturating_sub(self.last[1]));
            if d2.unsigned_abs() > u64::from(t.jump.unsigned_abs()) {
                return Some(Implausibility::Jump);
            }
        }
        self.last = [counts, self.last[0]];
        // The command of the previous tick drove the table up to this reading.
        if let Some(applied) = self.previous_command {
            let sign: i8 = if applied > F::zero() {
                1
            } else if applied < F::zero() {
                -1
            } else {
                0
            };
            if sign != self.run_sign {
                self.runs = [0; 4];
                self.run_sign = sign;
            }
            let magnitude = applied.abs();
            for (run, &level) in self.runs.iter_mut().zip(&t.levels) {
                *run = if sign != 0 && magnitude >= level {
                    (*run + 1).min(RUN_CAP)
                } else {
                    0
                };
            }
        }
        self.previous_command = Some(torque);
        let low = counts as i32;
        if let Some(slot) = self.fast.get_mut(usize::from(self.head)) {
            *slot = low;
        }
        self.head = ((usize::from(self.head) + 1) % FAST_LEN) as u8;
        self.readings = self.readings.saturating_add(1);
        let sigma = i64::from(self.run_sign);
        // Three readings `w`, `w/2` and 0 periods back: σ·(n_k + n_{k−w} − 2n_{k−w/2}).
        let curvature = |newest: i32, middle: i32, oldest: i32| {
            sigma
                * (i64::from(newest.wrapping_sub(middle)) - i64::from(middle.wrapping_sub(oldest)))
        };
        let classify = |newest: i32, oldest: i32| {
            if sigma * i64::from(newest.wrapping_sub(oldest)) < 0 {
                Implausibility::AgainstTorque
            } else {
                Implausibility::NoMotion
            }
        };
        for (w_index, &w) in FAST.iter().enumerate() {
            if usize::from(self.readings) <= w {
                continue;
            }
            let level = (0..3).rev().find(|&i| {
                self.runs
                    .get(i + 1)
                    .is_some_and(|&run| usize::from(run) >= w)
            });
            if let Some(i) = level {
                let (newest, middle, oldest) =
                    (self.fast_back(0), self.fast_back(w / 2), self.fast_back(w));
                let bound = t.fast.get(w_index).and_then(|row| row.get(i)).copied();
                if bound.is_some_and(|b| curvature(newest, middle, oldest) <= i64::from(b)) {
                    return Some(classify(newest, oldest));
                }
            }
        }
        self.slow_phase += 1;
        if self.slow_phase >= SLOW_STRIDE {
            self.slow_phase = 0;
            if let Some(slot) = self.slow.get_mut(usize::from(self.slow_head)) {
                *slot = low;
            }
            self.slow_head = ((usize::from(self.slow_head) + 1) % SLOW_LEN) as u8;
            self.slow_readings = self.slow_readings.saturating_add(1);
            if usize::from(self.slow_readings) >= SLOW_LEN && self.runs[0] >= SLOW_WINDOW {
                let (newest, middle, oldest) = (
                    self.slow_back(0),
                    self.slow_back(SLOW_LEN / 2),
                    self.slow_back(SLOW_LEN - 1),
                );
                if curvature(newest, middle, oldest) <= i64::from(t.slow) {
                    return Some(classify(newest, oldest));
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The default model's figures, from the module's equations evaluated by hand.
    #[test]
    fn thresholds_match_the_closed_form() {
        let q = core::f64::consts::TAU / 200_000.0;
        let (t, j, ts, delta, kappa) = (1e-3, 1.62, (9.0 * 1.28 + 0.5) * 1.1, 0.1, 0.95);
        let reach = (180.0 + ts) / j * t * t / q;
        let m = Model::<f64>::default();
        assert!((m.reach_counts() - reach).abs() < 1e-12);
        assert!((reach - 3.7966).abs() < 1e-4);
        let th = Thresholds::of(&m);
        assert_eq!(th.jump, 5);
        let g = |w: f64| w * w * t * t / (4.0 * q);
        let a1 = 2.0 / g(16.0);
        let expected =
            [2.0 / g(128.0), a1, 4.0 * a1, 16.0 * a1].map(|a| (j * a + ts + delta) / kappa);
        for (l, e) in m.levels().iter().zip(expected) {
            assert!((l - e).abs() < 1e-9, "{l} vs {e}");
        }
        assert!((m.levels()[1] - 15.697).abs() < 1e-3);
        // A frozen reading fails the 16-period window at L₁ and the 8-period one at L₂.
        assert_eq!(th.fast[1][0], 0);
        assert_eq!(th.fast[0][1], 0);
        assert_eq!(th.slow, 0);
    }

    /// Feeds `n` ticks of a constant command `u` to a table whose reading follows `reading(k)`.
    fn feed(
        monitor: &mut Monitor<f64>,
        ticks: core::ops::Range<i64>,
        u: f64,
        reading: impl Fn(i64) -> i64,
    ) -> Option<(i64, Implausibility)> {
        ticks
            .into_iter()
            .find_map(|k| monitor.check(reading(k), u).map(|w| (k, w)))
    }

    /// The rigid table under torque `u` from rest at 0: `θ = a·(kT)²/2`, `a = (u − T_s)/J`
    /// with the true friction 9 N·m.
    fn parabola(u: f64) -> impl Fn(i64) -> i64 {
        let q = core::f64::consts::TAU / 200_000.0;
        let a = (u - 9.0) / 1.62;
        move |k| (a * (k as f64 * 1e-3).powi(2) / 2.0 / q).floor() as i64
    }

    #[test]
    fn a_healthy_acceleration_is_plausible() {
        for u in [0.0f64, 5.0, 14.0, 16.0, 21.0, 60.0, 180.0] {
            let mut m = Monitor::default();
            let motion = parabola(u.max(9.0));
            assert_eq!(feed(&mut m, 0..300, u, &motion), None, "u = {u}");
        }
    }

    #[test]
    fn a_frozen_reading_under_torque_is_caught_by_the_end_of_its_window() {
        let l = Model::<f64>::default().levels();
        for (u, within) in [(l[1], 16), (l[2], 8), (l[0] + 1e-6, 144), (180.0, 8)] {
            let mut m = Monitor::default();
            // Commands from tick 0; the first interval ends at tick 1.
            let found = feed(&mut m, 0..400, u, |_| 1234);
            let (tick, what) = found.unwrap_or_else(|| panic!("u = {u}: not caught"));
            assert_eq!(what, Implausibility::NoMotion);
            assert!(tick <= within, "u = {u}: caught at {tick}");
        }
        // Below the breakaway bound a reading at rest is plausible.
        let mut m = Monitor::default();
        assert_eq!(feed(&mut m, 0..1000, 13.0, |_| 1234), None);
    }

    #[test]
    fn motion_against_the_torque_is_caught() {
        let mut m = Monitor::default();
        let away = parabola(40.0);
        let found = feed(&mut m, 0..100, -40.0, away);
        assert_eq!(found.map(|f| f.1), Some(Implausibility::AgainstTorque));
        assert!(found.is_some_and(|f| f.0 <= 8), "{found:?}");
    }

    #[test]
    fn a_jump_is_caught_in_its_tick() {
        let motion = parabola(60.0);
        for size in [12, -12, 500, -100_000, i64::MAX / 4] {
            let mut m = Monitor::default();
            let found = feed(&mut m, 0..300, 60.0, |k| {
                motion(k) + if k >= 150 { size } else { 0 }
            });
            assert_eq!(found, Some((150, Implausibility::Jump)), "size {size}");
        }
    }

    #[test]
    fn reset_forgets_the_history() {
        let mut m = Monitor::default();
        assert_eq!(feed(&mut m, 0..10, 0.0, |k| 100 * k), None);
        m.reset();
        // A new start far away is not a jump.
        assert_eq!(m.check(1_000_000, 0.0), None);
        assert_eq!(m.check(1_000_000, 0.0), None);
    }

    #[test]
    fn the_state_is_small() {
        // Readings (17 + 9 × 4 B), thresholds, runs and the last command: the figure the
        // design notes give for a board in f32.
        let size = core::mem::size_of::<Monitor<f32>>();
        assert!(size <= 200, "{size}");
    }

    #[test]
    fn an_off_monitor_checks_nothing() {
        let mut m = Monitor::<f64>::off();
        assert!(!m.is_enabled());
        assert_eq!(feed(&mut m, 0..100, 180.0, |k| k * k * 1000), None);
        m.reset();
        assert!(!m.is_enabled());
    }

    #[test]
    fn validation_names_the_field() {
        let bad = Model {
            inertia: 0.0,
            ..Model::<f32>::default()
        };
        assert_eq!(Monitor::new(&bad).unwrap_err().field, "inertia");
        let bad = Model {
            torque_gain_max: 0.5,
            ..Model::<f64>::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "torque_gain_max");
        let bad = Model {
            compliance_counts: f64::NAN,
            ..Model::<f64>::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "compliance_counts");
        assert!(Model::<f32>::default().validate().is_ok());
    }

    proptest! {
        /// Any reading stream and finite command stream: no panic, and once a cause is
        /// reported it is one of the three.
        #[test]
        fn never_panics_on_any_stream(
            readings in proptest::collection::vec(any::<i64>(), 0..300),
            torques in proptest::collection::vec(-1e6f64..1e6, 1..300),
        ) {
            let mut m = Monitor::<f64>::default();
            for (k, &n) in readings.iter().enumerate() {
                let _ = m.check(n, torques[k % torques.len()]);
            }
        }

        /// A healthy rigid table under any constant command never alarms.
        #[test]
        fn a_healthy_parabola_never_alarms(u in -180.0f64..180.0, start in -1_000_000i64..1_000_000) {
            let mut m = Monitor::<f64>::default();
            let motion = parabola(u.abs().max(9.0));
            let sign = if u < 0.0 { -1 } else { 1 };
            prop_assert_eq!(feed(&mut m, 0..200, u, |k| start + sign * motion(k)), None);
        }
    }
}
