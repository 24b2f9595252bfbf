//! The fault monitor (`twinworm_control::monitor`): no false alarm in Table 1 (rigid and
//! compliant, all four controllers, designed from the true or an identified model) nor in
//! 10 000 seeded random moves, and the stated detection latencies for faults injected at
//! random ticks of random moves through the public `FaultInjector`: a frozen encoder, a reversed
//! motor, encoder jumps of random size. The latency guarantees are those of the local
//! breakaway bound (the design's friction profile over the positions a window can visit);
//! each test also measures the latency from the fault's onset and the table's travel.
//!
//! Each latency test prints its measured worst case (`cargo test --test integration
//! fault_monitor -- --nocapture`).

use rand::{Rng, SeedableRng, rngs::SmallRng};
use twinworm::control::{
    Real,
    hw::{
        Disturb, Disturbance, ErrorType, Hardware,
        fault::{Fault, FaultInjector},
    },
    monitor::{Bounds, BreakawayProfile, Implausibility, Monitor},
    sim::{Move, Options, PAPER_WINDOW_TICKS, Sim},
    supervisor::{FaultCause, Limits, Supervisor},
    telemetry::{Sample, Sink},
};
use twinworm::lab::experiment::{
    self, ControllerKind, Controllers, PlantModel, Protocol, TablePlan, monitor_model,
};
use twinworm::plant::{Karnopp, Params, Plant, Profile, Simulator, compliant};

/// The wheel reading of every period as the plant has it, below the fault injector.
struct Truth<P> {
    sim: Sim<P>,
    counts: Vec<i64>,
}

impl<P: Simulator> ErrorType for Truth<P> {
    type Error = <Sim<P> as ErrorType>::Error;
}

impl<F: Real, P: Simulator> Hardware<F> for Truth<P> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        let counts = Hardware::<F>::read_counts(&mut self.sim)?;
        self.counts.push(counts);
        Ok(counts)
    }
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error> {
        self.sim.write_torque(torque_nm)
    }
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        Hardware::<F>::read_motor_counts(&mut self.sim)
    }
}

impl<P: Simulator> Disturb for Truth<P> {
    fn disturb(&mut self, d: Disturbance) {
        self.sim.disturb(d);
    }
}

/// The readings the controller and the monitor got, above the fault injector.
struct Seen<H> {
    inner: H,
    counts: Vec<i64>,
}

impl<H: ErrorType> ErrorType for Seen<H> {
    type Error = H::Error;
}

impl<F: Real, H: Hardware<F>> Hardware<F> for Seen<H> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        let counts = self.inner.read_counts()?;
        self.counts.push(counts);
        Ok(counts)
    }
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error> {
        self.inner.write_torque(torque_nm)
    }
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        self.inner.read_motor_counts()
    }
}

/// Disturbances pass through to the plant.
impl<H: Disturb> Disturb for Seen<H> {
    fn disturb(&mut self, d: Disturbance) {
        self.inner.disturb(d);
    }
}

/// The public fault injector ([`FaultInjector`]) between the plant's readings and the loop's:
/// `fault` from period `at` on, or none (a healthy table).
type Faulty<P> = Seen<FaultInjector<Truth<P>>>;

fn faulty<P: Simulator>(plant: P, fault: Option<Fault>, at: u32) -> Faulty<P> {
    let truth = Truth {
        sim: Sim::new(plant),
        counts: Vec::new(),
    };
    // Without a fault the injector never becomes active (period `u32::MAX`).
    let injector = match fault {
        Some(f) => FaultInjector::new(truth, f, at),
        None => FaultInjector::new(truth, Fault::StuckEncoder, u32::MAX),
    };
    Seen {
        inner: injector,
        counts: Vec::new(),
    }
}

/// Keeps every commanded torque of a move.
#[derive(Default)]
struct Commands(Vec<f64>);

impl Sink<f64> for Commands {
    type Error = core::convert::Infallible;
    fn record(&mut self, s: &Sample<f64>) -> Result<(), Self::Error> {
        self.0.push(s.output.torque);
        Ok(())
    }
}

/// The two plants of the tests.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Rigid,
    Compliant,
}

impl Kind {
    fn plant_model(self) -> PlantModel {
        match self {
            Self::Rigid => PlantModel::Rigid,
            Self::Compliant => PlantModel::COMPLIANT,
        }
    }
}

