//! Faults injected into a move from the command line or Python: their names, parameters and
//! the period they strike (`twinworm simulate --fault`, `tw.simulate(fault=...)`).
//!
//! | text | fault ([`Fault`]) |
//! |---|---|
//! | `stuck-encoder` | the wheel encoder keeps its last reading |
//! | `reversed-motor` | every command reaches the actuator negated |
//! | `encoder-jump=N` | every reading from then on is `N` counts off (`N` ≠ 0, \|N\| ≤ 2⁵²) |
//! | `read-error` | every encoder read fails |
//! | `write-error` | every torque write fails |
//! | `nan-command` | every command is corrupted to NaN on its way to the DAC |
//! | `friction-jump=X` | the friction is multiplied by `X` (0.01–100), once |

use crate::limits::{self, OutOfRange};
use twinworm_control::hw::fault::Fault;

/// Every fault, a placeholder where it takes a value, in the table's order: the one list
/// the parser and its error message read the names from ([`Fault::name`]).
const FAULTS: [Fault; 7] = [
    Fault::StuckEncoder,
    Fault::ReversedMotor,
    Fault::EncoderJump(0),
    Fault::ReadError,
    Fault::WriteError,
    Fault::NanCommand,
    Fault::FrictionJump(0.0),
];

/// How a fault is typed: its name, with `=N` (counts) or `=X` (a factor) where it takes a
/// value.
fn usage(fault: Fault) -> String {
    match fault {
        Fault::EncoderJump(_) => format!("{}=N", fault.name()),
        Fault::FrictionJump(_) => format!("{}=X", fault.name()),
        _ => fault.name().to_string(),
    }
}

/// Reads a fault from its text (module table).
///
/// # Errors
/// An unknown name (the valid ones listed), a missing or bad parameter (its range named).
pub fn parse(text: &str) -> Result<Fault, String> {
    let (name, value) = match text.split_once('=') {
        Some((name, value)) => (name.trim(), Some(value.trim())),
        None => (text.trim(), None),
    };
    let Some(kind) = FAULTS.into_iter().find(|f| f.name() == name) else {
        let valid: Vec<String> = FAULTS.into_iter().map(usage).collect();
        return Err(format!(
            "unknown fault `{name}` (valid: {})",
            valid.join(", ")
        ));
    };
    let needed = || value.ok_or_else(|| format!("`{name}` needs a value: `{name}=...`"));
    match kind {
        Fault::EncoderJump(_) => {
            let text = needed()?;
            let counts: i64 = text
                .parse()
                .map_err(|_| format!("`{name}`: `{text}` is not a whole number of counts"))?;
            if counts == 0 || counts.unsigned_abs() > limits::ENCODER_JUMP_COUNTS {
                return Err(format!(
                    "`{name}` = {counts} is out of range (valid: a non-zero count within ±{})",
                    limits::ENCODER_JUMP_COUNTS
                ));
            }
            Ok(Fault::EncoderJump(counts))
        }
        Fault::FrictionJump(_) => {
            let text = needed()?;
            let factor = text
                .parse::<f64>()
                .map_err(|_| format!("`{name}`: `{text}` is not a number"))
                .and_then(|x| limits::FRICTION_JUMP.check(x).map_err(|e| e.to_string()))?;
            Ok(Fault::FrictionJump(factor))
        }
        plain => match value {
            None => Ok(plain),
            Some(_) => Err(format!("`{name}` takes no value")),
        },
    }
}

/// The period a fault strikes `at` seconds into a move of `ticks` periods of `period` s:
/// `round(at/period)`, the first period counted 0. The one check of the fault's time, for
/// `twinworm simulate --fault-at` and Python's `simulate(fault_at=)` alike.
///
/// The move's periods are `0 ..= ticks − 1`, so `at` is valid from 0 to `(ticks − 1)·period`
/// (1.499 s of the default 1.5 s window): a fault due at the window's end would never strike,
/// and the move would be reported as injected with nothing injected.
///
/// # Errors
/// `at` negative, not finite or after the move's last period, the valid range named.
pub fn period_of(at: f64, period: f64, ticks: u32) -> Result<u32, OutOfRange> {
    let last = ticks.saturating_sub(1);
    let limit = limits::Limit {
        name: "fault_at",
        min: 0.0,
        max: f64::from(last) * period,
        unit: "s",
    };
    let at = limit.check(at)?;
    // `at/period ≤ ticks − 1` up to rounding, so the rounded value fits.
    Ok(((at / period).round() as u32).min(last))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_fault_reads_from_its_text() {
        assert_eq!(parse("stuck-encoder"), Ok(Fault::StuckEncoder));
        assert_eq!(parse(" reversed-motor "), Ok(Fault::ReversedMotor));
        assert_eq!(parse("encoder-jump=-40"), Ok(Fault::EncoderJump(-40)));
        assert_eq!(parse("friction-jump=2.5"), Ok(Fault::FrictionJump(2.5)));
        assert_eq!(parse("read-error"), Ok(Fault::ReadError));
        assert_eq!(parse("write-error"), Ok(Fault::WriteError));
        assert_eq!(parse("nan-command"), Ok(Fault::NanCommand));
        // Each name is the fault's own.
        for text in [
            "stuck-encoder",
            "reversed-motor",
            "encoder-jump=3",
            "friction-jump=2",
        ] {
            let name = text.split('=').next().unwrap();
            assert_eq!(parse(text).unwrap().name(), name);
        }
    }

    #[test]
    fn bad_faults_are_refused_with_the_reason() {
        for (text, why) in [
            ("frozen", "unknown fault `frozen` (valid: stuck-encoder"),
            ("encoder-jump", "needs a value"),
            ("encoder-jump=0", "out of range"),
            ("encoder-jump=1e3", "not a whole number"),
            ("encoder-jump=9223372036854775807", "out of range"),
            ("friction-jump=nan", "out of range"),
            ("friction-jump=1e9", "out of range"),
            ("friction-jump=x", "not a number"),
            ("stuck-encoder=3", "takes no value"),
        ] {
            let err = parse(text).unwrap_err();
            assert!(err.contains(why), "{text}: {err}");
        }
    }

    #[test]
    fn the_period_is_within_the_move() {
        assert_eq!(period_of(0.3, 1e-3, 1500), Ok(300));
        assert_eq!(period_of(1.499, 1e-3, 1500), Ok(1499));
        assert_eq!(period_of(0.0, 1e-3, 1500), Ok(0));
        for bad in [-0.1, 1.6, f64::NAN, f64::INFINITY] {
            assert!(period_of(bad, 1e-3, 1500).is_err(), "{bad}");
        }
    }

    /// A 1.5 s move has periods 0 to 1499: `--fault-at 1.5` (period 1500) was reported as
    /// injected although the move had ended; it is refused with the move's range.
    #[test]
    fn a_fault_after_the_last_period_is_refused() {
        let e = period_of(1.5, 1e-3, 1500).unwrap_err();
        assert_eq!(e.name, "fault_at");
        assert_eq!(e.range, "0 to 1.499 s");
        // Half a period past the last one rounds to the end of the move: refused too.
        assert!(period_of(1.4995, 1e-3, 1500).is_err());
        assert_eq!(period_of(0.0, 1e-3, 1), Ok(0));
        assert!(period_of(1e-3, 1e-3, 1).is_err());
    }
}
