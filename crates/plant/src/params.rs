//! Parameters of the simulated mechanism: units, defaults, validation.
//!
//! Every value is SI at the worm wheel (the table) unless its doc says otherwise. The defaults
//! are plausible values for a 90:1 index table chosen for this model, not the paper's (it gives
//! none).
//! Build a [`Params`] from [`Params::DEFAULT`] (or `Default`) by value, change fields, and call
//! [`Params::validate`]; [`Plant`](crate::Plant) constructors validate again.

use crate::error::{ParamError, finite, non_negative, positive};
use crate::profile::{check, difference_lower_bound};
use crate::worm::Worm;
use twinworm_profile::{Harmonic, Profile};

/// Resolution of the DAC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum DacResolution {
    /// A real converter of `n` bits (1..=24), offset binary over `[dac_min_v, dac_max_v)`.
    Bits(u8),
    /// An ideal, unquantised converter (tests, identification references).
    Continuous,
}

/// The actuator chain: command → DAC → linear amplifier and motor → gear → wheel torque.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ActuatorParams {
    /// DAC resolution. Default 12 bits.
    pub dac: DacResolution,
    /// Lowest DAC output (code 0), V. Default −10 V.
    pub dac_min_v: f64,
    /// Upper end of the DAC range, V: code `2ⁿ` would reach it. Default +10 V.
    pub dac_max_v: f64,
    /// Motor shaft torque per DAC volt (amplifier transconductance × torque constant), N·m/V.
    /// Default 0.2 N·m/V: ±10 V gives ±2 N·m at the motor.
    pub motor_gain: f64,
    /// Worm gear ratio `N` (motor turns per wheel turn). Default 90.
    pub gear_ratio: f64,
    /// Saturation of the wheel torque, ±N·m. Default 180 N·m (±2 N·m at the motor × 90).
    pub torque_limit: f64,
}

/// [`ActuatorParams::DEFAULT`].
impl Default for ActuatorParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl ActuatorParams {
    /// The defaults above: one DAC step is `18 N·m/V × 20 V / 4096 = 0.087890625 N·m`.
    pub const DEFAULT: Self = Self {
        dac: DacResolution::Bits(12),
        dac_min_v: -10.0,
        dac_max_v: 10.0,
        motor_gain: 0.2,
        gear_ratio: 90.0,
        torque_limit: 180.0,
    };

    fn validate(&self) -> Result<(), ParamError> {
        if let DacResolution::Bits(n) = self.dac
            && !(1..=24).contains(&n)
        {
            return Err(ParamError::OutOfRange("actuator.dac"));
        }
        finite(self.dac_min_v, "actuator.dac_min_v")?;
        finite(self.dac_max_v, "actuator.dac_max_v")?;
        if self.dac_min_v >= self.dac_max_v {
            return Err(ParamError::InvertedLimits("actuator.dac_min_v"));
        }
        positive(self.motor_gain, "actuator.motor_gain")?;
        positive(self.gear_ratio, "actuator.gear_ratio")?;
        positive(self.torque_limit, "actuator.torque_limit")
    }
}

/// The encoder on the worm wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct EncoderParams {
    /// Counts per wheel revolution. Default 200,000 (50,000 lines × 4; 1 count = 6.48″).
    pub counts_per_rev: u32,
    /// Additive Gaussian read noise, counts (1σ), drawn per period. Default 0 (off).
    pub noise: f64,
}

/// [`EncoderParams::DEFAULT`].
impl Default for EncoderParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl EncoderParams {
    /// The defaults above.
    pub const DEFAULT: Self = Self {
        counts_per_rev: crate::encoder::COUNTS_PER_REV,
        noise: 0.0,
    };

    /// Wheel angle of one count, rad: `2π / counts_per_rev` (the same bits as the plant's
    /// encoder).
    pub fn rad_per_count(&self) -> f64 {
        crate::encoder::Encoder::new(self.counts_per_rev, 0.0).rad_per_count()
    }

    fn validate(&self) -> Result<(), ParamError> {
        if self.counts_per_rev == 0 {
            return Err(ParamError::NotPositive("encoder.counts_per_rev"));
        }
        non_negative(self.noise, "encoder.noise")
    }
}

