//! Fuzzy connectives: t-norms (AND, implication), s-norms (OR, aggregation) and hedges.
//!
//! The formulas are the usual ones (`a, b ∈ [0, 1]`):
//!
//! | t-norm | `a ⊗ b` | s-norm | `a ⊕ b` |
//! |---|---|---|---|
//! | minimum | `min(a, b)` | maximum | `max(a, b)` |
//! | product | `a·b` | probabilistic sum | `a + b − a·b` |
//! | bounded difference | `max(0, a + b − 1)` | bounded sum | `min(1, a + b)` |
//! | drastic product | `min(a, b)` if `max(a, b) = 1`, else `0` | drastic sum | `max(a, b)` if `min(a, b) = 0`, else `1` |
//! | Einstein product | `a·b / (2 − (a + b − a·b))` | Einstein sum | `(a + b)/(1 + a·b)` |
//! | Hamacher product | `a·b / (a + b − a·b)` (`0` at `a = b = 0`) | Hamacher sum | `(a + b − 2a·b)/(1 − a·b)` (`1` at `a·b = 1`) |
//! | nilpotent minimum | `min(a, b)` if `a + b > 1`, else `0` | nilpotent maximum | `max(a, b)` if `a + b < 1`, else `1` |
//! | | | normalised sum | `(a + b)/max(1, a + b)` |
//! | | | unbounded sum | `a + b` |

use crate::real::{Real, max, min};

/// A t-norm: the AND of two degrees, and the implication `μ'(y) = w ⊗ μ(y)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TNorm {
    /// `min(a, b)` (implication: clipping).
    #[default]
    Minimum,
    /// `a·b` (implication: scaling).
    Product,
    /// `max(0, a + b − 1)`.
    BoundedDifference,
    /// `min(a, b)` if `max(a, b) = 1`, else `0`.
    DrasticProduct,
    /// `a·b / (2 − (a + b − a·b))`.
    EinsteinProduct,
    /// `a·b / (a + b − a·b)`, `0` when `a + b = 0`.
    HamacherProduct,
    /// `min(a, b)` if `a + b > 1`, else `0`.
    NilpotentMinimum,
}

/// An s-norm: the OR of two degrees, and the aggregation of implied output sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SNorm {
    /// `max(a, b)`.
    #[default]
    Maximum,
    /// `a + b − a·b` (probabilistic OR).
    ProbabilisticSum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `max(a, b)` if `min(a, b) = 0`, else `1`.
    DrasticSum,
    /// `(a + b)/(1 + a·b)`.
    EinsteinSum,
    /// `(a + b − 2a·b)/(1 − a·b)`, `1` when `a·b = 1`.
    HamacherSum,
    /// `max(a, b)` if `a + b < 1`, else `1`.
    NilpotentMaximum,
    /// `(a + b)/max(1, a + b)`.
    NormalizedSum,
    /// `a + b` (MATLAB's `sum`; may exceed 1).
    UnboundedSum,
}

impl TNorm {
    /// `a ⊗ b`.
    #[inline]
    pub fn apply<F: Real>(self, a: F, b: F) -> F {
        let (zero, one, two) = (F::zero(), F::one(), F::of(2.0));
        match self {
            Self::Minimum => min(a, b),
            Self::Product => a * b,
            Self::BoundedDifference => max(zero, a + b - one),
            Self::DrasticProduct => {
                if max(a, b) == one {
                    min(a, b)
                } else {
                    zero
                }
            }
            Self::EinsteinProduct => (a * b) / (two - (a + b - a * b)),
            Self::HamacherProduct => {
                if a + b != zero {
                    (a * b) / (a + b - a * b)
                } else {
                    zero
                }
            }
            Self::NilpotentMinimum => {
                if a + b > one {
                    min(a, b)
                } else {
                    zero
                }
            }
        }
    }
}

impl SNorm {
    /// `a ⊕ b`.
    #[inline]
    pub fn apply<F: Real>(self, a: F, b: F) -> F {
        let (zero, one, two) = (F::zero(), F::one(), F::of(2.0));
        match self {
            Self::Maximum => max(a, b),
            Self::ProbabilisticSum => a + b - a * b,
            Self::BoundedSum => min(one, a + b),
            Self::DrasticSum => {
                if min(a, b) == zero {
                    max(a, b)
                } else {
                    one
                }
            }
            Self::EinsteinSum => (a + b) / (one + a * b),
            Self::HamacherSum => {
                if a * b != one {
                    (a + b - two * a * b) / (one - a * b)
                } else {
                    one
                }
            }
            Self::NilpotentMaximum => {
                if a + b < one {
                    max(a, b)
                } else {
                    one
                }
            }
            Self::NormalizedSum => (a + b) / max(one, a + b),
            Self::UnboundedSum => a + b,
        }
    }
}

