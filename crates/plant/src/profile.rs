//! Periodic friction profiles: finite Fourier series in the wheel angle.
//!
//! A profile is
//!
//! ```text
//! T(θ) = m + Σᵢ aᵢ·cos(kᵢ·θ − φᵢ)        (N·m; θ in rad at the wheel, kᵢ ≥ 1 integer)
//! ```
//!
//! so it is 2π-periodic. [`Profile::value`] and [`Profile::slope`] evaluate it with the
//! crate's `trig` module: `libm`'s `sin`/`cos` bit for bit for arguments `|kθ − φ|` below
//! `2²⁰·π/2 ≈ 1.6·10⁶` rad, without `libm`'s 3 KB large-argument reduction (bit-identical on
//! every target; beyond that range the error is at most `ulp(kθ − φ)`, see `trig`).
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
use crate::trig;

/// Most harmonics a [`Profile`] holds (a fixed capacity keeps the plant small and `Copy`).
pub const MAX_HARMONICS: usize = 4;

/// Degree of the local expansion.
const DEGREE: usize = 7;
/// Phase window `k_max·|δ|` of the local expansion (rad).
const WINDOW_PHASE: f64 = 0.25;
/// `1/j` for the running factor `kʲ/j!`.
const INV: [f64; DEGREE + 1] = [1.0, 1.0, 0.5, 1.0 / 3.0, 0.25, 0.2, 1.0 / 6.0, 1.0 / 7.0];

/// One term `a·cos(k·θ − φ)` of a [`Profile`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Harmonic {
    /// Order `k`: cycles per revolution of the wheel (≥ 1).
    pub order: u16,
    /// Amplitude `a`, N·m.
    pub amplitude: f64,
    /// Phase `φ`, rad: the term peaks at `θ = φ/k`.
    pub phase: f64,
}

impl Harmonic {
    /// The term `amplitude·cos(order·θ − phase)`.
    pub const fn new(order: u16, amplitude: f64, phase: f64) -> Self {
        Self {
            order,
            amplitude,
            phase,
        }
    }

    const UNUSED: Self = Self::new(1, 0.0, 0.0);

    /// `k·θ − φ`.
    #[inline]
    fn argument(&self, theta: f64) -> f64 {
        f64::from(self.order) * theta - self.phase
    }
}

/// A periodic friction profile `T(θ) = m + Σ aᵢ·cos(kᵢθ − φᵢ)`, N·m.
///
/// ```
/// use twinworm_plant::{Harmonic, Profile};
/// let p = Profile::new(9.0, [Harmonic::new(1, 1.35, 0.0), Harmonic::new(90, 0.9, 0.0)]);
/// assert_eq!(p.value(0.0), 9.0 + 1.35 + 0.9);
/// assert_eq!(p.upper_bound(), 11.25);
/// let half = p.scaled(0.5);
/// assert_eq!(half.mean(), 4.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(into = "serde_repr::Profile", from = "serde_repr::Profile")
)]
pub struct Profile {
    mean: f64,
    harmonics: [Harmonic; MAX_HARMONICS],
    len: u8,
}

impl Profile {
    /// No friction at all.
    pub const ZERO: Self = Self::constant(0.0);

    /// A flat profile `T(θ) = mean`.
    pub const fn constant(mean: f64) -> Self {
        Self {
            mean,
            harmonics: [Harmonic::UNUSED; MAX_HARMONICS],
            len: 0,
        }
    }

    /// `T(θ) = mean + Σ harmonics`. `N ≤ MAX_HARMONICS` is checked at compile time.
    pub const fn new<const N: usize>(mean: f64, harmonics: [Harmonic; N]) -> Self {
        const {
            assert!(
                N <= MAX_HARMONICS,
                "a Profile holds at most MAX_HARMONICS harmonics"
            )
        };
        let mut all = [Harmonic::UNUSED; MAX_HARMONICS];
        let mut i = 0;
        while i < N {
            all[i] = harmonics[i];
            i += 1;
        }
        Self {
            mean,
            harmonics: all,
            len: N as u8,
        }
    }

