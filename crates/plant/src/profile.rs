//! The simulator's use of friction profiles ([`Profile`], `twinworm-profile`): their
//! validation, the bound of static above dynamic friction, and the local expansion the
//! integrators evaluate instead of the series.
//!
//! # Local expansion used by the integrators
//!
//! The integrators never call `cos` per step. Around a base angle `θb` they use the Taylor
//! polynomial of degree 7 in `δ = θ − θb`,
//!
//! ```text
//! T(θb + δ) ≈ m + Σᵢ aᵢ Σ_{j=0..7} (kᵢδ)ʲ/j! · cos⁽ʲ⁾(kᵢθb − φᵢ)
//! ```
//!
//! whose coefficients need one `sincos` per harmonic. It is used only while
//! `k_max·|δ| ≤ ρ = 1/4`; the Lagrange remainder then bounds its error by
//! `Σᵢ|aᵢ|·ρ⁸/8! ≈ 3.8e-10·Σᵢ|aᵢ|` (about 1e-10 N·m for the default profile, whose fastest
//! harmonic is also its smallest). Outside that window the integrator re-expands.

use crate::error::ParamError;
use twinworm_profile::{MAX_HARMONICS, Profile, trig};

/// Degree of the local expansion.
const DEGREE: usize = 7;
/// Phase window `k_max·|δ|` of the local expansion (rad).
const WINDOW_PHASE: f64 = 0.25;
/// `1/j` for the running factor `kʲ/j!`.
const INV: [f64; DEGREE + 1] = [1.0, 1.0, 0.5, 1.0 / 3.0, 0.25, 0.2, 1.0 / 6.0, 1.0 / 7.0];

/// Half width `ρ/k_max` of the window in which the local expansion of `profile` is used, rad
/// (`∞` for a flat profile).
pub(crate) fn half_width(profile: &Profile) -> f64 {
    let k_max = profile.max_order();
    if k_max == 0 {
        f64::INFINITY
    } else {
        WINDOW_PHASE / f64::from(k_max)
    }
}

/// Checks finiteness, orders ≥ 1, and `T(θ) ≥ 0` everywhere (by the lower bound), naming
/// `field`.
pub(crate) fn check(profile: &Profile, field: &'static str) -> Result<(), ParamError> {
    if !profile.mean().is_finite() {
        return Err(ParamError::NotFinite(field));
    }
    for h in profile.harmonics() {
        if !(h.amplitude.is_finite() && h.phase.is_finite()) {
            return Err(ParamError::NotFinite(field));
        }
        if h.order == 0 {
            return Err(ParamError::OutOfRange(field));
        }
    }
    if profile.lower_bound() < 0.0 {
        return Err(ParamError::NegativeFriction(field));
    }
    Ok(())
}

/// A lower bound of `s(θ) − d(θ)` over all θ.
///
/// Harmonics of the same order are combined as phasors before their magnitudes are summed, so
/// proportional profiles (`d = r·s`) get the bound `(1 − r)·(m_s − Σ|a_s|)` instead of the
/// much cruder `m_s − m_d − Σ|a_s| − Σ|a_d|`.
pub(crate) fn difference_lower_bound(s: &Profile, d: &Profile) -> f64 {
    let mut bound = s.mean() - d.mean();
    let mut seen = [0u16; 2 * MAX_HARMONICS];
    let mut n_seen = 0;
    let all = s.harmonics().iter().chain(d.harmonics());
    for h in all {
        if seen[..n_seen].contains(&h.order) {
            continue;
        }
        // At most `2·MAX_HARMONICS` distinct orders come from two profiles, so the slot exists.
        let Some(slot) = seen.get_mut(n_seen) else {
            break;
        };
        *slot = h.order;
        n_seen += 1;
        let (mut re, mut im) = (0.0, 0.0);
        for (sign, p) in [(1.0, s), (-1.0, d)] {
            for g in p.harmonics().iter().filter(|g| g.order == h.order) {
                re += sign * g.amplitude * trig::cos(g.phase);
                im += sign * g.amplitude * trig::sin(g.phase);
            }
        }
        bound -= libm::sqrt(re * re + im * im);
    }
    bound
}

/// The local Taylor expansion of `scale·(T(θ) + offset)` around `base` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Local {
    /// Expansion point `θb`, rad.
    pub(crate) base: f64,
    /// Half width of the validity window, rad (`∞` for a flat profile).
    pub(crate) half_width: f64,
    coef: [f64; DEGREE + 1],
}

impl Local {
    /// The zero function (a placeholder where a model needs no profile).
    pub(crate) const ZERO: Self = Self {
        base: 0.0,
        half_width: f64::INFINITY,
        coef: [0.0; DEGREE + 1],
    };

