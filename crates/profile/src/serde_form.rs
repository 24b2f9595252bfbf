//! The two serde forms of a [`Profile`] (see the crate docs).
//!
//! The profile's own form lists the harmonics in use and refuses a list longer than
//! [`MAX_HARMONICS`] while reading; [`slots`] writes and reads every slot as a fixed-length
//! tuple. Both name the struct `Profile` and refuse unknown keys.

use super::{Harmonic, MAX_HARMONICS, Profile};
use core::fmt;
use num_traits::ConstZero;
use serde::de::{Error, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use twinworm_fuzzy::Real;

/// `{ "mean": m, "harmonics": [{ "order": k, "amplitude": a, "phase": φ }, …] }`; both keys
/// are required (a profile in a file is the whole function, never merged with a default).
#[derive(Serialize)]
#[serde(rename = "Profile")]
struct Listed<'a, F> {
    mean: F,
    harmonics: &'a [Harmonic<F>],
}

#[derive(Deserialize)]
#[serde(rename = "Profile", deny_unknown_fields)]
struct ListedOwned<F: ConstZero + Copy> {
    mean: F,
    harmonics: Harmonics<F>,
}

/// Up to [`MAX_HARMONICS`] harmonics and their count, a sequence of any shorter length in the
/// file; the slots after it hold the filler, so a profile read back compares equal to the one
/// written.
struct Harmonics<F>([Harmonic<F>; MAX_HARMONICS], u8);

impl<F: Real + Serialize> Serialize for Profile<F> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Listed {
            mean: self.mean,
            harmonics: self.harmonics(),
        }
        .serialize(serializer)
    }
}

impl<'de, F: Real + ConstZero + Deserialize<'de>> Deserialize<'de> for Profile<F> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let p = ListedOwned::<F>::deserialize(deserializer)?;
        Ok(Self {
            mean: p.mean,
            slots: p.harmonics.0,
            len: p.harmonics.1,
        })
    }
}

impl<'de, F: ConstZero + Copy + Deserialize<'de>> Deserialize<'de> for Harmonics<F> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct List<F>(core::marker::PhantomData<F>);
        impl<'de, F: ConstZero + Copy + Deserialize<'de>> Visitor<'de> for List<F> {
            type Value = Harmonics<F>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a list of at most {MAX_HARMONICS} harmonics")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Harmonics<F>, A::Error> {
                let mut all = [Harmonic::UNUSED; MAX_HARMONICS];
                let mut len = 0;
                while let Some(h) = seq.next_element::<Harmonic<F>>()? {
                    let Some(slot) = all.get_mut(len) else {
                        return Err(A::Error::invalid_length(len + 1, &self));
                    };
                    *slot = h;
                    len += 1;
                }
                // `len ≤ MAX_HARMONICS = 4`: a longer list was refused above.
                Ok(Harmonics(all, len as u8))
            }
        }
        deserializer.deserialize_seq(List(core::marker::PhantomData))
    }
}

/// The fixed form of a [`Profile`], for `#[serde(with = "twinworm_profile::slots")]`:
/// `{ "mean": m, "harmonics": [h₀, h₁, h₂, h₃] }`, every slot written and exactly
/// [`MAX_HARMONICS`] read (a tuple: no length on a board's link).
pub mod slots {
    use super::{Harmonic, MAX_HARMONICS, Profile};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use twinworm_fuzzy::Real;

    #[derive(Serialize)]
    #[serde(rename = "Profile")]
    struct Slots<'a, F> {
        mean: &'a F,
        harmonics: &'a [Harmonic<F>; MAX_HARMONICS],
    }

    #[derive(Deserialize)]
    #[serde(rename = "Profile", deny_unknown_fields)]
    struct SlotsOwned<F> {
        mean: F,
        harmonics: [Harmonic<F>; MAX_HARMONICS],
    }

    /// Writes every slot of `profile`.
    ///
    /// # Errors
    /// The serializer's.
    pub fn serialize<F: Serialize, S: Serializer>(
        profile: &Profile<F>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        Slots {
            mean: &profile.mean,
            harmonics: &profile.slots,
        }
        .serialize(serializer)
    }

    /// Reads every slot.
    ///
    /// # Errors
    /// The deserializer's: a missing or unknown key, a list of another length.
    pub fn deserialize<'de, F: Real + Deserialize<'de>, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Profile<F>, D::Error> {
        let p = SlotsOwned::<F>::deserialize(deserializer)?;
        Ok(Profile::with_used_slots(p.mean, p.harmonics))
    }
}
