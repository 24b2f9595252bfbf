use super::*;
use std::io::Cursor;
use twinworm_control::{
    hw::fault::{Fault, FaultInjector},
    sim::Sim,
};
use twinworm_mcap::{Log, Options};
use twinworm_plant::{Frictionless, Params, Plant};

/// A cheaper run for tests that check plumbing, not accuracy: fast sweeps, sparse ramps.
fn quick(params: &Params) -> Config {
    let mut c = Config::for_plant(params);
    c.sweep.velocity = 0.4;
    c.breakaway.spacing = 0.02;
    c.pulse.positions = 1;
    c
}

#[test]
fn config_validation_names_the_field() {
    let mut c = Config::default();
    c.pulse.amplitudes = [60.0, 50.0];
    assert!(matches!(
        c.validate(),
        Err(IdentifyError::Config("pulse.amplitudes"))
    ));
    let mut c = Config::default();
    c.sweep.velocity = f64::NAN;
    assert!(matches!(
        c.validate(),
        Err(IdentifyError::Config("sweep.velocity"))
    ));
    let mut c = Config::default();
    c.fit.max_harmonics = 9;
    let text = c.validate().unwrap_err().to_string();
    assert_eq!(text, "invalid identification parameter `fit.max_harmonics`");
}

#[test]
fn inertia_of_a_frictionless_wheel() {
    let params = Params::default();
    let mut sim = Sim::new(Plant::<Frictionless>::with_model(params, 0).unwrap());
    let config = Config::for_plant(&params);
    let config = Config {
        period: 1e-3,
        torque_limit: 180.0,
        ..config
    };
    let mut rig = crate::rig::HardwareRig::<f64, _, _>::new(&mut sim, config.setup(), None);
    let mut r = program::Recorder::new(&mut rig, &config, None);
    program::inertia_pulses(&mut r, &config).unwrap();
    let j = analysis::inertia(&r.trace, &config).unwrap();
    assert_eq!(j.pairs, 2 * config.pulse.positions as usize);
    // Only the DAC's quantisation of the two torques (±0.044 N·m each) remains.
    assert!((j.value / 1.62 - 1.0).abs() < 2e-3, "{j:?}");
}

/// Forwards to `H` and remembers the last torque written.
struct LastTorque<H>(H, Option<f64>);

impl<H: twinworm_control::hw::ErrorType> twinworm_control::hw::ErrorType for LastTorque<H> {
    type Error = H::Error;
}

impl<H: twinworm_control::hw::Hardware<f64>> twinworm_control::hw::Hardware<f64> for LastTorque<H> {
    fn read_counts(&mut self) -> Result<i64, H::Error> {
        self.0.read_counts()
    }
    fn write_torque(&mut self, torque: f64) -> Result<(), H::Error> {
        self.1 = Some(torque);
        self.0.write_torque(torque)
    }
    fn read_motor_counts(&mut self) -> Option<Result<i64, H::Error>> {
        self.0.read_motor_counts()
    }
}

#[test]
fn a_hardware_error_stops_the_run_and_is_reported() {
    let params = Params::default();
    let sim = Sim::new(Plant::new(params, 0).unwrap());
    let mut hw = LastTorque(FaultInjector::new(sim, Fault::ReadError, 500), None);
    let err = run(&mut hw, &quick(&params), None).unwrap_err();
    assert!(
        matches!(
            err,
            IdentifyError::Hardware(twinworm_control::hw::ErrorKind::Encoder)
        ),
        "{err}"
    );
    assert_eq!(hw.1, Some(0.0), "the table was not told to stop");
}

#[test]
fn a_table_that_does_not_turn_is_an_experiment_error() {
    let params = Params::default();
    let sim = Sim::new(Plant::new(params, 0).unwrap());
    let mut hw = FaultInjector::new(sim, Fault::StuckEncoder, 60);
    let err = run(&mut hw, &quick(&params), None).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("did not travel") && text.contains("free to turn"),
        "{text}"
    );
}

/// Runs the quick identification with an MCAP log; returns it and the log's bytes.
fn logged_run(params: &Params) -> (Identification, Vec<u8>) {
    let config = quick(params);
    let log = Log::with_options(Cursor::new(Vec::new()), &Options::default()).unwrap();
    let mut trace_log = log::McapTraceLog::new(log, &config, Some(params)).unwrap();
    let id = run_on_sim(params, 5, &config, Some(&mut trace_log)).unwrap();
    trace_log.write_model(0, &id.model).unwrap();
    (id, trace_log.finish().unwrap().into_inner())
}

