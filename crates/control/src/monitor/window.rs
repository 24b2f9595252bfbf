//! The window state machine: the last readings and commands, the run of one command sign, the
//! 16-tick blocks of the slow window, and the checks of one tick ([`Monitor::check`]).

use super::least::{BLOCK, Least};
use super::{Implausibility, model::Bounds, thresholds::Thresholds};
use crate::{ConfigError, Real};

/// Fast windows, periods (even; the middle reading is `W/2` back): one and two blocks of the
/// least command's.
const FAST: [usize; 2] = [BLOCK, 2 * BLOCK];
/// Readings kept for the fast windows: the longest window and its start.
const FAST_LEN: usize = 17;
/// The slow window is sampled every `SLOW_STRIDE` ticks.
const SLOW_STRIDE: u16 = 16;
/// Slow samples kept: a window of `8·SLOW_STRIDE` periods.
const SLOW_LEN: usize = 9;
/// Blocks of `SLOW_STRIDE` periods in the slow window.
const BLOCKS: usize = SLOW_LEN - 1;
/// Periods spanned by the slow window.
const SLOW_WINDOW: u16 = (SLOW_LEN as u16 - 1) * SLOW_STRIDE;
/// Runs are counted up to here (beyond every window).
const RUN_CAP: u16 = 1024;

/// The monitor's state: recent readings and commands, and how long the command's sign held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Monitor<F> {
    thresholds: Thresholds<F>,
    /// Last readings (low 32 bits; window differences are far below 2³¹).
    fast: [i32; FAST_LEN],
    /// Magnitudes of the last applied commands.
    commands: Least<F>,
    slow: [i32; SLOW_LEN],
    /// Per slow block: least and largest reading (low bits), least command magnitude.
    block_low: [i32; BLOCKS],
    block_high: [i32; BLOCKS],
    block_command: [F; BLOCKS],
    /// The block being filled.
    current: (i32, i32, F),
    head: u8,
    slow_head: u8,
    block_head: u8,
    readings: u16,
    slow_readings: u8,
    slow_phase: u16,
    /// The last reading `n_{k−1}` and the step `n_{k−1} − n_{k−2}` to it (saturating).
    last: i64,
    last_step: i64,
    /// The torque ranges of `u_{k−2}` and `u_{k−1}` when the reading `n_k` arrives: the
    /// commands applied over the two periods of the jump check (`±T_max`: not known).
    ranges: [(F, F); 2],
    /// `u_{k−1}`, the command applied up to the reading.
    previous_command: Option<F>,
    run_sign: i8,
    /// Consecutive applied commands of sign `run_sign` (≠ 0).
    run: u16,
    /// The last bound of each fast window: `(lowest, highest, sign)` and `T_s⁺(window)`.
    cached: [Option<(i64, i64, i8, f64)>; 2],
    enabled: bool,
}

impl<F: Real> Default for Monitor<F> {
    /// The monitor of the nominal rigid table ([`Bounds::default`]).
    fn default() -> Self {
        Self::build(&Bounds::default())
    }
}

/// The wrapped offset `x − from` of a low-32-bit reading.
fn offset(x: i32, from: i32) -> i64 {
    i64::from(x.wrapping_sub(from))
}

impl<F: Real> Monitor<F> {
    /// A monitor for `model`, after [`Bounds::validate`].
    pub fn new(model: &Bounds<F>) -> Result<Self, ConfigError> {
        model.validate()?;
        Ok(Self::build(model))
    }

    fn build(model: &Bounds<F>) -> Self {
        Self::fresh(Thresholds::of(model))
    }

    fn fresh(thresholds: Thresholds<F>) -> Self {
        Self {
            thresholds,
            fast: [0; FAST_LEN],
            commands: Least::new(),
            slow: [0; SLOW_LEN],
            block_low: [0; BLOCKS],
            block_high: [0; BLOCKS],
            block_command: [F::zero(); BLOCKS],
            current: (0, 0, F::infinity()),
            head: 0,
            slow_head: 0,
            block_head: 0,
            readings: 0,
            slow_readings: 0,
            slow_phase: 0,
            last: 0,
            last_step: 0,
            ranges: [thresholds.torque_range(F::nan()); 2],
            previous_command: None,
            run_sign: 0,
            run: 0,
            cached: [None; 2],
            enabled: true,
        }
    }

