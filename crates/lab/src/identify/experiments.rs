//! The three identification experiments, driven one period at a time through [`Bench`].
//!
//! Positioning between tests uses a plain PD loop (`ωn = 100 rad/s`, critically damped for the
//! inertia it is given); where the wheel stops short of its target does not matter, because
//! every analysis measures from where each test actually started.

use super::{Config, IdentifyError, trace::Bench, trace::SegmentKind, tracking::Tracking};
use core::f64::consts::TAU;
use twinworm_control::hw::Hardware;
use twinworm_plant::Profile;

/// Natural frequency of the positioning PD, rad/s.
const POSITION_OMEGA: f64 = 100.0;
/// Periods of a still window: the wheel is at rest when the reading moved by at most
/// `STILL_BAND` counts over it.
const STILL_WINDOW: usize = 20;
const STILL_BAND: i64 = 6;
/// Fastest approach of a positioning move, rad/s.
const MAX_SPEED: f64 = 2.0;

/// Moves to `target` (counts) with a PD for `inertia`; returns when still (or after 3 s).
/// The table ends at rest, held by friction, with zero torque.
fn goto<H: Hardware<f64> + ?Sized>(
    b: &mut Bench<'_, '_, H>,
    target: i64,
    inertia: f64,
) -> Result<(), IdentifyError> {
    b.segment(SegmentKind::Other)?;
    let (q, t) = (b.rad_per_count(), b.period());
    let kp = inertia * POSITION_OMEGA * POSITION_OMEGA;
    let kd = 2.0 * inertia * POSITION_OMEGA;
    let mut history: Vec<i64> = Vec::new();
    let max_ticks = (3.0 / t).round() as usize;
    for k in 0..max_ticks {
        let c = b.read()?;
        let v = history.last().map_or(0.0, |&p| (c - p) as f64 * q / t);
        history.push(c);
        // PD with the approach speed limited: `Kd·(clamp(Kp/Kd·e, ±v_max) − ω̂)`.
        let wanted = (kp / kd * (target - c) as f64 * q).clamp(-MAX_SPEED, MAX_SPEED);
        b.write(kd * (wanted - v))?;
        if k >= 2 * STILL_WINDOW {
            let w = &history[history.len() - STILL_WINDOW..];
            let (lo, hi) = w
                .iter()
                .fold((i64::MAX, i64::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            if hi - lo <= STILL_BAND {
                break;
            }
        }
    }
    b.hold_zero(20)
}

/// Experiment 1: pairs of torque pulses of the two amplitudes, at `positions` starts, both
/// directions; each pulse is braked and the wheel brought back to the pair's start.
pub(super) fn inertia_pulses<H: Hardware<f64> + ?Sized>(
    b: &mut Bench<'_, '_, H>,
    config: &Config,
) -> Result<(), IdentifyError> {
    let p = &config.pulse;
    let q = b.rad_per_count();
    b.segment(SegmentKind::Other)?;
    b.hold_zero(50)?;
    let origin = b.read()?;
    let travel = (p.travel / q).ceil() as i64;
    let max_ticks = (p.max_duration / b.period()).ceil() as u32;
    let spacing = (TAU / f64::from(p.positions) / q).round() as i64;
    let brake = p.amplitudes[1];
    let mut pair = 0;
    for position in 0..p.positions {
        let start = origin + i64::from(position) * spacing;
        for direction in [1.0f64, -1.0] {
            for amplitude in p.amplitudes {
                goto(b, start, config.inertia_guess)?;
                let c0 = b.read()?;
                b.segment(SegmentKind::Pulse {
                    pair,
                    amplitude: direction * amplitude,
                })?;
                let mut ticks = 0;
                loop {
                    let c = b.read()?;
                    if direction * (c - c0) as f64 >= travel as f64 {
                        break;
                    }
                    if ticks >= max_ticks {
                        return Err(IdentifyError::Experiment(format!(
                            "a {:.1} N·m pulse from {:.4} rad did not travel {} rad in {} s: is the table free to turn?",
                            direction * amplitude,
                            c0 as f64 * q,
                            p.travel,
                            p.max_duration
                        )));
                    }
                    b.write(direction * amplitude)?;
                    ticks += 1;
                }
                // Brake until the counts stop advancing, then let friction hold the wheel.
                b.segment(SegmentKind::Other)?;
                let mut last = b.read()?;
                for _ in 0..max_ticks {
                    b.write(-direction * brake)?;
                    let c = b.read()?;
                    if direction * (c - last) as f64 <= 0.0 {
                        break;
                    }
                    last = c;
                }
                b.hold_zero(50)?;
            }
            pair += 1;
        }
    }
    b.checkpoint()
}

/// Experiment 2: one sweep per direction at constant velocity, PID tracking with a triple
/// pole designed for `inertia`.
pub(super) fn sweeps<H: Hardware<f64> + ?Sized>(
    b: &mut Bench<'_, '_, H>,
    config: &Config,
    inertia: f64,
) -> Result<(), IdentifyError> {
    let s = &config.sweep;
    let (q, t) = (b.rad_per_count(), b.period());
    let ramp = (s.ramp / t).round().max(1.0) as u32;
    let settle = (s.settle / t).round() as u32;
    let measure = (s.revolutions * TAU / s.velocity / t).round() as u32;
    let integral_limit = b.torque_limit() / 2.0;
    for direction in [1.0f64, -1.0] {
        b.segment(SegmentKind::Other)?;
        b.hold_zero(50)?;
        let mut tracking = Tracking::new(inertia, s.pole, q, t, integral_limit, b.read()?);
        let v = direction * s.velocity;
        let phases = [
            (SegmentKind::Other, ramp, v / s.ramp),
            (SegmentKind::Other, settle, 0.0),
            (SegmentKind::Sweep { velocity: v }, measure, 0.0),
            (SegmentKind::Other, ramp, -v / s.ramp),
        ];
        for (kind, ticks, accel) in phases {
            b.segment(kind)?;
            for _ in 0..ticks {
                let c = b.read()?;
                b.write(tracking.command(c, accel))?;
            }
        }
        b.segment(SegmentKind::Other)?;
        b.hold_zero(200)?;
    }
    b.checkpoint()
}

/// Experiment 3: ramps to breakaway along one revolution per direction. `dynamic` are the
/// identified dynamic profiles of worm A and worm B (the quick ramp's target).
pub(super) fn breakaways<H: Hardware<f64> + ?Sized>(
    b: &mut Bench<'_, '_, H>,
    config: &Config,
    dynamic: [&Profile; 2],
) -> Result<(), IdentifyError> {
    let c = &config.breakaway;
    let (q, t) = (b.rad_per_count(), b.period());
    let spacing = (c.spacing / q).round().max(1.0) as i64;
    let full = (c.revolutions * TAU / q).round() as i64;
    let step = c.ramp_rate * t;
    let quick = 20u32;
    let motion = i64::from(c.motion_counts);
    let limit = 0.95 * b.torque_limit();
    for (w, direction) in [(0usize, 1i64), (1, -1)] {
        let d = direction as f64;
        b.segment(SegmentKind::Other)?;
        b.hold_zero(100)?;
        let origin = b.read()?;
        let mut tests = 0;
        while direction * (b.read()? - origin) < full && tests < c.max_tests {
            tests += 1;
            b.segment(SegmentKind::Breakaway {
                direction: direction as i8,
                rest: c.rest_ticks,
            })?;
            let mut rest_sum = 0i64;
            for _ in 0..c.rest_ticks {
                rest_sum += b.tick(|_| 0.0)?;
            }
            let rest = rest_sum as f64 / f64::from(c.rest_ticks);
            let level = c.start_fraction * dynamic[w].value(rest * q).max(0.0);
            let mut u = 0.0f64;
            let mut k = 0u32;
            let mut moved = 0;
            loop {
                let reading = b.read()?;
                if d * (reading as f64 - rest) >= motion as f64 {
                    moved += 1;
                    if moved >= 2 {
                        break;
                    }
                } else {
                    moved = 0;
                }
                u = if k < quick {
                    level * f64::from(k + 1) / f64::from(quick)
                } else {
                    u + step
                };
                if u > limit {
                    return Err(IdentifyError::Experiment(format!(
                        "no breakaway up to {limit:.1} N·m at {:.4} rad",
                        rest * q
                    )));
                }
                b.write(d * u)?;
                k += 1;
            }
            // Push on by `spacing`, then stop and let the wheel settle.
            b.segment(SegmentKind::Other)?;
            let start = b.read()?;
            let mut boost = 0.3 * dynamic[w].mean().abs().max(1.0);
            let mut best = 0;
            let mut since = 0;
            while direction * (b.read()? - start) < spacing {
                let progress = direction * (b.read()? - start);
                if progress > best {
                    best = progress;
                    since = 0;
                } else {
                    since += 1;
                    if since > 100 {
                        boost *= 2.0;
                        since = 0;
                    }
                }
                if u + boost > limit {
                    return Err(IdentifyError::Experiment(format!(
                        "the wheel does not slide on at {:.4} rad",
                        start as f64 * q
                    )));
                }
                b.write(d * (u + boost))?;
            }
            b.hold_zero(c.stop_ticks)?;
        }
        b.checkpoint()?;
    }
    Ok(())
}
