//! The least command magnitude over the last 8 and the last 16 ticks, in a few operations per
//! tick: the fast windows' `u_min` (docs/design.md §14).
//!
//! The values are kept in blocks of [`BLOCK`] (van Herk and Gil–Werman's sliding minimum).
//! When a block is complete, each of its entries is replaced by the least of it and the
//! entries after it (its suffix minima, seven compares once per block). The last `8` values
//! are then the `p` values of the open block and the last `8 − p` of the one before, so their
//! least is `min(least of the open block, suffix of the last block at p)`; the last 16 add the
//! whole last block (its suffix at 0) and the block before it at `p`.
//!
//! The result is the least of the same values the plain fold over the last `w` values gives,
//! so the same bits: NaN is pushed as `+∞`, which is how the fold's compare-and-select treats
//! it, and magnitudes have no `−0`.

use crate::Real;

/// Values per block, and the shorter window.
pub(super) const BLOCK: usize = 8;
/// Blocks kept: the open one and the two before it.
const BLOCKS: usize = 3;

/// The last `2·BLOCK` values pushed, by blocks (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Least<F> {
    /// The open block's values (`len` of them, oldest first) and the two closed blocks before
    /// it as suffix minima; `open` is the index of the open block.
    blocks: [[F; BLOCK]; BLOCKS],
    /// The least value of the open block (`+∞` while it is empty).
    open_least: F,
    open: u8,
    len: u8,
}

impl<F: Real> Least<F> {
    /// No value pushed yet: the windows hold zeros (as a ring of zeros would).
    pub(super) fn new() -> Self {
        Self {
            blocks: [[F::zero(); BLOCK]; BLOCKS],
            open_least: F::infinity(),
            open: 0,
            len: 0,
        }
    }

    /// Adds the newest value.
    pub(super) fn push(&mut self, x: F) {
        let x = if x.is_nan() { F::infinity() } else { x };
        let open = usize::from(self.open) % BLOCKS;
        let len = usize::from(self.len) % BLOCK;
        let Some(block) = self.blocks.get_mut(open) else {
            return;
        };
        if let Some(slot) = block.get_mut(len) {
            *slot = x;
        }
        self.open_least = self.open_least.at_most(x);
        if len + 1 < BLOCK {
            self.len = (len + 1) as u8;
            return;
        }
        // Complete: each entry becomes the least of it and those after it.
        let mut after = F::infinity();
        for slot in block.iter_mut().rev() {
            after = slot.at_most(after);
            *slot = after;
        }
        self.open = ((open + 1) % BLOCKS) as u8;
        self.len = 0;
        self.open_least = F::infinity();
    }

    /// The suffix minimum at `p` of the closed block `back` blocks before the open one.
    fn closed(&self, back: usize, p: usize) -> F {
        let i = (usize::from(self.open) + BLOCKS - back) % BLOCKS;
        self.blocks
            .get(i)
            .and_then(|b| b.get(p))
            .copied()
            .unwrap_or(F::zero())
    }

    /// The least of the last `BLOCK` values.
    pub(super) fn last_block(&self) -> F {
        let p = usize::from(self.len);
        self.open_least.at_most(self.closed(1, p))
    }

    /// The least of the last `2·BLOCK` values, given [`last_block`](Self::last_block)'s.
    pub(super) fn last_two_blocks(&self, last_block: F) -> F {
        last_block
            .at_most(self.closed(1, 0))
            .at_most(self.closed(2, usize::from(self.len)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The plain fold over the last `w` of `pushed` (zeros before the first), newest first.
    fn fold(pushed: &[f32], w: usize) -> f32 {
        (0..w).fold(f32::INFINITY, |least, back| {
            let x = pushed
                .len()
                .checked_sub(1 + back)
                .and_then(|i| pushed.get(i))
                .copied()
                .unwrap_or(0.0);
            least.at_most(x)
        })
    }

    proptest! {
        #[test]
        fn the_blocks_give_the_folds_bits(
            values in prop::collection::vec(prop_oneof![
                4 => 0.0f32..200.0,
                1 => Just(f32::NAN),
                1 => Just(f32::INFINITY),
                1 => Just(0.0f32),
            ], 0..80)
        ) {
            let mut least = Least::new();
            for (n, &x) in values.iter().enumerate() {
                least.push(x);
                let pushed = &values[..=n];
                let eight = least.last_block();
                prop_assert_eq!(eight.to_bits(), fold(pushed, 8).to_bits(), "8 after {}", n + 1);
                let sixteen = least.last_two_blocks(eight);
                prop_assert_eq!(sixteen.to_bits(), fold(pushed, 16).to_bits(), "16 after {}", n + 1);
            }
        }
    }
}
