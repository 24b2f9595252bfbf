use super::read::{ReadError, Recording};
use super::*;
use std::io::{BufWriter, Cursor};
use twinworm_control::{
    pd,
    run::{MoveResult, Runner},
    sim::Sim,
    telemetry::{Sample, Sink},
};
use twinworm_plant::{Params, Plant};

const TICKS: u32 = 300;

/// Runs `moves` PD moves on the simulator into `sink`, and the same moves into a `Vec`.
fn run_moves<W: Write + Seek>(
    sink: &mut McapSink<W>,
    moves: usize,
) -> (Vec<Sample<f64>>, Vec<MoveResult<f64>>) {
    let params = Params::default();
    let mut all = Vec::new();
    let mut results = Vec::new();
    for m in 0..moves {
        let target = 1000 + 500 * m as i64;
        let label = MoveLabel {
            seed: Some(m as u64),
            ..MoveLabel::new("pd")
        };
        let mut plant = Plant::new(params, m as u64).unwrap();
        plant.reset_to((target - 200) as f64 * plant.rad_per_count());
        let mut sim = Sim::new(plant.clone());
        let mut twin = Sim::new(plant);
        let mut c = pd::Config::default().build().unwrap();
        let mut c2 = c;
        sink.begin_move(&label);
        let r = Runner::default()
            .run_move(&mut sim, &mut c, target, TICKS, sink)
            .unwrap();
        sink.end_move(&r).unwrap();
        let mut samples = Vec::new();
        let r2 = Runner::default()
            .run_move(&mut twin, &mut c2, target, TICKS, &mut samples)
            .unwrap();
        assert_eq!(r, r2);
        all.extend(samples);
        results.push(r);
    }
    (all, results)
}

/// A run's record: the default plant's clock and encoder, a small configuration message.
struct TestRun {
    period: f64,
    rad_per_count: f64,
}

impl RunRecord for TestRun {
    fn period(&self) -> f64 {
        self.period
    }
    fn rad_per_count(&self) -> f64 {
        self.rad_per_count
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "kind": "test", "seed": 3, "plant": { "inertia": Params::default().inertia } })
    }
}

fn config() -> TestRun {
    let params = Params::default();
    TestRun {
        period: params.period,
        rad_per_count: params.encoder.rad_per_count(),
    }
}

fn write_log(moves: usize, options: &Options) -> (Vec<u8>, Vec<Sample<f64>>, Vec<MoveResult<f64>>) {
    let mut sink = McapSink::with_options(Cursor::new(Vec::new()), &config(), options).unwrap();
    let (samples, results) = run_moves(&mut sink, moves);
    (sink.finish().unwrap().into_inner(), samples, results)
}

/// The default options with JSON samples, as logs were written before protobuf.
fn json_samples() -> Options {
    Options {
        samples: SampleEncoding::Json,
        ..Options::default()
    }
}

#[test]
fn every_sample_reads_back_in_order_with_its_values() {
    for (options, encodings) in [
        (Options::default(), ("protobuf", "protobuf")),
        (json_samples(), ("jsonschema", "json")),
    ] {
        every_sample_reads_back(&options, encodings);
    }
}

#[test]
fn protobuf_and_json_logs_read_back_the_same_samples() {
    let (proto, _, _) = write_log(3, &Options::default());
    let (json, _, _) = write_log(3, &json_samples());
    let proto = Recording::from_bytes(&proto).unwrap();
    let json = Recording::from_bytes(&json).unwrap();
    assert_eq!(proto.samples.len(), 3 * TICKS as usize);
    // Bit for bit, the fields the protobuf leaves out (time, position, target) included.
    assert_eq!(proto.samples, json.samples);
    assert_eq!(proto.moves, json.moves);
    assert!(proto.samples.iter().any(|s| s.kp_ratio.is_some()));
}

fn every_sample_reads_back(options: &Options, (schema_encoding, message_encoding): (&str, &str)) {
    let (bytes, samples, results) = write_log(3, options);
    let log = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(log.truncated, None);
    log.require_run_channels().unwrap();
    assert_eq!(log.samples.len(), samples.len());
    let q = config().rad_per_count;
    for (k, (got, want)) in log.samples.iter().zip(&samples).enumerate() {
        let m = (k / TICKS as usize) as u32;
        assert_eq!((got.move_index, got.tick), (m, want.tick));
        assert_eq!((got.counts, got.target), (want.counts, want.target));
        assert_eq!(got.torque, want.output.torque);
        assert_eq!(got.kp, want.output.kp);
        assert_eq!(got.velocity, want.output.velocity);
        assert_eq!(got.position, want.counts as f64 * q);
        // Log time: moves end to end, 1 ms per tick.
        let t = f64::from(m * TICKS + want.tick) * 1e-3;
        assert!((got.time - t).abs() < 1e-12, "{} vs {t}", got.time);
    }
    assert_eq!(log.moves.len(), 3);
    for (m, r) in log.moves.iter().zip(&results) {
        assert_eq!(
            (m.final_error, m.target, m.ticks),
            (r.final_error, r.target, r.ticks)
        );
        assert_eq!(m.controller, "pd");
    }
    let config = log.config.unwrap();
    assert_eq!(config["seed"], 3);
    assert_eq!(config["plant"]["inertia"], 1.62);
    // Channel summary: counts and span.
    let s = log.scan.require(SAMPLE_TOPIC).unwrap();
    assert_eq!(s.messages, 3 * u64::from(TICKS));
    assert_eq!(s.schema_encoding, schema_encoding);
    assert_eq!(s.message_encoding, message_encoding);
    assert_eq!(s.span_ns, Some((0, (3 * u64::from(TICKS) - 1) * 1_000_000)));
}