    /// Like [`Profile::new`] from a slice, for harmonics known at run time (identification).
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] when `harmonics` is longer than [`MAX_HARMONICS`].
    ///
    /// ```
    /// use twinworm_plant::{Harmonic, Profile};
    /// let p = Profile::from_slice(2.0, &[Harmonic::new(3, 0.5, 0.0)])?;
    /// assert_eq!(p.harmonics().len(), 1);
    /// assert!(Profile::from_slice(2.0, &[Harmonic::new(1, 0.1, 0.0); 5]).is_err());
    /// # Ok::<(), twinworm_plant::ParamError>(())
    /// ```
    pub fn from_slice(mean: f64, harmonics: &[Harmonic]) -> Result<Self, ParamError> {
        if harmonics.len() > MAX_HARMONICS {
            return Err(ParamError::OutOfRange("profile.harmonics"));
        }
        let mut all = [Harmonic::UNUSED; MAX_HARMONICS];
        all[..harmonics.len()].copy_from_slice(harmonics);
        Ok(Self {
            mean,
            harmonics: all,
            len: harmonics.len() as u8,
        })
    }

    /// The profile multiplied by `factor` (mean and every amplitude), e.g. `T_d = 0.8·T_s`.
    pub const fn scaled(self, factor: f64) -> Self {
        let mut out = self;
        out.mean *= factor;
        let mut i = 0;
        while i < MAX_HARMONICS {
            out.harmonics[i].amplitude *= factor;
            i += 1;
        }
        out
    }

    /// The mean `m`, N·m.
    pub const fn mean(&self) -> f64 {
        self.mean
    }

    /// The harmonics in use.
    pub fn harmonics(&self) -> &[Harmonic] {
        // `len ≤ MAX_HARMONICS` is an invariant of every constructor; `split_at_checked` keeps
        // the accessor free of a panic path (and of its source-location string on a board).
        self.harmonics
            .split_at_checked(usize::from(self.len))
            .map_or(&self.harmonics[..], |(used, _)| used)
    }

    /// `T(θ)`, N·m.
    pub fn value(&self, theta: f64) -> f64 {
        self.harmonics().iter().fold(self.mean, |acc, h| {
            acc + h.amplitude * trig::cos(h.argument(theta))
        })
    }

    /// `dT/dθ`, N·m/rad.
    pub fn slope(&self, theta: f64) -> f64 {
        self.harmonics().iter().fold(0.0, |acc, h| {
            acc - h.amplitude * f64::from(h.order) * trig::sin(h.argument(theta))
        })
    }

    /// `m − Σ|aᵢ|`, a lower bound of `T(θ)` (attained when the harmonics align).
    pub fn lower_bound(&self) -> f64 {
        self.mean - self.amplitude_sum()
    }

    /// `m + Σ|aᵢ|`, an upper bound of `T(θ)`.
    pub fn upper_bound(&self) -> f64 {
        self.mean + self.amplitude_sum()
    }

    /// The highest order `k` in use (0 for a flat profile).
    pub fn max_order(&self) -> u16 {
        self.harmonics().iter().map(|h| h.order).max().unwrap_or(0)
    }

    /// Half width `ρ/k_max` of the window in which the local expansion is used, rad (`∞` for a
    /// flat profile).
    pub(crate) fn half_width(&self) -> f64 {
        let k_max = self.max_order();
        if k_max == 0 {
            f64::INFINITY
        } else {
            WINDOW_PHASE / f64::from(k_max)
        }
    }

    fn amplitude_sum(&self) -> f64 {
        self.harmonics()
            .iter()
            .map(|h| libm::fabs(h.amplitude))
            .sum()
    }

    /// Checks finiteness, orders ≥ 1, and `T(θ) ≥ 0` everywhere (by the lower bound).
    pub(crate) fn check(&self, field: &'static str) -> Result<(), ParamError> {
        if !self.mean.is_finite() {
            return Err(ParamError::NotFinite(field));
        }
        for h in self.harmonics() {
            if !(h.amplitude.is_finite() && h.phase.is_finite()) {
                return Err(ParamError::NotFinite(field));
            }
            if h.order == 0 {
                return Err(ParamError::OutOfRange(field));
            }
        }
        if self.lower_bound() < 0.0 {
            return Err(ParamError::NegativeFriction(field));
        }
        Ok(())
    }
}