    /// A monitor that checks nothing (the supervisor's default: the bounds belong to the
    /// table, so a loop opts in with [`Monitor::new`]).
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }

    /// Whether this monitor checks anything.
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// Forgets the history (after a fault is cleared or the loop was stopped): the checks
    /// start again from the next reading.
    pub fn reset(&mut self) {
        *self = Self {
            enabled: self.enabled,
            ..Self::fresh(self.thresholds)
        };
    }

    /// The reading `back` ticks before the newest one (`back < FAST_LEN`).
    fn fast_back(&self, back: usize) -> i32 {
        let i = (usize::from(self.head) + FAST_LEN * 2 - 1 - back) % FAST_LEN;
        self.fast.get(i).copied().unwrap_or(0)
    }

    fn slow_back(&self, back: usize) -> i32 {
        let i = (usize::from(self.slow_head) + SLOW_LEN * 2 - 1 - back) % SLOW_LEN;
        self.slow.get(i).copied().unwrap_or(0)
    }

    /// `T_s⁺(window)` over the last `w + 1` readings (the newest is `newest`), cached per
    /// window (`slot`) while their span and the sign stay the same.
    fn fast_breakaway(&mut self, slot: usize, w: usize, newest: i64) -> f64 {
        let now = self.fast_back(0);
        let (low, high) = (0..=w).fold((0i64, 0i64), |(low, high), back| {
            let d = offset(self.fast_back(back), now);
            (low.min(d), high.max(d))
        });
        let key = (
            newest.saturating_add(low),
            newest.saturating_add(high),
            self.run_sign,
        );
        match self.cached.get(slot).copied().flatten() {
            Some((lo, hi, sign, bound)) if (lo, hi, sign) == key => bound,
            _ => {
                let bound = self.thresholds.window_breakaway(key.0, key.1, key.2);
                if let Some(cached) = self.cached.get_mut(slot) {
                    *cached = Some((key.0, key.1, key.2, bound));
                }
                bound
            }
        }
    }

    /// One tick: the reading `counts` and the command `torque` about to be written (finite).
    /// Returns what is implausible, if anything.
    pub fn check(&mut self, counts: i64, torque: F) -> Option<Implausibility> {
        if !self.enabled {
            return None;
        }
        let step = counts.saturating_sub(self.last);
        if self.readings >= 2 {
            let d2 = step.saturating_sub(self.last_step);
            let (low, high) = self.thresholds.jump_limits_of(self.ranges);
            if d2 <= low || d2 >= high {
                // Three equal readings under a torque that forces motion: no motion at all.
                let still = step == 0 && self.last_step == 0;
                return Some(if still {
                    Implausibility::NoMotion
                } else {
                    Implausibility::Jump
                });
            }
        }
        (self.last, self.last_step) = (counts, step);
        let low = counts as i32;
        if self.readings == 0 {
            self.current = (low, low, F::infinity());
        }
        // The command of the previous tick drove the table up to this reading.
        if let Some(applied) = self.previous_command {
            let sign: i8 = if applied > F::zero() {
                1
            } else if applied < F::zero() {
                -1
            } else {
                0
            };
            if sign != self.run_sign {
                self.run = 0;
                self.run_sign = sign;
            }
            self.run = if sign == 0 {
                0
            } else {
                (self.run + 1).min(RUN_CAP)
            };
            let magnitude = applied.abs();
            self.commands.push(magnitude);
            self.current.2 = self.current.2.at_most(magnitude);
        }
        self.ranges = [self.ranges[1], self.thresholds.torque_range(torque)];
        self.previous_command = Some(torque);
        if let Some(slot) = self.fast.get_mut(usize::from(self.head)) {
            *slot = low;
        }
        self.head = ((usize::from(self.head) + 1) % FAST_LEN) as u8;
        self.readings = self.readings.saturating_add(1);
        if offset(low, self.current.0) < 0 {
            self.current.0 = low;
        }
        if offset(low, self.current.1) > 0 {
            self.current.1 = low;
        }
        let sigma = i64::from(self.run_sign);
        // Three readings `w`, `w/2` and 0 periods back: σ·(n_k + n_{k−w} − 2n_{k−w/2}).
        let curvature = |newest: i32, middle: i32, oldest: i32| {
            sigma * (offset(newest, middle) - offset(middle, oldest))
        };
        let classify = |newest: i32, oldest: i32| {
            if sigma * offset(newest, oldest) < 0 {
                Implausibility::AgainstTorque
            } else {
                Implausibility::NoMotion
            }
        };
        // Each fast window that one sign held through: the curvature test against the least
        // bound any window can have first, and the window's own bound only if that fails.
        // The least command of the shorter window, once known.
        let mut last_block = None;
        for (slot, &w) in FAST.iter().enumerate() {
            if usize::from(self.readings) <= w || usize::from(self.run) < w {
                continue;
            }
            let block = *last_block.get_or_insert_with(|| self.commands.last_block());
            let least = if w == BLOCK {
                block
            } else {
                self.commands.last_two_blocks(block)
            };
            let (newest, middle, oldest) =
                (self.fast_back(0), self.fast_back(w / 2), self.fast_back(w));
            let curved = curvature(newest, middle, oldest);
            if self.thresholds.surely_plausible(w, least, curved) {
                continue;
            }
            let drive = self.thresholds.drive(least);
            let floor = self.thresholds.floor.to_f64();
            let Some(possible) = self.thresholds.alarm_bound(w, drive, floor) else {
                continue;
            };
            let d = curved as f64;
            if d > possible {
                continue;
            }
            let breakaway = self.fast_breakaway(slot, w, counts);
            if self
                .thresholds
                .alarm_bound(w, drive, breakaway)
                .is_some_and(|bound| d <= bound)
            {
                return Some(classify(newest, oldest));
            }
        }
        self.slow_phase += 1;
        if self.slow_phase >= SLOW_STRIDE {
            self.slow_phase = 0;
            if let Some(slot) = self.slow.get_mut(usize::from(self.slow_head)) {
                *slot = low;
            }
            self.slow_head = ((usize::from(self.slow_head) + 1) % SLOW_LEN) as u8;
            self.slow_readings = self.slow_readings.saturating_add(1);
            let b = usize::from(self.block_head);
            if let (Some(l), Some(h), Some(c)) = (
                self.block_low.get_mut(b),
                self.block_high.get_mut(b),
                self.block_command.get_mut(b),
            ) {
                (*l, *h, *c) = self.current;
            }
            self.block_head = ((b + 1) % BLOCKS) as u8;
            // The sample ends this block and starts the next.
            self.current = (low, low, F::infinity());
            if usize::from(self.slow_readings) >= SLOW_LEN && self.run >= SLOW_WINDOW {
                return self.slow_check(counts, low, curvature, classify);
            }
        }
        None
    }

    /// The 128-period window over the last eight blocks.
    fn slow_check(
        &self,
        counts: i64,
        low: i32,
        curvature: impl Fn(i32, i32, i32) -> i64,
        classify: impl Fn(i32, i32) -> Implausibility,
    ) -> Option<Implausibility> {
        let least = self
            .block_command
            .iter()
            .fold(F::infinity(), |m, &c| m.at_most(c));
        let drive = self.thresholds.drive(least);
        let (newest, middle, oldest) = (
            self.slow_back(0),
            self.slow_back(SLOW_LEN / 2),
            self.slow_back(SLOW_LEN - 1),
        );
        let d = curvature(newest, middle, oldest) as f64;
        let window = usize::from(SLOW_WINDOW);
        if d > self
            .thresholds
            .alarm_bound(window, drive, self.thresholds.floor.to_f64())?
        {
            return None;
        }
        let lowest = self.block_low.iter().map(|&x| offset(x, low)).min()?;
        let highest = self.block_high.iter().map(|&x| offset(x, low)).max()?;
        let breakaway = self.thresholds.window_breakaway(
            counts.saturating_add(lowest),
            counts.saturating_add(highest),
            self.run_sign,
        );
        let bound = self.thresholds.alarm_bound(window, drive, breakaway)?;
        (d <= bound).then(|| classify(newest, oldest))
    }
}
