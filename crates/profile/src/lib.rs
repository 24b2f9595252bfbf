//! # twinworm-profile
//!
//! Periodic friction profiles: finite Fourier series in the wheel angle,
//!
//! ```text
//! T(θ) = m + Σᵢ aᵢ·cos(kᵢ·θ − φᵢ)        (N·m; θ in rad at the wheel, kᵢ ≥ 1 integer)
//! ```
//!
//! so 2π-periodic. One type, [`Profile<F>`] with its terms [`Harmonic<F>`], serves the
//! simulator (`twinworm-plant`, in `f64`), the fault monitor and the identification
//! primitives (`twinworm-control`, in `f64` on the host and `f32` on a board) and the model
//! file (`twinworm-lab`). `no_std`, no allocation, no panic.
//!
//! A profile holds its mean and [`MAX_HARMONICS`] slots (a fixed capacity keeps it small and
//! `Copy`) and how many are in use ([`Profile::harmonics`]: the ones it was given); the others
//! hold the filler [`Harmonic::UNUSED`] (`0·cos(θ)`: order 1, amplitude and phase `+0`). The
//! fixed serde form [`slots`] carries no count: read back, a profile uses the slots up to the
//! last one that is not the filler.
//!
//! # Evaluation
//!
//! Every evaluation is in `f64`, whatever `F`. [`Profile::value`] and [`Profile::slope`] use
//! [`trig`]: `libm`'s `sin`/`cos` bit for bit for arguments `|kθ − φ|` below
//! `2²⁰·π/2 ≈ 1.6·10⁶` rad, without `libm`'s 3 KB large-argument reduction (bit-identical on
//! every target; beyond that range the error is at most `ulp(kθ − φ)`, see [`trig`]).
//! [`Profile::value_with`] takes the cosine to use (the breakaway primitive keeps `libm`'s,
//! exact at any argument). [`Profile::upper_bound_near`] bounds the profile over an interval
//! (the monitor's local breakaway bound).
//!
//! # Serde forms (feature `serde`)
//!
//! - The profile's own: `{ mean, harmonics: [{ order, amplitude, phase }, …] }`, the harmonics
//!   in use as a list of at most [`MAX_HARMONICS`], both keys required, no other key (the
//!   plant's parameters, the model file, Python's keywords).
//! - [`slots`] (`#[serde(with = "twinworm_profile::slots")]`): `{ mean, harmonics }` with all
//!   [`MAX_HARMONICS`] slots as a fixed-length tuple (the monitor's bounds and the primitives:
//!   a board's link has a fixed layout).
//!
//! ```
//! use twinworm_profile::{Harmonic, Profile};
//! let p = Profile::new(9.0, [Harmonic::new(1, 1.35, 0.0), Harmonic::new(90, 0.9, 0.0)]);
//! assert_eq!(p.value(0.0), 9.0 + 1.35 + 0.9);
//! assert_eq!(p.upper_bound(), 11.25);
//! assert_eq!(p.harmonics().len(), 2);
//! assert_eq!(p.scaled(0.5).mean(), 4.5);
//! assert_eq!(p.cast::<f32>().harmonics()[1].amplitude, 0.9f32); // a board runs it in f32
//! ```

#![cfg_attr(not(test), no_std)]

#[cfg(feature = "serde")]
mod serde_form;
#[cfg(test)]
mod tests;
pub mod trig;

#[cfg(feature = "serde")]
pub use serde_form::slots;

use core::f64::consts::{PI, TAU};
use num_traits::ConstZero;
use twinworm_fuzzy::Real;

/// Most harmonics a [`Profile`] holds.
pub const MAX_HARMONICS: usize = 4;

/// Widening of each harmonic's phase reach in [`Profile::upper_bound_near`], rad: covers the
/// rounding of `k·θ − φ` and of its reduction (`|k·θ − φ| < 10⁶`, so each is below 10⁻¹⁰ rad).
pub const ARGUMENT_GUARD: f64 = 1e-8;

/// One term `a·cos(k·θ − φ)` of a [`Profile`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Harmonic<F = f64> {
    /// Order `k`: cycles per revolution of the wheel (≥ 1).
    pub order: u16,
    /// Amplitude `a`, N·m.
    pub amplitude: F,
    /// Phase `φ`, rad: the term peaks at `θ = φ/k`.
    pub phase: F,
}

