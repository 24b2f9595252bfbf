//! The plant and controller parameters the study varies, their defaults, sane ranges and
//! values.

use super::SensitivityError;
use crate::experiment::{PDF_POLES, UnknownName};
use twinworm_plant::compliant::Drive;

/// One swept parameter.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Parameter {
    /// PDF pole, rad/s, fixed (not tuned), on the rigid wheel.
    PoleRigid,
    /// PDF pole, rad/s, fixed (not tuned), on the compliant drive.
    PoleCompliant,
    /// Mesh stiffness `k₂` of the compliant drive, N·m/rad.
    MeshStiffness,
    /// Dead band `2b` of the compliant drive (full width), counts.
    DeadBand,
    /// `T_d/T_s` of both worms, on the compliant drive.
    DynamicRatio,
}

impl Parameter {
    /// All parameters, in table order.
    pub const ALL: [Self; 5] = [
        Self::PoleRigid,
        Self::PoleCompliant,
        Self::MeshStiffness,
        Self::DeadBand,
        Self::DynamicRatio,
    ];

    /// Name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::PoleRigid => "pole-rigid",
            Self::PoleCompliant => "pole-compliant",
            Self::MeshStiffness => "mesh-stiffness",
            Self::DeadBand => "dead-band",
            Self::DynamicRatio => "dynamic-ratio",
        }
    }

    /// What the parameter is, with its unit and plant, for titles.
    pub fn title(self) -> &'static str {
        match self {
            Self::PoleRigid => "PDF pole, rad/s, fixed (rigid wheel)",
            Self::PoleCompliant => "PDF pole, rad/s, fixed (compliant drive)",
            Self::MeshStiffness => "mesh stiffness k2, N*m/rad (compliant drive, PDF pole tuned)",
            Self::DeadBand => "dead band 2b, counts (compliant drive, PDF pole tuned)",
            Self::DynamicRatio => "T_d/T_s (compliant drive, PDF pole tuned)",
        }
    }

    /// A short label for plot panels.
    pub fn label(self) -> &'static str {
        match self {
            Self::PoleRigid => "PDF pole, rad/s, fixed (rigid)",
            Self::PoleCompliant => "PDF pole, rad/s, fixed (compliant)",
            Self::MeshStiffness => "k2, N*m/rad (compliant, pole tuned)",
            Self::DeadBand => "dead band 2b, counts (compliant, tuned)",
            Self::DynamicRatio => "T_d/T_s (compliant, pole tuned)",
        }
    }

    /// The default value of the swept parameter (for the pole parameters: the default
    /// `pdf::Config` pole, though the default Table 1 tunes it).
    pub fn default_value(self) -> f64 {
        match self {
            Self::PoleRigid | Self::PoleCompliant => 60.0,
            Self::MeshStiffness => Drive::DEFAULT.mesh_stiffness,
            Self::DeadBand => Drive::DEFAULT.dead_band / twinworm_plant::RAD_PER_COUNT,
            Self::DynamicRatio => 0.8,
        }
    }

    /// The sane range, inclusive: the pole search range of the tuning; the documented ranges of
    /// `k₂` (0.5e6–3e6 N·m/rad) and of the dead band (0–12 counts, 0 a plain spring);
    /// `T_d/T_s` in 0.3–1 (above 1 the wheel could neither stick nor slide).
    pub fn range(self) -> (f64, f64) {
        match self {
            Self::PoleRigid | Self::PoleCompliant => (PDF_POLES[0], PDF_POLES[PDF_POLES.len() - 1]),
            Self::MeshStiffness => (0.5e6, 3e6),
            Self::DeadBand => (0.0, 12.0),
            Self::DynamicRatio => (0.3, 1.0),
        }
    }

    /// Whether PDF's pole is the swept value (else it is tuned as in the paper).
    pub fn is_pole(self) -> bool {
        matches!(self, Self::PoleRigid | Self::PoleCompliant)
    }

    /// The values swept: [`PDF_POLES`] for the pole parameters; otherwise `steps` values
    /// evenly over `default·(1 ± span)`, clipped to [`Parameter::range`] (duplicates after
    /// clipping dropped).
    pub fn values(self, span: f64, steps: usize) -> Vec<f64> {
        if self.is_pole() {
            return PDF_POLES.to_vec();
        }
        let (lo, hi) = self.range();
        let d = self.default_value();
        let mut out: Vec<f64> = Vec::with_capacity(steps);
        for i in 0..steps {
            let x = if steps == 1 {
                0.0
            } else {
                2.0 * i as f64 / (steps - 1) as f64 - 1.0
            };
            let v = (d * (1.0 + span * x)).clamp(lo, hi);
            if out
                .last()
                .is_none_or(|&last| (v - last).abs() > 1e-12 * v.abs().max(1.0))
            {
                out.push(v);
            }
        }
        out
    }

    /// Refuses a value outside [`Parameter::range`] (or not finite).
    pub fn check(self, value: f64) -> Result<(), SensitivityError> {
        let (lo, hi) = self.range();
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(SensitivityError::OutOfRange {
                parameter: self,
                value,
            })
        }
    }
}

impl core::fmt::Display for Parameter {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for Parameter {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        Self::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| UnknownName {
                what: "sweep axis",
                name: s.to_string(),
                expected: "pole-rigid, pole-compliant, mesh-stiffness, dead-band or dynamic-ratio",
            })
    }
}
