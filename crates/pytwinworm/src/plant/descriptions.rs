//! What each plant and drive parameter is, for `Plant.PARAMETERS` and
//! `Plant.DRIVE_PARAMETERS` (help text only: a field missing here is still a keyword,
//! described by its path).

use super::keywords::Field;

/// What each parameter is, by serde path, for `Plant.PARAMETERS` (help text only: a field
/// missing here is still a keyword, described by its path). The units and meanings are
/// those documented on `twinworm_plant::Params`.
pub const DESCRIPTIONS: &[(&str, &str)] = &[
    ("inertia", "inertia J at the wheel, kg·m²"),
    ("period", "control period, s"),
    ("teeth", "teeth Z of the worm wheel"),
    (
        "actuator.dac",
        "DAC resolution in bits (1..=24), None: unquantised",
    ),
    ("actuator.dac_min_v", "lowest DAC output, V"),
    ("actuator.dac_max_v", "upper end of the DAC range, V"),
    ("actuator.motor_gain", "motor torque per DAC volt, N·m/V"),
    ("actuator.gear_ratio", "worm gear ratio N"),
    ("actuator.torque_limit", "wheel torque saturation, N·m"),
    ("encoder.counts_per_rev", "encoder counts per revolution"),
    ("encoder.noise", "encoder read noise, counts (1σ)"),
    (
        "friction.worm_a.static_friction",
        "static friction profile of worm A, (mean, ((order, amplitude, phase), ...)), N·m",
    ),
    (
        "friction.worm_a.dynamic_friction",
        "dynamic friction profile of worm A, N·m",
    ),
    (
        "friction.worm_b.static_friction",
        "static friction profile of worm B, N·m",
    ),
    (
        "friction.worm_b.dynamic_friction",
        "dynamic friction profile of worm B, N·m",
    ),
    ("friction.preload_drag", "preload drag T_pre, N·m"),
    ("friction.viscous", "viscous coefficient B, N·m·s/rad"),
    (
        "friction.zero_velocity_band",
        "Karnopp zero-velocity band DV, rad/s",
    ),
    (
        "friction.variation",
        "per-move friction variation, relative 1σ",
    ),
    ("lugre.stiffness", "LuGre bristle stiffness σ0, N·m/rad"),
    ("lugre.damping", "LuGre bristle damping σ1, N·m·s/rad"),
    ("lugre.stribeck_velocity", "LuGre Stribeck velocity, rad/s"),
    ("lugre.substep", "LuGre integration sub-step, s"),
    (
        "stribeck.stribeck_velocity",
        "Stribeck velocity of the Stribeck model, rad/s",
    ),
];

/// What each drive parameter is, by serde path, for `Plant.DRIVE_PARAMETERS` (help text only,
/// as [`DESCRIPTIONS`]; the units and ranges are those documented on
/// `twinworm_plant::compliant::Drive`).
pub const DRIVE_DESCRIPTIONS: &[(&str, &str)] = &[
    (
        "drive.rotor_inertia",
        "rotor inertia J_r at the wheel, kg·m²",
    ),
    (
        "drive.worm_inertia",
        "inertia J_k of both worms and their clutches at the wheel, kg·m²",
    ),
    (
        "drive.shaft_stiffness",
        "shaft and clutch stiffness k1 (rotor to worms), N·m/rad at the wheel",
    ),
    (
        "drive.mesh_stiffness",
        "worm-wheel mesh and thrust bearing stiffness k2, N·m/rad",
    ),
    ("drive.damping_ratio", "damping ratio ζ of each coupling"),
    (
        "drive.dead_band",
        "full width 2b of the clutch-handover dead band in θ_r − θ_k, rad",
    ),
    (
        "drive.rotor_friction",
        "share of the mean friction carried by the rotor (Coulomb)",
    ),
    (
        "drive.wheel_friction",
        "share of the mean friction carried by the table bearing (Coulomb)",
    ),
    (
        "drive.amplifier_offset",
        "amplifier torque offset, N·m at the wheel",
    ),
    (
        "drive.cogging_amplitude",
        "motor cogging amplitude T_c, N·m at the wheel",
    ),
    (
        "drive.cogging_periods",
        "cogging periods P per motor revolution",
    ),
    (
        "drive.motor_counts_per_rev",
        "counts per motor revolution of the motor's own encoder (0: none)",
    ),
];

/// `(keyword, description)` of each field, the description from `descriptions` or the path.
pub fn described(fields: &[Field], descriptions: &[(&str, &str)]) -> Vec<(String, String)> {
    fields
        .iter()
        .map(|f| {
            let what = descriptions
                .iter()
                .find(|(p, _)| *p == f.path)
                .map_or_else(|| f.path.clone(), |(_, d)| (*d).to_string());
            (f.keyword.clone(), what)
        })
        .collect()
}
