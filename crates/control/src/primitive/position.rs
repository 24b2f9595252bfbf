//! [`Position`]: a speed-limited PD to a target, until the wheel is still.

use super::{InvalidPrimitive, Reading, Step, clamp, ticks, within};

/// Periods of the stillness window.
const STILL_WINDOW: usize = 20;

/// Moves the wheel to `target` with a PD for `inertia`, the approach speed limited, until it
/// is still; then `hold_ticks` periods at zero torque, so the table ends at rest, held by its
/// friction. Phase 0 throughout.
///
/// The law, with `Kp = J·ω²`, `Kd = 2J·ω`, `ω̂` the backward difference of the readings
/// (0 in the first period) and `e = target − counts`:
///
/// ```text
/// u = Kd·(clamp(Kp/Kd·e·q, ±max_speed) − ω̂)
/// ```
///
/// The wheel is still once it has moved at most `still_band` counts over the last 20
/// periods, checked from period 40 on; positioning gives up after `max_ticks` periods
/// (where it stops short does not matter to the experiments, which measure from where each
/// test actually starts).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Position {
    /// Target, counts.
    pub target: i64,
    /// The inertia the gains are designed for, kg·m² (a factor of 2 off is fine).
    pub inertia: f64,
    /// Natural frequency `ω` of the loop, rad/s.
    pub omega: f64,
    /// Fastest approach, rad/s.
    pub max_speed: f64,
    /// Motion over the stillness window that counts as still, counts.
    pub still_band: i64,
    /// Most periods of positioning.
    pub max_ticks: u32,
    /// Periods at zero torque once still.
    pub hold_ticks: u32,
}

impl Position {
    /// The laboratory's positioning to `target` for `inertia`: `ω = 100 rad/s`, at most
    /// 2 rad/s, still within 6 counts, at most 3 s at `period`, 20 periods of hold.
    pub fn to(target: i64, inertia: f64, period: f64) -> Self {
        Self {
            target,
            inertia,
            omega: 100.0,
            max_speed: 2.0,
            still_band: 6,
            max_ticks: libm::round(3.0 / period) as u32,
            hold_ticks: 20,
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        within(self.inertia, 1e-6, 1e6, "inertia")?;
        within(self.omega, 1e-3, 1e5, "omega")?;
        within(self.max_speed, 1e-6, 1e3, "max_speed")?;
        if !(0..=1 << 20).contains(&self.still_band) {
            return Err(InvalidPrimitive {
                field: "still_band",
            });
        }
        if self.target.unsigned_abs() > 1 << 52 {
            return Err(InvalidPrimitive { field: "target" });
        }
        ticks(self.max_ticks, "max_ticks")?;
        ticks(self.hold_ticks, "hold_ticks")
    }
}

/// A [`Position`] under way.
#[derive(Debug, Clone, PartialEq)]
pub struct Positioning {
    spec: Position,
    kp: f64,
    kd: f64,
    q: f64,
    period: f64,
    /// The last readings, oldest first once full (a ring from `next`).
    window: [i64; STILL_WINDOW],
    /// Readings seen so far.
    seen: usize,
    /// Periods left at zero torque once still (`None` while positioning).
    holding: Option<u32>,
}

impl Positioning {
    /// Starts `spec` at period `period` (s) and encoder resolution `q` (rad per count).
    pub fn new(spec: &Position, period: f64, q: f64) -> Self {
        Self {
            spec: *spec,
            kp: spec.inertia * spec.omega * spec.omega,
            kd: 2.0 * spec.inertia * spec.omega,
            q,
            period,
            window: [0; STILL_WINDOW],
            seen: 0,
            holding: None,
        }
    }

    /// One period.
    pub fn step(&mut self, reading: &Reading) -> Step {
        if let Some(left) = self.holding.as_mut() {
            if *left == 0 {
                return Step::Done;
            }
            *left -= 1;
            return Step::Command {
                torque: 0.0,
                phase: 0,
            };
        }
        let c = reading.counts;
        let k = self.seen;
        let v = match k.checked_sub(1) {
            Some(last) => {
                let previous = self.window.get(last % STILL_WINDOW).copied().unwrap_or(c);
                (c - previous) as f64 * self.q / self.period
            }
            None => 0.0,
        };
        if let Some(slot) = self.window.get_mut(k % STILL_WINDOW) {
            *slot = c;
        }
        self.seen += 1;
        let s = self.spec.max_speed;
        let wanted = clamp(
            self.kp / self.kd * (self.spec.target - c) as f64 * self.q,
            -s,
            s,
        );
        let torque = self.kd * (wanted - v);
        let still = k >= 2 * STILL_WINDOW && {
            let (lo, hi) = self
                .window
                .iter()
                .fold((i64::MAX, i64::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            hi - lo <= self.spec.still_band
        };
        if still || self.seen >= self.spec.max_ticks as usize {
            self.holding = Some(self.spec.hold_ticks);
        }
        Step::Command { torque, phase: 0 }
    }
}
