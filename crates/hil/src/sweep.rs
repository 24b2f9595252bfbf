//! The rule-base sweep: one fixed list of two-input points, evaluated alike on the host and
//! on a Cortex-M4F by any two-input rule base in `f32`.
//!
//! The firmware's `twinworm-codegen` image times the paper's compile-time rule base
//! (`paper::Fixed2`) and the modules `twinworm fuzzy codegen --float f32` generates over these
//! points; `tests/firmware.rs` evaluates the same points on the host and compares the
//! [`SweepReport`] lines. The points are fractions of each input's range ([`unit_points`]),
//! mapped onto a rule base's ranges by [`point`]:
//!
//! - a grid of 19 × 19: `0, 1/16, …, 1` on each axis (edges, corners and the paper's term
//!   peaks included) and `−0.05`, `1.05` just outside, where the inputs clamp;
//! - [`SEEDED_POINTS`] points drawn uniformly from `[−0.05, 1.05)²` by a fixed xorshift.

use crate::{Fnv1a, Probe};

/// Values on each axis of the grid: `−0.05`, the 17 of `k/16`, `1.05`.
const AXIS: u32 = 19;

/// Points of the grid.
pub const GRID_POINTS: u32 = AXIS * AXIS;

/// Points drawn from the seeded generator after the grid.
pub const SEEDED_POINTS: u32 = 640;

/// Every point of the sweep.
pub const POINTS: u32 = GRID_POINTS + SEEDED_POINTS;

/// The `k`-th value of a grid axis.
fn axis(k: u32) -> f32 {
    match k {
        0 => -0.05,
        k if k == AXIS - 1 => 1.05,
        k => (k - 1) as f32 / 16.0,
    }
}

/// The sweep's points as fractions of each input's range: the grid row by row, then the
/// seeded points.
pub fn unit_points() -> impl Iterator<Item = [f32; 2]> {
    let grid = (0..GRID_POINTS).map(|k| [axis(k / AXIS), axis(k % AXIS)]);
    let mut state = 0x2545_F491u32;
    let mut draw = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        // The top 24 bits, exact in `f32`: a multiple of 2⁻²⁴ in [0, 1).
        -0.05 + 1.1 * ((state >> 8) as f32 / 16_777_216.0)
    };
    let seeded = (0..SEEDED_POINTS).map(move |_| {
        let u = draw();
        [u, draw()]
    });
    grid.chain(seeded)
}

/// The fraction `unit` of each range `(lo, hi)`: `lo + u·(hi − lo)`, in `f32`.
pub fn point(unit: [f32; 2], ranges: &[(f32, f32); 2]) -> [f32; 2] {
    let at = |u: f32, (lo, hi): (f32, f32)| lo + u * (hi - lo);
    [at(unit[0], ranges[0]), at(unit[1], ranges[1])]
}

/// What a rule base gave over the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepReport {
    /// The rule base's name.
    pub name: &'static str,
    /// Points evaluated ([`POINTS`]).
    pub points: u32,
    /// Points with a result (`Some`: some rule fired).
    pub fired: u32,
    /// FNV-1a 64 over every point's result in order: a byte 0 for `None`, else a byte 1 and
    /// the `f32` bits (little-endian).
    pub hash: u64,
}

impl core::fmt::Display for SweepReport {
    /// `sweep paper_f32 points=1001 fired=990 hash=0x0123456789abcdef`.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "sweep {} points={} fired={} hash={:#018x}",
            self.name, self.points, self.fired, self.hash
        )
    }
}

/// Evaluates `evaluate` at every point of the sweep on `ranges`, with `probe` around each
/// evaluation alone (the point's mapping and the hashing stay outside).
///
/// The point goes into the evaluation, and its result comes out, through
/// [`core::hint::black_box`] inside the hooks, so the compiler can move no part of the
/// evaluation across them.
pub fn sweep<P: Probe + ?Sized>(
    name: &'static str,
    ranges: &[(f32, f32); 2],
    probe: &mut P,
    mut evaluate: impl FnMut(&[f32; 2]) -> Option<f32>,
) -> SweepReport {
    let mut report = SweepReport {
        name,
        points: 0,
        fired: 0,
        hash: 0,
    };
    let mut hash = Fnv1a::new();
    for unit in unit_points() {
        let x = point(unit, ranges);
        probe.enter();
        let y = core::hint::black_box(evaluate(&core::hint::black_box(x)));
        probe.leave();
        report.points += 1;
        match y {
            None => hash.write(&[0]),
            Some(y) => {
                report.fired += 1;
                hash.write(&[1]);
                hash.write(&y.to_bits().to_le_bytes());
            }
        }
    }
    report.hash = hash.finish();
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoProbe;

    #[test]
    fn the_sweep_covers_the_ranges_their_edges_and_just_outside() {
        let points: Vec<_> = unit_points().collect();
        assert_eq!(points.len(), POINTS as usize);
        for edge in [-0.05, 0.0, 1.0, 1.05] {
            assert!(
                points.iter().any(|p| p[0] == edge && p[1] == edge),
                "{edge}"
            );
        }
        let seeded = &points[GRID_POINTS as usize..];
        assert!(seeded.iter().flatten().all(|&u| (-0.05..1.05).contains(&u)));
        // Spread over the square: every quarter of it holds seeded points.
        for (a, b) in [(0.0, 0.5), (0.5, 1.0)] {
            for (c, d) in [(0.0, 0.5), (0.5, 1.0)] {
                let n = seeded
                    .iter()
                    .filter(|p| (a..b).contains(&p[0]) && (c..d).contains(&p[1]))
                    .count();
                assert!(n > 100, "{n} points in [{a}, {b}) × [{c}, {d})");
            }
        }
        assert_eq!(point([0.25, 1.0], &[(0.0, 1.0), (-1.0, 1.0)]), [0.25, 1.0]);
    }

    #[test]
    fn the_report_hashes_every_result_in_order() {
        let ranges = [(0.0, 1.0), (-1.0, 1.0)];
        let all = sweep("sum", &ranges, &mut NoProbe, |x| Some(x[0] + x[1]));
        assert_eq!((all.points, all.fired), (POINTS, POINTS));
        let some = sweep("half", &ranges, &mut NoProbe, |x| {
            (x[0] > 0.5).then_some(x[0] + x[1])
        });
        assert!(some.fired < POINTS && some.fired > 0);
        assert_ne!(some.hash, all.hash);
        assert!(
            all.to_string()
                .starts_with("sweep sum points=1001 fired=1001 hash=0x")
        );
    }
}
