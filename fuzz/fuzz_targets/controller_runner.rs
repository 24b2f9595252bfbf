//! Every controller under the `Runner` (with and without the fault monitor) on arbitrary
//! configurations and encoder streams. Property: every command is finite and within the
//! torque limit, and zero from the first fault on.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use twinworm_control::{
    Axis, Controller, fuzzy1, fuzzy2,
    hw::{ErrorKind, ErrorType, Hardware},
    monitor::{Bounds, Monitor},
    pd, pdf,
    run::Runner,
    supervisor::{Limits, Supervisor},
};

#[derive(Debug, Arbitrary)]
struct Case {
    kind: u8,
    inertia: f64,
    omega_n: f64,
    zeta: f64,
    torque_limit: f64,
    velocity_filter_tau: f64,
    pole: f64,
    kp_max_ratio: f64,
    error_scale_counts: f64,
    model: Option<(f64, f64, f64)>,
    target: i64,
    readings: Vec<Option<i64>>,
}

/// Replays the readings (`None`: a read error) and keeps every command written.
struct Stream {
    readings: Vec<Option<i64>>,
    next: usize,
    written: Vec<f64>,
}

impl ErrorType for Stream {
    type Error = ErrorKind;
}

impl Hardware<f64> for Stream {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        let r = self.readings.get(self.next).copied().flatten();
        self.next += 1;
        r.ok_or(ErrorKind::Encoder)
    }
    fn write_torque(&mut self, torque_nm: f64) -> Result<(), ErrorKind> {
        if !torque_nm.is_finite() {
            return Err(ErrorKind::InvalidCommand);
        }
        self.written.push(torque_nm);
        Ok(())
    }
}

fn drive<C: Controller<f64>>(controller: &mut C, limit: f64, case: &Case) {
    let supervisor = match case.model {
        Some((inertia, breakaway, compliance_counts)) => {
            let model = Bounds {
                inertia,
                breakaway,
                compliance_counts,
                ..Bounds::default()
            };
            let Ok(monitor) = Monitor::new(&model) else {
                return;
            };
            Supervisor::with_monitor(Limits::default(), monitor)
        }
        None => Supervisor::default(),
    };
    let mut runner = Runner::new(supervisor);
    let mut hw = Stream {
        readings: case.readings.clone(),
        next: 0,
        written: Vec::new(),
    };
    controller.set_target(case.target);
    let mut faulted = false;
    for k in 0..case.readings.len().min(4096) {
        let before = hw.written.len();
        let t = runner.tick(&mut hw, controller);
        let u = t.output.torque;
        assert!(u.is_finite() && u.abs() <= limit, "tick {k}: {t:?}");
        faulted |= t.fault.is_some();
        if faulted {
            assert_eq!(u, 0.0, "tick {k}: {t:?}");
            assert!(hw.written[before..].iter().all(|&w| w == 0.0), "tick {k}");
        }
    }
}

fuzz_target!(|case: Case| {
    let axis = Axis {
        torque_limit: case.torque_limit,
        velocity_filter_tau: case.velocity_filter_tau,
        ..Axis::default()
    };
    let pd = pd::Config {
        inertia: case.inertia,
        omega_n: case.omega_n,
        zeta: case.zeta,
        axis,
        ..pd::Config::default()
    };
    let limit = case.torque_limit;
    match case.kind % 4 {
        0 => {
            if let Ok(mut c) = pd.build() {
                drive(&mut c, limit, &case);
            }
        }
        1 => {
            let config = fuzzy1::Config {
                pd,
                kp_max_ratio: case.kp_max_ratio,
                error_scale_counts: case.error_scale_counts,
                ..fuzzy1::Config::default()
            };
            if let Ok(mut c) = config.build() {
                drive(&mut c, limit, &case);
            }
        }
        2 => {
            let config = fuzzy2::Config {
                pd,
                kp_max_ratio: case.kp_max_ratio,
                error_scale_counts: case.error_scale_counts,
                ..fuzzy2::Config::default()
            };
            if let Ok(mut c) = config.build() {
                drive(&mut c, limit, &case);
            }
        }
        _ => {
            let config = pdf::Config {
                inertia: case.inertia,
                pole: case.pole,
                axis,
            };
            if let Ok(mut c) = config.build() {
                drive(&mut c, limit, &case);
            }
        }
    }
});