/// The monitor bounds the laboratory uses for a move on `kind` (nominal parameters).
fn bounds(kind: Kind) -> Bounds<f64> {
    let params = Params::default();
    Bounds {
        compliance_counts: kind.plant_model().compliance_counts(&params),
        ..monitor_model(&params)
    }
}

/// The wheel-against-motor encoder check the laboratory adds on `kind` (the compliant drive
/// has a motor encoder), as `twinworm_lab::experiment::run_move` does.
fn crosscheck(kind: Kind) -> Option<twinworm::control::crosscheck::Encoders<f64>> {
    kind.plant_model().crosscheck(&Params::default())
}

fn supervisor(
    model: &Bounds<f64>,
    cross: Option<&twinworm::control::crosscheck::Encoders<f64>>,
) -> Supervisor<f64> {
    let s = Supervisor::with_monitor(Limits::default(), Monitor::new(model).unwrap());
    match cross {
        Some(c) => s.with_crosscheck(twinworm::control::crosscheck::CrossCheck::new(c).unwrap()),
        None => s,
    }
}

/// One random protocol move of a random controller with `fault` at `at`: the fault's tick,
/// the commands, the true encoder readings and those the loop got.
struct Run {
    fault: Option<(u32, FaultCause)>,
    commands: Vec<f64>,
    true_counts: Vec<i64>,
    seen: Vec<i64>,
}

fn run_faulty(
    kind: Kind,
    controller: ControllerKind,
    one: &Move,
    fault: Option<Fault>,
    at: u32,
) -> Run {
    run_monitored(
        &bounds(kind),
        crosscheck(kind).as_ref(),
        kind,
        controller,
        one,
        fault,
        at,
    )
}

/// [`run_faulty`] with the monitor's bounds `model` and the encoder cross-check `cross`.
fn run_monitored(
    model: &Bounds<f64>,
    cross: Option<&twinworm::control::crosscheck::Encoders<f64>>,
    kind: Kind,
    controller: ControllerKind,
    one: &Move,
    fault: Option<Fault>,
    at: u32,
) -> Run {
    let params = Params::default();
    let controllers = Controllers::default().designed_for(&params);
    let mut commands = Commands::default();
    macro_rules! go {
        ($plant:expr) => {{
            let mut plant = $plant;
            one.place(&mut plant);
            let mut hw = faulty(plant, fault, at);
            let s = Options {
                supervisor: supervisor(model, cross),
                fault: None,
            };
            let result = match controller {
                ControllerKind::Pd => one.drive(
                    &mut hw,
                    &mut controllers.pd.build().unwrap(),
                    &mut commands,
                    s,
                ),
                ControllerKind::Fuzzy1 => one.drive(
                    &mut hw,
                    &mut controllers.fuzzy1.build().unwrap(),
                    &mut commands,
                    s,
                ),
                ControllerKind::Fuzzy2 => one.drive(
                    &mut hw,
                    &mut controllers.fuzzy2.build().unwrap(),
                    &mut commands,
                    s,
                ),
                ControllerKind::Pdf => one.drive(
                    &mut hw,
                    &mut controllers.pdf.build().unwrap(),
                    &mut commands,
                    s,
                ),
            };
            (result, hw.inner.into_inner().counts, hw.counts)
        }};
    }
    let (result, true_counts, seen) = match kind {
        Kind::Rigid => go!(Plant::<Karnopp>::new(params, one.seed).unwrap()),
        Kind::Compliant => {
            go!(compliant::Plant::new(compliant::Params::default(), one.seed).unwrap())
        }
    };
    Run {
        fault: result.fault,
        commands: commands.0,
        true_counts,
        seen,
    }
}

const KINDS: [Kind; 2] = [Kind::Rigid, Kind::Compliant];

