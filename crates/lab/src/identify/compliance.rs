//! Identification of the compliant drive's added parameters through [`Hardware`]: the
//! stiffnesses, inertia split and dead band of the rotor – shaft – worms – mesh – wheel chain
//! of `twinworm_plant::compliant`, seen through the wheel encoder and, when the hardware has
//! one, the motor-side encoder ([`Hardware::read_motor_counts`]).
//!
//! # Experiment
//!
//! A slow constant-velocity sweep (the PID tracking loop of the friction sweeps, default
//! 0.3 rad/s) keeps every body sliding in one direction, so friction is Coulomb (a constant
//! level plus the profiles' slow ripple, below 15 Hz) and the clutch stays engaged on the
//! control worm: the chain is linear about the operating point. On top of the PID torque a
//! periodic multisine (default 44 lines between 40 and 480 Hz, Schroeder phases, 0.5 N·m each,
//! denser around the first mode) is commanded for a whole number of its periods.
//!
//! # Analysis
//!
//! The measured response is `G_m = DY_m / ((z_m − 1)·U_m)` at each excited line: `DY` the DFT
//! of the count differences (the ramp of the sweep becomes DC), `U` that of the commanded
//! torque, `z_m = e^{iω_m T}`. The noise of each line comes from the neighbouring unexcited
//! bins of `DY`. The model is the exact zero-order-hold discretisation of the linear chain
//! (the model of [`crate::stability`], with the plant's damping law
//! `c = 2ζ·√(k·J_a·J_b/(J_a + J_b))`), `G(z) = C(zI − Φ)⁻¹Γ`, and a Levenberg–Marquardt fit of
//! the weighted complex residuals `(DY_m − (z_m − 1)·G(z_m)·U_m)/σ_m` over the logarithms of
//! `(J_k, k₁, k₂, ζ)` finds the drive, with `J` (the rigid identification's) and `J_r` held.
//!
//! # What the wheel encoder can and cannot tell
//!
//! Undamped, the wheel's response is `1/(J s²·(1 + s²/ω₁²)(1 + s²/ω₂²))`: it depends on the
//! four unknowns `(J_r, J_k, k₁, k₂)` (with `J` known) only through the two mode frequencies.
//! The damping law adds a little more (the modal damping ratios depend on the split), but the
//! Jacobian of the sampled response over `ln(J_r, J_k, k₁, k₂, ζ)` at the defaults has
//! singular values 81, 4.9, 2.1, 0.45 and 1.4e-4: one direction
//! (≈ `0.60·ln J_r − 0.35·ln J_k + 0.02·ln k₁ − 0.72·ln k₂`) is not identifiable at all,
//! whatever the excitation and noise. One quantity must come from outside; this module takes
//! the rotor inertia `J_r` (the motor's data-sheet inertia times the ratio squared, the best
//! known number of the drive) as given, [`DriveConfig::rotor_inertia`]. Then `J_k`, `k₁`,
//! `k₂` and `ζ` are identifiable in principle, but only through the damping law (the weak
//! 0.45 direction). In practice, on the default simulator (0.5 N·m lines, 100 multisine
//! periods, SNR 3–50 per line) the fit determines the first mode `ω₁` to 1 % (1873 and
//! 1870 rad/s noise-free and noisy, against 1884) and `J` from the pulses to 0.3 %, and the
//! fit explains the data to the noise (normalised RMS 1.16 and 0.91); `J_k`, `k₁`, `k₂` come
//! out with relative standard errors of 50 % to 5·10⁴ and are not identified (noise-free:
//! 0.81, 1.4e6, 1.7e5 against 0.5, 5e6, 1e6), nor is `ω₂` reliably (4068 and 4185 against
//! 4222). The second mode (4222 rad/s) is above the Nyquist
//! frequency (3142 rad/s) and appears aliased at `2π/T − ω₂` (2061 rad/s, 328 Hz); the exact
//! sampled model places it, so it is fitted where it appears.
//!
//! Without a motor encoder the dead band is not seen (the clutch stays engaged) and is not
//! identified ([`DriveEstimate::dead_band`] is `None`). In the rigid limit a handover shifts
//! the wheel against the centre of mass by `2b·J_r/J` and the crossing takes `√(4b·J_r/u)`:
//! both give `b·J_r` only, so `b` needs `J_r` from outside as well.
//!
//! # With a motor encoder
//!
//! The rotor's response `θ_r/T` has the high-frequency asymptote `1/(J_r s²)` and, as
//! anti-resonances, the modes of worms and wheel with the rotor held. With `J` known it fixes
//! the split, so the fit frees `J_r` and uses both channels' lines, each weighted by its own
//! noise. The shaft torque swings about ten times a line's amplitude at the first mode, and a
//! flat multisine opens the clutch (3 % of the periods at 0.5 N·m per line): the dead band
//! makes the chain nonlinear and the fit is biased by 5–13 %. So [`identify_drive`] runs a
//! short pilot ([`DriveConfig::pilot_periods`], flat) to place the first mode `ω₁`, then the
//! measured run ([`DriveConfig::shaped_periods`]) with [`DriveConfig::shaped_amplitude`] on
//! every line but those within [`DriveConfig::resonance_band`]`·ω₁`, which get a tenth of it.
//! Two plain sweeps, one each way, then give the dead band ([`dead_band`]). On the default
//! simulator with 0.5 counts of wheel-encoder noise every inertia and stiffness comes out
//! within 5 % and `2b` within 0.1 count (the tests below).

