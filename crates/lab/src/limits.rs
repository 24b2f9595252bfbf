//! The valid range of every numeric parameter that enters the laboratory from outside: one
//! definition, checked where the value enters (the CLI's argument parsers, Python's argument
//! checks, [`Protocol::validate`](crate::experiment::Protocol::validate), the model file),
//! so the command line and Python refuse the same values with the same words.
//!
//! | parameter | valid | why |
//! |---|---|---|
//! | [`TARGETS_PER_CLASS`] `K` | 1 to 100,000 | moves are planned up front |
//! | [`REPEATS`] `M` | 1 to 100,000 | as above |
//! | [`MOVES_PER_CLASS`] `K·M` | 1 to 1,000,000 | per class and controller: bounded memory and time |
//! | [`WINDOW`] | 1 µs to 3,600 s | one move |
//! | [`WINDOW_TICKS`] | 1 to 10,000,000 periods | a move of no tick has no result |
//! | [`ANGLE`] | −1e9 to 1e9 rad | a target, a start, an index step: counts stay exact in `i64` |
//! | [`INERTIA`] | 1e-4 to 1e4 kg·m² | four decades about the table's 1.62 kg·m² |
//! | [`FRICTION_TORQUE`] | 0 to 1e4 N·m | any coefficient of a friction profile, in magnitude |
//! | [`ENCODER_NOISE`] | 0 to 200,000 counts (1σ) | the fault monitor allows for 5σ, at most 10⁶ counts |
//! | [`SENSITIVITY_SEEDS`] | 1 to 10,000 | seeds per value of the sensitivity study (`sweep`) |
//! | [`SENSITIVITY_STEPS`] | 1 to 41 | values per non-pole parameter of the sensitivity study |
//! | [`DESIGNS`] | 1 to 10,000 | designs of a design sweep (`sweep --design`): each is a Table 1 |
//! | [`SURFACE_ROWS`], [`SURFACE_COLUMNS`] | 1 to 1,000 | `fuzzy surface`: a table printed whole |
//! | [`MODEL_FILE_BYTES`] | 1 MiB | a model file is a page of TOML |
//! | [`LOG_FILE_BYTES`] | 4 GiB | a log is read into memory whole |
//! | `lugre.substep` | `period / 4096` and up | [`twinworm_plant::LuGreParams::MAX_SUBSTEPS`] |
//! | PDF `pole` | `0 < pole·period < 0.41809` | [`twinworm_control::pdf::is_discrete_stable`] |
//!
//! The last two depend on the period, so they are checked by the plant's and the
//! controller's own validation rather than listed as constants here.

use core::fmt;

/// The closed range `min ..= max` of one parameter, with the name it is known by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit<T> {
    /// Its name (the protocol field or Python keyword; the CLI names its flag).
    pub name: &'static str,
    /// Smallest valid value.
    pub min: T,
    /// Largest valid value.
    pub max: T,
    /// Unit (empty for counts).
    pub unit: &'static str,
}

/// A value outside its [`Limit`], or text that is not a number at all.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutOfRange {
    /// The parameter's name.
    pub name: &'static str,
    /// The value given, as text.
    pub value: String,
    /// The valid range, as text (`1 to 100000`).
    pub range: String,
}