/// Static and dynamic friction profiles of one worm (when it is the control worm).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WormFriction {
    /// Static (breakaway) friction `T_s(θ)`, N·m.
    pub static_friction: Profile,
    /// Dynamic (sliding, Coulomb) friction `T_d(θ)`, N·m.
    pub dynamic_friction: Profile,
}

/// Friction of the twin-worm mechanism, shared by every [`Friction`](crate::Friction) model.
///
/// The total friction of the control worm `w` is `s·(T_s,w(θ) + T_pre)` (static) and
/// `s·(T_d,w(θ) + T_pre)` (dynamic), `s` the per-move variation times any injected jump.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FrictionParams {
    /// Worm A: the control worm while the wheel torque is positive.
    pub worm_a: WormFriction,
    /// Worm B: the control worm while the wheel torque is negative.
    pub worm_b: WormFriction,
    /// `T_pre`: drag of the load worm's slipping torque clutch (the antibacklash preload),
    /// N·m, added to both static and dynamic friction. Default 0.5 N·m.
    pub preload_drag: f64,
    /// Viscous coefficient `B`, N·m·s/rad (LuGre's `σ2`). Default 0, as the paper.
    pub viscous: f64,
    /// Karnopp zero-velocity band `DV`, rad/s: `|ω| < DV` counts as zero velocity. Default
    /// 1e-4 rad/s (0.003 counts per 1 ms period). The integrator locates band crossings
    /// exactly, so `DV` needs no `h·T_max/J` margin; see the crate docs.
    pub zero_velocity_band: f64,
    /// Per-move friction variation, relative, 1σ: [`Plant::begin_move`](crate::Plant::begin_move)
    /// draws `s = 1 + variation·N(0, 1)` (clamped at 0). Default 0.02. Range `[0, 0.5]`.
    pub variation: f64,
}

/// `T_s0`, mean static friction of the worm mesh, N·m.
const TS0: f64 = 9.0;
/// `T_d / T_s`.
const DYNAMIC_RATIO: f64 = 0.8;
/// Teeth of the default wheel.
const TEETH: u16 = 90;

const fn default_static(phi1: f64, phi_z: f64, phi_2z: f64) -> Profile {
    Profile::new(
        TS0,
        [
            Harmonic::new(1, 0.15 * TS0, phi1),
            Harmonic::new(TEETH, 0.10 * TS0, phi_z),
            Harmonic::new(2 * TEETH, 0.03 * TS0, phi_2z),
        ],
    )
}

/// [`FrictionParams::DEFAULT`].
impl Default for FrictionParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl FrictionParams {
    /// The default profiles: `T_s(θ) = 9·[1 + 0.15 cos(θ−φ1) + 0.10 cos(90θ−φZ) + 0.03 cos(180θ−φ2Z)]`,
    /// `T_d = 0.8·T_s`. Worm A: `φ = (0.5, 1.2, 2.6)` rad. Worm B meshes on the opposite side
    /// of the wheel, so its eccentricity phase is `0.5 + π`; its tooth phases are
    /// `(2.9, 0.4)` rad. The phases are plausible fixed choices, not measured values.
    pub const DEFAULT: Self = {
        let a = default_static(0.5, 1.2, 2.6);
        let b = default_static(0.5 + core::f64::consts::PI, 2.9, 0.4);
        Self {
            worm_a: WormFriction {
                static_friction: a,
                dynamic_friction: a.scaled(DYNAMIC_RATIO),
            },
            worm_b: WormFriction {
                static_friction: b,
                dynamic_friction: b.scaled(DYNAMIC_RATIO),
            },
            preload_drag: 0.5,
            viscous: 0.0,
            zero_velocity_band: 1e-4,
            variation: 0.02,
        }
    };

    /// No friction anywhere (useful with [`Karnopp`](crate::Karnopp) only to test the band;
    /// use [`Frictionless`](crate::Frictionless) for an ideal mechanism).
    pub const NONE: Self = Self {
        worm_a: WormFriction {
            static_friction: Profile::ZERO,
            dynamic_friction: Profile::ZERO,
        },
        worm_b: WormFriction {
            static_friction: Profile::ZERO,
            dynamic_friction: Profile::ZERO,
        },
        preload_drag: 0.0,
        viscous: 0.0,
        zero_velocity_band: 1e-4,
        variation: 0.0,
    };