use super::{
    Config, IdentifyError, positive,
    trace::{Bench, SegmentKind, Trace, TraceLog},
};
use core::f64::consts::{PI, TAU};
use nalgebra::{Complex, DMatrix, DVector};
use twinworm_control::hw::Hardware;

/// Parameters of the linear chain (SI at the wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainParams {
    /// Total `J`, kg·m².
    pub inertia: f64,
    /// `J_r`, kg·m².
    pub rotor_inertia: f64,
    /// `J_k`, kg·m².
    pub worm_inertia: f64,
    /// `k₁`, N·m/rad.
    pub shaft_stiffness: f64,
    /// `k₂`, N·m/rad.
    pub mesh_stiffness: f64,
    /// `ζ` per coupling.
    pub damping_ratio: f64,
}

impl ChainParams {
    /// `J_w = J − J_r − J_k`, kg·m².
    pub fn wheel_inertia(&self) -> f64 {
        self.inertia - self.rotor_inertia - self.worm_inertia
    }

    /// The undamped mode frequencies `(ω₁, ω₂)`, rad/s (NaN if invalid).
    pub fn modes(&self) -> (f64, f64) {
        let (jr, jk, jw) = (self.rotor_inertia, self.worm_inertia, self.wheel_inertia());
        let (k1, k2) = (self.shaft_stiffness, self.mesh_stiffness);
        // det(K − λM)/λ = a·λ² − b·λ + c.
        let a = jr * jk * jw;
        let b = k1 * jw * (jr + jk) + k2 * jr * (jk + jw);
        let c = k1 * k2 * self.inertia;
        let d = (b * b - 4.0 * a * c).sqrt();
        (((b - d) / (2.0 * a)).sqrt(), ((b + d) / (2.0 * a)).sqrt())
    }

    /// Sampled (zero-order hold, period `period`) response from the torque to the wheel angle
    /// at `omegas` (rad/s), rad/(N·m). `None` for invalid parameters.
    pub fn sampled_response(&self, period: f64, omegas: &[f64]) -> Option<Vec<Complex<f64>>> {
        self.sampled_responses(period, omegas)
            .map(|g| g.into_iter().map(|[_, wheel]| wheel).collect())
    }

    /// Sampled responses from the torque to `[θ_r, θ_w]` (rotor, wheel) at `omegas` (rad/s),
    /// rad/(N·m): `G(z) = C(zI − Φ)⁻¹Γ` of the exact zero-order-hold discretisation of the
    /// chain. `None` for invalid parameters.
    pub fn sampled_responses(&self, period: f64, omegas: &[f64]) -> Option<Vec<[Complex<f64>; 2]>> {
        let t = period;
        let j = [self.rotor_inertia, self.worm_inertia, self.wheel_inertia()];
        let (k1, k2, z) = (
            self.shaft_stiffness,
            self.mesh_stiffness,
            self.damping_ratio,
        );
        if j.iter()
            .chain(&[k1, k2, t])
            .any(|v| !(v.is_finite() && *v > 0.0))
            || !(z.is_finite() && z >= 0.0)
        {
            return None;
        }
        let red = |a: f64, b: f64| a * b / (a + b);
        let c1 = 2.0 * z * (k1 * red(j[0], j[1])).sqrt();
        let c2 = 2.0 * z * (k2 * red(j[1], j[2])).sqrt();
        let k = [[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]];
        let c = [[c1, -c1, 0.0], [-c1, c1 + c2, -c2], [0.0, -c2, c2]];
        // Time in periods, velocities as ω·T, input as u·T²/J (as in `stability`).
        let mut a = DMatrix::<f64>::zeros(7, 7);
        for i in 0..3 {
            a[(i, 3 + i)] = 1.0;
            for m in 0..3 {
                a[(3 + i, m)] = -k[i][m] * t * t / j[i];
                a[(3 + i, 3 + m)] = -c[i][m] * t / j[i];
            }
        }
        a[(3, 6)] = self.inertia / j[0];
        let e = a.exp();
        let scale = t * t / self.inertia;
        let phi = e.view((0, 0), (6, 6)).map(|v| Complex::new(v, 0.0));
        let gamma = DVector::from_fn(6, |i, _| Complex::new(e[(i, 6)] * scale, 0.0));
        omegas
            .iter()
            .map(|&w| {
                let z = Complex::new((w * t).cos(), (w * t).sin());
                let m = DMatrix::<Complex<f64>>::identity(6, 6) * z - &phi;
                let x = m.lu().solve(&gamma)?;
                (x[0].re.is_finite() && x[2].re.is_finite()).then_some([x[0], x[2]])
            })
            .collect()
    }
}

