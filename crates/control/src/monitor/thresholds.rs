//! The thresholds derived once from the [`Bounds`]: the jump check's bounds, the curvature checks'
//! alarm bounds and levels, and the local breakaway bound of a window (docs/design.md §14).

use super::model::{Bounds, BreakawayProfile, counts_per_rev};
use crate::Real;
use core::f64::consts::{PI, TAU};
use twinworm_profile::Profile;

/// Relative guard on the curvature term against rounding (the healthy bound is strict); the
/// stated levels carry twice it, so a command at a level fails a frozen reading exactly.
const ROUNDING_GUARD: f64 = 1e-11;

/// The profile as the checks use it, with the encoder's revolution and the widening.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Local<F> {
    profile: BreakawayProfile<F>,
    /// `N`: counts per revolution.
    counts_per_rev: i64,
    /// Counts added below and above a window's readings (docs/design.md §14), whole.
    widening: i64,
    /// A compliant drive: either worm may carry the torque, any split of the friction.
    either_worm: bool,
}

/// Thresholds derived once from the [`Bounds`], in counts and N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Thresholds<F> {
    /// `[L₀, L₁, L₂, L₃]` with the global bound, N·m of command.
    pub(super) levels: [F; 4],
    /// `2 + 4(ε + ν)`, counts, rounded up to `F` (the checks widen by it).
    pub(super) slack: F,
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
    pub(super) floor: F,
    /// `T²/(Jq)` and the jump check's rounding guard, in `F`: the same operations as
    /// [`per_torque`](Self::per_torque) and [`jump_guard`](Self::jump_guard), done once here
    /// instead of at every tick (the same bits).
    tick_per_torque: F,
    tick_jump_guard: F,
    local: Option<Local<F>>,
}

