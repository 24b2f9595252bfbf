//! Latency benchmarks: `cargo bench --bench latency`.
use criterion::criterion_main;

mod fuzzy;

criterion_main!(fuzzy::benches);