    /// The profiles of `worm`.
    pub const fn worm(&self, worm: Worm) -> &WormFriction {
        match worm {
            Worm::A => &self.worm_a,
            Worm::B => &self.worm_b,
        }
    }

    /// Nominal static friction `T_s,w(θ) + T_pre` of `worm` (no variation), N·m.
    pub fn static_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.worm(worm).static_friction.value(theta) + self.preload_drag
    }

    /// Its slope `dT_s,w/dθ`, N·m/rad.
    pub fn static_slope(&self, worm: Worm, theta: f64) -> f64 {
        self.worm(worm).static_friction.slope(theta)
    }

    /// Nominal dynamic friction `T_d,w(θ) + T_pre` of `worm` (no variation), N·m.
    pub fn dynamic_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.worm(worm).dynamic_friction.value(theta) + self.preload_drag
    }

    fn validate(&self) -> Result<(), ParamError> {
        let profiles = [
            (
                &self.worm_a.static_friction,
                "friction.worm_a.static_friction",
            ),
            (
                &self.worm_a.dynamic_friction,
                "friction.worm_a.dynamic_friction",
            ),
            (
                &self.worm_b.static_friction,
                "friction.worm_b.static_friction",
            ),
            (
                &self.worm_b.dynamic_friction,
                "friction.worm_b.dynamic_friction",
            ),
        ];
        for (p, field) in profiles {
            check(p, field)?;
        }
        non_negative(self.preload_drag, "friction.preload_drag")?;
        non_negative(self.viscous, "friction.viscous")?;
        positive(self.zero_velocity_band, "friction.zero_velocity_band")?;
        finite(self.variation, "friction.variation")?;
        if !(0.0..=0.5).contains(&self.variation) {
            return Err(ParamError::OutOfRange("friction.variation"));
        }
        // The stick-slip integrator relies on T_d + B·DV ≤ T_s at every angle: otherwise the
        // wheel could neither stick nor slide at the edge of the band.
        let margin = self.viscous * self.zero_velocity_band;
        for (w, field) in [
            (&self.worm_a, "friction.worm_a"),
            (&self.worm_b, "friction.worm_b"),
        ] {
            if difference_lower_bound(&w.static_friction, &w.dynamic_friction) < margin {
                return Err(ParamError::DynamicAboveStatic(field));
            }
        }
        Ok(())
    }
}

/// Parameters of the [`LuGre`](crate::LuGre) model (Canudas de Wit et al. 1995), at the wheel.
///
/// `F_s(θ)` and `F_c(θ)` are the static and dynamic profiles of [`FrictionParams`]; `σ2` is
/// [`FrictionParams::viscous`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct LuGreParams {
    /// Bristle stiffness `σ0`, N·m/rad. Default 3e5: ~1 count of presliding at breakaway.
    pub stiffness: f64,
    /// Bristle damping `σ1`, N·m·s/rad. Default 700 (`≈ √(σ0·J)`, damping ratio ½).
    pub damping: f64,
    /// Stribeck velocity `v_s`, rad/s. Default 0.01.
    pub stribeck_velocity: f64,
    /// Longest integration sub-step, s. Default 10 µs (100 per 1 ms period). At least
    /// `period /` [`LuGreParams::MAX_SUBSTEPS`]: a shorter one is refused, not integrated for
    /// ever.
    pub substep: f64,
}

/// [`LuGreParams::DEFAULT`].
impl Default for LuGreParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl LuGreParams {
    /// The defaults above.
    pub const DEFAULT: Self = Self {
        stiffness: 3e5,
        damping: 700.0,
        stribeck_velocity: 0.01,
        substep: 1e-5,
    };

    /// The most sub-steps per control period (4096, as the compliant drive's integrator):
    /// `substep ≥ period / 4096`.
    pub const MAX_SUBSTEPS: u32 = 4096;