impl<F: Real> Thresholds<F> {
    pub(super) fn of(m: &Bounds<F>) -> Self {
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
                let least =
                    lowest_by_term(&l.profile.worm_a).min(lowest_by_term(&l.profile.worm_b));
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
            tick_per_torque: F::zero(),
            tick_jump_guard: F::zero(),
            local,
        };
        t.levels = t.levels_with(global);
        t.tick_per_torque = t.per_torque();
        t.tick_jump_guard = t.jump_guard(t.tick_per_torque, t.slack);
        t
    }

    /// `T²/(Jq)`: counts of second difference per N·m of net torque held over two periods, in
    /// the monitor's float.
    pub(super) fn per_torque(&self) -> F {
        self.period * self.period / (self.inertia * self.rad_per_count)
    }

    /// `[T⁻, T⁺]`: the torque into the table while the command `u` is applied, N·m:
    /// `[κ⁻u − δ, κ⁺u + δ]` for `u ≥ 0` (`[κ⁺u − δ, κ⁻u + δ]` for `u < 0`) within `±T_max`;
    /// `±T_max` for a command not known (NaN: before the first after a reset).
    pub(super) fn torque_range(&self, u: F) -> (F, F) {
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
    pub(super) fn jump_guard(&self, per_torque: F, slack: F) -> F {
        F::of(64.0) * F::epsilon() * (per_torque * (self.max_torque + self.breakaway) + slack)
    }

    /// `(⌊D⁻⌋, ⌈D⁺⌉)` for the commands `[u_{k−2}, u_{k−1}]` applied over the two periods
    /// before the reading (docs/design.md §14, jump), each bound widened by the rounding guard: a
    /// healthy table's second difference `n_k − 2n_{k−1} + n_{k−2}` lies strictly between
    /// them, and one at or beyond either is implausible. Computed in `F` (on the board, in the
    /// FPU's single precision), since the guard covers its rounding.
    pub(super) fn jump_limits(&self, applied: [F; 2]) -> (i64, i64) {
        self.jump_limits_of(applied.map(|u| self.torque_range(u)))
    }

    /// [`jump_limits`](Self::jump_limits) from the two commands' [`torque_range`]s
    /// (the monitor keeps each command's range for the next tick's check).
    ///
    /// [`torque_range`]: Self::torque_range
    pub(super) fn jump_limits_of(&self, ranges: [(F, F); 2]) -> (i64, i64) {
        let [(first_low, first_high), (second_low, second_high)] = ranges;
        let (per_torque, slack, half) = (self.tick_per_torque, self.slack, F::of(0.5));
        let guard = self.tick_jump_guard;
        let low = per_torque * (half * (first_low + second_low) - self.breakaway) - slack;
        let high = per_torque * (half * (first_high + second_high) + self.breakaway) + slack;
        (
            floor_i64(low - guard, i64::MIN),
            ceil_i64(high + guard, i64::MAX),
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
    pub(super) fn levels_with(&self, breakaway: f64) -> [F; 4] {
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
    pub(super) fn drive(&self, least_command: F) -> f64 {
        (self.torque_gain_min.to_f64() * least_command.to_f64()).min(self.max_torque.to_f64())
            - self.torque_resolution.to_f64()
    }

    /// The alarm bound of a window of `w` periods whose least command gives `drive` against
    /// the breakaway bound `breakaway`: a healthy table has `σD` above it, counts
    /// (`None`: no curvature is guaranteed).
    pub(super) fn alarm_bound(&self, w: usize, drive: f64, breakaway: f64) -> Option<f64> {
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
    pub(super) fn surely_plausible(&self, w: usize, least: F, d: i64) -> bool {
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
        // `W²/4` is a whole number below 2¹⁶, so its conversion is exact and needs no `f64`.
        let quarter_square = of_small::<F>((w * w / 4) as i32);
        let most = (excess + excess_guard) * self.tick_per_torque * quarter_square;
        let slack = self.slack;
        let d = counts_in::<F>(d);
        d > most - slack + epsilon * (most.abs() + slack + d.abs())
    }

    /// `T_s⁺(window)` for readings in `[lowest, highest]` under torque of sign `sign`, N·m.
    pub(super) fn window_breakaway(&self, lowest: i64, highest: i64, sign: i8) -> f64 {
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
            // The whole wheel: every term at its peak, summed as the local bound sums them,
            // so that no window's bound is above it.
            _ => profile.upper_bound_near(0.0, PI),
        };
        let profile_bound = if local.either_worm || sign == 0 {
            let means = p.worm_a.mean().to_f64().max(p.worm_b.mean().to_f64());
            bound_of(&p.worm_a).max(bound_of(&p.worm_b)).max(means)
        } else if sign > 0 {
            bound_of(&p.worm_a)
        } else {
            bound_of(&p.worm_b)
        };
        global.min(p.total(profile_bound))
    }
}

/// `m − |a₁| − |a₂| − …`, N·m: the profile's lower bound with each amplitude subtracted in
/// turn (the rounding the floor has always had; [`Profile::lower_bound`] sums the amplitudes
/// first).
fn lowest_by_term<F: Real>(profile: &Profile<F>) -> f64 {
    profile
        .harmonics()
        .iter()
        .fold(profile.mean().to_f64(), |acc, h| {
            acc - libm::fabs(h.amplitude.to_f64())
        })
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

/// `n` in `F`, rounded to nearest: the same value as [`Real::of_counts`], through `i32` where
/// `n` fits (one FPU conversion on a board, where an `i64` conversion is a library call).
fn counts_in<F: Real>(n: i64) -> F {
    match i32::try_from(n) {
        Ok(small) => of_small(small),
        Err(_) => F::of_counts(n),
    }
}

/// `n` in `F`, rounded to nearest (exact below `2²⁴` in `f32`).
fn of_small<F: Real>(n: i32) -> F {
    <F as num_traits::NumCast>::from(n).unwrap_or_else(|| F::of(f64::from(n)))
}

/// `⌊x⌋` as `i64`, saturating at `±2⁶³`; NaN gives `nan`. Within `±2³¹` through the
/// truncating conversion to `i32` and one compare, the same value as `x.floor()` converted:
/// `FloatCore::floor` is a call to `fmodf` on a board, a few hundred instructions per tick.
pub(super) fn floor_i64<F: Real>(x: F, nan: i64) -> i64 {
    match x.truncated_i32() {
        // `t` is `x` truncated towards 0 and exact in `F` (an `F` beyond `2²⁴` in `f32` is
        // whole already), so `x < t` only for a negative `x` with a fraction.
        Some(t) => i64::from(t) - i64::from(x < of_small(t)),
        // Beyond `±2³¹` (or NaN), in `f64`: exact from `f32`, and `libm::floor` is a few bit
        // operations where `FloatCore::floor` of an `f32` is `fmodf`.
        None => saturating_i64(libm::floor(x.to_f64()), nan),
    }
}

/// `⌈x⌉` as `i64`, saturating at `±2⁶³`; NaN gives `nan` (as [`floor_i64`]).
pub(super) fn ceil_i64<F: Real>(x: F, nan: i64) -> i64 {
    match x.truncated_i32() {
        Some(t) => i64::from(t) + i64::from(x > of_small(t)),
        None => saturating_i64(libm::ceil(x.to_f64()), nan),
    }
}

/// The whole number `x` as `i64`, saturating at `±2⁶³`; NaN gives `nan` (the bound that never alarms).
pub(super) fn saturating_i64<F: Real>(x: F, nan: i64) -> i64 {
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