/// The multisine sweep and the fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct DriveConfig {
    /// Sweep speed, rad/s (default 0.3).
    pub velocity: f64,
    /// Triple pole of the PID tracking loop, rad/s (default 30).
    pub pole: f64,
    /// Time to reach the speed and settle, s (default 1).
    pub settle: f64,
    /// Multisine period, control periods (default 1000: a 1 Hz grid at 1 ms).
    pub multisine_len: usize,
    /// Multisine periods measured (default 100).
    pub multisine_periods: usize,
    /// Amplitude of each line, N·m (default 0.5): every line of the wheel-only run and of
    /// the pilot run of [`identify_drive`].
    pub amplitude: f64,
    /// With a motor encoder: multisine periods of the pilot run that locates the first mode
    /// before the shaped run (default 20).
    pub pilot_periods: usize,
    /// With a motor encoder: amplitude of the shaped run's lines away from the first mode,
    /// N·m (default 1.0; at 2.0 the shaft torque's swing opens the clutch and the fit is
    /// wrong by tens of percent).
    pub shaped_amplitude: f64,
    /// With a motor encoder: multisine periods of the shaped run (default 200).
    pub shaped_periods: usize,
    /// With a motor encoder: the band `[lo, hi]·ω₁` around the pilot's first mode whose
    /// lines the shaped run attenuates (default 0.73–1.33, about 220–400 Hz on the default
    /// drive).
    pub resonance_band: [f64; 2],
    /// The factor on the amplitude of the lines inside [`DriveConfig::resonance_band`]
    /// (default 0.1).
    pub resonance_attenuation: f64,
    /// The rotor inertia `J_r`, kg·m², held in the fit when there is no motor encoder (not
    /// identifiable from the wheel encoder, see the module docs). Default 0.8. With a motor
    /// encoder `J_r` is fitted and this is not used.
    pub rotor_inertia: f64,
    /// Periods of each plain sweep of the dead-band measurement (default 1000).
    pub dead_band_periods: usize,
    /// Starting point of the fit: `J_k` (kg·m²), `k₁`, `k₂` (N·m/rad), `ζ`. Default
    /// (0.4, 3e6, 1.5e6, 0.03): deliberately off the plant's defaults.
    pub start: [f64; 4],
}

impl Default for DriveConfig {
    fn default() -> Self {
        Self {
            velocity: 0.3,
            pole: 30.0,
            settle: 1.0,
            multisine_len: 1000,
            multisine_periods: 100,
            amplitude: 0.5,
            pilot_periods: 20,
            shaped_amplitude: 1.0,
            shaped_periods: 200,
            resonance_band: [0.73, 1.33],
            resonance_attenuation: 0.1,
            rotor_inertia: 0.8,
            dead_band_periods: 1000,
            start: [0.4, 3e6, 1.5e6, 0.03],
        }
    }
}

impl DriveConfig {
    /// The longest run accepted, periods (10⁷: under three hours at 1 kHz, 240 MB of record).
    pub const MAX_PERIODS: usize = 10_000_000;

    /// Checks every field; the error names the first bad one.
    ///
    /// # Errors
    /// [`IdentifyError::Config`] naming the field.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        positive(self.velocity, "drive.velocity")?;
        positive(self.pole, "drive.pole")?;
        if !(self.settle.is_finite() && (0.0..=60.0).contains(&self.settle)) {
            return Err(IdentifyError::Config("drive.settle"));
        }
        // At least the 64 periods that leave room for lines and their neighbours.
        if !(64..=Self::MAX_PERIODS).contains(&self.multisine_len) {
            return Err(IdentifyError::Config("drive.multisine_len"));
        }
        let periods = self.multisine_len.saturating_mul(self.multisine_periods);
        if self.multisine_periods == 0 || periods > Self::MAX_PERIODS {
            return Err(IdentifyError::Config("drive.multisine_periods"));
        }
        positive(self.amplitude, "drive.amplitude")?;
        if self.pilot_periods == 0
            || self.multisine_len.saturating_mul(self.pilot_periods) > Self::MAX_PERIODS
        {
            return Err(IdentifyError::Config("drive.pilot_periods"));
        }
        positive(self.shaped_amplitude, "drive.shaped_amplitude")?;
        if self.shaped_periods == 0
            || self.multisine_len.saturating_mul(self.shaped_periods) > Self::MAX_PERIODS
        {
            return Err(IdentifyError::Config("drive.shaped_periods"));
        }
        let [lo, hi] = self.resonance_band;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(IdentifyError::Config("drive.resonance_band"));
        }
        if !(self.resonance_attenuation.is_finite()
            && (0.0..=1.0).contains(&self.resonance_attenuation))
        {
            return Err(IdentifyError::Config("drive.resonance_attenuation"));
        }
        positive(self.rotor_inertia, "drive.rotor_inertia")?;
        if !(1..=Self::MAX_PERIODS).contains(&self.dead_band_periods) {
            return Err(IdentifyError::Config("drive.dead_band_periods"));
        }
        for v in self.start {
            positive(v, "drive.start")?;
        }
        Ok(())
    }
}

