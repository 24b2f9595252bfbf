//! Multi-turn encoder counts from a wrapping hardware counter.
//!
//! A timer in quadrature-encoder mode counts up and down on every edge of the encoder's A and B
//! signals (×4 decoding), in a register of `BITS` bits that wraps silently: a 16-bit TIM3
//! wraps every 65 536 counts, about a third of a revolution of a 200 000-count encoder. The
//! controllers want an `i64` position that never wraps. [`Encoder::update`] reads the register,
//! takes the difference to the previous reading modulo `2^BITS`, interprets it as signed
//! (sign extension from `BITS` bits) and accumulates it.
//!
//! **Sampling condition.** The difference is unambiguous while the table moves less than
//! `2^(BITS−1)` counts between two reads: 32 767 counts per millisecond for a 16-bit timer read
//! every control period, i.e. 1 000 rad/s at the wheel, far above any real speed. Read the
//! counter at least once per control period (the loop does), and never stop reading while
//! the table can move.

/// A hardware counter in quadrature-encoder mode: the one register the [`Encoder`] reads.
///
/// On a real chip, implement it on the PAC's timer, e.g. for an STM32F405 with the `stm32f4`
/// crate:
///
/// ```text
/// struct Tim2(stm32f4::stm32f405::TIM2);
/// impl QuadratureCounter for Tim2 {
///     const BITS: u32 = 32;
///     fn count(&self) -> u32 { self.0.cnt.read().bits() }
/// }
/// ```
pub trait QuadratureCounter {
    /// Width of the counter register: 16 (TIM3/TIM4) or 32 (TIM2/TIM5); 1..=32.
    const BITS: u32;
    /// The raw counter value (only the low `BITS` bits are meaningful).
    fn count(&self) -> u32;
}

/// Extends a wrapping `BITS`-bit counter to multi-turn `i64` counts.
#[derive(Debug, Clone)]
pub struct Encoder<C> {
    counter: C,
    last_raw: u32,
    position: i64,
}

impl<C: QuadratureCounter> Encoder<C> {
    /// Starts counting from the counter's current value, which becomes position 0.
    pub fn new(counter: C) -> Self {
        Self::with_position(counter, 0)
    }

    /// Starts counting with the current counter value standing for `position` counts (after a
    /// homing run, for instance).
    pub fn with_position(counter: C, position: i64) -> Self {
        const { assert!(C::BITS >= 1 && C::BITS <= 32, "a counter has 1 to 32 bits") };
        let last_raw = counter.count();
        Self {
            counter,
            last_raw,
            position,
        }
    }

    /// Reads the counter and returns the multi-turn position, counts.
    ///
    /// Call it at least once per `2^(BITS−1)` counts of travel (see the module docs).
    pub fn update(&mut self) -> i64 {
        let raw = self.counter.count();
        let delta = sign_extend(raw.wrapping_sub(self.last_raw), C::BITS);
        self.last_raw = raw;
        self.position = self.position.wrapping_add(i64::from(delta));
        self.position
    }

    /// The position returned by the last [`Encoder::update`], counts.
    pub fn position(&self) -> i64 {
        self.position
    }

    /// The counter, e.g. to reconfigure it.
    pub fn counter(&self) -> &C {
        &self.counter
    }
}

/// The low `bits` bits of `x` as a two's-complement number.
fn sign_extend(x: u32, bits: u32) -> i32 {
    let unused = 32 - bits;
    // Shift the sign bit of the field into bit 31, then back with an arithmetic shift.
    ((x << unused) as i32) >> unused
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::cell::Cell;

    struct Fake<const BITS: u32>(Cell<u32>);
    impl<const BITS: u32> QuadratureCounter for &Fake<BITS> {
        const BITS: u32 = BITS;
        fn count(&self) -> u32 {
            self.0.get()
        }
    }

    #[test]
    fn sixteen_bit_counter_wraps_forward_and_back_without_a_jump() {
        let raw = Fake::<16>(Cell::new(0xFFF0));
        let mut enc = Encoder::new(&raw);
        raw.0.set(0x0010); // +32 counts through the wrap
        assert_eq!(enc.update(), 32);
        raw.0.set(0xFFE0); // −48 counts back through it
        assert_eq!(enc.update(), -16);
    }

    #[test]
    fn thirty_two_bit_counter_wraps_too() {
        let raw = Fake::<32>(Cell::new(u32::MAX - 4));
        let mut enc = Encoder::with_position(&raw, 1_000);
        raw.0.set(5); // +10 counts
        assert_eq!(enc.update(), 1_010);
        raw.0.set(u32::MAX); // −6 counts
        assert_eq!(enc.update(), 1_004);
    }

    #[test]
    fn many_turns_accumulate_beyond_the_register_width() {
        let raw = Fake::<16>(Cell::new(0));
        let mut enc = Encoder::new(&raw);
        let mut truth: i64 = 0;
        for _ in 0..100 {
            // 30 000 counts per read: under half the 16-bit range, as the sampling condition asks.
            truth += 30_000;
            raw.0.set((truth as u32) & 0xFFFF);
            enc.update();
        }
        assert_eq!(enc.position(), truth);
        assert_eq!(truth, 3_000_000); // 15 revolutions of a 200 000-count encoder
    }

    #[test]
    fn sign_extension_of_the_field_edges() {
        assert_eq!(sign_extend(0x7FFF, 16), 32_767);
        assert_eq!(sign_extend(0x8000, 16), -32_768);
        assert_eq!(sign_extend(0xFFFF_FFFF, 32), -1);
        assert_eq!(sign_extend(0x1_FFFF, 16), -1); // bits above the field are ignored
    }
}
