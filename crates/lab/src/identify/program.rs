//! The identification's experiments as sequences of real-time jobs on a [`Rig`], and the
//! [`Recorder`] that keeps their record.
//!
//! Each experiment decides, between jobs, what to run next from what the last one ended at
//! (its [`Outcome::last`] reading); every period of every job is recorded into the
//! [`Trace`], cut into segments by job and by phase. The jobs themselves run where the rig
//! runs them: in this process or on a board. See [`super`] for what each experiment measures.

use super::{
    Config, IdentifyError, SegmentKind, Trace, TraceLog,
    compliance::{self, DriveConfig},
    trace::Segment,
};
use crate::rig::{Rig, RigError};
use core::f64::consts::{PI, TAU};
use twinworm_control::{
    job::{End, Job, Outcome},
    pdf,
    primitive::{
        Breakaway, Failure, Hold, Line, Multisine, Position, Pulse, Reading, Track, TrackPhase,
    },
    supervisor::FaultCause,
};
use twinworm_plant::Profile;

/// Keeps the record of a run of jobs on a rig: the periods, cut into labelled segments.
pub(crate) struct Recorder<'r, 'l> {
    rig: &'r mut dyn Rig,
    log: Option<&'l mut dyn TraceLog>,
    pub(crate) trace: Trace,
    kind: SegmentKind,
    start: u64,
    /// The reading the last job ended on (where the next one starts).
    last: Option<Reading>,
}

impl<'r, 'l> Recorder<'r, 'l> {
    pub(crate) fn new(
        rig: &'r mut dyn Rig,
        config: &Config,
        log: Option<&'l mut dyn TraceLog>,
    ) -> Self {
        Self {
            rig,
            log,
            trace: Trace {
                period: config.period,
                rad_per_count: config.rad_per_count,
                motor_rad_per_count: config.motor_rad_per_count,
                ..Trace::default()
            },
            kind: SegmentKind::Other,
            start: 0,
            last: None,
        }
    }

    fn now(&self) -> u64 {
        self.trace.counts.len() as u64
    }

    /// Ends the current segment (if it has periods) and starts one of `kind`.
    fn segment(&mut self, kind: SegmentKind) -> Result<(), IdentifyError> {
        let len = self.now() - self.start;
        if len > 0 {
            let seg = Segment {
                index: self.trace.segments.len() as u32,
                kind: self.kind,
                start: self.start,
                len,
            };
            self.trace.segments.push(seg);
            if let Some(log) = self.log.as_mut() {
                log.segment(&seg).map_err(IdentifyError::Log)?;
            }
        }
        self.kind = kind;
        self.start = self.now();
        Ok(())
    }

    /// Runs `job`; each of its phases is a segment of kind `kinds(phase)`. A job that
    /// cannot be carried out, or that a fault stopped, is an error.
    fn run(
        &mut self,
        job: &Job,
        kinds: &dyn Fn(u8) -> SegmentKind,
    ) -> Result<Outcome<f64>, IdentifyError> {
        self.run_or(job, kinds, &|_| None)
    }

