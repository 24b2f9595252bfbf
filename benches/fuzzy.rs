//! Fuzzy inference latency: the paper's systems, one evaluation per iteration.
//!
//! Inputs come from a seeded table of 1024 points spread over the whole input space (including a
//! share where no rule fires) and are cycled through, so the compiler can fold nothing and the
//! branch predictor cannot learn one path. Goals (docs/design.md §7): `fuzzy/paper2/exact_f64`
//! ≤ 25 ns (≤ 0.35× a plain implementation in the same run, `scripts/bench`), and
//! `fuzzy/paper2/batch_f32` ≤ 4 ns per point.

use criterion::{Criterion, criterion_group};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use std::hint::black_box;
use twinworm::fuzzy::{
    Config, Defuzzifier,
    paper::{self, Fixed2},
};

const INPUTS: usize = 1024;

/// `(error, velocity)` pairs, uniform over `[0, 1] × [−1, 1]`.
fn inputs() -> Vec<(f64, f64)> {
    let mut rng = SmallRng::seed_from_u64(0);
    (0..INPUTS)
        .map(|_| (rng.random_range(0.0..=1.0), rng.random_range(-1.0..=1.0)))
        .collect()
}

/// The paper's two-input system with the exact centroid, in `f64` and `f32`: built at run time
/// (`exact_*`), as the compile-time constant [`Fixed2`] (`fixed_*`) and its batch path over
/// 1,024 points per call (`batch_*`); and with the sampled centroid (1001 points, the
/// MATLAB/scikit-fuzzy convention) for comparison.
pub fn paper2(c: &mut Criterion) {
    let xs = inputs();
    let sys = paper::two_input::<f64>();
    let mut i = 0;
    c.bench_function("fuzzy/paper2/exact_f64", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let (e, v) = xs[i];
            black_box(sys.evaluate(black_box(e), black_box(v)))
        })
    });

    let xs32: Vec<(f32, f32)> = xs.iter().map(|&(e, v)| (e as f32, v as f32)).collect();
    let sys32 = paper::two_input::<f32>();
    c.bench_function("fuzzy/paper2/exact_f32", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let (e, v) = xs32[i];
            black_box(sys32.evaluate(black_box(e), black_box(v)))
        })
    });

    c.bench_function("fuzzy/paper2/fixed_f64", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let (e, v) = xs[i];
            black_box(Fixed2.evaluate(black_box(e), black_box(v)))
        })
    });
    c.bench_function("fuzzy/paper2/fixed_f32", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let (e, v) = xs32[i];
            black_box(Fixed2.evaluate(black_box(e), black_box(v)))
        })
    });

    // The batch path, 1,024 points per call (criterion reports the time of the call).
    let (es, vs): (Vec<f64>, Vec<f64>) = xs.iter().copied().unzip();
    let mut out = vec![0.0f64; INPUTS];
    c.bench_function("fuzzy/paper2/batch_f64", |b| {
        b.iter(|| black_box(Fixed2.evaluate_batch(black_box(&es), black_box(&vs), &mut out)))
    });
    let (es32, vs32): (Vec<f32>, Vec<f32>) = xs32.iter().copied().unzip();
    let mut out32 = vec![0.0f32; INPUTS];
    c.bench_function("fuzzy/paper2/batch_f32", |b| {
        b.iter(|| black_box(Fixed2.evaluate_batch(black_box(&es32), black_box(&vs32), &mut out32)))
    });

    let sampled = paper::TwoInput::with_config(Config {
        defuzzifier: Defuzzifier::Sampled { points: 1001 },
        ..Config::default()
    })
    .expect("1001 points is a valid sampled centroid");
    c.bench_function("fuzzy/paper2/sampled1001_f64", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let (e, v) = xs[i];
            black_box(sampled.evaluate(black_box(e), black_box(v)))
        })
    });
}

/// The paper's one-input system with the exact centroid.
pub fn paper1(c: &mut Criterion) {
    let xs: Vec<f64> = inputs().into_iter().map(|(e, _)| e).collect();
    let sys = paper::one_input::<f64>();
    let mut i = 0;
    c.bench_function("fuzzy/paper1/exact_f64", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            black_box(sys.evaluate(black_box(xs[i])))
        })
    });
}

criterion_group!(benches, paper2, paper1);
