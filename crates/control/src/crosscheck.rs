//! The wheel encoder against the motor's own encoder.
//!
//! On a drive whose motor carries an encoder ([`Hardware::read_motor_counts`]), the two
//! readings differ only by the drive's deflection `δ = θ_r − θ_w` (shafts, clutch dead band,
//! mesh) and by their quantisation and noise. A deflection is bounded by the drive: it never
//! spans more than `S` wheel counts ([`Encoders::span_counts`]; the laboratory derives `S` from
//! the stiffnesses, the dead band and the torque the drive can pass). So the envelope of
//! `d = θ_m − θ_w` over the readings since the last reset is at most `S` wide on a healthy
//! table, and wider only when an encoder or the coupling has failed.
//!
//! This catches a frozen wheel encoder in any state in which the motor moves: the wheel
//! reading stops while the motor reading goes on, so the envelope grows by the motor's
//! travel. The table travels at most `S` counts unseen (the curvature checks of
//! [`crate::monitor`] need the command above a breakaway level and a window of 8 to 128
//! ticks instead). It also catches a frozen motor encoder, a slipping coupling and a
//! mis-set gear ratio. A table at rest with a frozen encoder shows nothing, because nothing
//! moves; the first motion shows it. A reversed motor moves both encoders together and is
//! the curvature checks' to find.
//!
//! # Arithmetic
//!
//! With `N_w` wheel counts and `N_m` motor counts per wheel revolution (the motor encoder's
//! counts per motor turn times the gear ratio, a whole number), readings `w`, `m` relative to
//! those at the reset give `d·N_w·N_m = m·N_w − w·N_m` in units of `1/N_m` wheel counts:
//! exact integers (`i128`), no float, no drift over any number of revolutions.
//!
//! [`Hardware::read_motor_counts`]: crate::hw::Hardware::read_motor_counts

use crate::{ConfigError, Problem, Real, monitor::Implausibility};

/// The two encoders and the most the drive's deflection spans.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Encoders<F> {
    /// `N_w`: wheel-encoder counts per wheel revolution.
    pub wheel_counts_per_rev: u64,
    /// `N_m`: motor-encoder counts per wheel revolution (per motor turn times the gear
    /// ratio).
    pub motor_counts_per_rev: u64,
    /// `S`: the widest the envelope of `θ_m − θ_w` can be on a healthy table, wheel counts
    /// (deflection, both encoders' quantisation and the wheel encoder's noise included).
    /// Range `(0, 10⁶]`.
    pub span_counts: F,
}

/// The largest `N_w` or `N_m` accepted (`2⁴⁰`): every product stays exact in `i128`.
pub const MAX_COUNTS_PER_REV: u64 = 1 << 40;

impl<F: Real> Encoders<F> {
    /// The same values in another float `G` (each rounded to nearest: exact from `f32` to
    /// `f64`; a board runs the host's `f64` design in `f32`).
    pub fn cast<G: Real>(&self) -> Encoders<G> {
        Encoders {
            wheel_counts_per_rev: self.wheel_counts_per_rev,
            motor_counts_per_rev: self.motor_counts_per_rev,
            span_counts: G::of(self.span_counts.to_f64()),
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// The field that is out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field: &'static str, n: u64| {
            if (1..=MAX_COUNTS_PER_REV).contains(&n) {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    problem: Problem::OutOfRange,
                })
            }
        };
        range("wheel_counts_per_rev", self.wheel_counts_per_rev)?;
        range("motor_counts_per_rev", self.motor_counts_per_rev)?;
        crate::axis::positive("span_counts", self.span_counts)?;
        if self.span_counts > F::of(1e6) {
            return Err(ConfigError {
                field: "span_counts",
                problem: Problem::OutOfRange,
            });
        }
        Ok(())
    }
}

/// The cross-check's state: the readings at the reset and the envelope of `d` since.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossCheck {
    wheel_counts_per_rev: i128,
    motor_counts_per_rev: i128,
    /// `S·N_m`, rounded up.
    span: i128,
    reference: Option<(i64, i64)>,
    low: i128,
    high: i128,
}

impl CrossCheck {
    /// A cross-check of `encoders`, after [`Encoders::validate`].
    ///
    /// # Errors
    /// The first invalid field of `encoders`.
    pub fn new<F: Real>(encoders: &Encoders<F>) -> Result<Self, ConfigError> {
        encoders.validate()?;
        let motor = i128::from(encoders.motor_counts_per_rev);
        // S·N_m ≤ 10⁶·2⁴⁰: exact enough in f64 and far inside i128.
        let span = libm::ceil(encoders.span_counts.to_f64() * encoders.motor_counts_per_rev as f64);
        Ok(Self {
            wheel_counts_per_rev: i128::from(encoders.wheel_counts_per_rev),
            motor_counts_per_rev: motor,
            span: span as i128,
            reference: None,
            low: 0,
            high: 0,
        })
    }

