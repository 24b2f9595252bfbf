//! The HIL image's move and scenario lines.
//!
//! They must be exactly the text of `hil::MoveReport`'s and `hil::ScenarioReport`'s `Display`
//! impls, which the host prints: `tests/firmware.rs` compares them line by line, so any drift
//! between [`move_line`] / [`scenario_line`] and those impls fails that test.

use twinworm_control::{hw::ErrorKind, supervisor::FaultCause};
use twinworm_firmware::console::Line;
use twinworm_hil as hil;

/// `hil::MoveReport`'s `Display`:
/// `move  3 increase target=123456 error=0 kp=0x47a3c000 hash=0x0123456789abcdef fault=none`.
pub fn move_line(report: &hil::MoveReport) {
    let mut line = Line::new();
    line.str("move ")
        .uint_padded(u64::from(report.index), 2)
        .str(" ")
        .str(report.spec.class.word())
        .str(" target=")
        .int(report.spec.target)
        .str(" error=")
        .int(report.final_error)
        .str(" kp=")
        .hex(u64::from(report.final_kp_bits), 8)
        .str(" hash=")
        .hex(report.hash, 16)
        .str(" fault=");
    match report.fault {
        None => line.str("none"),
        Some(cause) => fault(&mut line, cause),
    };
    line.print();
}

/// `FaultCause`'s `Display` (the match is exhaustive: a new cause does not compile until it is
/// written here).
fn fault(line: &mut Line, cause: FaultCause) -> &mut Line {
    match cause {
        FaultCause::Hardware(kind) => line.str("hardware fault: ").str(match kind {
            ErrorKind::Encoder => "encoder read failed",
            ErrorKind::Actuator => "actuator write failed",
            ErrorKind::InvalidCommand => "torque command is not finite",
            // `ErrorKind` is non-exhaustive; `Other` and any later kind.
            _ => "hardware error",
        }),
        FaultCause::NonFinite => line.str("non-finite torque command"),
        FaultCause::Runaway => line.str("runaway: error or velocity out of bounds"),
        FaultCause::Stall => line.str("stall: saturated torque without motion"),
        // The monitor's three findings share one line: the image has no flash to spare.
        FaultCause::Implausible(_) => line.str("implausible motion for the torque"),
    }
}

/// `hil::ScenarioReport`'s `Display`: `scenario moves=12 faults=0 hash=0x0123456789abcdef`.
pub fn scenario_line(summary: &hil::ScenarioReport) {
    Line::new()
        .str("scenario moves=")
        .uint(u64::from(summary.moves))
        .str(" faults=")
        .uint(u64::from(summary.faults))
        .str(" hash=")
        .hex(summary.hash, 16)
        .print();
}