/// The excited lines, in multisine harmonics (cycles per multisine period).
fn lines(len: usize, period: f64) -> Vec<usize> {
    let hz = |f: f64| (f * len as f64 * period).round() as usize;
    let mut l: Vec<usize> = (0..23).map(|i| hz(40.0 + 20.0 * f64::from(i))).collect();
    l.extend((0..21).map(|i| hz(285.0 + 3.0 * f64::from(i))));
    // Each line keeps three unexcited bins either side, inside the first half of the DFT.
    l.retain(|&h| h >= 4 && 2 * h + 4 < len);
    l.sort_unstable();
    l.dedup();
    l
}

/// Experiment: the multisine (line `m` of amplitude `amplitudes[m]`, N·m, on the lines of
/// [`lines`]) on top of a constant-velocity PID sweep (`+velocity`), one
/// [`SegmentKind::Sweep`] segment of exactly `periods · multisine_len` periods; then, with
/// `dead_band_legs`, the plain sweeps at `±velocity` of [`dead_band`].
pub(super) fn multisine_sweep<H: Hardware<f64> + ?Sized>(
    b: &mut Bench<'_, '_, H>,
    drive: &DriveConfig,
    inertia: f64,
    amplitudes: &[f64],
    periods: usize,
    dead_band_legs: bool,
) -> Result<(), IdentifyError> {
    let (q, t) = (b.rad_per_count(), b.period());
    let pole = drive.pole;
    let (kp, kd, ki) = (
        3.0 * inertia * pole * pole,
        3.0 * inertia * pole,
        inertia * pole.powi(3),
    );
    let beta = 1.0 - (-t / 2e-3f64).exp();
    let n = drive.multisine_len;
    let harmonics = lines(n, t);
    let count = harmonics.len() as f64;
    let phases: Vec<f64> = (0..harmonics.len())
        .map(|i| -PI * (i * (i + 1)) as f64 / count)
        .collect();
    let table: Vec<f64> = (0..n)
        .map(|k| {
            harmonics
                .iter()
                .zip(&phases)
                .zip(amplitudes.iter().chain(core::iter::repeat(&0.0)))
                .map(|((&h, &p), &a)| a * (TAU * (h * k) as f64 / n as f64 + p).sin())
                .sum::<f64>()
        })
        .collect();
    let ramp = (drive.settle / 2.0 / t).round().max(1.0) as usize;
    let settle = ramp + n; // one multisine period of transient before measuring
    let measure = periods * n;
    let integral_limit = b.torque_limit() / 2.0;
    b.segment(SegmentKind::Other)?;
    b.hold_zero(50)?;
    let c0 = b.read()?;
    let (mut theta_ref, mut omega_ref, mut integral, mut velocity) =
        (c0 as f64 * q, 0.0f64, 0.0f64, 0.0f64);
    let mut previous = c0;
    let v = drive.velocity;
    let accel = v / (ramp as f64 * t);
    let mut phases = vec![
        (SegmentKind::Other, ramp, accel, false),
        (SegmentKind::Other, ramp, 0.0, false),
        (SegmentKind::Other, settle, 0.0, true),
        (SegmentKind::Sweep { velocity: v }, measure, 0.0, true),
    ];
    if dead_band_legs {
        // The dead-band legs: the multisine's transient dies out, then plain sweeps at +v and
        // at −v, each after a settling stretch (see `dead_band`).
        let dwell = drive.dead_band_periods.max(1);
        phases.extend([
            (SegmentKind::Other, ramp, 0.0, false),
            (SegmentKind::Sweep { velocity: v }, dwell, 0.0, false),
            (SegmentKind::Other, 2 * ramp, -accel, false),
            (SegmentKind::Other, ramp, 0.0, false),
            (SegmentKind::Sweep { velocity: -v }, dwell, 0.0, false),
            (SegmentKind::Other, ramp, accel, false),
        ]);
    } else {
        phases.push((SegmentKind::Other, ramp, -accel, false));
    }
    let mut k = 0usize;
    for (kind, ticks, accel, excite) in phases {
        b.segment(kind)?;
        for _ in 0..ticks {
            let c = b.read()?;
            velocity += beta * ((c - previous) as f64 * q / t - velocity);
            previous = c;
            let e = theta_ref - c as f64 * q;
            integral = (integral + ki * e * t).clamp(-integral_limit, integral_limit);
            let extra = if excite { table[k % n] } else { 0.0 };
            if excite {
                k += 1;
            }
            b.write(kp * e + kd * (omega_ref - velocity) + integral + inertia * accel + extra)?;
            theta_ref += omega_ref * t + 0.5 * accel * t * t;
            omega_ref += accel * t;
        }
    }
    b.segment(SegmentKind::Other)?;
    b.hold_zero(200)?;
    b.checkpoint()
}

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