impl<F> Harmonic<F> {
    /// The term `amplitude·cos(order·θ − phase)`.
    pub const fn new(order: u16, amplitude: F, phase: F) -> Self {
        Self {
            order,
            amplitude,
            phase,
        }
    }
}

impl<F: ConstZero> Harmonic<F> {
    /// The filler of the slots a profile does not use: `0·cos(θ)`.
    pub const UNUSED: Self = Self::new(1, F::ZERO, F::ZERO);
}

impl<F: Real> Harmonic<F> {
    /// `k·θ − φ`, rad.
    #[inline]
    pub fn argument(&self, theta: f64) -> f64 {
        f64::from(self.order) * theta - self.phase.to_f64()
    }

    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Harmonic<G> {
        Harmonic {
            order: self.order,
            amplitude: G::of(self.amplitude.to_f64()),
            phase: G::of(self.phase.to_f64()),
        }
    }

    /// Whether this is the filler [`Harmonic::UNUSED`], bit for bit (a `−0` amplitude is a
    /// term). Only the fixed serde form needs it.
    #[cfg(feature = "serde")]
    fn is_unused(&self) -> bool {
        self.order == 1
            && self.amplitude.to_f64().to_bits() == 0
            && self.phase.to_f64().to_bits() == 0
    }
}

/// A harmonic profile with more terms than a [`Profile`] holds ([`MAX_HARMONICS`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooManyHarmonics;

impl core::fmt::Display for TooManyHarmonics {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "a profile holds at most {MAX_HARMONICS} harmonics")
    }
}

impl core::error::Error for TooManyHarmonics {}

/// A periodic friction profile `T(θ) = m + Σ aᵢ·cos(kᵢθ − φᵢ)`, N·m (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile<F = f64> {
    mean: F,
    slots: [Harmonic<F>; MAX_HARMONICS],
    /// Slots in use, `≤ MAX_HARMONICS` (every constructor keeps it).
    len: u8,
}

impl<F: Copy + ConstZero> Profile<F> {
    /// No friction at all.
    pub const ZERO: Self = Self::constant(F::ZERO);

    /// A flat profile `T(θ) = mean`.
    pub const fn constant(mean: F) -> Self {
        Self {
            mean,
            slots: [Harmonic::UNUSED; MAX_HARMONICS],
            len: 0,
        }
    }

    /// `T(θ) = mean + Σ harmonics`. `N ≤ MAX_HARMONICS` is checked at compile time.
    pub const fn new<const N: usize>(mean: F, harmonics: [Harmonic<F>; N]) -> Self {
        const {
            assert!(
                N <= MAX_HARMONICS,
                "a Profile holds at most MAX_HARMONICS harmonics"
            )
        };
        let mut slots = [Harmonic::UNUSED; MAX_HARMONICS];
        let mut i = 0;
        while i < N {
            slots[i] = harmonics[i];
            i += 1;
        }
        Self {
            mean,
            slots,
            // `N ≤ MAX_HARMONICS = 4`, checked above.
            len: N as u8,
        }
    }

    /// Like [`Profile::new`] from a slice, for harmonics known at run time (identification,
    /// files).
    ///
    /// # Errors
    /// [`TooManyHarmonics`] when `harmonics` is longer than [`MAX_HARMONICS`].
    ///
    /// ```
    /// use twinworm_profile::{Harmonic, Profile};
    /// let p = Profile::from_slice(2.0, &[Harmonic::new(3, 0.5, 0.0)])?;
    /// assert_eq!(p.harmonics().len(), 1);
    /// assert!(Profile::from_slice(2.0, &[Harmonic::new(1, 0.1, 0.0); 5]).is_err());
    /// # Ok::<(), twinworm_profile::TooManyHarmonics>(())
    /// ```
    pub fn from_slice(mean: F, harmonics: &[Harmonic<F>]) -> Result<Self, TooManyHarmonics> {
        let mut slots = [Harmonic::UNUSED; MAX_HARMONICS];
        slots
            .get_mut(..harmonics.len())
            .ok_or(TooManyHarmonics)?
            .copy_from_slice(harmonics);
        Ok(Self {
            mean,
            slots,
            // At most `MAX_HARMONICS = 4`: a longer slice was refused above.
            len: harmonics.len() as u8,
        })
    }
}

