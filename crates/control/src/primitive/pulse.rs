//! [`Pulse`]: a constant torque from rest until the wheel has travelled a distance, then a
//! brake.

use super::{Failure, InvalidPrimitive, Reading, Step, ticks, within};

/// From rest, the constant `torque` until the wheel has travelled `travel` counts in its
/// direction (phase 0); then `−sign(torque)·brake` until the readings stop advancing (at most
/// `max_ticks` periods), and `hold_ticks` periods at zero torque (phase 1).
///
/// Fails with [`Failure::NoTravel`] if the distance is not covered within `max_ticks`
/// periods. The inertia pulses of the identification are pairs of these at two torques from
/// the same start: while sliding, `½J·ω(s)² = u·s − F(s)` with the same friction work for both.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pulse {
    /// The torque, N·m (its sign is the direction; not 0).
    pub torque: f64,
    /// Travel, counts (≥ 1).
    pub travel: i64,
    /// Most periods of the pulse, and of the brake.
    pub max_ticks: u32,
    /// Brake torque, N·m (≥ 0), against the motion.
    pub brake: f64,
    /// Periods at zero torque after the brake.
    pub hold_ticks: u32,
}

impl Pulse {
    /// Checks the parameters.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        within(self.torque.abs(), f64::MIN_POSITIVE, 1e6, "torque")?;
        if !(1..=1 << 52).contains(&self.travel) {
            return Err(InvalidPrimitive { field: "travel" });
        }
        ticks(self.max_ticks, "max_ticks")?;
        within(self.brake, 0.0, 1e6, "brake")?;
        ticks(self.hold_ticks, "hold_ticks")
    }
}

/// Where a [`Pulse`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// Pushing from `start`, `ticks` periods so far.
    Push { start: i64, ticks: u32 },
    /// Braking: the last reading, and brake periods so far.
    Brake { last: i64, ticks: u32 },
    /// At zero torque, periods left.
    Hold { left: u32 },
}

/// A [`Pulse`] under way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulsing {
    spec: Pulse,
    direction: f64,
    stage: Option<Stage>,
}

impl Pulsing {
    /// Starts `spec`.
    pub fn new(spec: &Pulse) -> Self {
        Self {
            spec: *spec,
            direction: if spec.torque < 0.0 { -1.0 } else { 1.0 },
            stage: None,
        }
    }

    /// One period.
    pub fn step(&mut self, reading: &Reading) -> Step {
        let c = reading.counts;
        let d = self.direction;
        let stage = self.stage.unwrap_or(Stage::Push { start: c, ticks: 0 });
        let next = match stage {
            Stage::Push { start, ticks } => {
                if d * (c - start) as f64 >= self.spec.travel as f64 {
                    self.brake_from(c)
                } else if ticks >= self.spec.max_ticks {
                    return Step::Failed(Failure::NoTravel { from: start });
                } else {
                    self.stage = Some(Stage::Push {
                        start,
                        ticks: ticks + 1,
                    });
                    return Step::Command {
                        torque: self.spec.torque,
                        phase: 0,
                    };
                }
            }
            Stage::Brake { last, ticks } => {
                if d * (c - last) as f64 <= 0.0 || ticks >= self.spec.max_ticks {
                    Stage::Hold {
                        left: self.spec.hold_ticks,
                    }
                } else {
                    self.stage = Some(Stage::Brake {
                        last: c,
                        ticks: ticks + 1,
                    });
                    return self.braking();
                }
            }
            Stage::Hold { left } => Stage::Hold { left },
        };
        match next {
            Stage::Hold { left } => {
                if left == 0 {
                    self.stage = Some(Stage::Hold { left });
                    return Step::Done;
                }
                self.stage = Some(Stage::Hold { left: left - 1 });
                Step::Command {
                    torque: 0.0,
                    phase: 1,
                }
            }
            other => {
                self.stage = Some(other);
                self.braking()
            }
        }
    }

    /// The brake starts at the reading `c` that completed the travel (its first period).
    fn brake_from(&self, c: i64) -> Stage {
        Stage::Brake { last: c, ticks: 1 }
    }

    fn braking(&self) -> Step {
        Step::Command {
            torque: -self.direction * self.spec.brake,
            phase: 1,
        }
    }
}