#[test]
fn positive_torque_means_worm_a() {
    let (bytes, samples, _) = write_log(1, &Options::default());
    let log = Recording::from_bytes(&bytes).unwrap();
    // The PD pushes forwards first: worm A from the first nonzero command on.
    let first = samples.iter().position(|s| s.output.torque != 0.0).unwrap();
    assert!(samples[first].output.torque > 0.0);
    assert_eq!(log.samples[first].worm, Some(Worm::A));
    assert!(log.samples[..first].iter().all(|s| s.worm.is_none()));
}

#[test]
fn a_truncated_file_yields_its_complete_chunks_in_order() {
    // Small chunks: several per move.
    let options = Options {
        chunk_size: 16 * 1024,
        ..Options::default()
    };
    let (bytes, samples, _) = write_log(3, &options);
    let full = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(full.samples.len(), samples.len());
    let mut previous = 0;
    let mut distinct = 0;
    for cut in (8..bytes.len()).step_by(997).chain([bytes.len() - 1]) {
        let log = Recording::from_bytes(&bytes[..cut]).unwrap();
        assert!(log.truncated.is_some(), "cut at {cut}");
        let n = log.samples.len();
        // A prefix of the full log, never shorter than at a smaller cut.
        assert_eq!(log.samples[..], full.samples[..n]);
        assert!(n >= previous, "cut at {cut}");
        if n > previous {
            distinct += 1;
        }
        previous = n;
    }
    assert!(
        distinct > 5,
        "chunks did not come back one by one ({distinct})"
    );
    // Cut just before the footer: every sample is there.
    let log = Recording::from_bytes(&bytes[..bytes.len() - 1]).unwrap();
    assert_eq!(log.samples.len(), samples.len());
}

/// A writer whose process is "killed": nothing after the last flush reaches the file.
#[test]
fn a_run_cut_short_keeps_every_finished_move() {
    let file = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    #[derive(Clone)]
    struct Shared(std::sync::Arc<std::sync::Mutex<Vec<u8>>>, u64);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            let mut v = self.0.lock().unwrap();
            let pos = self.1 as usize;
            if v.len() < pos + b.len() {
                v.resize(pos + b.len(), 0);
            }
            v[pos..pos + b.len()].copy_from_slice(b);
            self.1 += b.len() as u64;
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl Seek for Shared {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            let len = self.0.lock().unwrap().len() as i64;
            self.1 = match p {
                std::io::SeekFrom::Start(n) => n,
                std::io::SeekFrom::End(d) => (len + d) as u64,
                std::io::SeekFrom::Current(d) => (self.1 as i64 + d) as u64,
            };
            Ok(self.1)
        }
    }
    let w = BufWriter::new(Shared(file.clone(), 0));
    let mut sink = McapSink::new(w, &config()).unwrap();
    let (samples, _) = run_moves(&mut sink, 2);
    // Half a third move, then the process dies: no finish, no drop.
    sink.begin_move(&MoveLabel::new("pd"));
    for s in &samples[..100] {
        sink.record(s).unwrap();
    }
    std::mem::forget(sink);
    let bytes = file.lock().unwrap().clone();
    let log = Recording::from_bytes(&bytes).unwrap();
    assert!(log.truncated.is_some());
    assert_eq!(log.moves.len(), 2);
    assert!(log.samples.len() >= 2 * TICKS as usize);
    assert!(log.config.is_some());
}

