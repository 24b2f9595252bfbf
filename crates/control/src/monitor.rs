//! The model-based plausibility monitor: does the motion the encoder reports fit the torque
//! that was commanded, on the identified model of the table?
//!
//! A [`Supervisor`](crate::supervisor::Supervisor) built with one (`Supervisor::with_monitor`,
//! feature `monitor`) runs it every
//! tick after its non-finite check; the default supervisor has it [`Monitor::off`], since its
//! bounds belong to the table. It needs nothing but the readings and the commands; no
//! allocation, no panic. Cost per tick: a few dozen integer operations and the jump check's
//! dozen `F` operations; for each fast window (8 and 16 periods) that one command sign held
//! through, its least command (8 or 16 compares), a dozen `F` operations that pass most
//! windows, and only for the rest about a dozen `f64` operations and its span (9 or 17
//! compares, only when the profile is needed); every 16 ticks the slow window's eight blocks
//! in `f64`. The friction
//! profile is evaluated only for a window whose readings could fail the check against the
//! least bound any window can have (a frozen or reversed reading, or a healthy table moving
//! barely faster than the friction where it stands allows; a clear acceleration skips it),
//! at most one `cos` per harmonic in use per such window, and not again while a
//! fast window's span and sign stay the same (a frozen reading costs one evaluation per
//! window). The state is 600 bytes in `f32` (readings, commands, blocks, both profiles).
//! On a Cortex-M4F (`scripts/firmware`, the controller image built with the monitor, QEMU
//! instruction counts) a whole `Runner::tick` with it takes 1,645 instructions on average and
//! 2,760 at most, against 699 and 800 with it off on the same trajectory; the image grows by
//! 20 KB of flash, mostly the software `f64` arithmetic of the exact window test (the FPU is
//! single precision) and `cos`. The jump check and a first, guarded test of each fast window
//! run in `F`, so on the board the common path stays in the FPU.
//!
//! # Model and notation
//!
//! [`Model`] bounds the table (SI at the wheel): inertia `J` (kg·m²), the largest breakaway
//! friction `T_s⁺` (N·m: the static friction's upper bound over position, preload and per-move
//! variation included), the torque constant's relative range `[κ⁻, κ⁺]` (actual wheel torque
//! per commanded N·m), the command resolution `δ` (N·m: DAC step, amplifier offset), the
//! actuator's saturation `T_max` (N·m), the period `T` (s), the encoder's `q` (rad/count) and
//! the compliance allowance `ε` (counts, below); optionally the static-friction profile of
//! each worm ([`Breakaway`], below). `n_k` is the reading of tick `k`; `u_k` the
//! command written in tick `k`, applied from that read to the next.
//!
//! The mechanism's centre of mass `θ_c` obeys `J·θ_c'' = T_in − T_f` with `|T_f| ≤ T_b`
//! (friction never exceeds breakaway at the position where it acts: it is `T_d ≤ T_s` while
//! sliding and the reaction to the net torque while stuck; `T_b` is `T_s⁺` or the local bound
//! below), and `κ⁻|u| − δ ≤ |T_in| ≤ κ⁺|u| + δ`, `|T_in| ≤ T_max`. The
//! encoder reads `n = ⌊(θ_c + e)/q⌋` with an excursion `|e| ≤ ε·q`: the elastic one of a
//! compliant drive (0 on a rigid wheel) plus the read noise `ν` (below, `ε` stands for
//! `ε + ν`). Rounding down adds `r ∈ [0, 1)` count per reading, so a combination
//! `n_a + n_b − 2n_m` of three readings differs from the same combination of `(θ_c + e)/q` by
//! less than 2 counts, and the excursions contribute at most `4ε`.
//!
//! # Checks
//!
//! 1. **Jump** (detected in the tick it happens). Over the two periods before the reading
//!    `n_k` the commands `u_{k−2}` and `u_{k−1}` were applied in turn, so the torque into the
//!    table lay in `[T⁻_j, T⁺_j]`: `[κ⁻u_j − δ, κ⁺u_j + δ]` for `u_j ≥ 0`, mirrored for
//!    `u_j < 0`, within `±T_max` (`±T_max` for a command not known: the first two ticks after
//!    a reset). The second difference of the true motion is the acceleration weighted by the
//!    triangle of area `T²` over the two periods, half over each, so with `|T_f| ≤ T_s⁺`
//!    `D⁻ < n_k − 2n_{k−1} + n_{k−2} < D⁺` with
//!    `D^∓ = T²/(Jq)·(½(T^∓_{k−2} + T^∓_{k−1}) ∓ T_s⁺) ∓ (2 + 4ε)`.
//!    A reading at or beyond either is a jump the dynamics cannot produce. A jump of `s`
//!    counts moves that second difference by `s`, so every jump with
//!    `|s| ≥ D⁺ − D⁻ ≤ T²/(Jq)·(W_T + 2T_s⁺) + 4 + 8ε` is caught in its tick, where `W_T`
//!    is the widest torque range a command leaves, `(κ⁺ − κ⁻)/κ⁺·T_max + (1 + κ⁻/κ⁺)·δ`
//!    ([`Model::least_caught_jump`]): 4.86 counts on the default rigid model, so every jump
//!    of 5 counts or more. Knowing the commands is what makes it tight: without them the
//!    acceleration could be anything up to `A = (T_max + T_s⁺)/J`, `A·T²/q = 3.80` counts
//!    each way ([`Model::reach_counts`]), and only jumps of 12 counts would be sure. A reading
//!    that freezes while the table moves `v` counts per period is a jump of `−v`: caught in its
//!    tick from 5 counts per period (5,000 counts/s, 9°/s) on. The bounds are computed in
//!    `F` (single precision on the board) and widened by `64ε_F·S`, `S = T²/(Jq)·(T_max +
//!    T_s⁺) + 2 + 4ε` bounding every term, eight times what the check's roundings can add
//!    up to; then rounded outwards to whole counts, since the readings are whole.
//! 2. **Too little motion, motion against the torque** (a frozen encoder, a reversed motor,
//!    a seized mechanism). While the last `W` commands all had the same sign `σ` and
//!    `σu ≥ u_min`, the net torque in direction `σ` was at least `J·a` with
//!    `a = (min(κ⁻u_min, T_max) − δ − T_b)/J > 0` throughout, so `σθ_c` is convex with
//!    curvature `≥ a` and the chord between the readings `W` and `0` periods ago lies above
//!    the middle reading by at least `a·(WT)²/8`:
//!    `σ·(n_k + n_{k−W} − 2n_{k−W/2}) > G − 2 − 4ε`, `G = a·W²T²/(4q)` counts.
//!    A reading pattern at or below that bound is implausible: the encoder shows too little
//!    motion ([`Implausibility::NoMotion`], a frozen encoder gives 0) or motion against the
//!    torque ([`Implausibility::AgainstTorque`], a reversed motor gives `≈ −G`). The velocity
//!    at the window's start does not enter: the test is on curvature, so it holds whether
//!    the table was at rest, coasting or braking. (`G` is computed in `f64` and reduced by
//!    10⁻¹¹ of itself against rounding; the stated levels carry twice that.)
//!
//!    Windows of 8 and 16 periods are checked every tick; a slow window of 128 periods,
//!    sampled every 16 ticks, keeps the least command and the range of the readings of each
//!    16-tick block. The stated levels follow from the model: `a₁` is the least curvature at
//!    which a frozen encoder fails the 16-period window (`G = 2 + 4ε`, so
//!    `a₁ = (2 + 4ε)·4q/(256T²)`), `a₂ = 4a₁` (frozen fails the 8-period window),
//!    `a₃ = 16a₁`, and `a₀ = (2 + 4ε)·4q/(128²T²)` for the slow window; each level is
//!    `L_i = (J·a_i + T_b + δ)/κ⁻` (one the drive cannot reach, `κ⁻L_i > T_max`, is `∞`).
//!    [`Model::levels`] gives them with `T_s⁺`, [`Model::levels_between`] with the local
//!    bound of a window.
//!
//! # The local breakaway bound
//!
//! Where the friction is well below its peak over the wheel, a command below `T_s⁺` still
//! moves the table; with `T_b = T_s⁺` a frozen reading there goes unseen while the table
//! creeps. Given [`Model::breakaway_profile`], each window uses instead
//!
//! `T_s⁺(window) = min(T_s⁺, (max_{θ ∈ Θ} T_s,w(θ) + e_p + T_pre)·(1 + v⁺))`,
//!
//! with the profile `T_s,w(θ) = m + Σᵢ aᵢ cos(kᵢθ − φᵢ)` of the control worm `w` (A while the
//! torque into the worms is positive, B while negative; the window's drive is above `δ`, so
//! the torque has the commands' sign `σ` throughout), the profiles' error allowance `e_p`,
//! the preload `T_pre` and the per-move rise `v⁺`. `θ = n·2π/N` for the reading `n`, `N = 2π/q`
//! counts per revolution (the profile is in the encoder's frame).
//!
//! **The positions `Θ`.** Friction acts at the wheel (where the encoder sits) or at the centre
//! of mass, `p = θ_c + e_el` with `|e_el| ≤ εq`. A reading `n_i = ⌊(θ_c + e_i)/q⌋` puts
//! `θ_c(t_i)/q` in `[n_i − ε, n_i + 1 + ε)`, so `p(t_i)/q ∈ [n_i − 2ε, n_i + 1 + 2ε)`.
//! Between two readings `θ_c` leaves their chord by at most `A·T²/8` (`|θ_c''| ≤ A`, the global
//! bound, whatever the friction). So a healthy table's friction acts within
//! `Θ = [n_lo − w, n_hi + 1 + w]·q`, `w = ⌈2ε + A·T²/(8q)⌉` counts (1 on the default rigid
//! table, 13 on the compliant drive), `n_lo`, `n_hi` the least and largest reading of the
//! window. No circularity: `Θ` needs only the global bound; the curvature then needs the
//! friction bound on `Θ` only.
//!
//! **The bound over `Θ`, exactly per term.** Let `Θ = [c − h, c + h]`. For `a > 0` the term's
//! maximum is `a·max cos x` over `x ∈ [x_c − kh, x_c + kh]`, `x_c = kc − φ`. Write
//! `d ∈ [0, π]` for the distance from `x_c` to the nearest multiple `2πj` of `2π`. `cos x`
//! depends only on the distance of `x` to `2πℤ` and falls with it on `[0, π]`; the point of
//! the interval nearest `2πj` is at distance `max(0, d − kh)`, and every other multiple is at
//! least `2π − d ≥ d` from `x_c`, so no nearer one exists. Hence the term's maximum is exactly
//! `a·cos(max(0, d − kh))` (and `a` when `kh ≥ π`). For `a < 0`, `a·cos x = |a|·cos(x + π)`.
//! The sum of the terms' maxima bounds the sum's maximum (`max Σ ≤ Σ max`). It is never above
//! the Lipschitz bound `T(c) + h·Σᵢ|aᵢ|kᵢ`, since `cos(max(0, d − kh)) ≤ cos d + kh`
//! (`cos` is 1-Lipschitz); for the nominal profile `Σ|aᵢ|kᵢ = 131` N·m/rad = 0.0041 N·m per
//! count, so the widening `w` costs little. A window spanning a revolution takes
//! `m + Σ|aᵢ|`. The arguments are reduced in `f64` (`|kθ − φ| < 10⁶`, phases `|φ| ≤ 10⁴`);
//! each term's reach is widened by 10⁻⁸ rad against their rounding.
//!
//! **A compliant drive** (`ε > 0`). The torque into the worms is the shaft's, which changes
//! sign while the rotor brakes against the command, and part of the friction may sit in
//! bearings at a constant level (the simulator gives the rotor and the table a share of the
//! mean). So there the bound is `max(T_A⁺, T_B⁺, m_A, m_B)`: both worms' bounds over `Θ`, and
//! each worm's mean (any mix `(1 − ρ)T_w(θ) + ρ·m̄` of profile and mean is at most the larger).
//!
//! # Stated latencies (`T = 1 ms`; the nominal table's bounds as the laboratory derives them,
//! `δ = 0.098` N·m, `e_p = 0.45` N·m, `v⁺ = 0.1`; compliant: `ε = 5.90` counts)
//!
//! | fault | condition | detected | rigid | compliant |
//! |---|---|---|---|---|
//! | jump of `s` counts | `\|s\| ≥` [`Model::least_caught_jump`] | in its tick | 5 counts | 53 counts |
//! | frozen encoder, table moving `v` counts per period | `\|v\| ≥` the same | in its tick | 5 counts | 53 counts |
//! | frozen encoder at reading `n` | 16 ticks of `\|u\| ≥ L₁(n)`, one sign | by their end | 10.72–15.70 N·m | 33.1–35.46 N·m |
//! | frozen encoder at reading `n` | 8 ticks of `\|u\| ≥ L₂(n)` | by their end | 15.74–20.72 N·m | 97.4–99.80 N·m |
//! | frozen encoder at reading `n` | 128 ticks of `\|u\| ≥ L₀(n)` | ≤ 16 ticks after | 9.07–14.05 N·m | 12.0–14.36 N·m |
//! | reversed motor | 8 ticks of `\|u\| ≥ L₂` over the readings seen | by their end | 15.74–20.72 N·m | 97.4–99.80 N·m |
//!
//! `L_i(n)` is the level with the local bound at the frozen reading (`Model::levels_between(n,
//! n, σ)`); the ranges run from the lowest friction on the wheel (worm B's trough on the
//! rigid table; each worm's mean on the compliant drive) to the global figure. The global
//! breakaway bound of the default model is 13.22 N·m. A frozen reading while the table
//! travels stops it dead, which is a jump (caught in its tick). Measured from the fault's
//! onset (`cargo test --test integration fault_monitor -- --nocapture`; 300
//! injections per fault and plant): frozen encoder, median 290 / 145 ticks, worst 939 / 958
//! (rigid / compliant), true travel before detection at most 4 226 / 13 047 counts (global
//! bound alone: 409 / 140, 1017 / 1054, 17 931 / 17 055); reversed motor, median 22 / 20,
//! worst 649 / 608, travel at most 622 / 221 counts (global: 25 / 21, 649 / 610, 652 / 285).
//!
//! Below the local bound no motion is required of a healthy table, so a frozen encoder at
//! rest under a smaller command is indistinguishable from a table held by its friction: the
//! encoder reports exactly what a healthy table would. Where the true friction is below the
//! bound (per-move variation below its 5σ allowance, the profile error allowance, the
//! compliant drive's split), such a command can still move the table; the tests measure it
//! (largest undetected travel 3 573 counts rigid, 20 166 compliant, against 14 740 / 20 166
//! with the global bound).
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
//! raises the levels through `a₁` (`J·a₁` = 20.4 N·m against 1.6 N·m on the rigid wheel, so
//! there the local bound gains little); the checks stay sound as long as the excursion stays
//! within `ε`, which holds for the deflection under any torque the drive can pass statically
//! (its dynamic overshoot is not bounded by this argument; the fault-monitor tests run every
//! Table 1 move and 10 000 random moves on both drives without a false alarm).

