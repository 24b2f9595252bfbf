//! The sensitivity of Table 1 to the plant: what explains the paper's numbers (`twinworm
//! sweep`, Python's `pytwinworm.sweep_paper`).
//!
//! The paper's PDF misses by −13.3 / −17.0 counts (average deviation 9.22 / 21.2) at the
//! positions it was not tuned for, while the simulator's PDF, tuned the same way, lands within a
//! count or two. This module asks which physics could produce misses of the paper's size, and
//! whether the paper's verdicts (PDF best where it was tuned, the two-variable fuzzy PD better
//! elsewhere) hold there. (The other kind of sweep, Table 1 per design of named controller and
//! plant settings, is [`crate::design_sweep`].)
//!
//! **Parameters** ([`Parameter`]), each varied alone about the defaults, everything else at
//! its default:
//!
//! - [`Parameter::PoleRigid`], [`Parameter::PoleCompliant`]: PDF's triple pole, 20–120 rad/s
//!   ([`PDF_POLES`]), *fixed* at the varied value (not re-tuned), on the rigid wheel and on
//!   the compliant drive;
//! - [`Parameter::MeshStiffness`]: the worm–wheel mesh stiffness `k₂` of the compliant drive,
//!   N·m/rad;
//! - [`Parameter::DeadBand`]: the clutch-handover dead band `2b` of the compliant drive, counts;
//! - [`Parameter::DynamicRatio`]: `T_d/T_s`, the dynamic friction profiles of both worms set to
//!   the static ones times the ratio, on the compliant drive.
//!
//! On the last three PDF's pole is tuned at one friction-increase position as the paper did
//! ([`TablePlan::new`]). The non-pole parameters span `±span` (default ±30 %) about the default
//! in `steps` values, clipped to the parameter's sane range ([`Parameter::range`]:
//! `T_d/T_s ≤ 1` cuts the top of the default ±30 % at 1.0); a value given outside the range is
//! refused with [`SensitivityError::OutOfRange`].
//!
//! **One point** ([`Point`]) is `(parameter, value, seed)`; it runs a *reduced* Table 1
//! ([`Config`]: 4 targets × 4 repeats per class by default, against the paper's 10 × 10) of the
//! two controllers the paper compares, fuzzy-2 and PDF, and keeps their [`Stats`] per position
//! class ([`Outcome`]). Each point's controllers are designed from the point's *true* parameters
//! ([`Controllers::designed_for`]), so the study isolates the physics from identification
//! errors. Points run in parallel (rayon; each table runs its moves in parallel too) and every
//! number depends only on the point and the configuration, never on the thread count.
//!
//! One concern per file: `parameter` (what is varied), `run` (the points and their tables),
//! `compare` ([`summarize`]: the seeds of each `(parameter, value)` averaged with their spread,
//! the distances from the paper, its verdicts) and `render` ([`render`], [`to_csv`]).
//!
//! ```no_run
//! use twinworm_lab::sensitivity::{self, Config, Parameter};
//!
//! let config = Config::default();
//! let points = config.points(&[Parameter::MeshStiffness])?;
//! let outcomes = sensitivity::run(&points, &config, &|| ())?;
//! print!("{}", sensitivity::render(&sensitivity::summarize(&outcomes), &config));
//! # Ok::<(), twinworm_lab::sensitivity::SensitivityError>(())
//! ```
//!
//! [`PDF_POLES`]: crate::experiment::PDF_POLES
//! [`TablePlan::new`]: crate::experiment::TablePlan::new
//! [`Stats`]: crate::experiment::Stats
//! [`Controllers::designed_for`]: crate::experiment::Controllers::designed_for

mod compare;
mod parameter;
mod render;
mod run;

pub use compare::{
    Cell, PAPER_DEVIATION_RANGE, PAPER_MEAN_RANGE, Spread, Summary, Verdicts, paper, summarize,
};
pub use parameter::Parameter;
pub use render::{render, to_csv};
pub use run::{Config, Outcome, Point, SensitivityError, run, run_point};

#[cfg(test)]
mod tests;