    fn validate(&self, inertia: f64, viscous: f64, period: f64) -> Result<(), ParamError> {
        positive(self.stiffness, "lugre.stiffness")?;
        non_negative(self.damping, "lugre.damping")?;
        positive(self.stribeck_velocity, "lugre.stribeck_velocity")?;
        positive(self.substep, "lugre.substep")?;
        // Both are finite and positive here (checked above and by the caller).
        if period / self.substep > f64::from(Self::MAX_SUBSTEPS) {
            return Err(ParamError::OutOfRange("lugre.substep"));
        }
        // Symplectic Euler on the bristle oscillator is stable for h·ω_n < 2 and
        // h·(σ1 + σ2)/J < 2; keep a factor of two in hand.
        let h = self.substep;
        if h * libm::sqrt(self.stiffness / inertia) > 1.0
            || h * (self.damping + viscous) / inertia > 1.0
        {
            return Err(ParamError::StepTooLarge("lugre.substep"));
        }
        Ok(())
    }
}

/// Parameters of the [`Stribeck`](crate::Stribeck) model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct StribeckParams {
    /// Stribeck velocity `v_s`, rad/s. Default 0.01.
    pub stribeck_velocity: f64,
}

/// [`StribeckParams::DEFAULT`].
impl Default for StribeckParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl StribeckParams {
    /// The default above.
    pub const DEFAULT: Self = Self {
        stribeck_velocity: 0.01,
    };

    fn validate(&self) -> Result<(), ParamError> {
        positive(self.stribeck_velocity, "stribeck.stribeck_velocity")
    }
}

/// Every parameter of the plant.
///
/// ```
/// use twinworm_plant::{ParamError, Params};
/// let mut p = Params::default();
/// assert_eq!(p.inertia, 1.62);
/// p.inertia = 0.0;
/// assert_eq!(p.validate(), Err(ParamError::NotPositive("inertia")));
/// ```
///
/// # Model files (feature `serde`)
///
/// With the `serde` feature, `Params` and every type in it implement `Serialize` and
/// `Deserialize`. The keys are the field names (snake_case, as in the validation errors'
/// dotted paths: `friction.worm_a.static_friction`); enum variants are snake_case too
/// (`"dac": {"bits": 12}` or `"dac": "continuous"`; a worm is `"A"` or `"B"`, as the logs write it). What a file
/// may leave out follows what has a default:
///
/// - `Params` and its parts with a `DEFAULT` (`actuator`, `encoder`, `friction`, `lugre`,
///   `stribeck`) fill every missing key from it, so a file holds only what differs from the
///   defaults (`{}` is [`Params::DEFAULT`]).
/// - A [`WormFriction`], a [`Profile`](crate::Profile) and a [`Harmonic`](crate::Harmonic)
///   have no default of their own (worm A's and worm B's profiles differ, and half a Fourier
///   series merged with another is rarely meant), so when one is given all of its keys are
///   required: `{"mean": 9.0, "harmonics": [{"order": 1, "amplitude": 1.35, "phase": 0.5}]}`;
///   a flat profile is `{"mean": 9.0, "harmonics": []}`.
/// - Unknown keys are refused at every level, so a misspelt parameter is an error, never a
///   silently kept default.
///
/// Reading a file does not validate it: call [`Params::validate`] (the [`Plant`](crate::Plant)
/// constructors do). Floats are written in the shortest form that reads back to the same
/// bits; a reader must parse them exactly (serde_json: feature `float_roundtrip`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Params {
    /// Inertia `J` at the wheel, kg·m². Default 1.62 (2e-4 kg·m² at the motor × 90²).
    pub inertia: f64,
    /// Control period: one [`Plant::step`](crate::Plant::step) advances it, s. Default 1 ms.
    pub period: f64,
    /// Teeth `Z` of the worm wheel: the meshing order of the default profiles. Default 90.
    pub teeth: u16,
    /// DAC, amplifier, motor and gear.
    pub actuator: ActuatorParams,
    /// Encoder on the wheel.
    pub encoder: EncoderParams,
    /// Friction profiles, preload, viscous term, Karnopp band, per-move variation.
    pub friction: FrictionParams,
    /// Extra parameters of the LuGre model.
    pub lugre: LuGreParams,
    /// Extra parameters of the Stribeck model.
    pub stribeck: StribeckParams,
}

impl Params {
    /// The defaults documented on each field (and on each part's `DEFAULT`).
    pub const DEFAULT: Self = Self {
        inertia: 1.62,
        period: 1e-3,
        teeth: TEETH,
        actuator: ActuatorParams::DEFAULT,
        encoder: EncoderParams::DEFAULT,
        friction: FrictionParams::DEFAULT,
        lugre: LuGreParams::DEFAULT,
        stribeck: StribeckParams::DEFAULT,
    };

