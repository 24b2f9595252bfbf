//! [`Breakaway`]: a torque ramp from rest until the wheel breaks away, then a push on.

use super::{Failure, InvalidPrimitive, Reading, Step, ticks, within};
use twinworm_profile::Profile;

/// One static-friction test at the position where the wheel rests, in `direction`:
///
/// 1. `rest_ticks` periods at zero torque; their mean reading `n̄` is the position;
/// 2. a quick ramp to `start_fraction·T_d(n̄·q)` over `quick_ticks` periods (`T_d` the
///    identified dynamic friction of the worm this direction loads, [`Breakaway::dynamic`]),
///    then a slow ramp of `ramp_step` N·m per period, until the wheel has moved
///    `motion_counts` from `n̄` in two periods in a row (phases 0: the breakaway is the
///    onset of this motion, located by the host's fit);
/// 3. a push of `u + b` (the ramp's last torque plus a boost `b` that doubles whenever the
///    wheel makes no progress for 100 periods) until it has moved `spacing` counts on, then
///    `stop_ticks` periods at zero torque (phase 1).
///
/// Fails with [`Failure::NoBreakaway`] when the ramp, or [`Failure::NoSlide`] when the push,
/// would exceed `torque_limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Breakaway {
    /// `+1` (worm A) or `−1` (worm B).
    pub direction: i8,
    /// Periods at rest before the ramp (≥ 1).
    pub rest_ticks: u32,
    /// The dynamic friction of the loaded worm, N·m, for the quick ramp's end.
    #[cfg_attr(feature = "serde", serde(with = "twinworm_profile::slots"))]
    pub dynamic: Profile<f64>,
    /// The quick ramp's end as a fraction of `T_d`, in `[0, 1)`.
    pub start_fraction: f64,
    /// Periods of the quick ramp (≥ 1).
    pub quick_ticks: u32,
    /// Slope of the slow ramp, N·m per period.
    pub ramp_step: f64,
    /// Motion that counts as breakaway, counts (≥ 1).
    pub motion_counts: u32,
    /// Largest torque either ramp or the push may reach, N·m.
    pub torque_limit: f64,
    /// The push's travel, counts (≥ 1).
    pub spacing: i64,
    /// The push's first boost, N·m.
    pub boost: f64,
    /// Periods at zero torque after the push (≥ 1).
    pub stop_ticks: u32,
}

impl Breakaway {
    /// Checks the parameters.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        if !matches!(self.direction, 1 | -1) {
            return Err(InvalidPrimitive { field: "direction" });
        }
        ticks(self.rest_ticks, "rest_ticks")?;
        if !(self.dynamic.mean().is_finite()
            && self.dynamic.lower_bound().is_finite()
            && self.dynamic.upper_bound() < 1e9)
            || self
                .dynamic
                .harmonics()
                .iter()
                .any(|h| !(h.amplitude.is_finite() && h.phase.is_finite() && h.phase.abs() <= 1e4))
        {
            return Err(InvalidPrimitive { field: "dynamic" });
        }
        within(self.start_fraction, 0.0, 0.999_999, "start_fraction")?;
        ticks(self.quick_ticks, "quick_ticks")?;
        within(self.ramp_step, 1e-9, 1e6, "ramp_step")?;
        if self.motion_counts == 0 || self.motion_counts > 1 << 20 {
            return Err(InvalidPrimitive {
                field: "motion_counts",
            });
        }
        within(self.torque_limit, 0.0, 1e6, "torque_limit")?;
        if !(1..=1 << 40).contains(&self.spacing) {
            return Err(InvalidPrimitive { field: "spacing" });
        }
        within(self.boost, 0.0, 1e6, "boost")?;
        ticks(self.stop_ticks, "stop_ticks")
    }
}

/// Where a [`Breakaway`] is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// At rest: periods so far and the sum of their readings.
    Rest { ticks: u32, sum: i64 },
    /// Ramping from rest position `rest` (counts) to `level`: torque `u`, periods `k`,
    /// readings beyond the motion threshold in a row.
    Ramp {
        rest: f64,
        level: f64,
        u: f64,
        k: u32,
        moved: u32,
    },
    /// Pushing on from `start` with ramp torque `u` and boost `boost`.
    Push {
        start: i64,
        u: f64,
        boost: f64,
        best: i64,
        since: u32,
    },
    /// At zero torque, periods left.
    Stop { left: u32 },
}

/// A [`Breakaway`] under way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breaking {
    spec: Breakaway,
    q: f64,
    stage: Stage,
}

impl Breaking {
    /// Starts `spec` at encoder resolution `q` (rad per count).
    pub fn new(spec: &Breakaway, q: f64) -> Self {
        Self {
            spec: *spec,
            q,
            stage: Stage::Rest { ticks: 0, sum: 0 },
        }
    }

    /// One period.
    pub fn step(&mut self, reading: &Reading) -> Step {
        let s = &self.spec;
        let d = f64::from(s.direction);
        let c = reading.counts;
        loop {
            match self.stage {
                Stage::Rest { ticks, sum } => {
                    if ticks < s.rest_ticks {
                        self.stage = Stage::Rest {
                            ticks: ticks + 1,
                            sum: sum.saturating_add(c),
                        };
                        return command(0.0, 0);
                    }
                    let rest = sum as f64 / f64::from(s.rest_ticks);
                    // `libm`'s cosine, exact at any argument (the rest may be many turns out).
                    let level =
                        s.start_fraction * s.dynamic.value_with(libm::cos, rest * self.q).max(0.0);
                    self.stage = Stage::Ramp {
                        rest,
                        level,
                        u: 0.0,
                        k: 0,
                        moved: 0,
                    };
                }
                Stage::Ramp {
                    rest,
                    level,
                    u,
                    k,
                    moved,
                } => {
                    let moved = if d * (c as f64 - rest) >= f64::from(s.motion_counts) {
                        moved + 1
                    } else {
                        0
                    };
                    if moved >= 2 {
                        self.stage = Stage::Push {
                            start: c,
                            u,
                            boost: s.boost,
                            best: 0,
                            since: 0,
                        };
                        continue;
                    }
                    let u = if k < s.quick_ticks {
                        level * f64::from(k + 1) / f64::from(s.quick_ticks)
                    } else {
                        u + s.ramp_step
                    };
                    if u > s.torque_limit {
                        return Step::Failed(Failure::NoBreakaway { at: rest });
                    }
                    self.stage = Stage::Ramp {
                        rest,
                        level,
                        u,
                        k: k + 1,
                        moved,
                    };
                    return command(d * u, 0);
                }
                Stage::Push {
                    start,
                    u,
                    mut boost,
                    mut best,
                    mut since,
                } => {
                    let progress = i64::from(s.direction) * (c - start);
                    if progress >= s.spacing {
                        self.stage = Stage::Stop { left: s.stop_ticks };
                        continue;
                    }
                    if progress > best {
                        best = progress;
                        since = 0;
                    } else {
                        since += 1;
                        if since > 100 {
                            boost *= 2.0;
                            since = 0;
                        }
                    }
                    if u + boost > s.torque_limit {
                        return Step::Failed(Failure::NoSlide { at: start });
                    }
                    self.stage = Stage::Push {
                        start,
                        u,
                        boost,
                        best,
                        since,
                    };
                    return command(d * (u + boost), 1);
                }
                Stage::Stop { left } => {
                    if left == 0 {
                        return Step::Done;
                    }
                    self.stage = Stage::Stop { left: left - 1 };
                    return command(0.0, 1);
                }
            }
        }
    }
}

fn command(torque: f64, phase: u8) -> Step {
    Step::Command { torque, phase }
}
