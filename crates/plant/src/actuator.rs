//! The actuator chain: see [`Actuator`].

use crate::params::{ActuatorParams, DacResolution};

/// What the actuator applies for one command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// DAC code written, `None` for a continuous DAC.
    pub code: Option<u32>,
    /// DAC output, V.
    pub volts: f64,
    /// Torque applied to the wheel, N·m.
    pub torque: f64,
    /// Whether the command was clipped by the DAC range or the torque limit.
    pub saturated: bool,
}

/// The DAC, amplifier, motor and gear of [`ActuatorParams`]:
///
/// ```text
/// V*  = u / (N·K)                         ideal DAC voltage for the command u (N·m at the wheel)
/// c   = round(clamp((V* − V_min)/LSB, 0, 2ⁿ − 1)),   LSB = (V_max − V_min)/2ⁿ, ties to even
/// V   = V_min + c·LSB                     (Continuous: V = clamp(V*, V_min, V_max))
/// T_in = clamp(N·K·V, −T_max, T_max)
/// ```
///
/// `K` is the motor torque per volt (amplifier × torque constant), `N` the gear ratio. With the
/// defaults (±10 V, 12 bits, K = 0.2 N·m/V, N = 90) one code is 0.087890625 N·m at the wheel,
/// code 2048 is exactly 0 V, and the DAC range itself saturates the torque at −180 /
/// +179.912 N·m. A NaN command is treated as 0 N·m.
///
/// ```
/// use twinworm_plant::{Actuator, ActuatorParams};
/// let act = Actuator::new(&ActuatorParams::DEFAULT);
/// assert_eq!(act.torque_step(), 0.087890625);
/// let d = act.drive(1.0);
/// assert_eq!(d.code, Some(2059)); // 2048 + round(1.0 / 0.0879)
/// assert!(act.drive(500.0).saturated);
/// assert_eq!(act.drive(f64::NAN).torque, 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    resolution: DacResolution,
    v_min: f64,
    v_max: f64,
    lsb: f64,
    max_code: u32,
    wheel_gain: f64,
    torque_limit: f64,
    /// `1/(N·K)`: the per-period path multiplies instead of dividing.
    volts_per_nm: f64,
    /// `1/LSB`.
    codes_per_volt: f64,
}

impl Actuator {
    /// The actuator of `p` (assumed validated: see [`Params::validate`](crate::Params::validate)).
    pub fn new(p: &ActuatorParams) -> Self {
        let (lsb, max_code) = match p.dac {
            DacResolution::Bits(n) => {
                let levels = 1u32 << n.clamp(1, 24);
                ((p.dac_max_v - p.dac_min_v) / f64::from(levels), levels - 1)
            }
            DacResolution::Continuous => (0.0, 0),
        };
        Self {
            resolution: p.dac,
            v_min: p.dac_min_v,
            v_max: p.dac_max_v,
            lsb,
            max_code,
            wheel_gain: p.gear_ratio * p.motor_gain,
            torque_limit: p.torque_limit,
            volts_per_nm: 1.0 / (p.gear_ratio * p.motor_gain),
            codes_per_volt: if lsb > 0.0 { 1.0 / lsb } else { 0.0 },
        }
    }

    /// Wheel torque per DAC volt `N·K`, N·m/V.
    pub const fn wheel_gain(&self) -> f64 {
        self.wheel_gain
    }

    /// Wheel torque of one DAC code, N·m (0 for a continuous DAC).
    pub const fn torque_step(&self) -> f64 {
        self.wheel_gain * self.lsb
    }

    /// Torque limit, ±N·m.
    pub const fn torque_limit(&self) -> f64 {
        self.torque_limit
    }