    /// [`Recorder::run`] with the message of a primitive's failure from `describe` where it
    /// gives one.
    fn run_or(
        &mut self,
        job: &Job,
        kinds: &dyn Fn(u8) -> SegmentKind,
        describe: &dyn Fn(Failure) -> Option<String>,
    ) -> Result<Outcome<f64>, IdentifyError> {
        let mut phase: Option<u8> = None;
        let mut failed: Option<IdentifyError> = None;
        let Self {
            rig,
            log,
            trace,
            kind,
            start,
            ..
        } = self;
        let outcome = rig.run(job, &mut |s| {
            if failed.is_some() {
                return;
            }
            if phase != Some(s.phase) {
                phase = Some(s.phase);
                let now = trace.counts.len() as u64;
                let len = now - *start;
                if len > 0 {
                    let seg = Segment {
                        index: trace.segments.len() as u32,
                        kind: *kind,
                        start: *start,
                        len,
                    };
                    trace.segments.push(seg);
                    if let Some(log) = log.as_mut()
                        && let Err(e) = log.segment(&seg)
                    {
                        failed = Some(IdentifyError::Log(e));
                        return;
                    }
                }
                *kind = kinds(s.phase);
                *start = now;
            }
            let index = trace.counts.len() as u64;
            trace.counts.push(s.reading.counts);
            trace.motor_counts.extend(s.reading.motor);
            trace.torque.push(s.torque);
            if let Some(log) = log.as_mut() {
                let segment = trace.segments.len() as u32;
                if let Err(e) =
                    log.tick(index, segment, s.reading.counts, s.reading.motor, s.torque)
                {
                    failed = Some(IdentifyError::Log(e));
                }
            }
        });
        let outcome = outcome.map_err(rig_error)?;
        if let Some(e) = failed {
            return Err(e);
        }
        self.last = Some(outcome.last);
        match outcome.end {
            End::Completed => Ok(outcome),
            End::Failed(why) => Err(IdentifyError::Experiment(
                describe(why).unwrap_or_else(|| self.failure(why)),
            )),
            End::Fault(FaultCause::Hardware(kind)) => Err(IdentifyError::Hardware(kind)),
            End::Fault(cause) => Err(IdentifyError::Experiment(format!(
                "the table stopped: {cause}"
            ))),
            End::Beyond { counts } => Err(IdentifyError::Experiment(format!(
                "an encoder read {counts} counts, beyond the ±2^52 the identification accepts"
            ))),
        }
    }

    /// The message of a primitive that could not be carried out.
    fn failure(&self, why: Failure) -> String {
        let q = self.trace.rad_per_count;
        match why {
            Failure::NoTravel { from } => format!(
                "a pulse from {:.4} rad did not travel its distance in its time",
                from as f64 * q
            ),
            Failure::NoBreakaway { at } => format!(
                "no breakaway up to {:.1} N·m at {:.4} rad",
                0.95 * self.rig.setup().torque_limit,
                at * q
            ),
            Failure::NoSlide { at } => {
                format!("the wheel does not slide on at {:.4} rad", at as f64 * q)
            }
        }
    }

    /// The reading the last job ended on.
    fn last(&self) -> Result<i64, IdentifyError> {
        self.last
            .map(|r| r.counts)
            .ok_or_else(|| IdentifyError::Experiment("no reading yet".into()))
    }

    /// `ticks` periods at zero torque, one segment.
    fn hold(&mut self, ticks: u32) -> Result<(), IdentifyError> {
        self.run(&Job::Hold(Hold { ticks }), &|_| SegmentKind::Other)
            .map(|_| ())
    }

    /// Marks the end of an experiment in the log.
    pub(crate) fn checkpoint(&mut self) -> Result<(), IdentifyError> {
        self.segment(SegmentKind::Other)?;
        if let Some(log) = self.log.as_mut() {
            log.checkpoint().map_err(IdentifyError::Log)?;
        }
        Ok(())
    }

    /// Stops the table and returns the record.
    pub(crate) fn finish(mut self) -> Result<Trace, IdentifyError> {
        self.segment(SegmentKind::Other)?;
        self.rig.stop().map_err(rig_error)?;
        if let Some(log) = self.log.as_mut() {
            log.checkpoint().map_err(IdentifyError::Log)?;
        }
        Ok(self.trace)
    }

    pub(crate) fn period(&self) -> f64 {
        self.trace.period
    }

    pub(crate) fn rad_per_count(&self) -> f64 {
        self.trace.rad_per_count
    }

    pub(crate) fn torque_limit(&self) -> f64 {
        self.rig.setup().torque_limit
    }
}

