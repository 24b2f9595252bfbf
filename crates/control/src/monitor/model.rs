//! The table's bounds the monitor checks against ([`Bounds`]), the static-friction profile of
//! each worm ([`BreakawayProfile`], a [`Profile`] each), their validation and the figures the model
//! states.

use super::thresholds::Thresholds;
use crate::{ConfigError, Problem, Real};
use core::f64::consts::TAU;
use twinworm_profile::Profile;

/// Checks a worm's profile by the monitor's rule: finite terms, orders ≥ 1, `|φ| ≤ 10⁴`,
/// `m − Σ|aᵢ| ≥ 0` and `m + Σ|aᵢ| ≤ 10⁹`, naming `field`.
fn check_profile<F: Real>(profile: &Profile<F>, field: &'static str) -> Result<(), ConfigError> {
    if !profile.mean().is_finite() {
        return Err(field_error(field, Problem::NotFinite));
    }
    for h in profile.harmonics() {
        if !(h.amplitude.is_finite() && h.phase.is_finite()) {
            return Err(field_error(field, Problem::NotFinite));
        }
        if h.order == 0 || h.phase.abs() > F::of(1e4) {
            return Err(field_error(field, Problem::OutOfRange));
        }
    }
    if profile.lower_bound() < 0.0 || profile.upper_bound() > 1e9 {
        return Err(field_error(field, Problem::OutOfRange));
    }
    Ok(())
}

/// The identified static friction by position: the curvature checks bound the friction over
/// the positions a window can have visited instead of over the whole wheel (docs/design.md §14).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
// Reading a profile's fixed form counts its slots in use, which needs `Real`.
#[cfg_attr(
    feature = "serde",
    serde(
        deny_unknown_fields,
        bound(deserialize = "F: Real + serde::Deserialize<'de>")
    )
)]
pub struct BreakawayProfile<F> {
    /// `T_s,A(θ)`: worm A, the control worm while the torque into the worms is positive
    /// (`θ` the wheel angle in the encoder's frame, `θ = n·2π/N` for the reading `n` and `N`
    /// counts per revolution; preload excluded; every phase `|φ| ≤ 10⁴`).
    #[cfg_attr(feature = "serde", serde(with = "twinworm_profile::slots"))]
    pub worm_a: Profile<F>,
    /// `T_s,B(θ)`: worm B, the control worm while it is negative.
    #[cfg_attr(feature = "serde", serde(with = "twinworm_profile::slots"))]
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

impl<F: Real> BreakawayProfile<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> BreakawayProfile<G> {
        BreakawayProfile {
            worm_a: self.worm_a.cast(),
            worm_b: self.worm_b.cast(),
            preload: G::of(self.preload.to_f64()),
            variation: G::of(self.variation.to_f64()),
            profile_error: G::of(self.profile_error.to_f64()),
        }
    }

    fn check(&self) -> Result<(), ConfigError> {
        check_profile(&self.worm_a, "breakaway_profile.worm_a")?;
        check_profile(&self.worm_b, "breakaway_profile.worm_b")?;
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
    pub(super) fn total(&self, profile_bound: f64) -> f64 {
        (profile_bound + self.profile_error.to_f64() + self.preload.to_f64())
            * (1.0 + self.variation.to_f64())
    }
}

/// Bounds of the table the monitor checks against (SI at the wheel; docs/design.md §14).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        default,
        deny_unknown_fields,
        bound(deserialize = "F: Real + serde::Deserialize<'de>")
    )
)]
pub struct Bounds<F> {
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
    pub breakaway_profile: Option<BreakawayProfile<F>>,
}

impl<F: Real> Default for Bounds<F> {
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

impl<F: Real> Bounds<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Bounds<G> {
        Bounds {
            inertia: G::of(self.inertia.to_f64()),
            breakaway: G::of(self.breakaway.to_f64()),
            torque_gain_min: G::of(self.torque_gain_min.to_f64()),
            torque_gain_max: G::of(self.torque_gain_max.to_f64()),
            torque_resolution: G::of(self.torque_resolution.to_f64()),
            max_torque: G::of(self.max_torque.to_f64()),
            period: G::of(self.period.to_f64()),
            rad_per_count: G::of(self.rad_per_count.to_f64()),
            compliance_counts: G::of(self.compliance_counts.to_f64()),
            noise_counts: G::of(self.noise_counts.to_f64()),
            breakaway_profile: self.breakaway_profile.map(|b| b.cast()),
        }
    }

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
    /// command leaves, `(κ⁺ − κ⁻)/κ⁺·T_max + (1 + κ⁻/κ⁺)·δ` (docs/design.md §14, jump). 4.86 on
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

    /// The command levels `[L₀, L₁, L₂, L₃]` (docs/design.md §14, curvature) with the global bound
    /// `T_s⁺`, N·m (`∞`: unreachable).
    pub fn levels(&self) -> [F; 4] {
        Thresholds::of(self).levels
    }

    /// `T_s⁺(window)`, N·m: the breakaway bound the curvature checks use for a window whose
    /// readings lie in `[lowest, highest]` under commands of sign `sign` (> 0: worm A, < 0:
    /// worm B, 0: either): the local bound of the profile, widened as docs/design.md §14
    /// derives, never above `T_s⁺` (which it is without a profile).
    pub fn breakaway_between(&self, lowest: i64, highest: i64, sign: i8) -> F {
        F::of(Thresholds::of(self).window_breakaway(lowest, highest, sign))
    }

    /// The levels `[L₀, L₁, L₂, L₃]` with the local bound
    /// [`breakaway_between`](Bounds::breakaway_between) in place of `T_s⁺`, N·m.
    pub fn levels_between(&self, lowest: i64, highest: i64, sign: i8) -> [F; 4] {
        let t = Thresholds::of(self);
        t.levels_with(t.window_breakaway(lowest, highest, sign))
    }
}

/// `N = 2π/q` when it is a whole number of counts within 10⁻⁷ relative (an `f32` `q` of
/// `2π/N` is), at most 2⁴⁰. The encoder is taken to have exactly `N` counts per revolution.
pub(super) fn counts_per_rev<F: Real>(rad_per_count: F) -> Option<i64> {
    let n = TAU / rad_per_count.to_f64();
    let whole = libm::round(n);
    (n.is_finite()
        && (1.0..=MAX_COUNTS_PER_REV).contains(&whole)
        && libm::fabs(n - whole) <= 1e-7 * whole)
        .then_some(whole as i64)
}