    /// What the chain applies for the command `command` (N·m at the wheel).
    pub fn drive(&self, command: f64) -> Drive {
        let command = if command.is_nan() { 0.0 } else { command };
        let ideal = command * self.volts_per_nm;
        let (code, volts, mut saturated) = match self.resolution {
            DacResolution::Bits(_) => {
                let x = (ideal - self.v_min) * self.codes_per_volt;
                let top = f64::from(self.max_code);
                let code = round_half_even(clamp(x, 0.0, top));
                (
                    Some(code as u32),
                    self.v_min + code * self.lsb,
                    !(-0.5..=top + 0.5).contains(&x),
                )
            }
            DacResolution::Continuous => {
                let v = clamp(ideal, self.v_min, self.v_max);
                (None, v, v != ideal)
            }
        };
        let raw_torque = self.wheel_gain * volts;
        let torque = clamp(raw_torque, -self.torque_limit, self.torque_limit);
        saturated |= torque != raw_torque;
        Drive {
            code,
            volts,
            torque,
            saturated,
        }
    }
}

/// Nearest integer, ties to even, for `0 ≤ x < 2⁵²` (adding and removing 2⁵² leaves no
/// fraction bits; plain IEEE arithmetic, so the same bits everywhere and no library call).
#[inline]
fn round_half_even(x: f64) -> f64 {
    const MAGIC: f64 = 4_503_599_627_370_496.0; // 2^52
    (x + MAGIC) - MAGIC
}

/// `x` clamped into `[lo, hi]` by compare and select.
///
/// Not `f64::clamp`: its `lo <= hi` assertion formats floats when it fails, and that pulls
/// core's float formatting (~16 KB) into a firmware image. `lo <= hi` holds here by
/// validation, and `x` is never NaN (`drive` maps a NaN command to 0).
#[inline(always)]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const STEP: f64 = 18.0 * 20.0 / 4096.0;

    fn default() -> Actuator {
        Actuator::new(&ActuatorParams::DEFAULT)
    }

    #[test]
    fn zero_command_is_exactly_zero_torque() {
        let d = default().drive(0.0);
        assert_eq!(d.code, Some(2048));
        assert_eq!(d.torque, 0.0);
        assert!(!d.saturated);
    }

    #[test]
    fn torque_is_quantised_to_dac_steps() {
        let act = default();
        assert_eq!(act.torque_step(), STEP);
        for i in -200..200 {
            let u = 0.0123 * f64::from(i);
            let t = act.drive(u).torque;
            let steps = t / STEP;
            assert!((steps - steps.round()).abs() < 1e-9, "{u} -> {t}");
            assert!((t - u).abs() <= 0.5 * STEP + 1e-12);
        }
    }

    #[test]
    fn saturates_at_the_dac_range() {
        let act = default();
        let hi = act.drive(1e6);
        assert_eq!(hi.code, Some(4095));
        assert!((hi.torque - (180.0 - STEP)).abs() < 1e-12);
        assert!(hi.saturated);
        let lo = act.drive(-1e6);
        assert_eq!((lo.code, lo.torque, lo.saturated), (Some(0), -180.0, true));
    }

    #[test]
    fn torque_limit_clamps_a_stronger_amplifier() {
        let p = ActuatorParams {
            motor_gain: 0.4,
            ..ActuatorParams::DEFAULT
        };
        let d = Actuator::new(&p).drive(300.0);
        assert_eq!(d.torque, 180.0);
        assert!(d.saturated);
    }

    #[test]
    fn continuous_dac_passes_the_command() {
        let p = ActuatorParams {
            dac: DacResolution::Continuous,
            ..ActuatorParams::DEFAULT
        };
        let act = Actuator::new(&p);
        let d = act.drive(12.345);
        assert_eq!(d.code, None);
        assert!((d.torque - 12.345).abs() < 1e-12);
        assert_eq!(act.torque_step(), 0.0);
        assert_eq!(act.drive(-400.0).torque, -180.0);
    }

    #[test]
    fn rounding_ties_go_to_even() {
        assert_eq!(round_half_even(2.5), 2.0);
        assert_eq!(round_half_even(3.5), 4.0);
        assert_eq!(round_half_even(4094.49), 4094.0);
        assert_eq!(round_half_even(0.0), 0.0);
    }

    proptest! {
        #[test]
        fn drive_is_monotonic_and_bounded(a in -300.0f64..300.0, b in -300.0f64..300.0) {
            let act = default();
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            prop_assert!(act.drive(lo).torque <= act.drive(hi).torque);
            prop_assert!(act.drive(a).torque.abs() <= 180.0);
        }
    }
}