fn rig_error(e: RigError) -> IdentifyError {
    match e {
        RigError::Hardware(kind) => IdentifyError::Hardware(kind),
        other => IdentifyError::Experiment(other.to_string()),
    }
}

/// Experiment 1: pairs of torque pulses of the two amplitudes, at `positions` starts, both
/// directions; each pulse is braked and the wheel brought back to the pair's start.
pub(crate) fn inertia_pulses(
    r: &mut Recorder<'_, '_>,
    config: &Config,
) -> Result<(), IdentifyError> {
    let p = &config.pulse;
    let q = r.rad_per_count();
    r.segment(SegmentKind::Other)?;
    r.hold(50)?;
    let origin = r.last()?;
    let travel = (p.travel / q).ceil() as i64;
    let max_ticks = (p.max_duration / r.period()).ceil() as u32;
    let spacing = (TAU / f64::from(p.positions) / q).round() as i64;
    let brake = p.amplitudes[1];
    let mut pair = 0;
    for position in 0..p.positions {
        let start = origin + i64::from(position) * spacing;
        for direction in [1.0f64, -1.0] {
            for amplitude in p.amplitudes {
                let goto = Position::to(start, config.inertia_guess, r.period());
                r.run(&Job::Position(goto), &|_| SegmentKind::Other)?;
                let pulse = Pulse {
                    torque: direction * amplitude,
                    travel,
                    max_ticks,
                    brake,
                    hold_ticks: 50,
                };
                let kind = SegmentKind::Pulse {
                    pair,
                    amplitude: direction * amplitude,
                };
                let timeout = |why| match why {
                    Failure::NoTravel { from } => Some(format!(
                        "a {:.1} N·m pulse from {:.4} rad did not travel {} rad in {} s: is the table free to turn?",
                        direction * amplitude,
                        from as f64 * q,
                        p.travel,
                        p.max_duration
                    )),
                    _ => None,
                };
                r.run_or(
                    &Job::Pulse(pulse),
                    &|phase| if phase == 0 { kind } else { SegmentKind::Other },
                    &timeout,
                )?;
            }
            pair += 1;
        }
    }
    r.checkpoint()
}

/// Experiment 2: one sweep per direction at constant velocity, PID tracking with a triple
/// pole designed for `inertia`.
pub(crate) fn sweeps(
    r: &mut Recorder<'_, '_>,
    config: &Config,
    inertia: f64,
) -> Result<(), IdentifyError> {
    let s = &config.sweep;
    let t = r.period();
    let (gains, beta) = tracking(inertia, s.pole, t);
    let ramp = (s.ramp / t).round().max(1.0) as u32;
    let settle = (s.settle / t).round() as u32;
    let measure = (s.revolutions * TAU / s.velocity / t).round() as u32;
    let integral_limit = r.torque_limit() / 2.0;
    for direction in [1.0f64, -1.0] {
        r.segment(SegmentKind::Other)?;
        r.hold(50)?;
        let v = direction * s.velocity;
        let phases = [
            TrackPhase {
                ticks: ramp,
                accel: v / s.ramp,
                excite: false,
            },
            TrackPhase {
                ticks: settle,
                accel: 0.0,
                excite: false,
            },
            TrackPhase {
                ticks: measure,
                accel: 0.0,
                excite: false,
            },
            TrackPhase {
                ticks: ramp,
                accel: -v / s.ramp,
                excite: false,
            },
        ];
        let track = Track::new(gains, inertia, beta, integral_limit, &phases, None);
        r.run(&Job::Track(track), &|phase| {
            if phase == 2 {
                SegmentKind::Sweep { velocity: v }
            } else {
                SegmentKind::Other
            }
        })?;
        r.segment(SegmentKind::Other)?;
        r.hold(200)?;
    }
    r.checkpoint()
}

/// Time constant of the tracking loop's first-order velocity filter, s: well above the loop's
/// bandwidth.
const VELOCITY_FILTER: f64 = 2e-3;