#[test]
fn a_write_failure_reaches_the_caller() {
    /// A seekable file on a disk that is full after `room` bytes.
    struct Full {
        file: Cursor<Vec<u8>>,
        room: u64,
    }
    impl Write for Full {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.file.position() + b.len() as u64 > self.room {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::StorageFull,
                    "disk full",
                ));
            }
            self.file.write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl Seek for Full {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.file.seek(p)
        }
    }
    let options = Options {
        chunk_size: 4096,
        ..Options::default()
    };
    let full = Full {
        file: Cursor::new(Vec::new()),
        room: 6000,
    };
    let mut sink = McapSink::with_options(full, &config(), &options).unwrap();
    let mut sim = Sim::new(Plant::new(Params::default(), 1).unwrap());
    let mut c = pd::Config::default().build().unwrap();
    sink.begin_move(&MoveLabel::new("pd"));
    let failure = Runner::default()
        .run_move(&mut sim, &mut c, 500, 1000, &mut sink)
        .unwrap_err();
    assert_eq!(failure.result.ticks, 1000, "the move went on");
    assert!(
        failure.error.to_string().contains("disk full"),
        "{}",
        failure.error
    );
    // The failure sticks: later writes fail too, naming the first error, and never panic.
    let later = sink.end_move(&failure.result).unwrap_err().to_string();
    assert!(later.contains("disk full"), "{later}");
    assert!(
        sink.error()
            .is_some_and(|e| e.to_string().contains("disk full"))
    );
    let last = sink
        .finish()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(last.contains("disk full"), "{last}");
}

#[test]
fn a_file_that_is_not_mcap_is_named_so() {
    for bytes in [&b""[..], b"hello, world", b"\x89MCA"] {
        match Recording::from_bytes(bytes) {
            Err(ReadError::NotMcap(why)) => assert!(!why.is_empty()),
            other => panic!("{other:?}"),
        }
    }
    let text = Recording::from_bytes(b"{}").unwrap_err().to_string();
    assert!(text.starts_with("not an MCAP file"), "{text}");
}

#[test]
fn a_log_without_the_run_channels_names_the_missing_one() {
    let mut log = Log::new(Cursor::new(Vec::new())).unwrap();
    let ch = log
        .channel(CONFIG_TOPIC, "twinworm.Config", &schema::config_schema())
        .unwrap();
    log.write(ch, 0, &config().to_json()).unwrap();
    let bytes = log.finish().unwrap().into_inner();
    let rec = Recording::from_bytes(&bytes).unwrap();
    let err = rec.require_run_channels().unwrap_err();
    let text = err.to_string();
    assert!(text.contains("/twinworm/sample"), "{text}");
    assert!(
        text.contains("channels present: /twinworm/config"),
        "{text}"
    );
}

#[test]
fn a_message_that_does_not_match_its_schema_is_an_error() {
    let mut log = Log::new(Cursor::new(Vec::new())).unwrap();
    let ch = log
        .channel(SAMPLE_TOPIC, "twinworm.Sample", &schema::sample_schema())
        .unwrap();
    log.write(ch, 0, &serde_json::json!({ "tick": "three" }))
        .unwrap();
    let bytes = log.finish().unwrap().into_inner();
    let err = Recording::from_bytes(&bytes).unwrap_err();
    assert!(
        matches!(err, ReadError::Decode { ref topic, .. } if topic == SAMPLE_TOPIC),
        "{err}"
    );
    // A protobuf sample that is not a `twinworm.Sample` (a truncated varint), and one with a
    // saturation code the schema does not have.
    for data in [&[0x08, 0x80][..], &[0x80, 0x01, 0x07]] {
        let mut log = Log::new(Cursor::new(Vec::new())).unwrap();
        let ch = log
            .protobuf_channel(
                SAMPLE_TOPIC,
                "twinworm.Sample",
                &proto::file_descriptor_set(),
            )
            .unwrap();
        log.writer
            .write_to_known_channel(
                &::mcap::records::MessageHeader {
                    channel_id: ch.0,
                    sequence: 4,
                    log_time: 0,
                    publish_time: 0,
                },
                data,
            )
            .unwrap();
        let bytes = log.finish().unwrap().into_inner();
        let err = Recording::from_bytes(&bytes).unwrap_err();
        assert!(
            matches!(err, ReadError::Decode { ref topic, sequence: 4, .. } if topic == SAMPLE_TOPIC),
            "{err}"
        );
    }
}

#[test]
fn corrupted_bytes_never_panic() {
    let (bytes, _, _) = write_log(
        1,
        &Options {
            chunk_size: 8192,
            ..Options::default()
        },
    );
    let mut state = 0x1234_5678_9abc_def0u64;
    for _ in 0..300 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let mut b = bytes.clone();
        let at = 8 + (state % (b.len() as u64 - 8)) as usize;
        b[at] ^= (state >> 32) as u8 | 1;
        // Any outcome but a panic.
        let _ = Recording::from_bytes(&b);
    }
}

