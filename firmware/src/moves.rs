//! The moves of the controller images: eight targets, a new one every second.
//!
//! The budget image of the link service (`twinworm-linked` in `board-sim/`) runs the same
//! moves as a host's move jobs; its build script reads this file (and nothing else of this
//! crate) to encode those requests, so it must stay free of `use` items.

/// Targets of the moves, counts (within ±5 000 of each other: under the supervisor's
/// 20 000-count error limit).
pub const TARGETS: [i64; 8] = [4_000, 1_000, -3_000, 500, 5_000, 2_000, -1_500, 0];

/// Ticks per move.
pub const MOVE_TICKS: u32 = 1_000;

/// The target of tick `tick`.
pub fn target(tick: u32) -> i64 {
    let i = (tick / MOVE_TICKS) as usize % TARGETS.len();
    TARGETS.get(i).copied().unwrap_or(0)
}