/// The tracking loop's gains (a triple pole at `−pole` for `inertia`) and its velocity
/// filter's coefficient at period `t`.
fn tracking(inertia: f64, pole: f64, t: f64) -> ([f64; 3], f64) {
    let g = pdf::triple_pole_gains(inertia, pole);
    ([g.kp, g.kd, g.ki], 1.0 - (-t / VELOCITY_FILTER).exp())
}

/// The drive identification's multisine (line `m` of amplitude `amplitudes[m]`, N·m, on the
/// lines of `compliance::lines`, Schroeder phases) on top of a constant-velocity PID sweep
/// (`+velocity`), one [`SegmentKind::Sweep`] segment of exactly `periods · multisine_len`
/// periods; then, with `dead_band_legs`, the plain sweeps at `±velocity` of the dead band.
pub(crate) fn multisine_sweep(
    r: &mut Recorder<'_, '_>,
    drive: &DriveConfig,
    inertia: f64,
    amplitudes: &[f64],
    periods: usize,
    dead_band_legs: bool,
) -> Result<(), IdentifyError> {
    let t = r.period();
    let n = drive.multisine_len;
    let harmonics = compliance::lines(n, t);
    let count = harmonics.len() as f64;
    let lines: Vec<Line> = harmonics
        .iter()
        .enumerate()
        .map(|(i, &h)| Line {
            harmonic: h as u16,
            amplitude: amplitudes.get(i).copied().unwrap_or(0.0),
            phase: -PI * (i * (i + 1)) as f64 / count,
        })
        .collect();
    let ramp = (drive.settle / 2.0 / t).round().max(1.0) as u32;
    let len = n as u32;
    let settle = ramp + len; // one multisine period of transient before measuring
    let measure = periods as u32 * len;
    let integral_limit = r.torque_limit() / 2.0;
    r.segment(SegmentKind::Other)?;
    r.hold(50)?;
    let v = drive.velocity;
    let accel = v / (f64::from(ramp) * t);
    let phase = |ticks, accel, excite| TrackPhase {
        ticks,
        accel,
        excite,
    };
    let mut phases = vec![
        (SegmentKind::Other, phase(ramp, accel, false)),
        (SegmentKind::Other, phase(ramp, 0.0, false)),
        (SegmentKind::Other, phase(settle, 0.0, true)),
        (
            SegmentKind::Sweep { velocity: v },
            phase(measure, 0.0, true),
        ),
    ];
    if dead_band_legs {
        // The dead-band legs: the multisine's transient dies out, then plain sweeps at +v and
        // at −v, each after a settling stretch.
        let dwell = drive.dead_band_periods.max(1) as u32;
        phases.extend([
            (SegmentKind::Other, phase(ramp, 0.0, false)),
            (SegmentKind::Sweep { velocity: v }, phase(dwell, 0.0, false)),
            (SegmentKind::Other, phase(2 * ramp, -accel, false)),
            (SegmentKind::Other, phase(ramp, 0.0, false)),
            (
                SegmentKind::Sweep { velocity: -v },
                phase(dwell, 0.0, false),
            ),
            (SegmentKind::Other, phase(ramp, accel, false)),
        ]);
    } else {
        phases.push((SegmentKind::Other, phase(ramp, -accel, false)));
    }
    let (gains, beta) = tracking(inertia, drive.pole, t);
    let steps: Vec<TrackPhase> = phases.iter().map(|(_, p)| *p).collect();
    let multisine = Multisine::new(len, &lines);
    let track = Track::new(
        gains,
        inertia,
        beta,
        integral_limit,
        &steps,
        Some(multisine),
    );
    let kinds: Vec<SegmentKind> = phases.iter().map(|(k, _)| *k).collect();
    r.run(&Job::Track(track), &|phase| {
        kinds
            .get(usize::from(phase))
            .copied()
            .unwrap_or(SegmentKind::Other)
    })?;
    r.segment(SegmentKind::Other)?;
    r.hold(200)?;
    r.checkpoint()
}