use crate::{ConfigError, Problem, Real};
use core::f64::consts::{PI, TAU};

/// What the monitor found implausible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Implausibility {
    /// The reading changed by an amount the commanded torque cannot produce in one period
    /// (a skipped or corrupted count; a reading that stopped dead while the table moved; a
    /// reversed motor under a large command, which accelerates the table the wrong way by
    /// more than any friction allows).
    Jump,
    /// The torque exceeds breakaway, yet the encoder shows less motion than it must cause
    /// (a frozen encoder, a seized mechanism). Three equal readings under a torque that
    /// must move the table within two periods are this too.
    NoMotion,
    /// The torque exceeds breakaway and the encoder moves against it (a reversed motor or
    /// encoder).
    AgainstTorque,
    /// The wheel and motor encoders disagree by more than the drive can deflect (a frozen or
    /// slipping encoder, a slipping coupling; [`crate::crosscheck`]).
    EncodersDisagree,
}

impl core::fmt::Display for Implausibility {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Jump => "encoder jump",
            Self::NoMotion => "no motion under torque",
            Self::AgainstTorque => "motion against torque",
            Self::EncodersDisagree => "wheel and motor encoders disagree",
        })
    }
}

/// Most harmonics a [`Profile`] holds: as many as a friction profile of the simulator.
pub const PROFILE_HARMONICS: usize = 4;

/// One term `a·cos(k·θ − φ)` of a [`Profile`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Harmonic<F> {
    /// Order `k`: cycles per revolution of the wheel (≥ 1).
    pub order: u16,
    /// Amplitude `a`, N·m (0: the slot is unused).
    pub amplitude: F,
    /// Phase `φ`, rad, `|φ| ≤ 10⁴` (the term peaks at `θ = φ/k`).
    pub phase: F,
}

impl<F: Real> Harmonic<F> {
    /// An unused slot.
    pub fn unused() -> Self {
        Self {
            order: 1,
            amplitude: F::zero(),
            phase: F::zero(),
        }
    }
}