/// A random protocol move: target anywhere on the wheel, step of either sign up to 3°.
fn random_move(rng: &mut SmallRng) -> Move {
    let step_deg = rng.random_range(0.05..3.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    Move {
        target: rng.random_range(0..200_000),
        step: f64::to_radians(step_deg),
        ticks: PAPER_WINDOW_TICKS,
        seed: rng.random(),
    }
}

fn random_controller(rng: &mut SmallRng) -> ControllerKind {
    ControllerKind::ALL[rng.random_range(0..4)]
}

/// Runs every move of Table 1 on both plants (`truth` simulated, `design` for the plan) and
/// asserts that none ends in a fault; the number of moves.
fn table_1_on_both_plants_without_a_fault(
    truth: &Params,
    design: &Params,
    controllers: &Controllers,
) -> usize {
    let mut moves = 0;
    for plant in [PlantModel::Rigid, PlantModel::COMPLIANT] {
        let protocol = Protocol {
            plant,
            ..Protocol::default()
        };
        let plan = TablePlan::new(truth, design, controllers, &protocol).unwrap();
        for (kind, spec) in &plan.jobs {
            let r = experiment::run_move(
                truth,
                &plan.controllers,
                *kind,
                &protocol,
                spec,
                &mut Commands::default(),
            )
            .unwrap();
            assert_eq!(r.fault, None, "{} {kind} {spec:?}", plant.name());
            moves += 1;
        }
    }
    moves
}

#[test]
fn no_false_alarm_in_table_1_on_either_plant() {
    let params = Params::default();
    let controllers = Controllers::default().designed_for(&params);
    let moves = table_1_on_both_plants_without_a_fault(&params, &params, &controllers);
    assert_eq!(moves, 2 * 3 * 10 * 10 * 4);
    println!("Table 1: {moves} moves on both plants, 0 false alarms");
}

#[test]
fn no_false_alarm_in_table_1_with_a_noisy_encoder() {
    // Gaussian read noise of 0.5 counts: the laboratory's bounds allow five standard deviations.
    let mut params = Params::default();
    params.encoder.noise = 0.5;
    let controllers = Controllers::default().designed_for(&params);
    let protocol = Protocol::default();
    let plan = TablePlan::new(&params, &params, &controllers, &protocol).unwrap();
    for (kind, spec) in &plan.jobs {
        let r = experiment::run_move(
            &params,
            &plan.controllers,
            *kind,
            &protocol,
            spec,
            &mut Commands::default(),
        )
        .unwrap();
        assert_eq!(r.fault, None, "{kind} {spec:?}");
    }
    println!(
        "Table 1, noisy encoder: {} moves, 0 false alarms",
        plan.jobs.len()
    );
}

#[test]
fn no_false_alarm_in_table_1_designed_from_an_identified_model() {
    // The monitor gets the identified profiles (with their error allowance), the plant runs
    // the truth: a noisy encoder (0.5 counts), both plants.
    let mut truth = Params::default();
    truth.encoder.noise = 0.5;
    let id = twinworm::lab::identify::run_on_sim(
        &truth,
        7,
        &twinworm::lab::identify::Config::for_plant(&truth),
        None,
    )
    .unwrap();
    let design = id.model.to_params(&truth).unwrap();
    let controllers = Controllers::default().designed_for(&design);
    assert!(
        controllers
            .monitor
            .is_some_and(|m| m.breakaway_profile.is_some())
    );
    let moves = table_1_on_both_plants_without_a_fault(&truth, &design, &controllers);
    println!(
        "Table 1 designed from an identified model: {moves} moves on both plants, 0 false alarms"
    );
}

#[test]
fn no_false_alarm_in_ten_thousand_random_moves() {
    let mut rng = SmallRng::seed_from_u64(0x5AFE);
    let mut per_kind = [0u32; 2];
    for i in 0..10_000 {
        // One compliant move in five: it costs ten rigid ones.
        let kind = if i % 5 == 0 {
            Kind::Compliant
        } else {
            Kind::Rigid
        };
        let one = random_move(&mut rng);
        let controller = random_controller(&mut rng);
        let run = run_faulty(kind, controller, &one, None, 0);
        assert_eq!(run.fault, None, "move {i}: {kind:?} {controller} {one:?}");
        per_kind[kind as usize] += 1;
    }
    println!("random moves: {per_kind:?} (rigid, compliant), 0 false alarms");
}

/// The false-alarm runs can fail: with the profiles understated by 15 % and no allowance
/// for the variation or the profile error, healthy random moves do raise alarms. (The
/// laboratory's bounds pass the same moves, `no_false_alarm_in_ten_thousand_random_moves`.)
#[test]
fn an_understated_friction_profile_gives_false_alarms() {
    let mut rng = SmallRng::seed_from_u64(0x5AFE);
    let understate = |p: Profile| p.scaled(0.85);
    let model = bounds(Kind::Rigid);
    let profile = model.breakaway_profile.unwrap();
    let wrong = Bounds {
        breakaway_profile: Some(BreakawayProfile {
            worm_a: understate(profile.worm_a),
            worm_b: understate(profile.worm_b),
            variation: 0.0,
            profile_error: 0.0,
            ..profile
        }),
        ..model
    };
    let moves = 2000;
    let alarms = (0..moves)
        .filter(|_| {
            let one = random_move(&mut rng);
            let controller = random_controller(&mut rng);
            let run = run_monitored(&wrong, None, Kind::Rigid, controller, &one, None, 0);
            run.fault.is_some()
        })
        .count();
    println!("understated profile: {alarms} false alarms in {moves} healthy rigid moves");
    assert!(alarms > 0);
}

/// The first window the monitor must catch, as `(start, end)` ticks: `W` commands from
/// `start ≥ from` on, all of one sign `σ` and of magnitude at least the level the monitor
/// guarantees for `W` (`L₂` for 8 periods, `L₁` for 16) with the breakaway bound over the
/// readings it saw from `start` to `end = start + W` (`Bounds::levels_between`).
fn guaranteed(
    model: &Bounds<f64>,
    run: &Run,
    from: usize,
    windows: &[usize],
) -> Option<(usize, usize)> {
    let (c, seen) = (&run.commands, &run.seen);
    (from..c.len().min(seen.len())).find_map(|end| {
        windows.iter().find_map(|&w| {
            let start = end.checked_sub(w).filter(|&s| s >= from)?;
            let window = &c[start..end];
            let sign = window[0].signum();
            if window[0] == 0.0 || window.iter().any(|u| u.signum() != sign) {
                return None;
            }
            let readings = &seen[start..=end];
            let (lo, hi) = (*readings.iter().min()?, *readings.iter().max()?);
            let level = model.levels_between(lo, hi, sign as i8)[if w == 8 { 2 } else { 1 }];
            window
                .iter()
                .all(|u| u.abs() >= level)
                .then_some((start, end))
        })
    })
}

/// Largest true travel, counts, from the reading at the fault's onset `at` up to `tick`.
fn travel(true_counts: &[i64], at: u32, tick: u32) -> i64 {
    let from = true_counts.get(at as usize).copied().unwrap_or(0);
    true_counts[(at as usize).min(true_counts.len())..(tick as usize + 1).min(true_counts.len())]
        .iter()
        .map(|n| (n - from).abs())
        .max()
        .unwrap_or(0)
}

/// Median and worst ticks from the fault's onset to its detection.
fn onset_summary(ticks: &mut [u32]) -> String {
    ticks.sort_unstable();
    match ticks {
        [] => "none caught".into(),
        _ => format!(
            "from the onset median {} worst {} ticks",
            ticks[ticks.len() / 2],
            ticks[ticks.len() - 1]
        ),
    }
}

#[test]
fn a_frozen_encoder_is_caught_within_sixteen_ticks_of_torque_above_the_local_l1() {
    let mut rng = SmallRng::seed_from_u64(0xF0_2E);
    for kind in KINDS {
        let model = bounds(kind);
        let (mut worst, mut caught, mut harmless) = (0usize, 0, 0);
        let mut onset = Vec::new();
        let mut moved = 0i64;
        let mut worst_drift = (0i64, 0.0f64);
        let mut local_l1 = (f64::INFINITY, 0.0f64);
        // A freeze hides the period's true step: a jump of minus that step, caught in its
        // tick once the step reaches the least caught jump.
        let least_jump = model.least_caught_jump().ceil() as i64;
        let mut in_tick = 0;
        for _ in 0..300 {
            let one = random_move(&mut rng);
            let controller = random_controller(&mut rng);
            let at = rng.random_range(1..1400);
            // The curvature checks alone (the motor-encoder cross-check has its own test).
            let run = run_monitored(
                &model,
                None,
                kind,
                controller,
                &one,
                Some(Fault::StuckEncoder),
                at,
            );
            let k = at as usize;
            let hidden = run.true_counts[k] - run.true_counts[k - 1];
            if k >= 2 && hidden.abs() >= least_jump {
                assert_eq!(
                    run.fault.map(|(tick, _)| tick),
                    Some(at),
                    "{kind:?} {controller}: frozen at {at} hiding a step of {hidden} counts"
                );
                in_tick += 1;
            }
            // The torque that must move the table where it froze: one sign, above the local
            // L₁ for 16 ticks (or L₂ for 8).
            let pushed = guaranteed(&model, &run, at as usize, &[8, 16]);
            let frozen = run.seen[at as usize];
            for sign in [1, -1] {
                let l1 = model.levels_between(frozen, frozen, sign)[1];
                local_l1 = (local_l1.0.min(l1), local_l1.1.max(l1));
            }
            match (run.fault, pushed) {
                (Some((tick, cause)), _) => {
                    assert!(
                        tick >= at,
                        "{kind:?} {controller}: fault at {tick} before the freeze at {at}"
                    );
                    assert!(
                        matches!(cause, FaultCause::Implausible(_) | FaultCause::Stall),
                        "{cause:?}"
                    );
                    if let Some((start, end)) = pushed {
                        assert!(
                            tick as usize <= end,
                            "{kind:?} {controller} frozen at {at}: window {start}..{end}, caught at {tick}"
                        );
                        worst = worst.max(tick as usize - start.min(tick as usize));
                    }
                    onset.push(tick - at);
                    moved = moved.max(travel(&run.true_counts, at, tick));
                    caught += 1;
                }
                (None, Some((start, end))) => {
                    panic!(
                        "{kind:?} {controller} frozen at {at}: window {start}..{end} above the local level, no fault"
                    )
                }
                (None, None) => harmless += 1,
            }
            if run.fault.is_none() {
                // Undetected: the command never held above the local L₁ (or L₂) long
                // enough. Below the local bound a healthy table need not move, yet the
                // true friction may be lower still (the variation, the allowances): the
                // table may creep. Measured, not asserted.
                let frozen = run.true_counts[at as usize];
                let drift = run.true_counts[at as usize..]
                    .iter()
                    .map(|n| (n - frozen).abs())
                    .max()
                    .unwrap_or(0);
                let peak = run.commands[at as usize..]
                    .iter()
                    .fold(0.0f64, |m, u| m.max(u.abs()));
                if drift > worst_drift.0 {
                    worst_drift = (drift, peak);
                }
            }
        }
        println!(
            "frozen encoder, {kind:?}: {caught} caught, worst {worst} ticks after a window above \
             the local level began (local L1 {:.2}–{:.2} N·m at the frozen readings, global {:.2}); \
             {}, true travel before detection at most {moved} counts; {harmless} never pushed \
             past the local level; largest undetected travel {} counts (peak command {:.2} N·m); \
             {in_tick} froze while the table moved at least {least_jump} counts per period, each \
             caught in that tick",
            local_l1.0,
            local_l1.1,
            model.levels()[1],
            onset_summary(&mut onset),
            worst_drift.0,
            worst_drift.1
        );
        assert!(worst <= 16, "{kind:?}: worst latency {worst}");
        assert!(
            caught > 100,
            "{kind:?}: only {caught} freezes were ever pushed"
        );
    }
}

/// On the compliant drive, whose motor has its own encoder, a frozen wheel encoder is caught
/// in any state in which the table moves: the wheel reading stops, the motor's goes on, and
/// the table travels at most the cross-check's span `S` (plus the one count it may cross in
/// the detecting period) before the fault. Freezes after which the table never travels `S`
/// are harmless and uncaught by design. Also measured: the envelope width of healthy moves,
/// against `S`.
#[test]
fn a_frozen_wheel_encoder_is_caught_by_the_motor_encoder_within_the_span() {
    let mut rng = SmallRng::seed_from_u64(0xC0_55);
    let kind = Kind::Compliant;
    let model = bounds(kind);
    let cross = crosscheck(kind).expect("the compliant drive has a motor encoder");
    let span = cross.span_counts;
    let (mut caught, mut by_crosscheck, mut still) = (0, 0, 0);
    let (mut onset, mut moved) = (Vec::new(), 0i64);
    for _ in 0..300 {
        let one = random_move(&mut rng);
        let controller = random_controller(&mut rng);
        let at = rng.random_range(1..1400);
        let run = run_monitored(
            &model,
            Some(&cross),
            kind,
            controller,
            &one,
            Some(Fault::StuckEncoder),
            at,
        );
        match run.fault {
            Some((tick, cause)) => {
                assert!(
                    tick >= at,
                    "{controller}: fault at {tick} before the freeze at {at}"
                );
                let travel = travel(&run.true_counts, at, tick);
                // The detecting reading may be one period's motion past the span.
                let step = run.true_counts[tick as usize]
                    - run.true_counts[(tick as usize).saturating_sub(1)];
                assert!(
                    travel as f64 <= span + step.abs() as f64 + 1.0,
                    "{controller} frozen at {at}: {travel} counts unseen (span {span:.1})"
                );
                if cause == FaultCause::Implausible(Implausibility::EncodersDisagree) {
                    by_crosscheck += 1;
                }
                onset.push(tick - at);
                moved = moved.max(travel);
                caught += 1;
            }
            None => {
                // Never caught: the table must not have travelled the span after the freeze.
                let travel = travel(&run.true_counts, at, run.true_counts.len() as u32 - 1);
                assert!(
                    (travel as f64) < span + 1.0,
                    "{controller} frozen at {at}: {travel} counts unseen, no fault"
                );
                still += 1;
            }
        }
    }
    // The healthy envelope of random moves of every controller leaves room below S.
    let controllers = Controllers::default().designed_for(&Params::default());
    let mut widest = 0.0f64;
    for i in 0..300 {
        let one = random_move(&mut rng);
        let c = &controllers;
        widest = widest.max(match ControllerKind::ALL[i % 4] {
            ControllerKind::Pd => envelope(&one, &cross, &mut c.pd.build().unwrap()),
            ControllerKind::Fuzzy1 => envelope(&one, &cross, &mut c.fuzzy1.build().unwrap()),
            ControllerKind::Fuzzy2 => envelope(&one, &cross, &mut c.fuzzy2.build().unwrap()),
            ControllerKind::Pdf => envelope(&one, &cross, &mut c.pdf.build().unwrap()),
        });
    }
    println!(
        "frozen wheel encoder, compliant drive with the motor encoder: {caught} caught \
         ({by_crosscheck} by the cross-check), {}, true travel before detection at most \
         {moved} counts (span S = {span:.1}); {still} freezes never travelled S; the widest \
         healthy envelope of 300 moves (all four controllers) {widest:.2} counts",
        onset_summary(&mut onset)
    );
    assert!(
        by_crosscheck > 100,
        "only {by_crosscheck} caught by the cross-check"
    );
    assert!(
        widest < span,
        "a healthy envelope {widest} reached the span {span}"
    );
}

/// The envelope width (counts) of the encoders' difference over the healthy move `one` of
/// `controller` on the default compliant drive.
fn envelope<C: twinworm::control::Controller<f64>>(
    one: &Move,
    cross: &twinworm::control::crosscheck::Encoders<f64>,
    controller: &mut C,
) -> f64 {
    let mut plant = compliant::Plant::new(compliant::Params::default(), one.seed).unwrap();
    one.place(&mut plant);
    let mut sim = Sim::new(plant);
    let mut check = twinworm::control::crosscheck::CrossCheck::new(cross).unwrap();
    let mut probe = Probe {
        hw: &mut sim,
        check: &mut check,
    };
    let run = one.drive(
        &mut probe,
        controller,
        &mut Commands::default(),
        Options {
            supervisor: supervisor(&bounds(Kind::Compliant), None),
            fault: None,
        },
    );
    assert_eq!(run.fault, None, "{one:?}");
    check.width_counts()
}

/// Passes a simulator through and feeds both of its encoders to a cross-check (outside the
/// supervisor, to measure the envelope of a healthy move).
struct Probe<'a, P> {
    hw: &'a mut Sim<P>,
    check: &'a mut twinworm::control::crosscheck::CrossCheck,
}