/// A lower bound of `s(θ) − d(θ)` over all θ.
///
/// Harmonics of the same order are combined as phasors before their magnitudes are summed, so
/// proportional profiles (`d = r·s`) get the bound `(1 − r)·(m_s − Σ|a_s|)` instead of the
/// much cruder `m_s − m_d − Σ|a_s| − Σ|a_d|`.
pub(crate) fn difference_lower_bound(s: &Profile, d: &Profile) -> f64 {
    let mut bound = s.mean - d.mean;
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
        coef[0] = scale * (profile.mean + offset);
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
        let k_max = profile.max_order();
        let half_width = if k_max == 0 {
            f64::INFINITY
        } else {
            WINDOW_PHASE / f64::from(k_max)
        };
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

/// The model-file form of a [`Profile`]: the mean and the harmonics in use, as a list.
///
/// A `Profile` keeps a fixed array and its length; the file shows neither the length nor the
/// unused slots, and a list longer than [`MAX_HARMONICS`] is refused while reading (so a
/// deserialized profile always holds its invariant `len ≤ MAX_HARMONICS`).
#[cfg(feature = "serde")]
mod serde_repr {
    use super::{Harmonic, MAX_HARMONICS};
    use core::fmt;
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// `{ "mean": m, "harmonics": [{ "order": k, "amplitude": a, "phase": φ }, …] }`; both keys
    /// are required (a profile in a file is the whole function, never merged with a default).
    #[derive(Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct Profile {
        mean: f64,
        harmonics: Harmonics,
    }

    /// Up to [`MAX_HARMONICS`] harmonics, a sequence of any shorter length in the file.
    struct Harmonics {
        all: [Harmonic; MAX_HARMONICS],
        len: u8,
    }

    impl From<super::Profile> for Profile {
        fn from(p: super::Profile) -> Self {
            Self {
                mean: p.mean,
                harmonics: Harmonics {
                    all: p.harmonics,
                    len: p.len,
                },
            }
        }
    }

    impl From<Profile> for super::Profile {
        fn from(p: Profile) -> Self {
            Self {
                mean: p.mean,
                harmonics: p.harmonics.all,
                len: p.harmonics.len,
            }
        }
    }

    impl Serialize for Harmonics {
        fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            serializer.collect_seq(&self.all[..usize::from(self.len)])
        }
    }

    impl<'de> Deserialize<'de> for Harmonics {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            struct List;
            impl<'de> Visitor<'de> for List {
                type Value = Harmonics;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    write!(f, "a list of at most {MAX_HARMONICS} harmonics")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Harmonics, A::Error> {
                    // Unused slots hold the same filler as `Profile::new`, so a profile read
                    // back compares equal to the one written.
                    let mut all = [Harmonic::UNUSED; MAX_HARMONICS];
                    let mut len = 0;
                    while let Some(h) = seq.next_element::<Harmonic>()? {
                        if len == MAX_HARMONICS {
                            return Err(A::Error::invalid_length(len + 1, &self));
                        }
                        all[len] = h;
                        len += 1;
                    }
                    Ok(Harmonics {
                        all,
                        // `len ≤ MAX_HARMONICS = 4` fits a u8.
                        len: len as u8,
                    })
                }
            }
            deserializer.deserialize_seq(List)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
    fn value_matches_the_written_out_series() {
        let p = default_like();
        for i in 0..1000 {
            let theta = -7.0 + 0.0137 * f64::from(i);
            assert!((p.value(theta) - reference(theta)).abs() < 1e-12);
        }
    }

    #[test]
    fn slope_matches_a_central_difference_of_the_reference() {
        let p = default_like();
        let h = 1e-6;
        for i in 0..200 {
            let theta = 0.031 * f64::from(i);
            let fd = (reference(theta + h) - reference(theta - h)) / (2.0 * h);
            assert!(
                (p.slope(theta) - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "{theta}"
            );
        }
    }

    #[test]
    fn bounds_enclose_the_profile() {
        let p = default_like();
        assert!((p.lower_bound() - (9.0 - 2.52)).abs() < 1e-12);
        for i in 0..10_000 {
            let v = p.value(f64::from(i) * 6.3e-4);
            assert!(p.lower_bound() <= v && v <= p.upper_bound());
        }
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
            Profile::constant(f64::NAN).check("x"),
            Err(ParamError::NotFinite("x"))
        );
        assert_eq!(
            Profile::new(1.0, [Harmonic::new(0, 0.1, 0.0)]).check("x"),
            Err(ParamError::OutOfRange("x"))
        );
        assert_eq!(
            Profile::new(1.0, [Harmonic::new(2, 1.5, 0.0)]).check("x"),
            Err(ParamError::NegativeFriction("x"))
        );
        assert_eq!(default_like().check("x"), Ok(()));
    }

    proptest! {
        #[test]
        fn profile_is_two_pi_periodic(theta in -100.0f64..100.0) {
            let p = default_like();
            let tau = core::f64::consts::TAU;
            prop_assert!((p.value(theta + tau) - p.value(theta)).abs() < 1e-9);
        }
    }
}

#[cfg(all(test, feature = "serde"))]
mod serde_tests {
    use super::*;

    #[test]
    fn more_harmonics_than_a_profile_holds_are_refused() {
        let h = r#"{"order": 1, "amplitude": 0.1, "phase": 0.0}"#;
        let list = [h; MAX_HARMONICS + 1].join(",");
        let json = format!(r#"{{"mean": 9.0, "harmonics": [{list}]}}"#);
        let e = serde_json::from_str::<Profile>(&json).unwrap_err();
        assert!(e.to_string().contains("invalid length"), "{e}");
        let json = format!(
            r#"{{"mean": 9.0, "harmonics": [{}]}}"#,
            [h; MAX_HARMONICS].join(",")
        );
        let p: Profile = serde_json::from_str(&json).unwrap();
        assert_eq!(p.harmonics().len(), MAX_HARMONICS);
    }
}
