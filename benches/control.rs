//! Controller ticks and the closed loop.
//!
//! Inputs vary per iteration (a seeded table of encoder readings around the target), so the
//! compiler can fold nothing; each tick sees a new reading, as on the table.

use criterion::{BatchSize, Criterion, Throughput, criterion_group};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use std::hint::black_box;
use twinworm::control::{
    Controller, fuzzy2, pd, pdf,
    sim::{self, Move, Options, Sim},
    supervisor::Supervisor,
    telemetry::Discard,
};
use twinworm::lab::experiment::PlantModel;
use twinworm::plant::{Params, Plant};

/// Encoder readings within ±40 counts of the target 0, moving by a few counts per tick.
fn readings() -> Vec<i64> {
    let mut rng = SmallRng::seed_from_u64(0);
    let mut c = 0i64;
    (0..1024)
        .map(|_| {
            c = (c + rng.random_range(-3..=3)).clamp(-40, 40);
            c
        })
        .collect()
}

fn tick<C: Controller<f64>>(c: &mut Criterion, id: &str, mut controller: C) {
    let readings = readings();
    controller.set_target(0);
    let mut i = 0;
    c.bench_function(id, |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(controller.update(black_box(readings[i])))
        })
    });
}

fn ticks(c: &mut Criterion) {
    tick(c, "control/tick_pd", pd::Config::default().build().unwrap());
    tick(
        c,
        "control/tick_fuzzy2",
        fuzzy2::Config::default().build().unwrap(),
    );
    tick(
        c,
        "control/tick_pdf",
        pdf::Config::default().build().unwrap(),
    );
}

fn closed_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("loop");
    group.throughput(Throughput::Elements(1500));
    // `loop/fuzzy2_move_1500_ticks` under the default supervisor (no monitor), and the same
    // moves under the laboratory's (`experiment::supervisor`: the fault monitor on the
    // nominal bounds and friction profile): the difference is the monitor's cost per tick.
    let params = Params::default();
    let monitored =
        twinworm::lab::experiment::supervisor(&params, None, PlantModel::Rigid).unwrap();
    for (id, supervisor) in [
        ("fuzzy2_move_1500_ticks", Supervisor::default()),
        ("fuzzy2_move_1500_ticks_monitored", monitored),
    ] {
        move_loop(&mut group, id, supervisor);
    }
    group.finish();
}

/// One 1500-tick fuzzy-2 move per iteration, on a fresh seeded plant, under `supervisor`.
fn move_loop(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: &str,
    supervisor: Supervisor<f64>,
) {
    let mut seed = 0u64;
    group.bench_function(id, |b| {
        b.iter_batched(
            || {
                seed += 1;
                let one = Move {
                    target: (seed as i64 * 7919) % 200_000,
                    step: sim::PAPER_STEP,
                    ticks: sim::PAPER_WINDOW_TICKS,
                    seed,
                };
                (
                    one,
                    Sim::new(one.fresh_plant(&Params::default()).unwrap()),
                    fuzzy2::Config::<f64>::default().build().unwrap(),
                )
            },
            |(one, mut sim, mut controller): (Move, Sim<Plant>, _)| {
                black_box(one.drive(
                    &mut sim,
                    &mut controller,
                    &mut Discard,
                    Options {
                        supervisor,
                        fault: None,
                    },
                ))
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, ticks, closed_loop);
