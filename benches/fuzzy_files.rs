//! Latency of fuzzy systems read from files, one evaluation per iteration, inputs cycled from
//! a seeded table of 1024 points over the input ranges (as in `fuzzy`).
//!
//! * `fuzzy/imported/paper2`: the paper's system written to a `.fis` file and read back,
//!   on the fixed path it qualifies for (`to_mamdani2`), beside `fuzzy/paper2/exact_f64`;
//! * `fuzzy/imported/paper2_general`: the same file on the general engine (`fis`, with the
//!   plan compiled at load: `fis::plan`);
//! * `fuzzy/imported/gauss`: Gaussian and bell terms, product implication, probabilistic
//!   sum (closed forms in `erf`, the adaptive quadrature before them: goal ≤ 1.5 µs);
//! * `fuzzy/imported/sugeno`: a first-order Takagi–Sugeno system.

use criterion::{Criterion, criterion_group};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use std::hint::black_box;
use std::path::Path;
use twinworm_fuzzy_io::{System, fixed, matlab};

const INPUTS: usize = 1024;

fn points(ranges: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let mut rng = SmallRng::seed_from_u64(0);
    (0..INPUTS)
        .map(|_| {
            ranges
                .iter()
                .map(|&(lo, hi)| rng.random_range(lo..=hi))
                .collect()
        })
        .collect()
}

fn general(c: &mut Criterion, id: &str, system: &System) {
    let ranges: Vec<_> = system.model().inputs.iter().map(|v| v.range).collect();
    let xs = points(&ranges);
    // What `System::evaluate` runs: the engine with the plan compiled at load.
    let fis = system.planned();
    let mut scratch = vec![0.0; fis.scratch_len()];
    let mut out = vec![None; fis.fis.outputs.len()];
    let mut i = 0;
    c.bench_function(id, |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let _ = fis.evaluate(black_box(&xs[i]), &mut scratch, &mut out);
            black_box(out[0])
        })
    });
}

/// The four ids above.
pub fn imported(c: &mut Criterion) {
    let text = matlab::write(&fixed::paper_two_input()).expect("the paper's system is a .fis");
    let model = matlab::parse("paper.fis", &text).expect("written .fis reads back");
    let fast = fixed::to_mamdani2::<3, 5, 3>(&model).expect("the paper's system is fixed-size");
    let xs = points(&[(0.0, 1.0), (-1.0, 1.0)]);
    let mut i = 0;
    c.bench_function("fuzzy/imported/paper2", |b| {
        b.iter(|| {
            i = (i + 1) % INPUTS;
            let x = &xs[i];
            black_box(fast.evaluate(black_box(x[0]), black_box(x[1])))
        })
    });
    let paper = System::new(model).expect("the paper's system is valid");
    general(c, "fuzzy/imported/paper2_general", &paper);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzzy_files");
    let gauss = twinworm_fuzzy_io::load(&dir.join("gauss.fll")).expect("gauss.fll");
    general(c, "fuzzy/imported/gauss", &gauss);
    let sugeno = twinworm_fuzzy_io::load(&dir.join("sugeno.fis")).expect("sugeno.fis");
    general(c, "fuzzy/imported/sugeno", &sugeno);
}

criterion_group!(benches, imported);