    /// Checks every field; the error names the first bad one.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive(self.inertia, "inertia")?;
        positive(self.period, "period")?;
        if self.teeth == 0 {
            return Err(ParamError::NotPositive("teeth"));
        }
        self.actuator.validate()?;
        self.encoder.validate()?;
        self.friction.validate()?;
        self.lugre
            .validate(self.inertia, self.friction.viscous, self.period)?;
        self.stribeck.validate()
    }

    /// Nominal static friction of worm A (the control worm of a positive move) at `theta`,
    /// preload included, no variation, N·m. See [`FrictionParams::static_friction`].
    pub fn nominal_static_friction(&self, theta: f64) -> f64 {
        self.friction.static_friction(Worm::A, theta)
    }

    /// Its slope `dT_s/dθ` (worm A), N·m/rad.
    pub fn nominal_static_slope(&self, theta: f64) -> f64 {
        self.friction.static_slope(Worm::A, theta)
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
    fn defaults_are_valid() {
        assert_eq!(Params::DEFAULT.validate(), Ok(()));
        assert_eq!(Params::default(), Params::DEFAULT);
    }

    #[test]
    fn default_profile_is_the_design_formula() {
        let f = FrictionParams::DEFAULT;
        for i in 0..100 {
            let th = 0.0631 * f64::from(i);
            let ts = 9.0
                * (1.0
                    + 0.15 * (th - 0.5).cos()
                    + 0.10 * (90.0 * th - 1.2).cos()
                    + 0.03 * (180.0 * th - 2.6).cos());
            assert!((f.static_friction(Worm::A, th) - (ts + 0.5)).abs() < 1e-12);
            assert!((f.dynamic_friction(Worm::A, th) - (0.8 * ts + 0.5)).abs() < 1e-12);
        }
    }

    /// Each case breaks one field and expects the error that names it.
    #[test]
    fn validation_names_the_bad_field() {
        type Edit = fn(&mut Params);
        let cases: [(Edit, ParamError); 26] = [
            (|p| p.inertia = f64::NAN, ParamError::NotFinite("inertia")),
            (|p| p.inertia = -1.0, ParamError::NotPositive("inertia")),
            (|p| p.period = 0.0, ParamError::NotPositive("period")),
            (
                |p| p.period = f64::INFINITY,
                ParamError::NotFinite("period"),
            ),
            (|p| p.teeth = 0, ParamError::NotPositive("teeth")),
            (
                |p| p.actuator.dac = DacResolution::Bits(0),
                ParamError::OutOfRange("actuator.dac"),
            ),
            (
                |p| p.actuator.dac = DacResolution::Bits(25),
                ParamError::OutOfRange("actuator.dac"),
            ),
            (
                |p| p.actuator.dac_min_v = 10.0,
                ParamError::InvertedLimits("actuator.dac_min_v"),
            ),
            (
                |p| p.actuator.dac_max_v = f64::NAN,
                ParamError::NotFinite("actuator.dac_max_v"),
            ),
            (
                |p| p.actuator.motor_gain = 0.0,
                ParamError::NotPositive("actuator.motor_gain"),
            ),
            (
                |p| p.actuator.gear_ratio = -90.0,
                ParamError::NotPositive("actuator.gear_ratio"),
            ),
            (
                |p| p.actuator.torque_limit = 0.0,
                ParamError::NotPositive("actuator.torque_limit"),
            ),
            (
                |p| p.encoder.counts_per_rev = 0,
                ParamError::NotPositive("encoder.counts_per_rev"),
            ),
            (
                |p| p.encoder.noise = -0.1,
                ParamError::Negative("encoder.noise"),
            ),
            (
                |p| p.friction.worm_b.static_friction = Profile::constant(f64::NAN),
                ParamError::NotFinite("friction.worm_b.static_friction"),
            ),
            (
                |p| {
                    p.friction.worm_a.dynamic_friction =
                        Profile::new(1.0, [Harmonic::new(1, 2.0, 0.0)])
                },
                ParamError::NegativeFriction("friction.worm_a.dynamic_friction"),
            ),
            (
                |p| {
                    p.friction.worm_a.dynamic_friction =
                        p.friction.worm_a.static_friction.scaled(1.01)
                },
                ParamError::DynamicAboveStatic("friction.worm_a"),
            ),
            (
                |p| p.friction.preload_drag = -0.5,
                ParamError::Negative("friction.preload_drag"),
            ),
            (
                |p| p.friction.viscous = f64::NAN,
                ParamError::NotFinite("friction.viscous"),
            ),
            (
                |p| p.friction.zero_velocity_band = 0.0,
                ParamError::NotPositive("friction.zero_velocity_band"),
            ),
            (
                |p| p.friction.variation = 0.6,
                ParamError::OutOfRange("friction.variation"),
            ),
            (
                |p| p.lugre.substep = 1e-2,
                ParamError::StepTooLarge("lugre.substep"),
            ),
            (
                |p| p.lugre.substep = 1e-300,
                ParamError::OutOfRange("lugre.substep"),
            ),
            (
                |p| p.lugre.substep = 1e-3 / 4097.0,
                ParamError::OutOfRange("lugre.substep"),
            ),
            (
                |p| p.lugre.stiffness = 0.0,
                ParamError::NotPositive("lugre.stiffness"),
            ),
            (
                |p| p.stribeck.stribeck_velocity = -1.0,
                ParamError::NotPositive("stribeck.stribeck_velocity"),
            ),
        ];
        for (edit, expected) in cases {
            let mut p = Params::DEFAULT;
            edit(&mut p);
            assert_eq!(p.validate(), Err(expected));
            assert_eq!(p.validate().unwrap_err().field(), expected.field());
        }
    }

    #[test]
    fn viscous_margin_is_required_at_the_band_edge() {
        let mut p = Params::DEFAULT;
        let same = p.friction.worm_a.static_friction;
        p.friction.worm_a.dynamic_friction = same;
        p.friction.worm_b.dynamic_friction = p.friction.worm_b.static_friction;
        assert_eq!(
            p.validate(),
            Ok(()),
            "T_d = T_s is allowed without viscous friction"
        );
        p.friction.viscous = 1.0;
        assert_eq!(
            p.validate(),
            Err(ParamError::DynamicAboveStatic("friction.worm_a"))
        );
    }

    #[test]
    fn errors_display_the_field() {
        let text = format!("{}", ParamError::NotPositive("inertia"));
        assert_eq!(text, "inertia must be positive");
    }
}

