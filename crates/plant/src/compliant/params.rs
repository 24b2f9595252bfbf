//! Parameters of the compliant drive: the rigid plant's [`crate::Params`] plus [`Drive`].

use crate::encoder::RAD_PER_COUNT;
use crate::error::{ParamError, finite, non_negative, positive};

/// The compliance, the inertia split, the friction split and the actuator imperfections of the
/// three-body drive, all reflected to the wheel side (SI: kg·m², N·m/rad, N·m, rad).
///
/// The wheel inertia is not a field: it is the rigid plant's `J` minus the rotor and the worm
/// group, so `J` stays defined once ([`Params::wheel_inertia`]). The defaults are engineering
/// estimates for a 90:1 index table (no published data exists for this mechanism); each field
/// gives its rationale and the plausible range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct Drive {
    /// `J_r`: motor rotor, coupling and any gearing before the worms, kg·m². Default 0.8:
    /// about 1e-4 kg·m² at the motor shaft times 90². Range 0.4–1.2.
    pub rotor_inertia: f64,
    /// `J_k`: the two worms with their one-way and torque clutches, kg·m². Default 0.5: two
    /// steel worms of about 30 mm with their clutches, 6e-5 kg·m² at worm speed times 90².
    /// Range 0.2–0.8.
    pub worm_inertia: f64,
    /// `k₁`: torsional stiffness of the shafts and clutches between rotor and worms, N·m/rad at
    /// the wheel. Default 5e6 (a 20 mm shaft of ~0.3 m is ~600 N·m/rad at the motor, ×90²).
    /// Range 1e6–1e8.
    pub shaft_stiffness: f64,
    /// `k₂`: stiffness of the worm–wheel mesh and the worms' thrust bearings, N·m/rad.
    /// Default 1e6: tooth contact and axial bearing compliance of a ~200 mm wheel. Range
    /// 0.5e6–3e6.
    pub mesh_stiffness: f64,
    /// `ζ`: damping ratio given to each coupling over the reduced inertia of the pair it joins,
    /// `c = 2ζ·√(k·J_a·J_b/(J_a + J_b))`. Default 0.05 (steel structures with oil-lubricated
    /// contacts, 2–10 %). Range 0.02–0.1. See [`Params::damping`].
    pub damping_ratio: f64,
    /// `2b`: full width of the clutch-handover dead band in `θ_r − θ_k`, rad at the wheel. No
    /// torque passes while `|θ_r − θ_k| < b`: the free travel of the one-way clutches when the
    /// control worm changes. Default 3 counts (`3·2π/200000` rad, 9.4e-5 rad). Range 0.6–12
    /// counts. 0 makes the coupling a plain spring.
    pub dead_band: f64,
    /// `ρ_r`: share of the mean friction carried by the rotor (motor bearings, seals), as a
    /// constant Coulomb level. Default 0.1. Range 0–0.3.
    pub rotor_friction: f64,
    /// `ρ_w`: share of the mean friction carried by the wheel's table bearing, constant
    /// Coulomb. Default 0.05. Range 0–0.2. The worm–wheel contact keeps the rest,
    /// position dependent.
    pub wheel_friction: f64,
    /// Constant amplifier offset added to the actuator torque, N·m at the wheel. Default 0
    /// (a trimmed amplifier); untrimmed ones show 0.1–0.4 N·m.
    pub amplifier_offset: f64,
    /// Cogging amplitude `T_c` of the motor, N·m at the wheel: `T_c·sin(P·N·θ_r)`. Default 0.
    /// Range 0–0.5 (a few percent of the motor's rated torque).
    pub cogging_amplitude: f64,
    /// Cogging periods `P` per motor revolution (slot count). Default 24. Range 6–72.
    pub cogging_periods: u16,
    /// Counts per motor revolution of the motor's own encoder, read as
    /// [`Plant::motor_counts`](super::Plant::motor_counts); 0 for a motor without one.
    /// Default 131,072: the 17-bit absolute encoder of current AC servo motors (0.17 wheel
    /// counts at 90:1; premium motors carry 20–24 bits, older ones a 2,500-line incremental
    /// encoder, 10,000 counts). Range 0 or 1,000 to 2²³. The drive identification needs the
    /// fine one: at 10,000 counts its stiffness and inertia-split errors grow to tens of
    /// percent.
    /// Noise-free: a motor encoder's edges are digital, only its quantisation is seen.
    pub motor_counts_per_rev: u32,
}

