//! Plant latency: one control period (`Plant::step`, 1 ms of simulated time) per iteration.
//!
//! The command is a closed PD loop (ωn = 100 rad/s, critically damped, on the encoder counts)
//! whose target alternates between 0 and 1° every 150 periods, with a per-move friction draw,
//! so every 150 ms holds a full move: breakaway, saturated acceleration, sliding, braking, the
//! stop and a stuck tail (about a third of the periods end stuck with the default Karnopp
//! plant). The PD costs a few ns of the time.
//! Goal (docs/design.md §7): the rigid closed loop at ≥ 10 M ticks/s, i.e. controller tick and
//! plant period together ≤ 100 ns. `plant/period_compliant` runs the same loop on the
//! three-body compliant drive (defaults); its goal is ≤ 5× `plant/period_karnopp`.

use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use twinworm::plant::{LuGre, Params, Plant, Simulator, compliant};

/// Periods per target: one 1° move and its stuck tail.
const HOLD: u32 = 150;

/// A PD-driven plant (rigid or compliant, through [`Simulator`]); each call advances it one
/// period.
struct Loop<S: Simulator> {
    plant: S,
    tick: u32,
    target: f64,
    counts: i64,
    last: i64,
}

impl<S: Simulator> Loop<S> {
    fn new(plant: S) -> Self {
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
        self.plant.step(black_box(u));
        self.last = self.counts;
        self.counts = self.plant.counts();
        self.counts
    }
}

/// One period of the default (Karnopp) plant, of the LuGre plant and of the compliant drive.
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

    let mut soft = Loop::new(
        compliant::Plant::new(compliant::Params::default(), 1)
            .expect("default parameters are valid"),
    );
    c.bench_function("plant/period_compliant", |b| {
        b.iter(|| black_box(soft.period()))
    });
}

criterion_group!(benches, period);