impl<P: Simulator> ErrorType for Probe<'_, P> {
    type Error = <Sim<P> as ErrorType>::Error;
}

impl<P: Simulator> Hardware<f64> for Probe<'_, P> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        let wheel = Hardware::<f64>::read_counts(self.hw)?;
        if let Some(Ok(motor)) = Hardware::<f64>::read_motor_counts(self.hw) {
            let _ = self.check.check(wheel, motor);
        }
        Ok(wheel)
    }
    fn write_torque(&mut self, torque_nm: f64) -> Result<(), Self::Error> {
        self.hw.write_torque(torque_nm)
    }
}

impl<P: Simulator> Disturb for Probe<'_, P> {
    fn disturb(&mut self, d: Disturbance) {
        self.hw.disturb(d);
    }
}

#[test]
fn a_reversed_motor_is_caught_within_eight_ticks_of_torque_above_the_local_l2() {
    let mut rng = SmallRng::seed_from_u64(0x2E_7E25);
    for kind in KINDS {
        let model = bounds(kind);
        let (mut worst, mut caught) = (0usize, 0);
        let mut onset = Vec::new();
        let mut moved = 0i64;
        for _ in 0..300 {
            let one = random_move(&mut rng);
            let controller = random_controller(&mut rng);
            let at = rng.random_range(0..1400);
            let run = run_faulty(kind, controller, &one, Some(Fault::ReversedMotor), at);
            let pushed = guaranteed(&model, &run, at as usize, &[8]);
            match run.fault {
                Some((tick, cause)) => {
                    assert!(
                        tick >= at,
                        "{kind:?} {controller}: fault at {tick} before the reversal at {at}"
                    );
                    assert!(matches!(cause, FaultCause::Implausible(_)), "{cause:?}");
                    if let Some((start, end)) = pushed {
                        assert!(
                            tick as usize <= end,
                            "{kind:?} {controller} reversed at {at}: window {start}..{end}, caught at {tick}"
                        );
                        worst = worst.max(tick as usize - start.min(tick as usize));
                    }
                    onset.push(tick - at);
                    moved = moved.max(travel(&run.true_counts, at, tick));
                    caught += 1;
                }
                None => assert!(
                    pushed.is_none(),
                    "{kind:?} {controller} reversed at {at}: 8 ticks above the local L2, no fault"
                ),
            }
        }
        println!(
            "reversed motor, {kind:?}: {caught} caught, worst {worst} ticks after 8 ticks above \
             the local L2 began (global L2 {:.2} N·m); {}, true travel before detection at most \
             {moved} counts",
            model.levels()[2],
            onset_summary(&mut onset)
        );
        assert!(worst <= 8, "{kind:?}: worst latency {worst}");
        assert!(
            caught > 100,
            "{kind:?}: only {caught} reversals were ever pushed"
        );
    }
}