/// Weighted residuals of the chain `p` against `r` (re and im of each line, the wheel's
/// lines first, then the motor's when measured).
fn residuals(p: &ChainParams, r: &Response, period: f64) -> Option<DVector<f64>> {
    let g = p.sampled_responses(period, &r.omega)?;
    let channels = if r.motor.is_empty() { 1 } else { 2 };
    let mut out = DVector::zeros(2 * channels * g.len());
    for (m, [g_rotor, g_wheel]) in g.iter().enumerate() {
        let z = Complex::new((r.omega[m] * period).cos(), (r.omega[m] * period).sin());
        let e = (r.dy[m] - (z - 1.0) * g_wheel * r.u[m]) / r.sigma[m];
        out[2 * m] = e.re;
        out[2 * m + 1] = e.im;
        if let Some(&(dr, sigma)) = r.motor.get(m) {
            let e = (dr - (z - 1.0) * g_rotor * r.u[m]) / sigma;
            out[2 * (g.len() + m)] = e.re;
            out[2 * (g.len() + m) + 1] = e.im;
        }
    }
    Some(out)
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

/// What the drive identification found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveEstimate {
    /// `J` used (the rigid identification's), kg·m².
    pub inertia: f64,
    /// `J_r`, kg·m²: fitted with a motor encoder, else given
    /// ([`DriveConfig::rotor_inertia`]).
    pub rotor_inertia: f64,
    /// `J_k`, kg·m².
    pub worm_inertia: f64,
    /// `J_w = J − J_r − J_k`, kg·m².
    pub wheel_inertia: f64,
    /// `k₁`, N·m/rad.
    pub shaft_stiffness: f64,
    /// `k₂`, N·m/rad.
    pub mesh_stiffness: f64,
    /// `ζ` per coupling.
    pub damping_ratio: f64,
    /// `2b`, the full dead band, rad (`None`: not measured, no motor encoder).
    pub dead_band: Option<f64>,
    /// The undamped modes `(ω₁, ω₂)` of the fitted chain, rad/s.
    pub modes: (f64, f64),
    /// Relative standard errors (1σ, from the fit's covariance) of `(J_k, k₁, k₂, ζ)`.
    pub rel_std_error: [f64; 4],
    /// Relative standard error of `J_r` (`None` when `J_r` was given, not fitted).
    pub rotor_inertia_rel_std_error: Option<f64>,
    /// Normalised RMS residual of the fit (≈ 1 when the model explains the data to the
    /// noise).
    pub rms_residual: f64,
    /// Lines fitted (per channel).
    pub lines: usize,
}

impl DriveEstimate {
    /// The design model of the drive: `base` (friction shares, actuator imperfections, which
    /// this identification does not measure; the dead band too when it was not measured) with
    /// the fitted inertias, stiffnesses, damping and dead band, and `J` of the rigid
    /// identification in `rigid`.
    ///
    /// Without a motor encoder the fitted values one by one are not determined (see the
    /// module docs), but the chain they make has the identified modes and `J`, and the
    /// sampled PD loop's stability limit depends on the chain only through those: the gain
    /// bound designed from this model is the identified machine's (a test checks it against
    /// the true drive's).
    pub fn design_model(
        &self,
        rigid: &twinworm_plant::Params,
        base: &twinworm_plant::compliant::Drive,
    ) -> twinworm_plant::compliant::Params {
        let mut rigid = *rigid;
        rigid.inertia = self.inertia;
        twinworm_plant::compliant::Params {
            rigid,
            drive: twinworm_plant::compliant::Drive {
                rotor_inertia: self.rotor_inertia,
                worm_inertia: self.worm_inertia,
                shaft_stiffness: self.shaft_stiffness,
                mesh_stiffness: self.mesh_stiffness,
                damping_ratio: self.damping_ratio,
                dead_band: self.dead_band.unwrap_or(base.dead_band),
                ..*base
            },
        }
    }
}

/// The forward-difference Jacobian of `residual` at `x` (step 1e-6 in each coordinate, the
/// logarithms), from its value `e0` there; `None` where the residual cannot be evaluated.
fn forward_jacobian(
    residual: &dyn Fn(&[f64]) -> Option<DVector<f64>>,
    x: &[f64],
    e0: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    let mut jac = DMatrix::zeros(e0.len(), x.len());
    for i in 0..x.len() {
        let mut y = x.to_vec();
        y[i] += 1e-6;
        let e = residual(&y)?;
        jac.set_column(i, &((e - e0) / 1e-6));
    }
    Some(jac)
}

