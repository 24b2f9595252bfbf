//! Plant latency: one control period (`Plant::step`, 1 ms of simulated time) per iteration.
//!
//! The command is a closed PD loop (ωn = 100 rad/s, critically damped, on the encoder counts)
//! whose target alternates between 0 and 1° every 150 periods, with a per-move friction draw,
//! so every 150 ms holds a full move: breakaway, saturated acceleration, sliding, braking, the
//! stop and a stuck tail (about a third of the periods end stuck with the default Karnopp
//! plant). The PD costs a few ns of the time.
//! Goal (docs/design.md §7): the rigid closed loop at ≥ 10 M ticks/s, i.e. controller tick and
//! plant period together ≤ 100 ns.

use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use twinworm::plant::{Friction, LuGre, Params, Plant};

/// Periods per target: one 1° move and its stuck tail.
const HOLD: u32 = 150;

/// A PD-driven plant; each call advances it one period.
struct Loop<F: Friction> {
    plant: Plant<F>,
    tick: u32,
    target: f64,
    counts: i64,
    last: i64,
}

impl<F: Friction> Loop<F> {
    fn new(plant: Plant<F>) -> Self {
        let counts = plant.counts();
        Self {
            plant,
            tick: 0,
            target: 0.0,
            counts,
            last: counts,
        }
    }

    #[inline]
    fn period(&mut self) -> i64 {
        if self.tick.is_multiple_of(HOLD) {
            self.target = if (self.tick / HOLD).is_multiple_of(2) {
                1f64.to_radians()
            } else {
                0.0
            };
            self.plant.begin_move();
        }
        self.tick = self.tick.wrapping_add(1);
        let q = self.plant.rad_per_count();
        let omega = (self.counts - self.last) as f64 * q * 1e3;
        let u = 16_200.0 * (self.target - self.counts as f64 * q) - 324.0 * omega;
        let m = self.plant.step(black_box(u));
        self.last = self.counts;
        self.counts = m.counts;
        m.counts
    }
}

/// One period of the default (Karnopp) plant and of the LuGre plant.
pub fn period(c: &mut Criterion) {
    let mut karnopp =
        Loop::new(Plant::new(Params::default(), 1).expect("default parameters are valid"));
    c.bench_function("plant/period_karnopp", |b| {
        b.iter(|| black_box(karnopp.period()))
    });

    let mut lugre = Loop::new(
        Plant::<LuGre>::with_model(Params::default(), 1).expect("default parameters are valid"),
    );
    c.bench_function("plant/period_lugre", |b| {
        b.iter(|| black_box(lugre.period()))
    });
}

criterion_group!(benches, period);