/// A static-friction profile of one worm, `T(θ) = m + Σᵢ aᵢ·cos(kᵢθ − φᵢ)` (N·m; `θ` the
/// wheel angle in the encoder's frame, `θ = n·2π/N` for the reading `n` and `N` counts per
/// revolution), preload excluded.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Profile<F> {
    /// The mean `m`, N·m.
    pub mean: F,
    /// Up to [`PROFILE_HARMONICS`] terms; unused slots have amplitude 0.
    pub harmonics: [Harmonic<F>; PROFILE_HARMONICS],
}

impl<F: Real> Profile<F> {
    /// The flat profile `T(θ) = mean`.
    pub fn constant(mean: F) -> Self {
        Self {
            mean,
            harmonics: [Harmonic::unused(); PROFILE_HARMONICS],
        }
    }

    /// `T(θ)`, N·m (in `f64`).
    pub fn value(&self, theta: f64) -> f64 {
        self.harmonics.iter().fold(self.mean.to_f64(), |acc, h| {
            acc + h.amplitude.to_f64() * libm::cos(f64::from(h.order) * theta - h.phase.to_f64())
        })
    }

    /// `m + Σ|aᵢ|`, N·m: the bound over all positions.
    pub fn upper_bound(&self) -> f64 {
        self.harmonics.iter().fold(self.mean.to_f64(), |acc, h| {
            acc + libm::fabs(h.amplitude.to_f64())
        })
    }

    /// `m − Σ|aᵢ|`, N·m: a bound from below over all positions.
    pub fn lower_bound(&self) -> f64 {
        self.harmonics.iter().fold(self.mean.to_f64(), |acc, h| {
            acc - libm::fabs(h.amplitude.to_f64())
        })
    }

    /// An upper bound of `T(θ)` over `|θ − centre| ≤ half` (rad), the maximum of each term
    /// over the interval, exactly (module docs, "The local breakaway bound"): one `cos` per
    /// harmonic in use.
    pub fn upper_bound_near(&self, centre: f64, half: f64) -> f64 {
        let mut sum = self.mean.to_f64();
        for h in &self.harmonics {
            let a = h.amplitude.to_f64();
            if a == 0.0 {
                continue;
            }
            let k = f64::from(h.order);
            // A negative amplitude peaks where the cosine is −1: shift by π.
            let x = k * centre - h.phase.to_f64() + if a < 0.0 { PI } else { 0.0 };
            let distance = libm::fabs(x - TAU * libm::round(x / TAU));
            let reach = k * half + ARGUMENT_GUARD;
            sum += libm::fabs(a)
                * if distance <= reach {
                    1.0
                } else {
                    libm::cos(distance - reach)
                };
        }
        sum
    }

    fn check(&self, field: &'static str) -> Result<(), ConfigError> {
        if !self.mean.is_finite() {
            return Err(field_error(field, Problem::NotFinite));
        }
        for h in &self.harmonics {
            if !(h.amplitude.is_finite() && h.phase.is_finite()) {
                return Err(field_error(field, Problem::NotFinite));
            }
            if h.order == 0 || h.phase.abs() > F::of(1e4) {
                return Err(field_error(field, Problem::OutOfRange));
            }
        }
        if self.lower_bound() < 0.0 || self.upper_bound() > 1e9 {
            return Err(field_error(field, Problem::OutOfRange));
        }
        Ok(())
    }
}

/// Widening of each harmonic's phase reach, rad: covers the rounding of `k·θ − φ` and of
/// its reduction (`|k·θ − φ| < 10⁶`, so each is below 10⁻¹⁰ rad).
const ARGUMENT_GUARD: f64 = 1e-8;

/// The identified static friction by position: the curvature checks bound the friction over
/// the positions a window can have visited instead of over the whole wheel (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Breakaway<F> {
    /// `T_s,A(θ)`: worm A, the control worm while the torque into the worms is positive.
    pub worm_a: Profile<F>,
    /// `T_s,B(θ)`: worm B, the control worm while it is negative.
    pub worm_b: Profile<F>,
    /// `T_pre`: preload drag added to either worm, N·m (≥ 0).
    pub preload: F,
    /// `v⁺`: largest relative rise of the friction over the profile in one move (the
    /// laboratory: five standard deviations of the per-move variation), in `[0, 10⁶]`.
    pub variation: F,
    /// `e_p`: largest error of the profiles against the true static friction, N·m (≥ 0): the
    /// identification's accuracy (0 for profiles known exactly).
    pub profile_error: F,
}

impl<F: Real> Breakaway<F> {
    fn check(&self) -> Result<(), ConfigError> {
        self.worm_a.check("breakaway_profile.worm_a")?;
        self.worm_b.check("breakaway_profile.worm_b")?;
        for (field, x) in [
            ("breakaway_profile.preload", self.preload),
            ("breakaway_profile.variation", self.variation),
            ("breakaway_profile.profile_error", self.profile_error),
        ] {
            crate::axis::non_negative(field, x)?;
            if x > F::of(1e6) {
                return Err(field_error(field, Problem::OutOfRange));
            }
        }
        Ok(())
    }

    /// `(T⁺ + e_p + T_pre)·(1 + v⁺)` for a profile bound `T⁺`, N·m.
    fn total(&self, profile_bound: f64) -> f64 {
        (profile_bound + self.profile_error.to_f64() + self.preload.to_f64())
            * (1.0 + self.variation.to_f64())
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
    /// The static friction by position, if known: the curvature checks then use the local
    /// bound `T_s⁺(window)` (never above `T_s⁺`). Default `None` (the global bound only).
    /// Needs a whole number of counts per revolution, `2π/q`.
    pub breakaway_profile: Option<Breakaway<F>>,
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
            rad_per_count: F::of(TAU / 200_000.0),
            compliance_counts: F::zero(),
            noise_counts: F::zero(),
            breakaway_profile: None,
        }
    }
}

fn field_error(field: &'static str, problem: Problem) -> ConfigError {
    ConfigError { field, problem }
}

/// Most counts per revolution a profile is used with (`2⁴⁰`).
const MAX_COUNTS_PER_REV: f64 = 1_099_511_627_776.0;

impl<F: Real> Model<F> {
    /// Checks every field: all finite; `J`, `κ⁻`, `T_max`, `T`, `q` > 0; `T_s⁺`, `δ`, `ε`
    /// ≥ 0; `κ⁺ ≥ κ⁻`; `ε ≤ 10⁶` counts; every derived threshold finite; a profile's terms
    /// finite, orders ≥ 1, `|φ| ≤ 10⁴`, `m − Σ|a| ≥ 0`, `T_pre`, `e_p`, `v⁺` in `[0, 10⁶]`,
    /// and `2π/q` a whole number (to 10⁻⁷ relative) of at most 2⁴⁰ counts.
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
        if let Some(p) = &self.breakaway_profile {
            p.check()?;
            if counts_per_rev(self.rad_per_count).is_none() {
                return Err(field_error("rad_per_count", Problem::OutOfRange));
            }
        }
        let t = Thresholds::of(self);
        let (low, high) = t.jump_limits([F::nan(); 2]);
        if !(t.levels.iter().all(|l| !l.is_nan())
            && low > i64::MIN
            && high < i64::MAX
            && t.slack.is_finite()
            && t.floor.is_finite())
        {
            return Err(field_error("inertia", Problem::OutOfRange));
        }
        Ok(())
    }

    /// `A·T²/q`: the most the table can change its per-period motion in one period, counts.
    pub fn reach_counts(&self) -> F {
        (self.max_torque + self.breakaway) / self.inertia * self.period * self.period
            / self.rad_per_count
    }

    /// The least jump caught in the tick it happens whatever the commands were, counts:
    /// `T²/(Jq)·(W_T + 2T_s⁺) + 4 + 8(ε + ν)`, where `W_T` is the widest torque range a
    /// command leaves, `(κ⁺ − κ⁻)/κ⁺·T_max + (1 + κ⁻/κ⁺)·δ` (module docs, check 1). 4.86 on
    /// the default rigid model.
    pub fn least_caught_jump(&self) -> F {
        let t = Thresholds::of(self);
        let (t_max, delta) = (self.max_torque.to_f64(), self.torque_resolution.to_f64());
        let (low_gain, high_gain) = (self.torque_gain_min.to_f64(), self.torque_gain_max.to_f64());
        let widest = if t_max > delta {
            t_max - (low_gain * (t_max - delta) / high_gain - delta).max(-t_max)
        } else {
            2.0 * t_max
        };
        let per_torque = t.per_torque().to_f64();
        let guard = t.jump_guard(t.per_torque(), t.slack).to_f64();
        let width = per_torque * (widest + 2.0 * self.breakaway.to_f64()) + 2.0 * t.slack.to_f64();
        // The two guards, and as much again for this sum's own rounding.
        F::of(width + 4.0 * guard)
    }

    /// The command levels `[L₀, L₁, L₂, L₃]` of the module docs with the global bound
    /// `T_s⁺`, N·m (`∞`: unreachable).
    pub fn levels(&self) -> [F; 4] {
        Thresholds::of(self).levels
    }

    /// `T_s⁺(window)`, N·m: the breakaway bound the curvature checks use for a window whose
    /// readings lie in `[lowest, highest]` under commands of sign `sign` (> 0: worm A, < 0:
    /// worm B, 0: either): the local bound of the profile, widened as the module docs
    /// derive, never above `T_s⁺` (which it is without a profile).
    pub fn breakaway_between(&self, lowest: i64, highest: i64, sign: i8) -> F {
        F::of(Thresholds::of(self).window_breakaway(lowest, highest, sign))
    }

    /// The levels `[L₀, L₁, L₂, L₃]` with the local bound
    /// [`breakaway_between`](Model::breakaway_between) in place of `T_s⁺`, N·m.
    pub fn levels_between(&self, lowest: i64, highest: i64, sign: i8) -> [F; 4] {
        let t = Thresholds::of(self);
        t.levels_with(t.window_breakaway(lowest, highest, sign))
    }
}