#[cfg(all(test, feature = "serde"))]
mod serde_tests {
    use super::*;

    /// Every number in `p`, floats as their bits, in a fixed order (the unused harmonic slots
    /// included, through `Profile`'s `PartialEq` in the callers).
    fn bits(p: &Params) -> Vec<u64> {
        let profile = |v: &mut Vec<u64>, pr: &Profile| {
            v.push(pr.mean().to_bits());
            for h in pr.harmonics() {
                v.extend([u64::from(h.order), h.amplitude.to_bits(), h.phase.to_bits()]);
            }
        };
        let a = &p.actuator;
        let dac = match a.dac {
            DacResolution::Bits(n) => u64::from(n),
            DacResolution::Continuous => u64::MAX,
        };
        let mut v = vec![
            p.inertia.to_bits(),
            p.period.to_bits(),
            u64::from(p.teeth),
            dac,
        ];
        v.extend(
            [
                a.dac_min_v,
                a.dac_max_v,
                a.motor_gain,
                a.gear_ratio,
                a.torque_limit,
            ]
            .map(f64::to_bits),
        );
        v.extend([
            u64::from(p.encoder.counts_per_rev),
            p.encoder.noise.to_bits(),
        ]);
        let f = &p.friction;
        for w in [&f.worm_a, &f.worm_b] {
            profile(&mut v, &w.static_friction);
            profile(&mut v, &w.dynamic_friction);
        }
        v.extend([f.preload_drag, f.viscous, f.zero_velocity_band, f.variation].map(f64::to_bits));
        let l = &p.lugre;
        v.extend([l.stiffness, l.damping, l.stribeck_velocity, l.substep].map(f64::to_bits));
        v.push(p.stribeck.stribeck_velocity.to_bits());
        v
    }