    /// Expands `scale·(profile(θ) + offset)` around `base` (one `sincos` per harmonic).
    pub(crate) fn new(profile: &Profile, base: f64, scale: f64, offset: f64) -> Self {
        let mut coef = [0.0; DEGREE + 1];
        coef[0] = scale * (profile.mean() + offset);
        for h in profile.harmonics() {
            let (s, c) = trig::sincos(h.argument(base));
            // j-th derivative of cos(x) is cos, −sin, −cos, sin, repeating.
            let d = [c, -s, -c, s];
            let k = f64::from(h.order);
            let mut w = scale * h.amplitude;
            for (j, cj) in coef.iter_mut().enumerate() {
                *cj += w * d[j & 3];
                if j < DEGREE {
                    w *= k * INV[j + 1];
                }
            }
        }
        let half_width = half_width(profile);
        Self {
            base,
            half_width,
            coef,
        }
    }

    /// The expansion at `δ = θ − base` (Estrin's scheme: short dependency chains).
    #[inline]
    pub(crate) fn eval(&self, delta: f64) -> f64 {
        let c = &self.coef;
        let x2 = delta * delta;
        let x4 = x2 * x2;
        let p01 = c[0] + c[1] * delta;
        let p23 = c[2] + c[3] * delta;
        let p45 = c[4] + c[5] * delta;
        let p67 = c[6] + c[7] * delta;
        (p01 + x2 * p23) + x4 * (p45 + x2 * p67)
    }

    /// Whether `theta` lies inside the validity window.
    #[inline]
    pub(crate) fn covers(&self, theta: f64) -> bool {
        libm::fabs(theta - self.base) <= self.half_width
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use twinworm_profile::Harmonic;

    fn default_like() -> Profile {
        Profile::new(
            9.0,
            [
                Harmonic::new(1, 1.35, 0.3),
                Harmonic::new(90, 0.9, 1.1),
                Harmonic::new(180, 0.27, 2.0),
            ],
        )
    }

    /// The profile written out with std's cos: an independent reference.
    fn reference(theta: f64) -> f64 {
        9.0 + 1.35 * (theta - 0.3).cos()
            + 0.9 * (90.0 * theta - 1.1).cos()
            + 0.27 * (180.0 * theta - 2.0).cos()
    }

    #[test]
    fn proportional_profiles_get_the_tight_difference_bound() {
        let s = default_like();
        let d = s.scaled(0.8);
        // s − d = 0.2·s, whose lower bound is 0.2·(9 − 2.52).
        assert!((difference_lower_bound(&s, &d) - 0.2 * 6.48).abs() < 1e-12);
    }

    #[test]
    fn local_expansion_is_accurate_inside_its_window() {
        let p = default_like();
        for &base in &[0.0, 1.234, -5.0, 1000.0] {
            let local = Local::new(&p, base, 1.0, 0.0);
            let w = local.half_width;
            assert!((w - 0.25 / 180.0).abs() < 1e-18);
            for i in -50..=50 {
                let delta = w * f64::from(i) / 50.0;
                let err = (local.eval(delta) - reference(base + delta)).abs();
                // 3.8e-10·Σ|a| from the remainder, plus rounding of the reference.
                assert!(err < 1.5e-9, "base {base} delta {delta} err {err}");
            }
        }
    }

    #[test]
    fn local_expansion_applies_scale_and_offset() {
        let p = default_like();
        let local = Local::new(&p, 0.7, 1.1, 0.5);
        assert!((local.eval(0.0) - 1.1 * (reference(0.7) + 0.5)).abs() < 1e-12);
    }

    #[test]
    fn flat_profile_has_an_infinite_window() {
        let local = Local::new(&Profile::constant(3.0), 2.0, 2.0, 1.0);
        assert_eq!(local.half_width, f64::INFINITY);
        assert_eq!(local.eval(1e6), 8.0);
    }

    #[test]
    fn check_names_the_problem() {
        assert_eq!(
            check(&Profile::constant(f64::NAN), "x"),
            Err(ParamError::NotFinite("x"))
        );
        assert_eq!(
            check(&Profile::new(1.0, [Harmonic::new(0, 0.1, 0.0)]), "x"),
            Err(ParamError::OutOfRange("x"))
        );
        assert_eq!(
            check(&Profile::new(1.0, [Harmonic::new(2, 1.5, 0.0)]), "x"),
            Err(ParamError::NegativeFriction("x"))
        );
        assert_eq!(check(&default_like(), "x"), Ok(()));
    }
}