/// `N = 2π/q` when it is a whole number of counts within 10⁻⁷ relative (an `f32` `q` of
/// `2π/N` is), at most 2⁴⁰. The encoder is taken to have exactly `N` counts per revolution.
fn counts_per_rev<F: Real>(rad_per_count: F) -> Option<i64> {
    let n = TAU / rad_per_count.to_f64();
    let whole = libm::round(n);
    (n.is_finite()
        && (1.0..=MAX_COUNTS_PER_REV).contains(&whole)
        && libm::fabs(n - whole) <= 1e-7 * whole)
        .then_some(whole as i64)
}

/// Fast windows, periods (even; the middle reading is `W/2` back).
const FAST: [usize; 2] = [8, 16];
/// Readings kept for the fast windows: the longest window and its start.
const FAST_LEN: usize = 17;
/// Commands kept for the fast windows' least magnitude.
const COMMANDS_LEN: usize = FAST_LEN - 1;
/// The slow window is sampled every `SLOW_STRIDE` ticks.
const SLOW_STRIDE: u16 = 16;
/// Slow samples kept: a window of `8·SLOW_STRIDE` periods.
const SLOW_LEN: usize = 9;
/// Blocks of `SLOW_STRIDE` periods in the slow window.
const BLOCKS: usize = SLOW_LEN - 1;
/// Periods spanned by the slow window.
const SLOW_WINDOW: u16 = (SLOW_LEN as u16 - 1) * SLOW_STRIDE;
/// Runs are counted up to here (beyond every window).
const RUN_CAP: u16 = 1024;
/// Relative guard on the curvature term against rounding (the healthy bound is strict); the
/// stated levels carry twice it, so a command at a level fails a frozen reading exactly.
const ROUNDING_GUARD: f64 = 1e-11;

/// The profile as the checks use it, with the encoder's revolution and the widening.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Local<F> {
    profile: Breakaway<F>,
    /// `N`: counts per revolution.
    counts_per_rev: i64,
    /// Counts added below and above a window's readings (module docs), whole.
    widening: i64,
    /// A compliant drive: either worm may carry the torque, any split of the friction.
    either_worm: bool,
}

/// Thresholds derived once from a [`Model`], in counts and N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Thresholds<F> {
    /// `[L₀, L₁, L₂, L₃]` with the global bound, N·m of command.
    levels: [F; 4],
    /// `2 + 4(ε + ν)`, counts, rounded up to `F` (the checks widen by it).
    slack: F,
    /// The model's `J`, `T_s⁺`, `κ⁻`, `κ⁺`, `δ`, `T_max`, `T`, `q`.
    inertia: F,
    breakaway: F,
    torque_gain_min: F,
    torque_gain_max: F,
    torque_resolution: F,
    max_torque: F,
    period: F,
    rad_per_count: F,
    /// No window's bound is below this, N·m: commands whose drive stays below need no check.
    /// Rounded down to `F`.
    floor: F,
    local: Option<Local<F>>,
}

impl<F: Real> Thresholds<F> {
    fn of(m: &Model<F>) -> Self {
        // The curvature checks and the widening in f64, from the model's exact values.
        let excursion = m.compliance_counts.to_f64() + m.noise_counts.to_f64();
        let slack = round_up(2.0 + 4.0 * excursion);
        let local = m.breakaway_profile.and_then(|profile| {
            // Positions a window can visit beyond its readings: 2(ε + ν) + A·T²/(8q).
            let period = m.period.to_f64();
            let reach = (m.max_torque.to_f64() + m.breakaway.to_f64()) / m.inertia.to_f64()
                * period
                * period
                / m.rad_per_count.to_f64();
            let widening = libm::ceil(2.0 * excursion + reach / 8.0);
            let counts_per_rev = counts_per_rev(m.rad_per_count)?;
            (widening.is_finite() && widening < 1e12).then_some(Local {
                profile,
                counts_per_rev,
                widening: widening as i64,
                either_worm: m.compliance_counts > F::zero(),
            })
        });
        let global = m.breakaway.to_f64();
        let floor = match &local {
            Some(l) => {
                let least = l
                    .profile
                    .worm_a
                    .lower_bound()
                    .min(l.profile.worm_b.lower_bound());
                global.min(l.profile.total(least))
            }
            None => global,
        };
        let mut t = Self {
            levels: [F::infinity(); 4],
            slack,
            inertia: m.inertia,
            breakaway: m.breakaway,
            torque_gain_min: m.torque_gain_min,
            torque_gain_max: m.torque_gain_max,
            torque_resolution: m.torque_resolution,
            max_torque: m.max_torque,
            period: m.period,
            rad_per_count: m.rad_per_count,
            floor: round_down(floor),
            local,
        };
        t.levels = t.levels_with(global);
        t
    }

    /// `T²/(Jq)`: counts of second difference per N·m of net torque held over two periods, in
    /// the monitor's float.
    fn per_torque(&self) -> F {
        self.period * self.period / (self.inertia * self.rad_per_count)
    }

    /// `[T⁻, T⁺]`: the torque into the table while the command `u` is applied, N·m:
    /// `[κ⁻u − δ, κ⁺u + δ]` for `u ≥ 0` (`[κ⁺u − δ, κ⁻u + δ]` for `u < 0`) within `±T_max`;
    /// `±T_max` for a command not known (NaN: before the first after a reset).
    fn torque_range(&self, u: F) -> (F, F) {
        let t_max = self.max_torque;
        if !u.is_finite() {
            return (-t_max, t_max);
        }
        let (low_gain, high_gain) = if u >= F::zero() {
            (self.torque_gain_min, self.torque_gain_max)
        } else {
            (self.torque_gain_max, self.torque_gain_min)
        };
        let delta = self.torque_resolution;
        (
            (low_gain * u - delta).within(-t_max, t_max),
            (high_gain * u + delta).within(-t_max, t_max),
        )
    }

    /// `S = T²/(Jq)·(T_max + T_s⁺) + 2 + 4(ε + ν)` bounds every term of the jump check, and
    /// the check's dozen operations in `F` err by less than `8ε_F·S` together (`ε_F` the
    /// machine epsilon, each rounding at most `ε_F/2` of a term, the quotient `T²/(Jq)` three
    /// of them); the guard is eight times that.
    fn jump_guard(&self, per_torque: F, slack: F) -> F {
        F::of(64.0) * F::epsilon() * (per_torque * (self.max_torque + self.breakaway) + slack)
    }

    /// `(⌊D⁻⌋, ⌈D⁺⌉)` for the commands `[u_{k−2}, u_{k−1}]` applied over the two periods
    /// before the reading (module docs, check 1), each bound widened by the rounding guard: a
    /// healthy table's second difference `n_k − 2n_{k−1} + n_{k−2}` lies strictly between
    /// them, and one at or beyond either is implausible. Computed in `F` (on the board, in the
    /// FPU's single precision), since the guard covers its rounding.
    fn jump_limits(&self, applied: [F; 2]) -> (i64, i64) {
        let (first_low, first_high) = self.torque_range(applied[0]);
        let (second_low, second_high) = self.torque_range(applied[1]);
        let (per_torque, slack, half) = (self.per_torque(), self.slack, F::of(0.5));
        let guard = self.jump_guard(per_torque, slack);
        let low = per_torque * (half * (first_low + second_low) - self.breakaway) - slack;
        let high = per_torque * (half * (first_high + second_high) + self.breakaway) + slack;
        (
            saturating_i64((low - guard).floor(), i64::MIN),
            saturating_i64((high + guard).ceil(), i64::MAX),
        )
    }

