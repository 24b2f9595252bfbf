//! The experiment: a multisine on top of the slow constant-velocity PID sweep, its lines and
//! their amplitudes, and the plain sweeps of the dead-band measurement (module docs of
//! [`super`]).

use super::super::{IdentifyError, positive};
use core::f64::consts::TAU;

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
    /// the pilot run of [`identify_drive`](super::identify_drive).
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
pub(crate) fn lines(len: usize, period: f64) -> Vec<usize> {
    let hz = |f: f64| (f * len as f64 * period).round() as usize;
    let mut l: Vec<usize> = (0..23).map(|i| hz(40.0 + 20.0 * f64::from(i))).collect();
    l.extend((0..21).map(|i| hz(285.0 + 3.0 * f64::from(i))));
    // Each line keeps three unexcited bins either side, inside the first half of the DFT.
    l.retain(|&h| h >= 4 && 2 * h + 4 < len);
    l.sort_unstable();
    l.dedup();
    l
}

/// The shaped run's line amplitudes (N·m): [`DriveConfig::shaped_amplitude`], times
/// [`DriveConfig::resonance_attenuation`] for the lines within
/// [`DriveConfig::resonance_band`] of the first mode `first_mode` (rad/s).
pub(crate) fn shaped_amplitudes(drive: &DriveConfig, period: f64, first_mode: f64) -> Vec<f64> {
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