    /// Forgets the readings: the envelope starts again at the next pair.
    pub fn reset(&mut self) {
        self.reference = None;
        self.low = 0;
        self.high = 0;
    }

    /// The width of the envelope so far, wheel counts.
    pub fn width_counts(&self) -> f64 {
        (self.high - self.low) as f64 / self.motor_counts_per_rev as f64
    }

    /// Takes one period's readings (`wheel` and `motor`, each in its own counts); an
    /// [`Implausibility::EncodersDisagree`] when their envelope has grown wider than `S`.
    pub fn check(&mut self, wheel: i64, motor: i64) -> Option<Implausibility> {
        let (w0, m0) = *self.reference.get_or_insert((wheel, motor));
        let dw = i128::from(wheel) - i128::from(w0);
        let dm = i128::from(motor) - i128::from(m0);
        // |dw|, |dm| < 2⁶⁴ and both counts per revolution ≤ 2⁴⁰: no overflow.
        let d = dm * self.wheel_counts_per_rev - dw * self.motor_counts_per_rev;
        self.low = self.low.min(d);
        self.high = self.high.max(d);
        (self.high - self.low > self.span).then_some(Implausibility::EncodersDisagree)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 200,000 wheel counts and 90 × 131,072 motor counts per revolution.
    fn model(span: f64) -> Encoders<f64> {
        Encoders {
            wheel_counts_per_rev: 200_000,
            motor_counts_per_rev: 90 * 131_072,
            span_counts: span,
        }
    }

    #[test]
    fn agreeing_encoders_never_alarm_over_many_revolutions() {
        let mut c = CrossCheck::new(&model(2.0)).unwrap();
        // The exact relation m = w·N_m/N_w (floored), over 100 revolutions.
        let ratio = 90.0 * 131_072.0 / 200_000.0;
        for w in (0..20_000_000i64).step_by(997) {
            let m = (w as f64 * ratio).floor() as i64 + 1_000_000_000;
            assert_eq!(c.check(w + 12_345, m), None, "{w}");
        }
        assert!(
            c.width_counts() < 1.0 / ratio + 1e-9,
            "{}",
            c.width_counts()
        );
    }

    #[test]
    fn a_frozen_wheel_encoder_alarms_once_the_motor_has_moved_the_span() {
        let mut c = CrossCheck::new(&model(10.0)).unwrap();
        let per_count = 90 * 131_072 / 200_000; // 58 motor counts per wheel count, floored
        assert_eq!(c.check(500, 0), None);
        // The wheel reading stays at 500 while the motor turns on.
        let mut alarmed_at = None;
        for k in 1..100i64 {
            if c.check(500, k * per_count).is_some() {
                alarmed_at = Some(k);
                break;
            }
        }
        // 10 counts of span: the alarm comes with the 11th count of motor travel (58/58.98
        // wheel counts per step).
        assert_eq!(alarmed_at, Some(11));
        // A reset forgets it.
        c.reset();
        assert_eq!(c.check(500, 11 * per_count), None);
    }

    #[test]
    fn a_frozen_motor_encoder_alarms_too() {
        let mut c = CrossCheck::new(&model(5.0)).unwrap();
        let hits: Vec<bool> = (0..10).map(|w| c.check(w, 7).is_some()).collect();
        assert_eq!(
            hits,
            [
                false, false, false, false, false, false, true, true, true, true
            ]
        );
    }

    #[test]
    fn extreme_readings_do_not_overflow() {
        let mut c = CrossCheck::new(&Encoders {
            wheel_counts_per_rev: MAX_COUNTS_PER_REV,
            motor_counts_per_rev: MAX_COUNTS_PER_REV,
            span_counts: 1e6,
        })
        .unwrap();
        assert_eq!(c.check(i64::MIN, i64::MAX), None);
        assert_eq!(
            c.check(i64::MAX, i64::MIN),
            Some(Implausibility::EncodersDisagree)
        );
    }

    #[test]
    fn invalid_models_are_refused_by_field() {
        let bad = [
            (
                Encoders {
                    wheel_counts_per_rev: 0,
                    ..model(1.0)
                },
                "wheel_counts_per_rev",
            ),
            (
                Encoders {
                    motor_counts_per_rev: MAX_COUNTS_PER_REV + 1,
                    ..model(1.0)
                },
                "motor_counts_per_rev",
            ),
            (model(0.0), "span_counts"),
            (model(f64::NAN), "span_counts"),
            (model(2e6), "span_counts"),
        ];
        for (m, field) in bad {
            assert_eq!(CrossCheck::new(&m).unwrap_err().field, field);
        }
    }
}
