//! Latency benchmarks: `cargo bench --bench latency`.
//!
//! One criterion target with a module per crate; IDs are `crate/what`.
use criterion::criterion_main;

mod control;
mod fuzzy;
mod fuzzy_files;
mod plant;
mod telemetry;

criterion_main!(
    fuzzy::benches,
    fuzzy_files::benches,
    plant::benches,
    control::benches,
    telemetry::benches
);