/// Levenberg–Marquardt on `cost = |e(x)|²` from each of `starts`; the best end point and its
/// cost. Steps are clamped to ±0.5 per coordinate (the coordinates are logarithms).
fn least_squares(
    residual: &dyn Fn(&[f64]) -> Option<DVector<f64>>,
    starts: &[Vec<f64>],
) -> Option<(Vec<f64>, f64)> {
    let jacobian = |x: &[f64], e0: &DVector<f64>| forward_jacobian(residual, x, e0);
    let mut best: Option<(Vec<f64>, f64)> = None;
    for start in starts {
        let mut x = start.clone();
        let Some(mut c) = residual(&x).map(|e| e.norm_squared()) else {
            continue;
        };
        let mut lambda = 1e-2;
        for _ in 0..200 {
            let Some(e0) = residual(&x) else { break };
            let Some(jac) = jacobian(&x, &e0) else { break };
            let jtj = jac.transpose() * &jac;
            let g = jac.transpose() * &e0;
            let mut improved = false;
            for _ in 0..20 {
                let mut a = jtj.clone();
                for i in 0..x.len() {
                    a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
                }
                let Some(step) = a.lu().solve(&(-&g)) else {
                    break;
                };
                let y: Vec<f64> = x
                    .iter()
                    .zip(step.iter())
                    .map(|(xi, si)| xi + si.clamp(-0.5, 0.5))
                    .collect();
                match residual(&y).map(|e| e.norm_squared()) {
                    Some(cy) if cy < c => {
                        let done = (c - cy) < 1e-10 * c;
                        x = y;
                        c = cy;
                        lambda = (lambda / 3.0).max(1e-9);
                        improved = !done;
                        break;
                    }
                    _ => lambda *= 4.0,
                }
            }
            if !improved {
                break;
            }
        }
        if best.as_ref().is_none_or(|(_, cb)| c < *cb) {
            best = Some((x, c));
        }
    }
    best.filter(|(_, c)| c.is_finite())
}

/// The chain fitted to a multisine response, with the fit's statistics.
struct ChainFit {
    chain: ChainParams,
    rel_std_error: [f64; 4],
    rotor_inertia_rel_std_error: Option<f64>,
    rms_residual: f64,
    lines: usize,
}

/// Fits the chain to the multisine response of `trace` with `J = inertia`: over
/// `ln(J_k, k₁, k₂, ζ)` with `J_r` held at [`DriveConfig::rotor_inertia`] when the trace has
/// no motor readings, over `ln(J_k, k₁, k₂, ζ, J_r)` when it has.
fn fit_chain(trace: &Trace, inertia: f64, drive: &DriveConfig) -> Result<ChainFit, IdentifyError> {
    let r = response(trace, drive)?;
    let period = trace.period;
    let with_motor = !r.motor.is_empty();
    let make = |x: &[f64]| ChainParams {
        inertia,
        rotor_inertia: x.get(4).map_or(drive.rotor_inertia, |v| v.exp()),
        worm_inertia: x[0].exp(),
        shaft_stiffness: x[1].exp(),
        mesh_stiffness: x[2].exp(),
        damping_ratio: x[3].exp(),
    };
    let residual = |x: &[f64]| residuals(&make(x), &r, period);
    let s = drive.start;
    // A few starts spread over the first mode (the fit has local minima a line apart); with
    // a motor encoder also over the rotor's share of `J` (no prior on the split).
    let rotor_shares: &[f64] = if with_motor { &[0.3, 0.5, 0.7] } else { &[0.0] };
    let mut starts = Vec::new();
    for &share in rotor_shares {
        for scale in [1.0, 0.7, 1.4, 0.5, 2.0] {
            let mut x = vec![
                s[0].ln(),
                (s[1] * scale).ln(),
                (s[2] * scale).ln(),
                s[3].ln(),
            ];
            if with_motor {
                x[0] = s[0].min(0.9 * (1.0 - share) * inertia).ln();
                x.push((share * inertia).ln());
            }
            starts.push(x);
        }
    }
    let (x, c) = least_squares(&residual, &starts)
        .ok_or(IdentifyError::Fit("the drive model could not be evaluated"))?;
    let chain = make(&x);
    if chain.wheel_inertia().is_nan() || chain.wheel_inertia() <= 0.0 {
        return Err(IdentifyError::Fit("the fitted inertias leave no wheel"));
    }
    let e0 = residual(&x).ok_or(IdentifyError::Fit("bad fitted drive"))?;
    let dof = (e0.len() as f64 - x.len() as f64).max(1.0);
    let s2 = c / dof;
    let jac = forward_jacobian(&residual, &x, &e0).ok_or(IdentifyError::Fit("bad fitted drive"))?;
    let cov = (jac.transpose() * jac)
        .try_inverse()
        .ok_or(IdentifyError::Fit("the drive fit is singular"))?
        * s2;
    let sd = |i: usize| cov[(i, i)].max(0.0).sqrt();
    Ok(ChainFit {
        chain,
        rel_std_error: core::array::from_fn(sd),
        rotor_inertia_rel_std_error: with_motor.then(|| sd(4)),
        rms_residual: s2.sqrt(),
        lines: r.omega.len(),
    })
}

