//! The measured response at the excited lines: the DFT of the count differences and of the
//! torque, each line's noise from its unexcited neighbours, and the dead band from the plain
//! sweeps.

use super::super::{
    IdentifyError,
    trace::{SegmentKind, Trace},
};
use super::{DriveConfig, experiment::lines};
use core::f64::consts::TAU;
use nalgebra::Complex;

/// The measured response at the excited lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Line frequencies, rad/s.
    pub omega: Vec<f64>,
    /// DFT of the wheel's count differences, rad.
    pub dy: Vec<Complex<f64>>,
    /// DFT of the torque, N·m.
    pub u: Vec<Complex<f64>>,
    /// Noise of `dy` at each line (from the neighbouring bins), rad.
    pub sigma: Vec<f64>,
    /// DFT of the motor encoder's count differences (wheel-side rad) and its noise, per
    /// line; empty without a motor encoder.
    pub motor: Vec<(Complex<f64>, f64)>,
}

fn dft(x: &[f64], bin: usize) -> Complex<f64> {
    let n = x.len() as f64;
    let w = -TAU / n;
    // Recurrence-free: exact angles (bins times index modulo the length).
    let len = x.len();
    x.iter()
        .enumerate()
        .map(|(k, &v)| {
            let a = w * ((bin * k) % len) as f64;
            Complex::new(v * a.cos(), v * a.sin())
        })
        .sum()
}

/// The line `bin` of the differences `dy` and its noise: the RMS of the six neighbouring,
/// unexcited bins.
fn line(dy: &[f64], bin: usize) -> (Complex<f64>, f64) {
    let neighbours: Vec<f64> = [1usize, 2, 3]
        .iter()
        .flat_map(|&d| [bin - d, bin + d])
        .map(|b| dft(dy, b).norm_sqr())
        .collect();
    let sigma = (neighbours.iter().sum::<f64>() / neighbours.len() as f64).sqrt();
    (dft(dy, bin), sigma.max(1e-30))
}

/// Differences of successive readings, times `q` (rad).
fn differences(readings: &[i64], q: f64) -> Vec<f64> {
    readings
        .windows(2)
        .map(|w| (w[1] - w[0]) as f64 * q)
        .collect()
}

/// The response of the first sweep segment of `trace` (see the module docs), with the motor
/// channel when the trace has motor readings and `drive` their resolution.
pub fn response(trace: &Trace, drive: &DriveConfig) -> Result<Response, IdentifyError> {
    drive.validate()?;
    let seg = trace
        .segments
        .iter()
        .find(|s| matches!(s.kind, SegmentKind::Sweep { .. }))
        .ok_or(IdentifyError::Fit("no multisine sweep in the record"))?;
    let (q, t) = (trace.rad_per_count, trace.period);
    let readings = trace.readings(seg);
    let torques = trace.torques(seg);
    let n = torques.len();
    if readings.len() != n + 1 || n < drive.multisine_len {
        return Err(IdentifyError::Fit("the multisine sweep is incomplete"));
    }
    let periods = n / drive.multisine_len;
    let dy = differences(readings, q);
    let motor = match trace.motor_rad_per_count {
        Some(qm) if !trace.motor_counts.is_empty() => {
            let m = trace.motor_readings(seg);
            if m.len() != readings.len() {
                return Err(IdentifyError::Fit("the motor readings are incomplete"));
            }
            Some(differences(m, qm))
        }
        Some(_) => {
            return Err(IdentifyError::Fit(
                "a motor encoder is configured but the record has no motor readings",
            ));
        }
        None => None,
    };
    let mut out = Response {
        omega: Vec::new(),
        dy: Vec::new(),
        u: Vec::new(),
        sigma: Vec::new(),
        motor: Vec::new(),
    };
    for h in lines(drive.multisine_len, t) {
        let bin = h * periods;
        let (y, sigma) = line(&dy, bin);
        out.omega.push(TAU * bin as f64 / (n as f64 * t));
        out.dy.push(y);
        out.u.push(dft(torques, bin));
        out.sigma.push(sigma);
        if let Some(dr) = &motor {
            out.motor.push(line(dr, bin));
        }
    }
    Ok(out)
}

/// The full dead band `2b` from the plain sweeps at `+v` and `−v` (rad), see the module docs:
/// `2b = ⟨Δ⟩₊ − ⟨Δ⟩₋ − (⟨u⟩₊ − ⟨u⟩₋)/k₁` with `Δ = θ_m − θ_w` the motor reading (at the
/// wheel) less the wheel reading and `u` the torque, averaged over each sweep. `None` without
/// motor readings or without both sweeps.
pub fn dead_band(trace: &Trace, motor_rad_per_count: f64, shaft_stiffness: f64) -> Option<f64> {
    if trace.motor_counts.len() != trace.counts.len() {
        return None;
    }
    // The first sweep carries the multisine; the plain sweeps follow it.
    let mut plain = trace
        .segments
        .iter()
        .filter(|s| matches!(s.kind, SegmentKind::Sweep { .. }))
        .skip(1);
    let mut mean = |want_positive: bool| -> Option<(f64, f64)> {
        let seg = plain.find(|s| match s.kind {
            SegmentKind::Sweep { velocity } => (velocity > 0.0) == want_positive,
            _ => false,
        })?;
        let (c, m, u) = (
            trace.readings(seg),
            trace.motor_readings(seg),
            trace.torques(seg),
        );
        let n = u.len();
        if n == 0 || c.len() < n || m.len() < n {
            return None;
        }
        let offset = c[..n]
            .iter()
            .zip(&m[..n])
            .map(|(&c, &m)| m as f64 * motor_rad_per_count - c as f64 * trace.rad_per_count)
            .sum::<f64>()
            / n as f64;
        Some((offset, u.iter().sum::<f64>() / n as f64))
    };
    let (forward, backward) = (mean(true)?, mean(false)?);
    let width = forward.0 - backward.0 - (forward.1 - backward.1) / shaft_stiffness;
    width.is_finite().then_some(width.max(0.0))
}
