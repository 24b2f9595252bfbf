//! A small seeded PRNG held in the plant, so that `no_std` runs are reproducible everywhere.
//!
//! xoshiro256** (Blackman & Vigna 2018, <https://prng.di.unimi.it/>) seeded by expanding a
//! `u64` with SplitMix64, as its authors recommend. Uniforms take the top 53 bits. Gaussians
//! use the Box–Muller transform with `libm`'s `log` and `sqrt` and the crate's `sincos` (the
//! same bits as `libm::sincos` on `[0, 2π)`), producing pairs; the second value of a pair is
//! kept for the next call. All integer and `libm`-equivalent operations, hence bit-identical
//! on the host and the MCU.

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
///
/// The project's one SplitMix64: the plant's seed expander, the experiments' per-move seeds
/// and their target shuffles all go through it.
#[inline]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64 step: advances `state` by the golden-ratio increment and mixes it.
#[inline]
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    mix64(*state)
}

/// The SplitMix64 generator: tiny, with a 64-bit state, for shuffles and seed streams (the
/// plant's noise uses the stronger [`Rng`]).
///
/// ```
/// use twinworm_plant::SplitMix64;
/// let mut g = SplitMix64::new(1234567);
/// assert_eq!(g.next_u64(), 6457827717110365317); // the reference implementation's first output
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator starting from `seed`.
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        splitmix64(&mut self.0)
    }

    /// Uniform in `[0, 1)`, multiples of 2⁻⁵³.
    #[inline]
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// xoshiro256** with a cached Box–Muller spare.
///
/// ```
/// use twinworm_plant::Rng;
/// let (mut a, mut b) = (Rng::new(7), Rng::new(7));
/// assert_eq!(a.next_u64(), b.next_u64());
/// let u = a.uniform();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// A generator whose whole stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        // SplitMix64 outputs are never all zero for four consecutive states.
        Self { s, spare: None }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)`, multiples of 2⁻⁵³.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal `N(0, 1)` (Box–Muller).
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] keeps the logarithm finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let (s, c) = twinworm_profile::trig::sincos(core::f64::consts::TAU * u2);
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published SplitMix64 outputs for seed 0 (e.g. the test vectors of Vigna's reference
    /// `splitmix64.c` as used by many ports).
    #[test]
    fn splitmix_matches_reference_vector() {
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut s), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(&mut s), 0x06C4_5D18_8009_454F);
    }

    /// xoshiro256** from the state [1, 2, 3, 4]: the first output is `rotl(2·5, 7)·9`.
    #[test]
    fn xoshiro_first_outputs_follow_the_definition() {
        let mut r = Rng {
            s: [1, 2, 3, 4],
            spare: None,
        };
        assert_eq!(r.next_u64(), 11520);
        assert_eq!(r.next_u64(), 0);
        assert_eq!(r.next_u64(), 1_509_978_240);
        assert_eq!(r.next_u64(), 1_215_971_899_390_074_240);
    }

    #[test]
    fn seeds_give_distinct_streams() {
        let (mut a, mut b) = (Rng::new(1), Rng::new(2));
        assert!((0..8).any(|_| a.next_u64() != b.next_u64()));
    }

    #[test]
    fn uniform_moments() {
        let mut r = Rng::new(11);
        let n = 100_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
            sq += u * u;
        }
        let mean = sum / f64::from(n);
        assert!((mean - 0.5).abs() < 0.005);
        assert!((sq / f64::from(n) - mean * mean - 1.0 / 12.0).abs() < 0.002);
    }

    #[test]
    fn gaussian_moments() {
        let mut r = Rng::new(5);
        let n = 100_000;
        let (mut sum, mut sq, mut quart) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.gaussian();
            sum += z;
            sq += z * z;
            quart += z * z * z * z;
        }
        let n = f64::from(n);
        assert!((sum / n).abs() < 0.015);
        assert!((sq / n - 1.0).abs() < 0.02);
        assert!((quart / n - 3.0).abs() < 0.1, "kurtosis of a normal is 3");
    }
}