/// A freeze while the table moves hides that period's step: a jump of minus the step, so it
/// is caught in its tick once the step reaches `least_caught_jump` (5 counts on the rigid
/// table). Freezes during the moves' first 80 ticks, where the table travels.
#[test]
fn a_freeze_while_the_table_moves_fast_is_caught_in_its_tick() {
    let mut rng = SmallRng::seed_from_u64(0xFA57);
    let model = bounds(Kind::Rigid);
    let least = model.least_caught_jump().ceil() as i64;
    let (mut fast, mut slow_caught, mut slowest) = (0, 0, i64::MAX);
    for _ in 0..300 {
        let one = random_move(&mut rng);
        let controller = random_controller(&mut rng);
        let at = rng.random_range(2..80);
        let run = run_faulty(Kind::Rigid, controller, &one, Some(Fault::StuckEncoder), at);
        let k = at as usize;
        let hidden = run.true_counts[k] - run.true_counts[k - 1];
        let in_tick = run.fault.map(|(tick, _)| tick) == Some(at);
        if hidden.abs() >= least {
            assert!(
                in_tick,
                "{controller}: frozen at {at} hiding a step of {hidden} counts: {:?}",
                run.fault
            );
            fast += 1;
        } else if in_tick {
            slow_caught += 1;
            slowest = slowest.min(hidden.abs());
        }
    }
    println!(
        "freeze at speed, Rigid: {fast} freezes hid a step of at least {least} counts, all caught \
         in their tick; {slow_caught} slower ones were caught in their tick too (steps down to \
         {slowest} counts)"
    );
    assert!(fast > 100, "only {fast} freezes at speed");
}