    #[test]
    fn default_params_round_trip_through_json_bit_for_bit() {
        let p = Params::DEFAULT;
        let json = serde_json::to_string(&p).unwrap();
        let back: Params = serde_json::from_str(&json).unwrap();
        assert_eq!(bits(&back), bits(&p));
        assert_eq!(back, p, "unused harmonic slots too");
        assert_eq!(serde_json::to_string(&back).unwrap(), json);
    }

    #[test]
    fn a_continuous_dac_and_a_flat_profile_round_trip() {
        let mut p = Params::DEFAULT;
        p.actuator.dac = DacResolution::Continuous;
        p.friction.worm_b.dynamic_friction = Profile::constant(-0.0);
        let back: Params = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(bits(&back), bits(&p));
        assert_eq!(back, p);
    }

    #[test]
    fn unknown_keys_are_refused_at_every_level() {
        for json in [
            r#"{"intertia": 2.0}"#,
            r#"{"friction": {"preload": 0.1}}"#,
            r#"{"lugre": {"sigma0": 1e5}}"#,
            r#"{"friction": {"worm_a": {"static_friction": {"mean": 9.0, "harmonics": [],
                "len": 0}, "dynamic_friction": {"mean": 7.0, "harmonics": []}}}}"#,
            r#"{"friction": {"worm_a": {"static_friction": {"mean": 9.0, "harmonics":
                [{"order": 1, "amplitude": 0.1, "phase": 0.0, "phi": 1.0}]},
                "dynamic_friction": {"mean": 7.0, "harmonics": []}}}}"#,
        ] {
            let e = serde_json::from_str::<Params>(json).unwrap_err();
            assert!(e.to_string().contains("unknown field"), "{json}: {e}");
        }
    }

    #[test]
    fn a_partial_file_fills_the_rest_from_the_defaults() {
        let p: Params = serde_json::from_str(
            r#"{"inertia": 2.0, "actuator": {"dac": {"bits": 16}}, "lugre": {"stiffness": 1e5},
                "friction": {"preload_drag": 0.7,
                    "worm_b": {"static_friction": {"mean": 9.0, "harmonics": []},
                               "dynamic_friction": {"mean": 7.0, "harmonics": []}}}}"#,
        )
        .unwrap();
        let mut expected = Params::DEFAULT;
        expected.inertia = 2.0;
        expected.actuator.dac = DacResolution::Bits(16);
        expected.lugre.stiffness = 1e5;
        expected.friction.preload_drag = 0.7;
        expected.friction.worm_b = WormFriction {
            static_friction: Profile::constant(9.0),
            dynamic_friction: Profile::constant(7.0),
        };
        assert_eq!(p, expected);
        assert_eq!(
            serde_json::from_str::<Params>("{}").unwrap(),
            Params::DEFAULT
        );
    }

    #[test]
    fn a_profile_is_never_half_given() {
        // No default to merge with: a worm or a profile in a file is complete.
        for json in [
            r#"{"friction": {"worm_a": {"static_friction": {"mean": 9.0, "harmonics": []}}}}"#,
            r#"{"friction": {"worm_a": {"static_friction": {"mean": 9.0},
                "dynamic_friction": {"mean": 7.0, "harmonics": []}}}}"#,
        ] {
            let e = serde_json::from_str::<Params>(json).unwrap_err();
            assert!(e.to_string().contains("missing field"), "{json}: {e}");
        }
    }

    #[test]
    fn enums_are_snake_case() {
        assert_eq!(
            serde_json::to_string(&DacResolution::Bits(12)).unwrap(),
            r#"{"bits":12}"#
        );
        assert_eq!(
            serde_json::to_string(&DacResolution::Continuous).unwrap(),
            r#""continuous""#
        );
        assert_eq!(serde_json::to_string(&Worm::A).unwrap(), r#""A""#);
        assert_eq!(serde_json::from_str::<Worm>(r#""B""#).unwrap(), Worm::B);
    }

    /// The top-level keys of a model file, derived from serde: downstream parameter lists
    /// (bindings, file templates) can be built the same way instead of by hand.
    #[test]
    fn top_level_field_names_come_from_serde() {
        let value = serde_json::to_value(Params::DEFAULT).unwrap();
        let mut keys: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            [
                "actuator", "encoder", "friction", "inertia", "lugre", "period", "stribeck",
                "teeth"
            ]
        );
    }
}
