//! The Rust API refuses the non-physical and non-terminating inputs by name.

use std::path::Path;
use twinworm::{
    control::{ConfigError, pdf},
    lab::{
        experiment::{self, ControllerKind, Controllers, ExperimentError, MoveSpec, Protocol},
        model::{IdentifiedModel, ModelError},
    },
    mcap::read::{ReadError, Recording},
    plant::{ParamError, Params, Plant},
};

#[test]
fn a_lugre_substep_that_would_never_finish_is_refused() {
    for substep in [1e-300, 1e-12, 1e-3 / 5000.0] {
        let mut p = Params::default();
        p.lugre.substep = substep;
        assert_eq!(
            p.validate(),
            Err(ParamError::OutOfRange("lugre.substep")),
            "{substep}"
        );
        assert!(Plant::new(p, 1).is_err());
    }
    let mut p = Params::default();
    p.lugre.substep = 1e-3 / 4096.0;
    assert!(p.validate().is_ok());
}

#[test]
fn pdf_poles_past_the_sampled_loop_bound_are_refused() {
    let refused = |pole: f64| -> ConfigError {
        pdf::Config::<f64> {
            pole,
            ..Default::default()
        }
        .validate()
        .unwrap_err()
    };
    for pole in [5000.0, 1e103, 1e300] {
        assert_eq!(refused(pole).field, "pole");
    }
    // Through the laboratory's controller set too.
    let mut c = Controllers::default();
    c.pdf.pole = 5000.0;
    assert!(matches!(c.validate(), Err(e) if e.field == "pole"));
}

#[test]
fn a_model_with_inertia_1e300_is_refused() {
    let text = IdentifiedModel::of_params(&Params::default())
        .to_toml_string()
        .unwrap()
        .replace("inertia = 1.62", "inertia = 1e300");
    let e = IdentifiedModel::from_toml_str(&text).unwrap_err();
    assert!(
        matches!(&e, ModelError::OutOfRange { field, .. } if field == "inertia"),
        "{e}"
    );
}

#[test]
fn a_move_shorter_than_one_tick_is_an_error_not_50000_counts() {
    let protocol = Protocol {
        window: 1e-4,
        ..Protocol::default()
    };
    let spec = MoveSpec::single(1.0, 1);
    let r = experiment::run_move(
        &Params::default(),
        &Controllers::default(),
        ControllerKind::Pd,
        &protocol,
        &spec,
        &mut twinworm::control::telemetry::Discard,
    );
    assert!(
        matches!(&r, Err(ExperimentError::Limit(e)) if e.name == "window / period"),
        "{r:?}"
    );
}

#[test]
fn huge_counts_are_refused_by_the_protocol() {
    for (targets_per_class, repeats) in [(usize::MAX, 1), (4_294_967_296, 10), (10, 1 << 40)] {
        let p = Protocol {
            targets_per_class,
            repeats,
            ..Protocol::default()
        };
        assert!(matches!(p.validate(), Err(ExperimentError::Limit(_))));
    }
}

#[test]
fn an_endless_log_is_refused_on_its_first_bytes() {
    match Recording::open(Path::new("/dev/zero")) {
        Err(ReadError::NotMcap(_)) => {}
        other => panic!("{other:?}"),
    }
}

/// Zero torque is not a brake: after a fault the loop writes 0 N·m and the table coasts until
/// friction stops it. Measured on the simulator: a read error 10 ms into a 1° move.
#[test]
fn after_a_fault_zero_torque_lets_the_table_coast() {
    use twinworm::control::{
        Controller, fuzzy2,
        hw::{
            Disturb, Disturbance, ErrorType, Hardware,
            fault::{Fault, FaultInjector},
        },
        run::Runner,
        sim::Sim,
    };
    /// Remembers the last position the loop read.
    struct LastRead<H> {
        inner: H,
        last: Option<i64>,
    }
    impl<H: ErrorType> ErrorType for LastRead<H> {
        type Error = H::Error;
    }
    impl<H: Hardware<f64>> Hardware<f64> for LastRead<H> {
        fn read_counts(&mut self) -> Result<i64, Self::Error> {
            let c = self.inner.read_counts()?;
            self.last = Some(c);
            Ok(c)
        }
        fn write_torque(&mut self, torque_nm: f64) -> Result<(), Self::Error> {
            self.inner.write_torque(torque_nm)
        }
    }
    impl<H: Disturb> Disturb for LastRead<H> {
        fn disturb(&mut self, d: Disturbance) {
            self.inner.disturb(d);
        }
    }
    let target = 50_000;
    let sim = LastRead {
        inner: Sim::new(super::super::common::plant_before(target, 5)),
        last: None,
    };
    let mut hw = FaultInjector::new(sim, Fault::ReadError, 10);
    let mut controller = fuzzy2::Config::<f64>::default().build().unwrap();
    controller.set_target(target);
    let result = Runner::default()
        .run_move(
            &mut hw,
            &mut controller,
            target,
            twinworm::control::sim::PAPER_WINDOW_TICKS,
            &mut twinworm::control::telemetry::Discard,
        )
        .unwrap_or_else(|f| match f.error {});
    assert_eq!(result.fault.map(|f| f.0), Some(10));
    let mut sim = hw.into_inner();
    let at_fault = sim.last.unwrap();
    let at_end = Hardware::<f64>::read_counts(&mut sim.inner).unwrap();
    let coasted = at_end - at_fault;
    // Moving forwards at the fault, it goes on for over a thousand counts with 0 N·m, past
    // the target it was 556 counts short of when it started.
    assert!(coasted > 1_000, "coasted {coasted} counts");
    assert!(at_end > target, "{at_end}");
}