    /// `W²T²/(4q)`: counts of curvature term per rad/s² over a window of `w` periods.
    fn per_curvature(&self, w: usize) -> f64 {
        let t = self.period.to_f64();
        (w * w) as f64 * t * t / (4.0 * self.rad_per_count.to_f64())
    }

    /// The curvatures `a₀..a₃` (rad/s²): a frozen reading fails the 128-period window at
    /// `a₀`, the 16-period one at `a₁`, the 8-period one at `a₂ = 4a₁`; `a₃ = 16a₁`.
    fn curvatures(&self) -> [f64; 4] {
        let slack = self.slack.to_f64();
        let a1 = slack / self.per_curvature(16);
        [slack / self.per_curvature(128), a1, 4.0 * a1, 16.0 * a1]
    }

    /// `L_i = (J·a_i + T_b + δ)/κ⁻` for the breakaway bound `T_b`, `∞` where `κ⁻L_i > T_max`.
    fn levels_with(&self, breakaway: f64) -> [F; 4] {
        let (kappa, j) = (self.torque_gain_min.to_f64(), self.inertia.to_f64());
        self.curvatures().map(|a| {
            let l = (j * a * (1.0 + 2.0 * ROUNDING_GUARD)
                + breakaway
                + self.torque_resolution.to_f64())
                / kappa;
            if kappa * l <= self.max_torque.to_f64() {
                F::of(l)
            } else {
                F::infinity()
            }
        })
    }

    /// `min(κ⁻·u, T_max) − δ`: the least torque into the table under commands of least
    /// magnitude `u`, N·m.
    fn drive(&self, least_command: F) -> f64 {
        (self.torque_gain_min.to_f64() * least_command.to_f64()).min(self.max_torque.to_f64())
            - self.torque_resolution.to_f64()
    }

    /// The alarm bound of a window of `w` periods whose least command gives `drive` against
    /// the breakaway bound `breakaway`: a healthy table has `σD` above it, counts
    /// (`None`: no curvature is guaranteed).
    fn alarm_bound(&self, w: usize, drive: f64, breakaway: f64) -> Option<f64> {
        let excess = drive - breakaway;
        if excess.is_nan() || excess <= 0.0 {
            return None;
        }
        let g = excess / self.inertia.to_f64() * self.per_curvature(w);
        Some(g * (1.0 - ROUNDING_GUARD) - self.slack.to_f64())
    }

    /// Whether a fast window of `w` periods, least command `least` and curvature term `d`
    /// counts passes against the least bound any window can have, decided in `F` (on the
    /// board, the FPU's single precision) with a guard over its rounding: `true` only where
    /// [`alarm_bound`](Self::alarm_bound) in `f64` would pass it too (no curvature
    /// guaranteed, or `d` above the bound); `false` leaves the decision to it. Most ticks of
    /// a healthy move end here.
    fn surely_plausible(&self, w: usize, least: F, d: i64) -> bool {
        let floor = self.floor;
        let drive =
            (self.torque_gain_min * least).at_most(self.max_torque) - self.torque_resolution;
        let excess = drive - floor;
        // Each operation errs by at most ε/2 of its magnitude; eight times the sum of them.
        let epsilon = F::of(64.0) * F::epsilon();
        let excess_guard = epsilon * (drive.abs() + floor + self.torque_resolution);
        if !(excess.is_finite() && excess_guard.is_finite()) {
            return false;
        }
        if excess + excess_guard <= F::zero() {
            return true;
        }
        if excess - excess_guard <= F::zero() {
            return false;
        }
        // `G ≤ (excess + guard)·T²/(Jq)·W²/4`, and the bound is `G(1 − γ) − (2 + 4ε) ≤ G − slack`.
        let quarter_square = F::of((w * w) as f64 / 4.0);
        let most = (excess + excess_guard) * self.per_torque() * quarter_square;
        let slack = self.slack;
        let d = F::of_counts(d);
        d > most - slack + epsilon * (most.abs() + slack + d.abs())
    }

    /// `T_s⁺(window)` for readings in `[lowest, highest]` under torque of sign `sign`, N·m.
    fn window_breakaway(&self, lowest: i64, highest: i64, sign: i8) -> f64 {
        let global = self.breakaway.to_f64();
        let Some(local) = &self.local else {
            return global;
        };
        let lo = lowest.min(highest).saturating_sub(local.widening);
        let hi = highest
            .max(lowest)
            .saturating_add(1)
            .saturating_add(local.widening);
        let n = local.counts_per_rev;
        let span = hi.saturating_sub(lo);
        let p = &local.profile;
        // `n ≥ 1` by construction; `checked_rem_euclid` keeps the impossible `n = 0` from
        // being a panic path on the board (it would take the whole wheel's bound).
        let bound_of = |profile: &Profile<F>| match lo.checked_rem_euclid(n) {
            Some(start) if span < n => {
                let radians = TAU / n as f64;
                let centre = (start as f64 + span as f64 / 2.0) * radians;
                profile.upper_bound_near(centre, span as f64 / 2.0 * radians)
            }
            _ => profile.upper_bound(),
        };
        let profile_bound = if local.either_worm || sign == 0 {
            let means = p.worm_a.mean.to_f64().max(p.worm_b.mean.to_f64());
            bound_of(&p.worm_a).max(bound_of(&p.worm_b)).max(means)
        } else if sign > 0 {
            bound_of(&p.worm_a)
        } else {
            bound_of(&p.worm_b)
        };
        global.min(p.total(profile_bound))
    }
}

/// The monitor's state: recent readings and commands, and how long the command's sign held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monitor<F> {
    thresholds: Thresholds<F>,
    /// Last readings (low 32 bits; window differences are far below 2³¹).
    fast: [i32; FAST_LEN],
    /// Magnitudes of the last applied commands.
    commands: [F; COMMANDS_LEN],
    slow: [i32; SLOW_LEN],
    /// Per slow block: least and largest reading (low bits), least command magnitude.
    block_low: [i32; BLOCKS],
    block_high: [i32; BLOCKS],
    block_command: [F; BLOCKS],
    /// The block being filled.
    current: (i32, i32, F),
    head: u8,
    command_head: u8,
    slow_head: u8,
    block_head: u8,
    readings: u16,
    slow_readings: u8,
    slow_phase: u16,
    last: [i64; 2],
    /// `u_{k−2}` and `u_{k−1}` when the reading `n_k` arrives: the commands applied over the
    /// two periods of the jump check (NaN: not known).
    before_previous_command: F,
    previous_command: Option<F>,
    run_sign: i8,
    /// Consecutive applied commands of sign `run_sign` (≠ 0).
    run: u16,
    /// The last bound of each fast window: `(lowest, highest, sign)` and `T_s⁺(window)`.
    cached: [Option<(i64, i64, i8, f64)>; 2],
    enabled: bool,
}

impl<F: Real> Default for Monitor<F> {
    /// The monitor of the nominal rigid table ([`Model::default`]).
    fn default() -> Self {
        Self::build(&Model::default())
    }
}

/// `x` in `F`, rounded up (exactly `x` when `F` holds it).
fn round_up<F: Real>(x: f64) -> F {
    let y = F::of(x);
    if y.to_f64() < x {
        y + y.abs() * F::epsilon()
    } else {
        y
    }
}

/// `x` in `F`, rounded down (exactly `x` when `F` holds it).
fn round_down<F: Real>(x: f64) -> F {
    let y = F::of(x);
    if y.to_f64() > x {
        y - y.abs() * F::epsilon()
    } else {
        y
    }
}

/// The whole number `x` as `i64`, saturating at `±2⁶³`; NaN gives `nan` (the bound that never alarms).
fn saturating_i64<F: Real>(x: F, nan: i64) -> i64 {
    if x.is_nan() {
        nan
    } else if x >= F::of(9.223_372_036_854_776e18) {
        i64::MAX
    } else if x <= F::of(-9.223_372_036_854_776e18) {
        i64::MIN
    } else {
        x.to_i64().unwrap_or(nan)
    }
}