/// Fits the chain to the multisine response of `trace`, with `J = inertia`; with motor
/// readings (and [`Trace::motor_rad_per_count`]) `J_r` is fitted and the dead band measured
/// from the plain sweeps ([`dead_band`]).
///
/// # Errors
/// [`IdentifyError::Fit`] when the record lacks the sweeps or the fit fails;
/// [`IdentifyError::Config`] for an invalid `drive`.
pub fn analyze_drive(
    trace: &Trace,
    inertia: f64,
    drive: &DriveConfig,
) -> Result<DriveEstimate, IdentifyError> {
    drive.validate()?;
    let fit = fit_chain(trace, inertia, drive)?;
    let p = fit.chain;
    let dead = match trace.motor_rad_per_count {
        Some(qm) if fit.rotor_inertia_rel_std_error.is_some() => Some(
            dead_band(trace, qm, p.shaft_stiffness)
                .ok_or(IdentifyError::Fit("the dead-band sweeps are missing"))?,
        ),
        _ => None,
    };
    Ok(DriveEstimate {
        inertia,
        rotor_inertia: p.rotor_inertia,
        worm_inertia: p.worm_inertia,
        wheel_inertia: p.wheel_inertia(),
        shaft_stiffness: p.shaft_stiffness,
        mesh_stiffness: p.mesh_stiffness,
        damping_ratio: p.damping_ratio,
        dead_band: dead,
        modes: p.modes(),
        rel_std_error: fit.rel_std_error,
        rotor_inertia_rel_std_error: fit.rotor_inertia_rel_std_error,
        rms_residual: fit.rms_residual,
        lines: fit.lines,
    })
}

/// The shaped run's line amplitudes (N·m): [`DriveConfig::shaped_amplitude`], times
/// [`DriveConfig::resonance_attenuation`] for the lines within
/// [`DriveConfig::resonance_band`] of the first mode `first_mode` (rad/s).
fn shaped_amplitudes(drive: &DriveConfig, period: f64, first_mode: f64) -> Vec<f64> {
    let n = drive.multisine_len as f64;
    let [lo, hi] = drive.resonance_band;
    lines(drive.multisine_len, period)
        .into_iter()
        .map(|h| {
            let ratio = TAU * h as f64 / (n * period) / first_mode;
            let attenuated = (lo..=hi).contains(&ratio);
            drive.shaped_amplitude
                * if attenuated {
                    drive.resonance_attenuation
                } else {
                    1.0
                }
        })
        .collect()
}

/// Runs the multisine sweep on `hw` with `J = inertia` and fits the drive.
pub fn identify_drive<H: Hardware<f64> + ?Sized>(
    hw: &mut H,
    config: &Config,
    drive: &DriveConfig,
    inertia: f64,
    log: Option<&mut dyn TraceLog>,
) -> Result<DriveEstimate, IdentifyError> {
    config.validate()?;
    drive.validate()?;
    let mut log = log;
    if let Some(l) = log.as_deref_mut() {
        l.begin_drive().map_err(IdentifyError::Log)?;
    }
    let flat = vec![drive.amplitude; lines(drive.multisine_len, config.period).len()];
    let Some(_) = config.motor_rad_per_count else {
        let mut bench = Bench::new(hw, config, log);
        let run = multisine_sweep(
            &mut bench,
            drive,
            inertia,
            &flat,
            drive.multisine_periods,
            false,
        );
        let trace = bench.finish();
        run?;
        return analyze_drive(&trace?, inertia, drive);
    };
    // The pilot: the flat multisine, short, to place the first mode (not logged: it only
    // chooses the measured run's amplitudes, which that run's record holds).
    let mut bench = Bench::new(hw, config, None);
    let run = multisine_sweep(
        &mut bench,
        drive,
        inertia,
        &flat,
        drive.pilot_periods,
        false,
    );
    let pilot = bench.finish();
    run?;
    let first_mode = fit_chain(&pilot?, inertia, drive)?.chain.modes().0;
    if !(first_mode.is_finite() && first_mode > 0.0) {
        return Err(IdentifyError::Fit("the pilot run found no first mode"));
    }
    // The shaped run, with the dead-band legs.
    let amplitudes = shaped_amplitudes(drive, config.period, first_mode);
    let mut bench = Bench::new(hw, config, log);
    let run = multisine_sweep(
        &mut bench,
        drive,
        inertia,
        &amplitudes,
        drive.shaped_periods,
        true,
    );
    let trace = bench.finish();
    run?;
    analyze_drive(&trace?, inertia, drive)
}