#[test]
fn a_log_replays_to_the_same_model() {
    let mut params = Params::default();
    params.encoder.noise = 0.5;
    let (live, bytes) = logged_run(&params);
    let (config, trace) = log::read_trace(&bytes).unwrap();
    assert_eq!(config, quick(&params));
    let replayed = analyze(&trace, &config).unwrap();
    assert_eq!(replayed, live);
    // Cut short: what is left reads, and the analysis says what is missing.
    let (_, partial) = log::read_trace(&bytes[..bytes.len() / 2]).unwrap();
    assert!(partial.counts.len() < trace.counts.len());
    assert_eq!(trace.counts[..partial.counts.len()], partial.counts[..]);
    let err = analyze(&partial, &config).unwrap_err().to_string();
    assert!(err.contains("in one of the two directions"), "{err}");
    // Damaged bytes: an error or a (shorter) record, never a panic.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..20 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let mut damaged = bytes.clone();
        let at = 8 + (state % 20_000) as usize;
        damaged[at] ^= 0x5a;
        if let Ok((config, trace)) = log::read_trace(&damaged) {
            let _ = analyze(&trace, &config);
        }
    }
}

#[test]
fn a_logged_compliant_run_replays_to_the_same_drive() {
    // The whole identification on the compliant drive with its motor encoder, logged: the
    // log holds the drive's measured run with the motor readings, and replays to the same
    // model, drive section included, bit for bit.
    let mut params = twinworm_plant::compliant::Params::default();
    params.rigid.encoder.noise = 0.5;
    let config = Config::for_compliant(&params);
    let log = Log::with_options(Cursor::new(Vec::new()), &Options::default()).unwrap();
    let mut trace_log = log::McapTraceLog::new(log, &config, Some(&params.rigid)).unwrap();
    let live = run_on_compliant_sim(&params, 3, &config, Some(&mut trace_log)).unwrap();
    assert!(live.model.drive.is_some());
    let bytes = trace_log.finish().unwrap().into_inner();
    let logged = log::read_run(&bytes).unwrap();
    assert_eq!(logged.truncated, None);
    let drive = logged.drive.as_ref().expect("the drive run is in the log");
    assert_eq!(drive.motor_counts.len(), drive.counts.len());
    assert!(drive.motor_rad_per_count.is_some());
    assert_eq!(analyze_run(&logged).unwrap(), live);
    // Without the drive topics the same log gives the rigid part alone.
    let rigid = analyze(&logged.trace, &logged.config).unwrap();
    assert_eq!(rigid.model.drive, None);
    assert_eq!(rigid.model.inertia, live.model.inertia);
}

#[test]
fn a_run_log_is_not_an_identification_log() {
    use crate::log::RunConfig;
    use twinworm_mcap::McapSink;
    let sink = McapSink::new(Cursor::new(Vec::new()), &RunConfig::new("x")).unwrap();
    let bytes = sink.finish().unwrap().into_inner();
    let err = log::read_trace(&bytes).unwrap_err().to_string();
    assert!(
        err.contains("no channel `/twinworm/identify/config`"),
        "{err}"
    );
    let err = log::read_trace(b"not a log").unwrap_err().to_string();
    assert!(err.contains("not an MCAP file"), "{err}");
}

#[test]
fn an_inconsistent_trace_is_refused() {
    let trace = Trace {
        period: 1e-3,
        rad_per_count: 1e-5,
        motor_rad_per_count: None,
        counts: vec![0; 10],
        motor_counts: Vec::new(),
        torque: vec![0.0; 10],
        segments: vec![Segment {
            index: 0,
            kind: SegmentKind::Other,
            start: 0,
            len: 5,
        }],
    };
    let err = analyze(&trace, &Config::default()).unwrap_err();
    assert!(matches!(err, IdentifyError::Inconsistent(_)), "{err}");
}

#[test]
fn extreme_readings_are_refused_not_overflowed() {
    let mut trace = Trace {
        period: 1e-3,
        rad_per_count: 1e-5,
        motor_rad_per_count: None,
        counts: vec![0, i64::MAX, i64::MIN, 0],
        motor_counts: Vec::new(),
        torque: vec![0.0; 4],
        segments: vec![Segment {
            index: 0,
            kind: SegmentKind::Sweep { velocity: 0.1 },
            start: 0,
            len: 4,
        }],
    };
    let err = analyze(&trace, &Config::default()).unwrap_err().to_string();
    assert!(err.contains("out of range"), "{err}");
    // A board that reads garbage stops the run with an error.
    struct Wild;
    impl twinworm_control::hw::ErrorType for Wild {
        type Error = core::convert::Infallible;
    }
    impl twinworm_control::hw::Hardware<f64> for Wild {
        fn read_counts(&mut self) -> Result<i64, Self::Error> {
            Ok(i64::MIN)
        }
        fn write_torque(&mut self, _: f64) -> Result<(), Self::Error> {
            Ok(())
        }
    }
    let err = run(&mut Wild, &Config::default(), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("beyond"), "{err}");
    trace.counts = vec![0; 4];
    assert!(analyze(&trace, &Config::default()).is_err());
}