impl fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` = {} is out of range (valid: {})",
            self.name, self.value, self.range
        )
    }
}

impl std::error::Error for OutOfRange {}

impl<T: fmt::Display> Limit<T> {
    /// The range as text, e.g. `1 to 100000` or `0.0001 to 10000 kg·m²`.
    pub fn range(&self) -> String {
        if self.unit.is_empty() {
            format!("{} to {}", self.min, self.max)
        } else {
            format!("{} to {} {}", self.min, self.max, self.unit)
        }
    }

    fn refuse(&self, value: impl fmt::Display) -> OutOfRange {
        OutOfRange {
            name: self.name,
            value: value.to_string(),
            range: self.range(),
        }
    }
}

impl Limit<u64> {
    /// `value` if it is within the range.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the parameter and the range.
    pub fn check(&self, value: u64) -> Result<u64, OutOfRange> {
        if (self.min..=self.max).contains(&value) {
            Ok(value)
        } else {
            Err(self.refuse(value))
        }
    }

    /// [`Limit::check`] for a `usize`.
    ///
    /// # Errors
    /// As [`Limit::check`].
    pub fn check_usize(&self, value: usize) -> Result<usize, OutOfRange> {
        match u64::try_from(value) {
            Ok(v) => self.check(v).map(|_| value),
            Err(_) => Err(self.refuse(value)),
        }
    }

    /// Parses a whole number and checks it: any size of number is read, so a value past
    /// `u64` is reported as out of range, not as a parse failure.
    ///
    /// # Errors
    /// [`OutOfRange`] for text that is not a whole number or a value outside the range.
    pub fn parse(&self, text: &str) -> Result<usize, OutOfRange> {
        let trimmed = text.trim();
        let digits = trimmed.strip_prefix('+').unwrap_or(trimmed);
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(OutOfRange {
                name: self.name,
                value: format!("`{text}` (not a whole number)"),
                range: self.range(),
            });
        }
        let value = digits
            .parse::<u64>()
            .map_err(|_| self.refuse(trimmed))
            .and_then(|v| self.check(v))?;
        usize::try_from(value).map_err(|_| self.refuse(value))
    }
}

impl Limit<f64> {
    /// `value` if it is finite and within the range.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the parameter and the range.
    pub fn check(&self, value: f64) -> Result<f64, OutOfRange> {
        if value >= self.min && value <= self.max {
            Ok(value)
        } else {
            Err(self.refuse(shown(value)))
        }
    }

    /// Parses a number and checks it ([`Limit::check`]: `nan` and `inf` are outside every
    /// range).
    ///
    /// # Errors
    /// [`OutOfRange`] for text that is not a number or a value outside the range.
    pub fn parse(&self, text: &str) -> Result<f64, OutOfRange> {
        match text.trim().parse::<f64>() {
            Ok(value) => self.check(value),
            Err(_) => Err(OutOfRange {
                name: self.name,
                value: format!("`{text}` (not a number)"),
                range: self.range(),
            }),
        }
    }
}

/// `x` as text, in exponent form when it is very large or very small (`1e300`, not 301
/// digits).
pub fn shown(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// Targets per position class (`K`).
pub const TARGETS_PER_CLASS: Limit<u64> = Limit {
    name: "targets_per_class",
    min: 1,
    max: 100_000,
    unit: "",
};

/// Moves per target (`M`).
pub const REPEATS: Limit<u64> = Limit {
    name: "repeats",
    min: 1,
    max: 100_000,
    unit: "",
};

/// Moves per position class and controller, `K·M`.
pub const MOVES_PER_CLASS: Limit<u64> = Limit {
    name: "targets_per_class x repeats",
    min: 1,
    max: 1_000_000,
    unit: "moves",
};

/// Length of one move, s.
pub const WINDOW: Limit<f64> = Limit {
    name: "window",
    min: 1e-6,
    max: 3600.0,
    unit: "s",
};

/// Control periods in one move window (`round(window / period)`).
pub const WINDOW_TICKS: Limit<u64> = Limit {
    name: "window / period",
    min: 1,
    max: 10_000_000,
    unit: "periods",
};

/// A target, start or step angle, rad (1e9 rad is 3.2e13 counts at 200,000 per turn).
pub const ANGLE: Limit<f64> = Limit {
    name: "angle",
    min: -1e9,
    max: 1e9,
    unit: "rad",
};

/// Inertia at the worm wheel, kg·m² (a model file's, a design's).
pub const INERTIA: Limit<f64> = Limit {
    name: "inertia",
    min: 1e-4,
    max: 1e4,
    unit: "kg·m²",
};

/// Magnitude of any coefficient of a friction profile (mean, amplitude), N·m.
pub const FRICTION_TORQUE: Limit<f64> = Limit {
    name: "friction torque",
    min: 0.0,
    max: 1e4,
    unit: "N·m",
};

/// Encoder read noise of a simulated plant, counts (1σ): the fault monitor built for the plant
/// ([`monitor_model`](crate::experiment::monitor_model)) allows for `5σ`, and its model takes
/// at most 10⁶ counts of noise.
pub const ENCODER_NOISE: Limit<f64> = Limit {
    name: "encoder_noise",
    min: 0.0,
    max: 2e5,
    unit: "counts",
};

/// Factor of an injected friction jump (`fault = "friction-jump=X"`).
pub const FRICTION_JUMP: Limit<f64> = Limit {
    name: "friction-jump",
    min: 0.01,
    max: 100.0,
    unit: "",
};

/// Largest injected encoder jump (`fault = "encoder-jump=N"`), counts: the readings stay
/// within the ±2⁵² the identification and the logs take exactly.
pub const ENCODER_JUMP_COUNTS: u64 = 1 << 52;

/// Seeds per parameter value of the sensitivity study ([`crate::sensitivity`]).
pub const SENSITIVITY_SEEDS: Limit<u64> = Limit {
    name: "seeds",
    min: 1,
    max: 10_000,
    unit: "",
};

/// Values per non-pole parameter of the sensitivity study ([`crate::sensitivity`]).
pub const SENSITIVITY_STEPS: Limit<u64> = Limit {
    name: "steps",
    min: 1,
    max: 41,
    unit: "",
};

/// Designs of one design sweep ([`crate::design_sweep`]): each runs a whole Table 1 (with the
/// identification of its design model by default, about a second), so the cap keeps a sweep
/// within hours, as [`MOVES_PER_CLASS`] keeps one table's moves.
pub const DESIGNS: Limit<u64> = Limit {
    name: "designs",
    min: 1,
    max: 10_000,
    unit: "",
};

/// Rows of `twinworm fuzzy surface` (points of the first input).
pub const SURFACE_ROWS: Limit<u64> = Limit {
    name: "rows",
    min: 1,
    max: 1000,
    unit: "",
};

/// Columns of `twinworm fuzzy surface` (points of the second input).
pub const SURFACE_COLUMNS: Limit<u64> = Limit {
    name: "columns",
    min: 1,
    max: 1000,
    unit: "",
};

/// The largest model file read, bytes (checked before reading).
pub const MODEL_FILE_BYTES: u64 = 1 << 20;

/// The largest MCAP log read, bytes (checked before reading).
pub const LOG_FILE_BYTES: u64 = twinworm_mcap::read::MAX_LOG_BYTES;

/// Every count limit, for bindings that list them (name, min, max).
pub const COUNTS: [Limit<u64>; 7] = [
    TARGETS_PER_CLASS,
    REPEATS,
    MOVES_PER_CLASS,
    WINDOW_TICKS,
    SENSITIVITY_SEEDS,
    SENSITIVITY_STEPS,
    DESIGNS,
];

/// Every real-valued limit, for bindings that list them (name, min, max).
pub const REALS: [Limit<f64>; 6] = [
    WINDOW,
    ANGLE,
    INERTIA,
    FRICTION_TORQUE,
    ENCODER_NOISE,
    FRICTION_JUMP,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_names_the_parameter_and_its_range() {
        assert_eq!(TARGETS_PER_CLASS.parse("10"), Ok(10));
        for text in [
            "0",
            "100001",
            "4294967296",
            "18446744073709551615",
            "1e9",
            "-1",
            "",
        ] {
            let e = TARGETS_PER_CLASS.parse(text).unwrap_err();
            let shown = e.to_string();
            assert!(shown.contains("`targets_per_class`"), "{shown}");
            assert!(shown.contains("valid: 1 to 100000"), "{shown}");
        }
        // Past u64: still an out-of-range value, shown as given.
        let e = REPEATS.parse("99999999999999999999999").unwrap_err();
        assert_eq!(e.value, "99999999999999999999999");
    }

    #[test]
    fn real_limits_refuse_nan_and_the_outside() {
        assert_eq!(INERTIA.check(1.62), Ok(1.62));
        for v in [f64::NAN, f64::INFINITY, 1e300, 0.0, -1.0] {
            assert!(INERTIA.check(v).is_err(), "{v}");
        }
        assert!(
            INERTIA
                .check(1e300)
                .unwrap_err()
                .to_string()
                .contains("0.0001 to 10000 kg·m²")
        );
    }

    #[test]
    fn the_encoder_noise_range_is_what_the_fault_monitor_takes() {
        let monitor = |noise: f64| {
            let mut p = twinworm_plant::Params::DEFAULT;
            p.encoder.noise = noise;
            crate::experiment::monitor_model(&p).validate()
        };
        assert!(monitor(ENCODER_NOISE.max).is_ok());
        assert!(monitor(ENCODER_NOISE.max * (1.0 + 1e-9)).is_err());
        assert!(ENCODER_NOISE.check(1e300).is_err());
    }

    #[test]
    fn real_limits_parse_text_and_refuse_what_is_not_a_number() {
        assert_eq!(ENCODER_NOISE.parse(" 2.5 "), Ok(2.5));
        for text in ["nan", "inf", "-1", "1e300", "ten", ""] {
            let shown = ENCODER_NOISE.parse(text).unwrap_err().to_string();
            assert!(shown.contains("`encoder_noise`"), "{text}: {shown}");
            assert!(
                shown.contains("valid: 0 to 200000 counts"),
                "{text}: {shown}"
            );
        }
        let e = ENCODER_NOISE.parse("ten").unwrap_err();
        assert_eq!(e.value, "`ten` (not a number)");
    }
}