/// Experiment 3: ramps to breakaway along one revolution per direction. `dynamic` are the
/// identified dynamic profiles of worm A and worm B (the quick ramp's target).
pub(crate) fn breakaways(
    r: &mut Recorder<'_, '_>,
    config: &Config,
    dynamic: [&Profile; 2],
) -> Result<(), IdentifyError> {
    let c = &config.breakaway;
    let (q, t) = (r.rad_per_count(), r.period());
    let spacing = (c.spacing / q).round().max(1.0) as i64;
    let full = (c.revolutions * TAU / q).round() as i64;
    let limit = 0.95 * r.torque_limit();
    for (w, direction) in [(0usize, 1i64), (1, -1)] {
        r.segment(SegmentKind::Other)?;
        r.hold(100)?;
        let origin = r.last()?;
        let test = Breakaway {
            direction: direction as i8,
            rest_ticks: c.rest_ticks,
            dynamic: *dynamic[w],
            start_fraction: c.start_fraction,
            quick_ticks: 20,
            ramp_step: c.ramp_rate * t,
            motion_counts: c.motion_counts,
            torque_limit: limit,
            spacing,
            boost: 0.3 * dynamic[w].mean().abs().max(1.0),
            stop_ticks: c.stop_ticks,
        };
        let kind = SegmentKind::Breakaway {
            direction: direction as i8,
            rest: c.rest_ticks,
        };
        let mut tests = 0;
        while direction * (r.last()? - origin) < full && tests < c.max_tests {
            tests += 1;
            r.run(&Job::Breakaway(test), &|phase| {
                if phase == 0 { kind } else { SegmentKind::Other }
            })?;
        }
        r.checkpoint()?;
    }
    Ok(())
}

/// The drive identification with its motor encoder, as jobs on `rig`: the pilot (a flat
/// multisine, not logged: it only places the first mode), then the shaped run with the
/// dead-band legs (logged), analysed by `compliance::analyze_drive`. Without a motor encoder,
/// one flat run of `multisine_periods`.
pub(crate) fn identify_drive(
    rig: &mut dyn Rig,
    config: &Config,
    drive: &DriveConfig,
    inertia: f64,
    log: Option<&mut dyn TraceLog>,
) -> Result<compliance::DriveEstimate, IdentifyError> {
    config.validate()?;
    drive.validate()?;
    let mut log = log;
    if let Some(l) = log.as_deref_mut() {
        l.begin_drive().map_err(IdentifyError::Log)?;
    }
    let flat = vec![drive.amplitude; compliance::lines(drive.multisine_len, config.period).len()];
    let run_with = |rig: &mut dyn Rig,
                    log: Option<&mut dyn TraceLog>,
                    amplitudes: &[f64],
                    periods: usize,
                    legs: bool| {
        let mut r = Recorder::new(rig, config, log);
        let run = multisine_sweep(&mut r, drive, inertia, amplitudes, periods, legs);
        let trace = r.finish();
        run?;
        trace
    };
    if config.motor_rad_per_count.is_none() {
        let trace = run_with(rig, log, &flat, drive.multisine_periods, false)?;
        return compliance::analyze_drive(&trace, inertia, drive);
    }
    let pilot = run_with(rig, None, &flat, drive.pilot_periods, false)?;
    let first_mode = compliance::fit_chain(&pilot, inertia, drive)?
        .chain
        .modes()
        .0;
    if !(first_mode.is_finite() && first_mode > 0.0) {
        return Err(IdentifyError::Fit("the pilot run found no first mode"));
    }
    let amplitudes = compliance::shaped_amplitudes(drive, config.period, first_mode);
    let trace = run_with(rig, log, &amplitudes, drive.shaped_periods, true)?;
    compliance::analyze_drive(&trace, inertia, drive)
}
