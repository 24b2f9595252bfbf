//! MCAP logging overhead per control tick.
//!
//! The samples are those of a real fuzzy-2 move on the simulator, replayed in a loop into an
//! `McapSink` whose file is a byte counter: what is timed is the JSON encoding, the chunking
//! and the zstd compression of one tick, not the disk.

use criterion::{Criterion, Throughput, criterion_group};
use std::hint::black_box;
use std::io::{Seek, SeekFrom, Write};
use twinworm::control::{
    fuzzy2,
    run::Runner,
    sim::{Move, Sim},
    telemetry::{Sample, Sink},
};
use twinworm::lab::log::RunConfig;
use twinworm::mcap::{Compression, McapSink, Options};
use twinworm::plant::{Params, Plant};

/// A seekable file that keeps nothing.
#[derive(Default)]
struct Counter {
    position: u64,
    len: u64,
}

impl Write for Counter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.position += buf.len() as u64;
        self.len = self.len.max(self.position);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Counter {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.position = match to {
            SeekFrom::Start(n) => n,
            SeekFrom::End(d) => self.len.saturating_add_signed(d),
            SeekFrom::Current(d) => self.position.saturating_add_signed(d),
        };
        Ok(self.position)
    }
}

/// The 1500 samples of one move from 5° (2 778 counts) before the target.
fn move_samples() -> Vec<Sample<f64>> {
    let mut plant = Plant::new(Params::default(), 0).unwrap();
    let target = 50_000;
    let start = (target - 2778) as f64 * plant.rad_per_count();
    Move::place_at(&mut plant, start);
    let mut sim = Sim::new(plant);
    let mut controller = fuzzy2::Config::default().build().unwrap();
    let mut samples = Vec::new();
    Runner::default()
        .run_move(&mut sim, &mut controller, target, 1500, &mut samples)
        .unwrap();
    samples
}

fn mcap_tick(c: &mut Criterion) {
    let samples = move_samples();
    let mut group = c.benchmark_group("telemetry");
    group.throughput(Throughput::Elements(1));
    for (id, compression) in [
        ("mcap_tick", Compression::Zstd),
        ("mcap_tick_uncompressed", Compression::None),
    ] {
        let options = Options {
            compression,
            ..Options::default()
        };
        let mut sink =
            McapSink::with_options(Counter::default(), &RunConfig::new("bench"), &options).unwrap();
        let mut i = 0;
        group.bench_function(id, |b| {
            b.iter(|| {
                i = (i + 1) % samples.len();
                sink.record(black_box(&samples[i])).unwrap();
            })
        });
        black_box(sink.finish().unwrap().len);
    }
    group.finish();
}

criterion_group!(benches, mcap_tick);