impl Profile<f64> {
    /// The profile multiplied by `factor` (mean and every amplitude), e.g. `T_d = 0.8·T_s`.
    pub const fn scaled(self, factor: f64) -> Self {
        let mut out = self;
        out.mean *= factor;
        let mut i = 0;
        while i < MAX_HARMONICS {
            out.slots[i].amplitude *= factor;
            i += 1;
        }
        out
    }
}

impl<F: Real> Profile<F> {
    /// The mean `m`, N·m.
    pub fn mean(&self) -> F {
        self.mean
    }

    /// The same harmonics about another mean, N·m.
    pub fn with_mean(self, mean: F) -> Self {
        Self { mean, ..self }
    }

    /// The harmonics in use.
    pub fn harmonics(&self) -> &[Harmonic<F>] {
        // `len ≤ MAX_HARMONICS` is an invariant of every constructor; `split_at_checked` keeps
        // the accessor free of a panic path (and of its source-location string on a board).
        self.slots
            .split_at_checked(usize::from(self.len))
            .map_or(&self.slots[..], |(terms, _)| terms)
    }

    /// The harmonics in use, to change them in place.
    pub fn harmonics_mut(&mut self) -> &mut [Harmonic<F>] {
        let used = usize::from(self.len).min(MAX_HARMONICS);
        let (terms, _) = self.slots.split_at_mut(used);
        terms
    }

    /// The slots up to the last that is not [`Harmonic::UNUSED`], in use (the count of a
    /// profile read in the fixed form).
    #[cfg(feature = "serde")]
    fn with_used_slots(mean: F, slots: [Harmonic<F>; MAX_HARMONICS]) -> Self {
        let used = slots
            .iter()
            .rposition(|h| !h.is_unused())
            .map_or(0, |last| last + 1);
        Self {
            mean,
            slots,
            // `used ≤ MAX_HARMONICS = 4`.
            len: used as u8,
        }
    }

    /// The highest order `k` in use (0 for a flat profile).
    pub fn max_order(&self) -> u16 {
        self.harmonics().iter().map(|h| h.order).max().unwrap_or(0)
    }

    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Profile<G> {
        Profile {
            mean: G::of(self.mean.to_f64()),
            slots: self.slots.map(|h| h.cast()),
            len: self.len,
        }
    }

    /// `T(θ)`, N·m, with [`trig::cos`].
    pub fn value(&self, theta: f64) -> f64 {
        self.value_with(trig::cos, theta)
    }

    /// `T(θ)`, N·m, with the cosine `cos` (e.g. `libm::cos`, exact at any argument but 3 KB
    /// larger on a board than [`trig::cos`]).
    pub fn value_with(&self, cos: impl Fn(f64) -> f64, theta: f64) -> f64 {
        self.harmonics().iter().fold(self.mean.to_f64(), |acc, h| {
            acc + h.amplitude.to_f64() * cos(h.argument(theta))
        })
    }

    /// `dT/dθ`, N·m/rad, with [`trig::sin`].
    pub fn slope(&self, theta: f64) -> f64 {
        self.harmonics().iter().fold(0.0, |acc, h| {
            acc - h.amplitude.to_f64() * f64::from(h.order) * trig::sin(h.argument(theta))
        })
    }

    /// `m − Σ|aᵢ|`, N·m: a lower bound of `T(θ)` over all positions (attained when the
    /// harmonics align).
    pub fn lower_bound(&self) -> f64 {
        self.mean.to_f64() - self.amplitude_sum()
    }

    /// `m + Σ|aᵢ|`, N·m: an upper bound of `T(θ)` over all positions.
    pub fn upper_bound(&self) -> f64 {
        self.mean.to_f64() + self.amplitude_sum()
    }

    fn amplitude_sum(&self) -> f64 {
        self.harmonics()
            .iter()
            .map(|h| libm::fabs(h.amplitude.to_f64()))
            .sum()
    }

    /// An upper bound of `T(θ)` over `|θ − centre| ≤ half` (rad): the maximum of each term over
    /// the interval, exactly, its phase reach widened by [`ARGUMENT_GUARD`] (docs/design.md
    /// §14, the local breakaway bound). One `cos` per harmonic in use.
    pub fn upper_bound_near(&self, centre: f64, half: f64) -> f64 {
        let mut sum = self.mean.to_f64();
        for h in self.harmonics() {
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
}
