use criterion::{Criterion, criterion_group};

fn placeholder(c: &mut Criterion) {
    c.bench_function("placeholder", |b| b.iter(|| std::hint::black_box(1)));
}

criterion_group!(benches, placeholder);