/// The finest motor encoder accepted, counts per motor revolution (23 bits): with the gear
/// ratio's bound every reading of a multi-turn motion stays exact in `f64`.
pub const MAX_MOTOR_COUNTS_PER_REV: u32 = 1 << 23;

impl Drive {
    /// The defaults above.
    pub const DEFAULT: Self = Self {
        rotor_inertia: 0.8,
        worm_inertia: 0.5,
        shaft_stiffness: 5e6,
        mesh_stiffness: 1e6,
        damping_ratio: 0.05,
        dead_band: 3.0 * RAD_PER_COUNT,
        rotor_friction: 0.1,
        wheel_friction: 0.05,
        amplifier_offset: 0.0,
        cogging_amplitude: 0.0,
        cogging_periods: 24,
        motor_counts_per_rev: 131_072,
    };
}

impl Default for Drive {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Every parameter of the compliant plant: the rigid plant's (actuator, encoder, friction,
/// period, total inertia `J`) and the [`Drive`].
///
/// ```
/// use twinworm_plant::ParamError;
/// use twinworm_plant::compliant::Params;
/// let mut p = Params::default();
/// assert!((p.wheel_inertia() - 0.32).abs() < 1e-12); // 1.62 − 0.8 − 0.5
/// p.drive.mesh_stiffness = -1.0;
/// assert_eq!(p.validate(), Err(ParamError::NotPositive("drive.mesh_stiffness")));
/// p.drive.mesh_stiffness = 1e6;
/// p.drive.worm_inertia = 1.0; // leaves no wheel
/// assert_eq!(p.validate(), Err(ParamError::OutOfRange("drive.worm_inertia")));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct Params {
    /// The rigid plant's parameters; `rigid.inertia` is the total `J_r + J_k + J_w`.
    pub rigid: crate::Params,
    /// The compliance and its split.
    pub drive: Drive,
}

impl Params {
    /// The rigid defaults with [`Drive::DEFAULT`].
    pub const DEFAULT: Self = Self {
        rigid: crate::Params::DEFAULT,
        drive: Drive::DEFAULT,
    };

    /// `J_w = J − J_r − J_k`, kg·m².
    pub fn wheel_inertia(&self) -> f64 {
        self.rigid.inertia - self.drive.rotor_inertia - self.drive.worm_inertia
    }

    /// The coupling dampers `(c₁, c₂)`, N·m·s/rad: `c = 2ζ·√(k·J_a·J_b/(J_a + J_b))` over the
    /// pair each coupling joins (rotor–worms, worms–wheel). For well separated modes this is
    /// close to the modal ratio ζ of each mode; it is exact for each pair taken alone.
    pub fn damping(&self) -> (f64, f64) {
        let d = &self.drive;
        let jw = self.wheel_inertia();
        let reduced = |a: f64, b: f64| a * b / (a + b);
        let c1 = 2.0
            * d.damping_ratio
            * libm::sqrt(d.shaft_stiffness * reduced(d.rotor_inertia, d.worm_inertia));
        let c2 = 2.0 * d.damping_ratio * libm::sqrt(d.mesh_stiffness * reduced(d.worm_inertia, jw));
        (c1, c2)
    }