/// A linguistic hedge, applied to a degree `x ∈ [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Hedge {
    /// No hedge (an unused slot of [`Hedges`]).
    #[default]
    None,
    /// `1 − x`.
    Not,
    /// `x²`.
    Very,
    /// `√x`.
    Somewhat,
    /// `2x²` for `x ≤ 0.5`, else `1 − 2(1 − x)²`.
    Extremely,
    /// `√(x/2)` for `x ≤ 0.5`, else `1 − √((1 − x)/2)`.
    Seldom,
    /// `1`.
    Any,
}

impl Hedge {
    /// The hedged degree.
    #[inline]
    pub fn apply<F: Real>(self, x: F) -> F {
        let (one, half, two) = (F::one(), F::of(0.5), F::of(2.0));
        match self {
            Self::None => x,
            Self::Not => one - x,
            Self::Very => x * x,
            Self::Somewhat => x.sqrt(),
            Self::Extremely => {
                if x <= half {
                    two * x * x
                } else {
                    one - two * (one - x) * (one - x)
                }
            }
            Self::Seldom => {
                if x <= half {
                    (half * x).sqrt()
                } else {
                    one - (half * (one - x)).sqrt()
                }
            }
            Self::Any => one,
        }
    }
}

/// Up to [`Hedges::CAPACITY`] hedges, applied in order (the first is applied first: for
/// "very not A", `[Not, Very]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Hedges {
    /// The hedges; slots from `len` on are [`Hedge::None`].
    pub list: [Hedge; Hedges::CAPACITY],
    /// How many are used.
    pub len: u8,
}

impl Hedges {
    /// Most hedges one proposition may carry.
    pub const CAPACITY: usize = 6;
    /// No hedge.
    pub const NONE: Self = Self {
        list: [Hedge::None; Self::CAPACITY],
        len: 0,
    };

    /// One hedge.
    pub const fn one(h: Hedge) -> Self {
        let mut list = [Hedge::None; Self::CAPACITY];
        list[0] = h;
        Self { list, len: 1 }
    }

    /// Appends `h` (applied after the others); `false` if full.
    pub fn push(&mut self, h: Hedge) -> bool {
        match self.list.get_mut(usize::from(self.len)) {
            Some(slot) => {
                *slot = h;
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// The hedges in use, in the order they are applied.
    pub fn as_slice(&self) -> &[Hedge] {
        self.list.get(..usize::from(self.len)).unwrap_or(&self.list)
    }

    /// Applies every hedge to `x`.
    #[inline]
    pub fn apply<F: Real>(&self, x: F) -> F {
        self.as_slice().iter().fold(x, |x, h| h.apply(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_by_their_formulas() {
        let (a, b) = (0.25f64, 0.5f64);
        assert_eq!(TNorm::Minimum.apply(a, b), 0.25);
        assert_eq!(TNorm::Product.apply(a, b), 0.125);
        assert_eq!(TNorm::BoundedDifference.apply(a, b), 0.0);
        assert_eq!(TNorm::DrasticProduct.apply(1.0, b), 0.5);
        assert_eq!(TNorm::DrasticProduct.apply(a, b), 0.0);
        assert_eq!(TNorm::EinsteinProduct.apply(a, b), 0.125 / (2.0 - 0.625));
        assert_eq!(TNorm::HamacherProduct.apply(0.0, 0.0), 0.0);
        assert_eq!(TNorm::NilpotentMinimum.apply(0.75, b), 0.5);
        assert_eq!(SNorm::Maximum.apply(a, b), 0.5);
        assert_eq!(SNorm::ProbabilisticSum.apply(a, b), 0.625);
        assert_eq!(SNorm::BoundedSum.apply(0.75, b), 1.0);
        assert_eq!(SNorm::EinsteinSum.apply(a, b), 0.75 / 1.125);
        assert_eq!(SNorm::HamacherSum.apply(1.0, 1.0), 1.0);
        assert_eq!(SNorm::NormalizedSum.apply(0.75, 0.75), 1.0);
        assert_eq!(SNorm::UnboundedSum.apply(0.75, 0.75), 1.5);
    }

    #[test]
    fn hedges_apply_in_order() {
        let mut very_not = Hedges::one(Hedge::Not);
        assert!(very_not.push(Hedge::Very));
        assert_eq!(very_not.apply(0.25f64), 0.5625);
        assert_eq!(Hedge::Extremely.apply(0.25f64), 0.125);
        assert_eq!(Hedge::Seldom.apply(0.5f64), 0.5);
        assert_eq!(Hedge::Any.apply(0.0f64), 1.0);
        let mut full = Hedges::NONE;
        for _ in 0..Hedges::CAPACITY {
            assert!(full.push(Hedge::Very));
        }
        assert!(!full.push(Hedge::Very));
    }
}
