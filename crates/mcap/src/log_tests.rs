//! The writer's Foxglove side: `/twinworm/log` (`foxglove.Log`) lines for move summaries and
//! latched faults, and the samples' `kp_ratio` and `friction_level`.

use super::*;
use std::io::Cursor;
use twinworm_control::{
    Output,
    run::MoveResult,
    supervisor::FaultCause,
    telemetry::{Sample, Sink},
};
use twinworm_plant::{FrictionParams, Params};

/// A run record with the default plant's friction profiles.
struct WithFriction;

impl RunRecord for WithFriction {
    fn period(&self) -> f64 {
        1e-3
    }
    fn rad_per_count(&self) -> f64 {
        core::f64::consts::TAU / 200_000.0
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "kind": "test" })
    }
    fn friction(&self) -> Option<FrictionParams> {
        Some(Params::default().friction)
    }
}

/// A sample at `tick` with gain `kp`, fuzzy change `delta_kp`, torque `torque`.
fn sample(
    tick: u32,
    kp: f64,
    delta_kp: f64,
    torque: f64,
    fault: Option<FaultCause>,
) -> Sample<f64> {
    Sample {
        tick,
        target: 10_000,
        counts: 9_000 + i64::from(tick),
        output: Output {
            torque,
            kp,
            delta_kp,
            ..Output::default()
        },
        fault,
    }
}

fn result(
    ticks: u32,
    fault: Option<(u32, FaultCause)>,
    settling_tick: Option<u32>,
) -> MoveResult<f64> {
    MoveResult {
        target: 10_000,
        final_counts: 9_999,
        final_error: 1,
        settling_tick,
        overshoot: 3,
        limit_cycle: false,
        final_kp: 2.0,
        fault,
        ticks,
    }
}

/// Every message of the JSON channel `topic` in `bytes`, decoded.
fn messages<T: serde::de::DeserializeOwned>(bytes: &[u8], topic: &str) -> Vec<(u64, T)> {
    ::mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect()
}

/// Every sample in `bytes` (protobuf), decoded by `prost` alone, with its log time.
fn proto_samples(bytes: &[u8]) -> Vec<(u64, crate::proto::Sample)> {
    use prost::Message as _;
    ::mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == SAMPLE_TOPIC)
        .inspect(|m| assert_eq!(m.channel.message_encoding, "protobuf"))
        .map(|m| {
            (
                m.log_time,
                crate::proto::Sample::decode(&m.data[..]).unwrap(),
            )
        })
        .collect()
}

#[test]
fn moves_and_faults_reach_foxglove_log_lines_with_their_levels() {
    let mut sink = McapSink::new(Cursor::new(Vec::new()), &WithFriction).unwrap();
    // A clean, settled move of PD.
    sink.begin_move(&MoveLabel::new("pd"));
    for t in 0..4 {
        sink.record(&sample(t, 100.0, 0.0, 1.0, None)).unwrap();
    }
    sink.end_move(&result(4, None, Some(1))).unwrap();
    // A fuzzy move whose fault latches at tick 2 and stays latched.
    sink.begin_move(&MoveLabel::new("fuzzy2"));
    for t in 0..4 {
        let fault = (t >= 2).then_some(FaultCause::NonFinite);
        sink.record(&sample(
            t,
            100.0 + 10.0 * f64::from(t + 1),
            10.0,
            -1.0,
            fault,
        ))
        .unwrap();
    }
    sink.end_move(&result(4, Some((2, FaultCause::NonFinite)), None))
        .unwrap();
    let bytes = sink.finish().unwrap().into_inner();

    let lines: Vec<(u64, LogMessage)> = messages(&bytes, LOG_TOPIC);
    let levels: Vec<u8> = lines.iter().map(|(_, l)| l.level).collect();
    // INFO summary; ERROR fault (once, though latched for two ticks); ERROR summary.
    assert_eq!(levels, [2, 4, 4]);
    let (t0, first) = &lines[0];
    assert_eq!(*t0, 4_000_000);
    assert_eq!(
        first.timestamp,
        Timestamp {
            sec: 0,
            nsec: 4_000_000
        }
    );
    assert_eq!((first.name.as_str(), first.line), ("twinworm/pd", 0));
    assert!(
        first.message.contains("final error 1 counts"),
        "{}",
        first.message
    );
    assert!(
        first.message.contains("settled in 0.001 s"),
        "{}",
        first.message
    );
    // The fault line sits at the tick it latched: move 1 starts at 4 ms, tick 2 is 6 ms.
    let (t1, fault) = &lines[1];
    assert_eq!(*t1, 6_000_000);
    assert_eq!(fault.line, 1);
    assert!(
        fault.message.contains("tick 2") && fault.message.contains("non-finite"),
        "{}",
        fault.message
    );
    assert!(lines[2].1.message.contains("never settled") && lines[2].1.message.contains("fault"));

    let samples: Vec<SampleMessage> = crate::read::Recording::from_bytes(&bytes).unwrap().samples;
    // PD: Kp0 = Kp; fuzzy2: Kp0 = tick 0's Kp less its change = 110 − 10.
    for s in &samples {
        let expected = if s.move_index == 0 {
            1.0
        } else {
            (100.0 + 10.0 * f64::from(s.tick + 1)) / 100.0
        };
        assert_eq!(s.kp_ratio, Some(expected), "{s:?}");
    }
    // Friction: worm A for positive torque, B for negative, each its profile at the read
    // angle plus the preload drag, computed here from the documented default profile.
    let a = &samples[0];
    let b = &samples[4];
    let ts = |theta: f64, phase_1: f64| {
        9.0 * (1.0
            + 0.15 * (theta - phase_1).cos()
            + 0.10 * (90.0 * theta - 1.2).cos()
            + 0.03 * (180.0 * theta - 2.6).cos())
            + 0.5
    };
    let ts_a = ts(a.position, 0.5);
    assert!(
        (a.friction_level.unwrap() - ts_a).abs() < 1e-9,
        "{a:?} vs {ts_a}"
    );
    let expected_b = Params::default()
        .friction
        .static_friction(Worm::B, b.position);
    assert_eq!(b.worm, Some(Worm::B));
    assert_eq!(b.friction_level, Some(expected_b));
    assert_ne!(b.friction_level, Some(ts(b.position, 0.5)));
}

#[test]
fn without_a_plant_the_friction_level_is_null() {
    struct Bare;
    impl RunRecord for Bare {
        fn period(&self) -> f64 {
            1e-3
        }
        fn rad_per_count(&self) -> f64 {
            1e-5
        }
        fn to_json(&self) -> serde_json::Value {
            serde_json::json!({})
        }
    }
    let write = |options: &crate::Options| {
        let mut sink = McapSink::with_options(Cursor::new(Vec::new()), &Bare, options).unwrap();
        sink.record(&sample(0, 100.0, 0.0, 1.0, None)).unwrap();
        sink.finish().unwrap().into_inner()
    };
    // Protobuf: the optional field is absent.
    let samples = proto_samples(&write(&crate::Options::default()));
    assert_eq!(samples[0].1.friction_level, None);
    assert_eq!(samples[0].1.kp_ratio, Some(1.0));
    // JSON: it is null.
    let json = crate::Options {
        samples: crate::SampleEncoding::Json,
        ..crate::Options::default()
    };
    let samples: Vec<(u64, serde_json::Value)> = messages(&write(&json), SAMPLE_TOPIC);
    assert_eq!(samples[0].1["friction_level"], serde_json::Value::Null);
    assert_eq!(samples[0].1["kp_ratio"], 1.0);
}