/// The wrapped offset `x − from` of a low-32-bit reading.
fn offset(x: i32, from: i32) -> i64 {
    i64::from(x.wrapping_sub(from))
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
            commands: [F::zero(); COMMANDS_LEN],
            slow: [0; SLOW_LEN],
            block_low: [0; BLOCKS],
            block_high: [0; BLOCKS],
            block_command: [F::zero(); BLOCKS],
            current: (0, 0, F::infinity()),
            head: 0,
            command_head: 0,
            slow_head: 0,
            block_head: 0,
            readings: 0,
            slow_readings: 0,
            slow_phase: 0,
            last: [0; 2],
            before_previous_command: F::nan(),
            previous_command: None,
            run_sign: 0,
            run: 0,
            cached: [None; 2],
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

    /// The least magnitude of the last `w ≤ COMMANDS_LEN` applied commands.
    fn least_command(&self, w: usize) -> F {
        (0..w).fold(F::infinity(), |least, back| {
            let i = (usize::from(self.command_head) + COMMANDS_LEN * 2 - 1 - back) % COMMANDS_LEN;
            least.at_most(self.commands.get(i).copied().unwrap_or(F::zero()))
        })
    }

    /// `T_s⁺(window)` over the last `w + 1` readings (the newest is `newest`), cached per
    /// window (`slot`) while their span and the sign stay the same.
    fn fast_breakaway(&mut self, slot: usize, w: usize, newest: i64) -> f64 {
        let now = self.fast_back(0);
        let (low, high) = (0..=w).fold((0i64, 0i64), |(low, high), back| {
            let d = offset(self.fast_back(back), now);
            (low.min(d), high.max(d))
        });
        let key = (
            newest.saturating_add(low),
            newest.saturating_add(high),
            self.run_sign,
        );
        match self.cached.get(slot).copied().flatten() {
            Some((lo, hi, sign, bound)) if (lo, hi, sign) == key => bound,
            _ => {
                let bound = self.thresholds.window_breakaway(key.0, key.1, key.2);
                if let Some(cached) = self.cached.get_mut(slot) {
                    *cached = Some((key.0, key.1, key.2, bound));
                }
                bound
            }
        }
    }

    /// One tick: the reading `counts` and the command `torque` about to be written (finite).
    /// Returns what is implausible, if anything.
    pub fn check(&mut self, counts: i64, torque: F) -> Option<Implausibility> {
        if !self.enabled {
            return None;
        }
        if self.readings >= 2 {
            let d2 = counts
                .saturating_sub(self.last[0])
                .saturating_sub(self.last[0].saturating_sub(self.last[1]));
            let (low, high) = self.thresholds.jump_limits([
                self.before_previous_command,
                self.previous_command.unwrap_or(F::nan()),
            ]);
            if d2 <= low || d2 >= high {
                // Three equal readings under a torque that forces motion: no motion at all.
                let still = counts == self.last[0] && self.last[0] == self.last[1];
                return Some(if still {
                    Implausibility::NoMotion
                } else {
                    Implausibility::Jump
                });
            }
        }
        self.last = [counts, self.last[0]];
        let low = counts as i32;
        if self.readings == 0 {
            self.current = (low, low, F::infinity());
        }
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
                self.run = 0;
                self.run_sign = sign;
            }
            self.run = if sign == 0 {
                0
            } else {
                (self.run + 1).min(RUN_CAP)
            };
            let magnitude = applied.abs();
            if let Some(slot) = self.commands.get_mut(usize::from(self.command_head)) {
                *slot = magnitude;
            }
            self.command_head = ((usize::from(self.command_head) + 1) % COMMANDS_LEN) as u8;
            self.current.2 = self.current.2.at_most(magnitude);
        }
        self.before_previous_command = self.previous_command.unwrap_or(F::nan());
        self.previous_command = Some(torque);
        if let Some(slot) = self.fast.get_mut(usize::from(self.head)) {
            *slot = low;
        }
        self.head = ((usize::from(self.head) + 1) % FAST_LEN) as u8;
        self.readings = self.readings.saturating_add(1);
        if offset(low, self.current.0) < 0 {
            self.current.0 = low;
        }
        if offset(low, self.current.1) > 0 {
            self.current.1 = low;
        }
        let sigma = i64::from(self.run_sign);
        // Three readings `w`, `w/2` and 0 periods back: σ·(n_k + n_{k−w} − 2n_{k−w/2}).
        let curvature = |newest: i32, middle: i32, oldest: i32| {
            sigma * (offset(newest, middle) - offset(middle, oldest))
        };
        let classify = |newest: i32, oldest: i32| {
            if sigma * offset(newest, oldest) < 0 {
                Implausibility::AgainstTorque
            } else {
                Implausibility::NoMotion
            }
        };
        // Each fast window that one sign held through: the curvature test against the least
        // bound any window can have first, and the window's own bound only if that fails.
        let floor = self.thresholds.floor.to_f64();
        for (slot, &w) in FAST.iter().enumerate() {
            if usize::from(self.readings) <= w || usize::from(self.run) < w {
                continue;
            }
            let least = self.least_command(w);
            let (newest, middle, oldest) =
                (self.fast_back(0), self.fast_back(w / 2), self.fast_back(w));
            let curved = curvature(newest, middle, oldest);
            if self.thresholds.surely_plausible(w, least, curved) {
                continue;
            }
            let drive = self.thresholds.drive(least);
            let Some(possible) = self.thresholds.alarm_bound(w, drive, floor) else {
                continue;
            };
            let d = curved as f64;
            if d > possible {
                continue;
            }
            let breakaway = self.fast_breakaway(slot, w, counts);
            if self
                .thresholds
                .alarm_bound(w, drive, breakaway)
                .is_some_and(|bound| d <= bound)
            {
                return Some(classify(newest, oldest));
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
            let b = usize::from(self.block_head);
            if let (Some(l), Some(h), Some(c)) = (
                self.block_low.get_mut(b),
                self.block_high.get_mut(b),
                self.block_command.get_mut(b),
            ) {
                (*l, *h, *c) = self.current;
            }
            self.block_head = ((b + 1) % BLOCKS) as u8;
            // The sample ends this block and starts the next.
            self.current = (low, low, F::infinity());
            if usize::from(self.slow_readings) >= SLOW_LEN && self.run >= SLOW_WINDOW {
                return self.slow_check(counts, low, curvature, classify);
            }
        }
        None
    }

    /// The 128-period window over the last eight blocks.
    fn slow_check(
        &self,
        counts: i64,
        low: i32,
        curvature: impl Fn(i32, i32, i32) -> i64,
        classify: impl Fn(i32, i32) -> Implausibility,
    ) -> Option<Implausibility> {
        let least = self
            .block_command
            .iter()
            .fold(F::infinity(), |m, &c| m.at_most(c));
        let drive = self.thresholds.drive(least);
        let (newest, middle, oldest) = (
            self.slow_back(0),
            self.slow_back(SLOW_LEN / 2),
            self.slow_back(SLOW_LEN - 1),
        );
        let d = curvature(newest, middle, oldest) as f64;
        let window = usize::from(SLOW_WINDOW);
        if d > self
            .thresholds
            .alarm_bound(window, drive, self.thresholds.floor.to_f64())?
        {
            return None;
        }
        let lowest = self.block_low.iter().map(|&x| offset(x, low)).min()?;
        let highest = self.block_high.iter().map(|&x| offset(x, low)).max()?;
        let breakaway = self.thresholds.window_breakaway(
            counts.saturating_add(lowest),
            counts.saturating_add(highest),
            self.run_sign,
        );
        let bound = self.thresholds.alarm_bound(window, drive, breakaway)?;
        (d <= bound).then(|| classify(newest, oldest))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The default model's figures, from the module's equations evaluated by hand.
    #[test]
    fn thresholds_match_the_closed_form() {
        let q = TAU / 200_000.0;
        let (t, j, ts, delta, kappa) = (1e-3, 1.62, (9.0 * 1.28 + 0.5) * 1.1, 0.1, 0.95);
        let reach = (180.0 + ts) / j * t * t / q;
        let m = Model::<f64>::default();
        assert!((m.reach_counts() - reach).abs() < 1e-12);
        assert!((reach - 3.7966).abs() < 1e-4);
        let th = Thresholds::of(&m);
        // The jump check: without known commands, ±(A·T²/q + 2); with `u` held, the range
        // of `(κu ± δ ∓ T_s⁺)·T²/(Jq) ± 2`.
        let c = t * t / (j * q);
        // The alarm thresholds are those bounds rounded outwards to whole counts.
        assert_eq!(th.jump_limits([f64::NAN; 2]), (-6, 6));
        assert!((reach + 2.0 - 5.7966).abs() < 1e-4);
        for u in [100.0, -37.5, 180.0] {
            let (low, high) = th.jump_limits([u, u]);
            let (small, large) = if u > 0.0 { (0.95, 1.05) } else { (1.05, 0.95) };
            let upper = c * ((large * u + delta).min(180.0) + ts) + 2.0;
            let lower = c * (small * u - delta - ts) - 2.0;
            assert_eq!(
                (low, high),
                (lower.floor() as i64, upper.ceil() as i64),
                "{u}"
            );
        }
        // At full torque a frozen reading (0) is beyond the lower bound: 0.95·180 − 0.1 −
        // 13.22 N·m leaves 3.10 − 2 = 1.10 counts.
        assert_eq!(th.jump_limits([180.0, 180.0]).0, 1);
        // The widest range: `κ⁺u + δ` reaches `T_max` at `u = (T_max − δ)/κ⁺`.
        let widest = 180.0 - (0.95 * (180.0 - delta) / 1.05 - delta);
        let least = c * (widest + 2.0 * ts) + 4.0;
        assert!((m.least_caught_jump() - least).abs() < 1e-9);
        assert!((least - 4.8602).abs() < 1e-4, "{least}");
        let g = |w: f64| w * w * t * t / (4.0 * q);
        let a1 = 2.0 / g(16.0);
        let expected =
            [2.0 / g(128.0), a1, 4.0 * a1, 16.0 * a1].map(|a| (j * a + ts + delta) / kappa);
        for (l, e) in m.levels().iter().zip(expected) {
            assert!((l - e).abs() < 1e-9, "{l} vs {e}");
        }
        assert!((m.levels()[1] - 15.697).abs() < 1e-3);
        // A frozen reading fails the 16-period window at L₁, the 8-period one at L₂ and the
        // 128-period one at L₀: the alarm bound there is 0 (to rounding).
        let l = m.levels();
        for (w, level) in [(16, l[1]), (8, l[2]), (128, l[0])] {
            let bound = th.alarm_bound(w, th.drive(level), ts).unwrap();
            assert!(bound.abs() < 1e-6, "W = {w}: {bound}");
        }
    }

    /// The nominal table's static friction: `9·[1 + 0.15 cos(θ − φ₁) + 0.10 cos(90θ − φ₉₀) +
    /// 0.03 cos(180θ − φ₁₈₀)]` N·m with worm A's and worm B's phases, preload 0.5 N·m, 10 %
    /// variation allowance.
    fn nominal() -> Breakaway<f64> {
        let worm = |p1: f64, p90: f64, p180: f64| Profile {
            mean: 9.0,
            harmonics: [
                Harmonic {
                    order: 1,
                    amplitude: 1.35,
                    phase: p1,
                },
                Harmonic {
                    order: 90,
                    amplitude: 0.9,
                    phase: p90,
                },
                Harmonic {
                    order: 180,
                    amplitude: 0.27,
                    phase: p180,
                },
                Harmonic::unused(),
            ],
        };
        Breakaway {
            worm_a: worm(0.5, 1.2, 2.6),
            worm_b: worm(0.5 + PI, 2.9, 0.4),
            preload: 0.5,
            variation: 0.1,
            profile_error: 0.0,
        }
    }

    fn with_profile() -> Model<f64> {
        Model {
            breakaway_profile: Some(nominal()),
            ..Model::default()
        }
    }

    /// The largest of `profile` over `n + 1` evenly spaced points of `[lo, hi]`.
    fn brute_max(profile: &Profile<f64>, lo: f64, hi: f64, n: u32) -> f64 {
        (0..=n)
            .map(|i| profile.value(lo + (hi - lo) * f64::from(i) / f64::from(n)))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The reading of the lowest static friction of worm A (a 1-count grid over the wheel).
    fn trough() -> i64 {
        let a = nominal().worm_a;
        (0..200_000i64)
            .min_by(|&x, &y| {
                let v = |n: i64| a.value(n as f64 * TAU / 200_000.0);
                v(x).total_cmp(&v(y))
            })
            .unwrap_or(0)
    }

    #[test]
    fn the_local_bound_is_below_the_global_one_where_the_friction_is_low() {
        let m = with_profile();
        let n = trough();
        let local = m.breakaway_between(n, n, 1);
        // At the trough T_s,A is 9 − 1.35 − 0.9 − 0.27 at most (the terms need not align).
        let at = nominal().worm_a.value(n as f64 * TAU / 200_000.0);
        assert!(local < m.breakaway - 4.0, "{local}");
        assert!(local >= (at + 0.5) * 1.1, "{local} vs {at}");
        // Widened by the rounding and A·T²/(8q): at most a few counts of Lipschitz slope.
        let lipschitz = 1.35 + 0.9 * 90.0 + 0.27 * 180.0;
        let q = TAU / 200_000.0;
        assert!(
            local <= (at + 0.5 + lipschitz * 3.0 * q) * 1.1,
            "{local} vs {at}"
        );
        // Worm B meshes elsewhere; a whole revolution gives the global figure.
        assert!(m.breakaway_between(n, n, -1) > local);
        assert_eq!(m.breakaway_between(0, 200_000, 1), m.breakaway);
        // Without a profile, or on a compliant drive (both worms, each at least its mean).
        assert_eq!(
            Model::<f64>::default().breakaway_between(n, n, 1),
            m.breakaway
        );
        let compliant = Model {
            compliance_counts: 5.9,
            ..with_profile()
        };
        let c = compliant.breakaway_between(n, n, 1);
        assert!(c >= (9.0 + 0.5) * 1.1 && c < m.breakaway, "{c}");
    }

    #[test]
    fn a_freeze_at_rest_above_the_local_bound_is_caught_within_sixteen_ticks() {
        let model = with_profile();
        let n = trough();
        let local = model.levels_between(n, n, 1)[1];
        let global = model.levels()[1];
        assert!(local < global - 4.0, "{local} vs {global}");
        for u in [local, 0.5 * (local + global), global - 0.01] {
            let mut m = Monitor::new(&model).unwrap();
            let found = feed(&mut m, 0..100, u, |_| n);
            assert!(
                matches!(found, Some((k, Implausibility::NoMotion)) if k <= 16),
                "{u}: {found:?}"
            );
            // The global bound alone sees nothing within 16 ticks (below L₀ never).
            let mut m = Monitor::default();
            assert_eq!(feed(&mut m, 0..17, u, |_| n), None, "{u}");
        }
        // In f32 too.
        let model32 = Model::<f32> {
            breakaway_profile: Some(Breakaway {
                worm_a: Profile {
                    mean: 9.0,
                    harmonics: nominal().worm_a.harmonics.map(|h| Harmonic {
                        order: h.order,
                        amplitude: h.amplitude as f32,
                        phase: h.phase as f32,
                    }),
                },
                worm_b: Profile::constant(9.0),
                preload: 0.5,
                variation: 0.1,
                profile_error: 0.0,
            }),
            ..Model::default()
        };
        let mut m = Monitor::new(&model32).unwrap();
        let u = 0.5 * (local + global) as f32;
        let found = (0..100).find_map(|k| m.check(n, u).map(|w| (k, w)));
        assert!(matches!(found, Some((k, _)) if k <= 16), "{found:?}");
        // Just above the local L₀ the slow window catches it within 128 + 16 ticks.
        let slow = model.levels_between(n, n, 1)[0] + 1e-6;
        let mut m = Monitor::new(&model).unwrap();
        let found = feed(&mut m, 0..400, slow, |_| n);
        assert!(
            matches!(found, Some((k, Implausibility::NoMotion)) if k <= 144),
            "{found:?}"
        );
        // Below the local level no curvature is guaranteed: the reading may rest.
        let mut m = Monitor::new(&model).unwrap();
        let below = model.breakaway_between(n, n, 1) - 0.01;
        assert_eq!(feed(&mut m, 0..1000, below, |_| n), None);
    }

    #[test]
    fn a_healthy_start_at_the_trough_is_plausible() {
        // The true friction at the trough (nominal, no variation), the table from rest.
        let n = trough();
        let q = TAU / 200_000.0;
        let at = nominal().worm_a.value(n as f64 * q) + 0.5;
        let model = with_profile();
        for u in [
            at + 0.01,
            model.levels_between(n, n, 1)[1],
            12.0,
            30.0,
            180.0,
        ] {
            let mut m = Monitor::new(&model).unwrap();
            let a = (0.95 * u - at) / 1.62;
            let motion = |k: i64| n + (a * (k as f64 * 1e-3).powi(2) / 2.0 / q).floor() as i64;
            assert_eq!(feed(&mut m, 0..300, u, motion), None, "u = {u}");
        }
    }

    proptest! {
        /// Each term's bound is its exact maximum over the interval (a fine grid's maximum,
        /// up to the grid's spacing), and a profile's bound covers its grid maximum and is
        /// never above the Lipschitz bound `T(c) + h·Σ|aᵢ|kᵢ`.
        #[test]
        fn the_interval_bound_against_a_fine_grid(
            terms in proptest::collection::vec((1u16..200, -3.0f64..3.0, -10.0f64..10.0), 1..=4),
            centre in -10.0f64..10.0,
            half in 0.0f64..0.05,
        ) {
            let mut profile = Profile::constant(20.0);
            for (slot, &(order, amplitude, phase)) in profile.harmonics.iter_mut().zip(&terms) {
                *slot = Harmonic { order, amplitude, phase };
            }
            let n = 20_000;
            let spacing = 2.0 * half / f64::from(n);
            for h in &profile.harmonics {
                let single = Profile { mean: 0.0, harmonics: [*h, Harmonic::unused(), Harmonic::unused(), Harmonic::unused()] };
                let exact = brute_max(&single, centre - half, centre + half, n);
                let bound = single.upper_bound_near(centre, half);
                // The grid misses the peak by at most half a spacing; the bound widens each
                // term's reach by ARGUMENT_GUARD.
                let slack = h.amplitude.abs()
                    * ((f64::from(h.order) * spacing).powi(2) + ARGUMENT_GUARD);
                prop_assert!(bound >= exact - 1e-12, "{bound} < {exact}");
                prop_assert!(bound <= exact + slack + 1e-12, "{bound} > {exact}");
            }
            let bound = profile.upper_bound_near(centre, half);
            prop_assert!(bound >= brute_max(&profile, centre - half, centre + half, n) - 1e-12);
            let lipschitz: f64 = profile.harmonics.iter().map(|h| h.amplitude.abs() * f64::from(h.order)).sum();
            prop_assert!(bound <= profile.value(centre) + half * lipschitz + 1e-9);
            prop_assert!(bound <= profile.upper_bound() + 1e-12);
        }

        /// The window bound covers the profile at every position a window can visit, and is
        /// never above the global bound.
        #[test]
        fn the_window_bound_covers_the_profile_over_the_widened_span(
            lowest in -1_000_000i64..1_000_000,
            width in 0i64..3000,
            sign in prop_oneof![Just(1i8), Just(-1i8)],
        ) {
            let m = with_profile();
            let bound = m.breakaway_between(lowest, lowest + width, sign);
            prop_assert!(bound <= m.breakaway);
            let p = nominal();
            let worm = if sign > 0 { p.worm_a } else { p.worm_b };
            let q = TAU / 200_000.0;
            // Widening of the rigid default: ⌈A·T²/(8q)⌉ = 1 count each side, + 1 rounding.
            let seen = brute_max(&worm, (lowest - 1) as f64 * q, (lowest + width + 2) as f64 * q, 4 * (width as u32 + 3));
            prop_assert!(bound >= (seen + 0.5) * 1.1 - 1e-9 || bound == m.breakaway, "{bound} vs {seen}");
        }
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
        for size in [5, -5, 12, 500, -100_000, i64::MAX / 4] {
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
        // Readings (17 + 9 × 4 B), the last 16 commands, eight slow blocks (12 B each), the
        // thresholds with the two worms' profiles (about 140 B), the cached bound of each
        // fast window and the last command: the figure the design notes give for a board
        // in f32.
        let size = core::mem::size_of::<Monitor<f32>>();
        assert!(size <= 600, "{size}");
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
        assert!(with_profile().validate().is_ok());
        let mut p = nominal();
        p.worm_b.harmonics[0].order = 0;
        let bad = Model {
            breakaway_profile: Some(p),
            ..Model::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().field,
            "breakaway_profile.worm_b"
        );
        let mut p = nominal();
        p.worm_a.mean = 1.0; // below its amplitudes: negative friction somewhere
        let bad = Model {
            breakaway_profile: Some(p),
            ..Model::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().field,
            "breakaway_profile.worm_a"
        );
        let mut p = nominal();
        p.variation = -0.5;
        let bad = Model {
            breakaway_profile: Some(p),
            ..Model::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().field,
            "breakaway_profile.variation"
        );
        // A revolution that is not a whole number of counts.
        let bad = Model {
            rad_per_count: 1e-5,
            ..with_profile()
        };
        assert_eq!(bad.validate().unwrap_err().field, "rad_per_count");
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

        /// The same with the nominal profiles, in f32 and f64, and any window span.
        #[test]
        fn never_panics_with_a_profile(
            readings in proptest::collection::vec(any::<i64>(), 0..300),
            torques in proptest::collection::vec(-1e6f64..1e6, 1..300),
            lowest in any::<i64>(),
            highest in any::<i64>(),
        ) {
            let model = with_profile();
            let mut m = Monitor::new(&model).unwrap();
            for (k, &n) in readings.iter().enumerate() {
                let _ = m.check(n, torques[k % torques.len()]);
            }
            let _ = model.breakaway_between(lowest, highest, 0);
            let bound = model.breakaway_between(lowest, highest, 1);
            prop_assert!(bound.is_finite() && bound <= model.breakaway);
            let mut m32 = Monitor::<f32>::new(&Model {
                breakaway_profile: Some(Breakaway {
                    worm_a: Profile::constant(7.0),
                    worm_b: Profile::constant(8.0),
                    preload: 0.5,
                    variation: 0.1,
                    profile_error: 0.2,
                }),
                ..Model::default()
            })
            .unwrap();
            for (k, &n) in readings.iter().enumerate() {
                let _ = m32.check(n, torques[k % torques.len()] as f32);
            }
        }

        /// A healthy rigid table under any constant command never alarms.
        #[test]
        /// A rigid body under random commands (each tick's torque anywhere in its
        /// `[κ⁻u − δ, κ⁺u + δ]`, the friction anywhere in `±T_s⁺`, both held over the period
        /// and integrated in closed form), read through a floor with a random offset: no
        /// alarm while healthy, and a jump of at least `least_caught_jump` counts caught in
        /// the tick it happens.
        #[test]
        fn every_jump_above_the_stated_size_is_caught_in_its_tick(
            seed in any::<u64>(),
            offset in 0.0f64..1.0,
            at in 3usize..60,
            extra in 0i64..40,
            negative in any::<bool>(),
        ) {
            let m = Model::<f64>::default();
            let mut monitor = Monitor::new(&m).unwrap();
            // The board's monitor in `f32` sees the same readings and commands.
            let mut board = Monitor::<f32>::default();
            let (t, j, q) = (m.period, m.inertia, m.rad_per_count);
            let mut rng = seed | 1;
            let mut uniform = move || {
                // xorshift64: a stream independent of the monitor's arithmetic.
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                (rng >> 11) as f64 / (1u64 << 53) as f64
            };
            let least = m.least_caught_jump().ceil() as i64;
            prop_assert!(least == 5);
            let size = (least + extra) * if negative { -1 } else { 1 };
            let (mut angle, mut speed) = (0.0f64, 0.0f64);
            let mut command = 0.0;
            for k in 0..80usize {
                let reading = (angle / q + offset).floor() as i64
                    + if k >= at { size } else { 0 };
                // This tick's command anywhere in ±T_max (and beyond), sometimes held.
                if uniform() < 0.7 {
                    command = f64::from(((2.0 * uniform() - 1.0) * 190.0) as f32);
                }
                let found = monitor.check(reading, command);
                let found_on_board = board.check(reading, command as f32);
                if k == at {
                    prop_assert_eq!(found, Some(Implausibility::Jump), "size {}", size);
                    prop_assert_eq!(found_on_board, Some(Implausibility::Jump), "f32, size {}", size);
                    break;
                }
                prop_assert_eq!(found, None, "healthy tick {}", k);
                prop_assert_eq!(found_on_board, None, "f32, healthy tick {}", k);
                let gain = 0.95 + 0.1 * uniform();
                let torque = (gain * command + (2.0 * uniform() - 1.0) * m.torque_resolution)
                    .clamp(-m.max_torque, m.max_torque);
                let friction = (2.0 * uniform() - 1.0) * m.breakaway;
                let a = (torque - friction) / j;
                angle += speed * t + a * t * t / 2.0;
                speed += a * t;
            }
        }

        #[test]
        fn a_healthy_parabola_never_alarms(u in -180.0f64..180.0, start in -1_000_000i64..1_000_000) {
            let mut m = Monitor::<f64>::default();
            let motion = parabola(u.abs().max(9.0));
            let sign = if u < 0.0 { -1 } else { 1 };
            prop_assert_eq!(feed(&mut m, 0..200, u, |k| start + sign * motion(k)), None);
        }
    }
}