    /// Checks every field, the rigid ones first; the error names the first bad one (dotted
    /// path from [`Params`], rigid fields without a prefix).
    ///
    /// # Errors
    /// A [`ParamError`] naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.rigid.validate()?;
        let d = &self.drive;
        positive(d.rotor_inertia, "drive.rotor_inertia")?;
        positive(d.worm_inertia, "drive.worm_inertia")?;
        // Every term is finite and positive here, so the difference cannot be NaN.
        if self.wheel_inertia() <= 0.0 {
            return Err(ParamError::OutOfRange("drive.worm_inertia"));
        }
        positive(d.shaft_stiffness, "drive.shaft_stiffness")?;
        positive(d.mesh_stiffness, "drive.mesh_stiffness")?;
        non_negative(d.damping_ratio, "drive.damping_ratio")?;
        if d.damping_ratio > 2.0 {
            return Err(ParamError::OutOfRange("drive.damping_ratio"));
        }
        non_negative(d.dead_band, "drive.dead_band")?;
        non_negative(d.rotor_friction, "drive.rotor_friction")?;
        non_negative(d.wheel_friction, "drive.wheel_friction")?;
        if d.rotor_friction + d.wheel_friction > 1.0 {
            return Err(ParamError::OutOfRange("drive.wheel_friction"));
        }
        finite(d.amplifier_offset, "drive.amplifier_offset")?;
        non_negative(d.cogging_amplitude, "drive.cogging_amplitude")?;
        if d.cogging_periods == 0 {
            return Err(ParamError::NotPositive("drive.cogging_periods"));
        }
        if d.motor_counts_per_rev > MAX_MOTOR_COUNTS_PER_REV {
            return Err(ParamError::OutOfRange("drive.motor_counts_per_rev"));
        }
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_sum_to_the_rigid_inertia() {
        let p = Params::DEFAULT;
        assert_eq!(p.validate(), Ok(()));
        let sum = p.drive.rotor_inertia + p.drive.worm_inertia + p.wheel_inertia();
        assert_eq!(sum, p.rigid.inertia);
    }

    #[test]
    fn damping_gives_the_pair_ratio() {
        let p = Params::DEFAULT;
        let (c1, _) = p.damping();
        let (jr, jk, k1): (f64, f64, f64) = (0.8, 0.5, 5e6);
        // Two masses on a spring and damper: ζ = c/(2√(k·J_red)).
        let zeta = c1 / (2.0 * (k1 * jr * jk / (jr + jk)).sqrt());
        assert!((zeta - 0.05).abs() < 1e-12);
    }

    /// Each bad value is refused with its field named; none panics.
    #[test]
    fn invalid_values_name_their_field() {
        type Set = fn(&mut Params, f64);
        let cases: [(Set, &str); 9] = [
            (|p, v| p.drive.rotor_inertia = v, "drive.rotor_inertia"),
            (|p, v| p.drive.worm_inertia = v, "drive.worm_inertia"),
            (|p, v| p.drive.shaft_stiffness = v, "drive.shaft_stiffness"),
            (|p, v| p.drive.mesh_stiffness = v, "drive.mesh_stiffness"),
            (|p, v| p.drive.damping_ratio = v, "drive.damping_ratio"),
            (|p, v| p.drive.dead_band = v, "drive.dead_band"),
            (|p, v| p.drive.rotor_friction = v, "drive.rotor_friction"),
            (|p, v| p.drive.wheel_friction = v, "drive.wheel_friction"),
            (
                |p, v| p.drive.cogging_amplitude = v,
                "drive.cogging_amplitude",
            ),
        ];
        for (set, field) in cases {
            for bad in [f64::NAN, f64::INFINITY, -1.0] {
                let mut p = Params::DEFAULT;
                set(&mut p, bad);
                let err = p.validate().expect_err(field);
                assert_eq!(err.field(), field, "{bad}");
            }
        }
        let mut p = Params::DEFAULT;
        p.drive.amplifier_offset = f64::NAN;
        assert_eq!(
            p.validate(),
            Err(ParamError::NotFinite("drive.amplifier_offset"))
        );
        p = Params::DEFAULT;
        p.rigid.inertia = 1.0; // below J_r + J_k
        assert_eq!(
            p.validate(),
            Err(ParamError::OutOfRange("drive.worm_inertia"))
        );
        p = Params::DEFAULT;
        p.drive.cogging_periods = 0;
        assert_eq!(
            p.validate(),
            Err(ParamError::NotPositive("drive.cogging_periods"))
        );
        p = Params::DEFAULT;
        p.drive.motor_counts_per_rev = MAX_MOTOR_COUNTS_PER_REV + 1;
        assert_eq!(
            p.validate(),
            Err(ParamError::OutOfRange("drive.motor_counts_per_rev"))
        );
        p.drive.motor_counts_per_rev = 0; // no motor encoder
        assert_eq!(p.validate(), Ok(()));
        p = Params::DEFAULT;
        p.rigid.period = 0.0;
        assert_eq!(p.validate(), Err(ParamError::NotPositive("period")));
    }
}