#[test]
fn nan_terms_survive_as_nan() {
    let mut sink = McapSink::new(Cursor::new(Vec::new()), &config()).unwrap();
    let mut s = Sample::<f64> {
        tick: 0,
        target: 1,
        counts: 0,
        output: twinworm_control::Output::default(),
        fault: Some(twinworm_control::supervisor::FaultCause::NonFinite),
    };
    s.output.p = f64::NAN;
    sink.record(&s).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    let log = Recording::from_bytes(&bytes).unwrap();
    assert!(log.samples[0].p.is_nan());
    assert_eq!(
        log.samples[0].fault.as_deref(),
        Some("non-finite torque command")
    );
    // Samples without begin_move/end_move: an unlabelled move 0.
    assert_eq!(log.samples[0].move_index, 0);
}

#[test]
fn render_lists_channels_span_and_moves() {
    let (bytes, _, results) = write_log(2, &Options::default());
    let text = Recording::parse(&bytes, false).unwrap().render(10);
    assert!(text.contains("/twinworm/sample"), "{text}");
    assert!(text.contains(&format!("{:>9}", 2 * TICKS)), "{text}");
    assert!(text.contains("moves: 2"), "{text}");
    assert!(
        text.contains(&format!("{:>6}", results[1].final_error)),
        "{text}"
    );
    assert!(text.contains("time span: 0.000 s to 0.600 s"), "{text}");
}

#[test]
fn render_survives_extreme_values() {
    let m = MoveMessage {
        move_index: 0,
        controller: "x".into(),
        class: None,
        target_index: None,
        repeat: None,
        seed: None,
        plant: None,
        start_time: f64::NAN,
        target: i64::MAX,
        final_counts: i64::MIN,
        final_error: i64::MIN,
        settling_tick: None,
        settling_time: None,
        overshoot: i64::MIN,
        limit_cycle: false,
        final_kp: f64::INFINITY,
        fault: None,
        fault_tick: None,
        ticks: u32::MAX,
    };
    let rec = Recording {
        moves: vec![m.clone(), m],
        ..Recording::default()
    };
    assert!(rec.render(5).contains("moves: 2"));
}

/// The logged control worm follows the plant's rule and stays unknown until a torque with a
/// sign was commanded.
#[test]
fn the_control_worm_is_none_until_a_torque_with_a_sign() {
    assert_eq!(control_worm(0.0, None), None);
    assert_eq!(control_worm(f64::NAN, None), None);
    assert_eq!(control_worm(2.0, None), Some(Worm::A));
    assert_eq!(control_worm(-2.0, None), Some(Worm::B));
    assert_eq!(control_worm(0.0, Some(Worm::B)), Some(Worm::B));
    assert_eq!(control_worm(f64::NAN, Some(Worm::A)), Some(Worm::A));
    assert_eq!(control_worm(-0.5, Some(Worm::A)), Some(Worm::B));
}

/// A log of both plants (as `reproduce` writes) is summarised in one block per plant, so the
/// compliant drive's errors are never averaged with the rigid wheel's.
#[test]
fn render_summarises_each_plant_in_its_own_block() {
    let summary = |plant: Option<&str>, final_error: i64| MoveMessage {
        move_index: 0,
        controller: "pd".into(),
        class: Some("friction-increase".into()),
        target_index: Some(0),
        repeat: Some(0),
        seed: None,
        plant: plant.map(str::to_string),
        start_time: 0.0,
        target: 100,
        final_counts: 100 - final_error,
        final_error,
        settling_tick: None,
        settling_time: None,
        overshoot: 0,
        limit_cycle: false,
        final_kp: 1.0,
        fault: None,
        fault_tick: None,
        ticks: 10,
    };
    let rec = Recording {
        moves: vec![
            summary(None, 1),
            summary(None, -1),
            summary(Some("compliant"), 6),
        ],
        ..Recording::default()
    };
    let text = rec.render(0);
    let rigid = text.find("plant: rigid\n").expect(&text);
    let compliant = text.find("plant: compliant\n").expect(&text);
    assert!(rigid < compliant, "{text}");
    let row = |moves: usize, average: f64, mean: f64, max: u64, within: f64| {
        format!(
            "{:<8} {:<18} {:>6} {:>9.2} {:>9.2} {:>7} {:>7.1}",
            "pd", "friction-increase", moves, average, mean, max, within
        )
    };
    let rigid_row = text.find(&row(2, 0.0, 1.0, 1, 100.0)).expect(&text);
    let compliant_row = text.find(&row(1, 6.0, 6.0, 6, 0.0)).expect(&text);
    assert!(rigid < rigid_row && rigid_row < compliant && compliant < compliant_row);
    // The sum of both plants is not a row.
    assert!(
        !text.contains(&row(3, 2.0, 8.0 / 3.0, 6, 200.0 / 3.0)),
        "{text}"
    );
    // One plant: one block, no heading.
    let rec = Recording {
        moves: vec![summary(None, 1)],
        ..Recording::default()
    };
    let text = rec.render(0);
    assert!(!text.contains("plant:"), "{text}");
    assert!(text.contains(&row(1, 1.0, 1.0, 1, 100.0)), "{text}");
}