#[test]
fn an_impossible_jump_is_caught_in_its_tick() {
    let mut rng = SmallRng::seed_from_u64(0x70_3B);
    for kind in KINDS {
        let model = bounds(kind);
        // Guaranteed: |s| ≥ T²/(Jq)·(W_T + 2T_s⁺) + 4 + 8(ε + ν), see the monitor's docs.
        let reach = model.reach_counts();
        let least = model.least_caught_jump().ceil() as i64;
        let mut caught = 0;
        for _ in 0..300 {
            let one = random_move(&mut rng);
            let controller = random_controller(&mut rng);
            let at = rng.random_range(2..1400);
            let size =
                rng.random_range(least..least + 300) * if rng.random_bool(0.5) { 1 } else { -1 };
            let run = run_faulty(kind, controller, &one, Some(Fault::EncoderJump(size)), at);
            assert_eq!(
                run.fault,
                Some((at, FaultCause::Implausible(Implausibility::Jump))),
                "{kind:?} {controller} jump {size} at {at}"
            );
            caught += 1;
        }
        println!(
            "jump, {kind:?}: {caught} of {caught} caught in their tick, sizes >= {least} counts \
             (one-period reach {reach:.2} counts)"
        );
        if kind == Kind::Rigid {
            assert!(least <= 10, "{least} counts");
        }
    }
}

