//! `u64` division without compiler-builtins' `__aeabi_uldivmod`.
//!
//! The Cortex-M4 divides 32-bit integers in hardware but not 64-bit ones; Rust's `/` on `u64`
//! calls compiler-builtins' general routine, about 0.9 KB of flash. The firmware divides
//! `u64`s only to print numbers and to scale its instruction counts, a few thousand times per
//! run, so a 64-step shift-and-subtract loop is plenty fast and costs a few dozen bytes.

/// `(n / d, n % d)`; `d = 0` gives `(u64::MAX, n)` instead of a panic (the callers never
/// divide by zero; they pass `max(1)`).
pub fn div_rem(n: u64, d: u64) -> (u64, u64) {
    // Restoring binary long division, one quotient bit per step from the top. `rem < d`
    // holds before each shift, so `rem` fits in 65 bits: the carry out of the shift is
    // tracked in `high` and means `rem ≥ 2⁶⁴ > d`.
    let (mut q, mut rem) = (0u64, 0u64);
    for i in (0..64).rev() {
        let high = rem >> 63 != 0;
        rem = (rem << 1) | ((n >> i) & 1);
        q <<= 1;
        if high || rem >= d {
            rem = rem.wrapping_sub(d);
            q |= 1;
        }
    }
    (q, rem)
}

/// `n / d` (see [`div_rem`]).
pub fn div(n: u64, d: u64) -> u64 {
    div_rem(n, d).0
}
