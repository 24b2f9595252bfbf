//! The paper's two-input system in `f32`, as a Cortex-M4F board runs it (single-precision
//! FPU), beside the host's `f64`.
//!
//! Nothing here needs `std`: the crate is `#![no_std]` and allocation-free, and the code of
//! `board_delta_kp` builds unchanged for a `thumbv7em-none-eabihf` target (this example's
//! `main` only adds the printing). `Fixed2` is the rule base as a compile-time constant, so
//! nothing is built at run time and its constants are folded into the code.
//!
//! The example sweeps a grid of the normalised error `e ∈ [0, 1]` and approach velocity
//! `v ∈ [−1, 1]` and checks that `f32` agrees with `f64` to a few `f32` rounding steps, and
//! that both fire (or not) at the same points.
//!
//! Run: `cargo run -p twinworm-fuzzy --example f32_board`

use twinworm_fuzzy::paper::Fixed2;

/// What a board calls every tick: `δKp` for the normalised error and velocity, 0 when no rule
/// fires ("no adjustment"). `no_std`, no allocation, no panic.
fn board_delta_kp(error: f32, velocity: f32) -> f32 {
    Fixed2.evaluate(error, velocity).unwrap_or(0.0)
}

fn main() {
    let steps = 100;
    let (mut worst, mut worst_at, mut points) = (0.0f64, (0.0, 0.0), 0);
    for i in 0..=steps {
        for j in 0..=2 * steps {
            let e = f64::from(i) / f64::from(steps);
            let v = f64::from(j) / f64::from(steps) - 1.0;
            let host = Fixed2.evaluate(e, v);
            let board = Fixed2.evaluate(e as f32, v as f32);
            // The same rules fire in both precisions.
            assert_eq!(host.is_some(), board.is_some(), "at ({e}, {v})");
            if let (Some(h), Some(b)) = (host, board) {
                let gap = (h - f64::from(b)).abs();
                if gap > worst {
                    (worst, worst_at) = (gap, (e, v));
                }
            }
            points += 1;
        }
    }
    println!("{points} grid points, e in [0, 1], v in [-1, 1]");
    println!(
        "largest |f64 − f32| = {worst:.2e} at e = {:.2}, v = {:.2} (f32 epsilon {:.2e})",
        worst_at.0,
        worst_at.1,
        f32::EPSILON
    );
    let (e, v) = (0.3f32, 0.6f32);
    println!("board: δKp({e}, {v}) = {} (f32)", board_delta_kp(e, v));
    println!(
        "board: δKp(0, 0) = {} (no rule fires: no adjustment)",
        board_delta_kp(0.0, 0.0)
    );
    // What the example shows: single precision is within a few roundings of double.
    assert!(worst < 1e-6, "f32 is {worst} off f64");
    assert_eq!(board_delta_kp(0.0, 0.0), 0.0);
}