/// The identification's error against the true static friction, measured: the largest
/// `T_s,true(θ) − T_s,identified(θ)` over a revolution (10⁵ points) for each worm, on the
/// noisy table the identification tests use and on the noiseless one, against the allowance
/// the laboratory gives the monitor.
#[test]
fn the_profile_allowance_covers_the_identification_error() {
    use twinworm::lab::identify;
    use twinworm::plant::Worm;
    for (noise, seed) in [(0.5, 7), (0.0, 1), (0.5, 3)] {
        let mut truth = Params::default();
        truth.encoder.noise = noise;
        let id =
            identify::run_on_sim(&truth, seed, &identify::Config::for_plant(&truth), None).unwrap();
        let design = id.model.to_params(&truth).unwrap();
        let allowance = monitor_model(&design)
            .breakaway_profile
            .map(|p| p.profile_error)
            .unwrap_or(0.0);
        let mut worst = [f64::NEG_INFINITY; 2];
        for (i, worm) in [Worm::A, Worm::B].into_iter().enumerate() {
            for k in 0..100_000 {
                let th = core::f64::consts::TAU * f64::from(k) / 1e5;
                let e = truth.friction.static_friction(worm, th)
                    - design.friction.static_friction(worm, th);
                worst[i] = worst[i].max(e);
            }
        }
        println!(
            "identification (noise {noise}, seed {seed}): true − identified static friction at most \
             {:.3} N·m (worm A), {:.3} N·m (worm B); allowance {allowance:.3} N·m",
            worst[0], worst[1]
        );
        assert!(allowance > 0.0);
        assert!(
            worst.iter().all(|&e| e <= allowance),
            "{worst:?} vs {allowance}"
        );
    }
}

/// Every valid design gives a valid monitor: the variation at its largest (0.5, so
/// `v⁺ = 2.5`), a noisy encoder, another wheel resolution, harmonics with large phases.
#[test]
fn the_laboratory_bounds_of_any_valid_design_are_valid() {
    let mut designs = vec![Params::default()];
    let mut p = Params::default();
    p.friction.variation = 0.5;
    p.encoder.noise = 3.0;
    designs.push(p);
    let mut p = Params::default();
    p.encoder.counts_per_rev = 4096;
    let odd = twinworm::plant::Profile::new(2.0, [twinworm::plant::Harmonic::new(7, 1.5, 1e5)]);
    p.friction.worm_a.static_friction = odd;
    p.friction.worm_a.dynamic_friction = odd.scaled(0.8);
    designs.push(p);
    for design in designs {
        design.validate().unwrap();
        let model = monitor_model(&design);
        assert!(Monitor::new(&model).is_ok(), "{model:?}");
        let compliant = Bounds {
            compliance_counts: PlantModel::COMPLIANT.compliance_counts(&design),
            ..model
        };
        assert!(Monitor::new(&compliant).is_ok(), "{compliant:?}");
    }
}