/// On the simulated compliant drive `params` (seed `seed`): the inertia pulses of the rigid
/// identification for `J`, then [`identify_drive`] with `config.drive`; with the motor encoder
/// when `config` has one ([`Config::for_compliant`]), else the wheel encoder only.
pub fn identify_drive_on_sim(
    params: &twinworm_plant::compliant::Params,
    seed: u64,
    config: &Config,
) -> Result<DriveEstimate, IdentifyError> {
    identify_drive_on_sim_with(params, seed, config, &config.drive)
}

/// [`identify_drive_on_sim`] with a given [`DriveConfig`].
pub fn identify_drive_on_sim_with(
    params: &twinworm_plant::compliant::Params,
    seed: u64,
    config: &Config,
    drive: &DriveConfig,
) -> Result<DriveEstimate, IdentifyError> {
    config.validate()?;
    let plant = twinworm_plant::compliant::Plant::new(*params, seed)
        .map_err(|e| IdentifyError::Experiment(format!("invalid plant: {e}")))?;
    let mut sim = twinworm_control::sim::Sim::new(plant);
    let inertia = {
        let mut bench = Bench::new(&mut sim, config, None);
        let run = super::experiments::inertia_pulses(&mut bench, config);
        let trace = bench.finish();
        run?;
        super::analysis::inertia(&trace?, config)?.value
    };
    identify_drive(&mut sim, config, drive, inertia, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use twinworm_plant::compliant::Params;

    /// What the wheel encoder determines at this SNR: `J` (the pulses) and the first mode;
    /// the fit explains the data to the noise. `J_k`, `k₁`, `k₂` are printed, not asserted:
    /// they are not determined (see the module docs).
    fn check(p: &Params, e: &DriveEstimate) {
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        eprintln!("{e:#?}");
        assert!(rel(e.inertia, p.rigid.inertia) < 0.01, "J");
        assert!(rel(e.modes.0, 1884.0) < 0.01, "first mode");
        assert!(e.rms_residual < 1.5, "fit");
    }

    #[test]
    fn compliance_noise_free() {
        let p = Params::default();
        let config = Config::for_plant(&p.rigid);
        let e = identify_drive_on_sim(&p, 1, &config).unwrap();
        check(&p, &e);
    }

    /// With the motor encoder every parameter of the chain is determined: the inertias and
    /// stiffnesses within 5 % and the full dead band within one count, noise-free and with
    /// 0.5 counts of wheel-encoder noise.
    #[test]
    fn compliance_with_the_motor_encoder() {
        for (seed, noise) in [(1, 0.0), (2, 0.5), (3, 0.5), (4, 0.5)] {
            let mut p = Params::default();
            p.rigid.encoder.noise = noise;
            let config = Config::for_compliant(&p);
            let e = identify_drive_on_sim(&p, seed, &config).unwrap();
            eprintln!("{e:#?}");
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            let d = &p.drive;
            for (name, got, want) in [
                ("J", e.inertia, p.rigid.inertia),
                ("J_r", e.rotor_inertia, d.rotor_inertia),
                ("J_k", e.worm_inertia, d.worm_inertia),
                ("J_w", e.wheel_inertia, p.wheel_inertia()),
                ("k1", e.shaft_stiffness, d.shaft_stiffness),
                ("k2", e.mesh_stiffness, d.mesh_stiffness),
            ] {
                assert!(
                    rel(got, want) < 0.05,
                    "noise {noise}: {name} {got} vs {want}"
                );
            }
            let q = p.rigid.encoder.rad_per_count();
            let band = e.dead_band.expect("measured") / q;
            assert!((band - d.dead_band / q).abs() < 1.0, "2b {band} counts");
            assert!(e.rms_residual < 1.5, "fit");
        }
    }

    /// The public analysis entry points refuse a configuration that would divide by zero or
    /// index before the first bin, instead of panicking.
    #[test]
    fn a_bad_drive_config_is_an_error_not_a_panic() {
        let trace = Trace {
            period: 1e-3,
            rad_per_count: 1e-5,
            ..Trace::default()
        };
        for drive in [
            DriveConfig {
                multisine_len: 0,
                ..DriveConfig::default()
            },
            DriveConfig {
                multisine_periods: 0,
                ..DriveConfig::default()
            },
            DriveConfig {
                amplitude: f64::NAN,
                ..DriveConfig::default()
            },
        ] {
            assert!(matches!(
                response(&trace, &drive),
                Err(IdentifyError::Config(_))
            ));
            assert!(matches!(
                analyze_drive(&trace, 1.62, &drive),
                Err(IdentifyError::Config(_))
            ));
        }
        assert_eq!(dead_band(&trace, 1e-6, 5e6), None);
    }

    #[test]
    fn compliance_noisy() {
        let mut p = Params::default();
        p.rigid.encoder.noise = 0.5;
        let config = Config::for_plant(&p.rigid);
        let e = identify_drive_on_sim(&p, 2, &config).unwrap();
        check(&p, &e);
    }
}
