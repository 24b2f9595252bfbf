//! What a board is configured with: the controller of its moves, the identified gain bound,
//! the supervisor's limits, the fault monitor's model and the link watchdog.
//!
//! The host designs these from an identified model and sends them; the board checks them
//! with [`Settings::validate`], the same function the host calls before sending, keeps the old
//! ones when they are refused, and commits them to flash only on request and only while no job
//! runs ([`crate::board::store`]). The board's float is `f32`: these are the configurations
//! of `twinworm-control` in `f32`, the fuzzy-2 rules as the compile-time constant `Fixed2`
//! (the same bits as the paper's rule base built at run time).

use serde::{Deserialize, Serialize};
use twinworm_control::{
    ConfigError, Controller, Output, Problem, crosscheck, fuzzy1, fuzzy2, monitor, pd, pdf,
    supervisor::{Limits, Supervisor},
};

/// The controller a board's moves run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // one lives on the board; no allocator to box it
pub enum ControllerSettings {
    /// Fixed-gain PD.
    Pd(pd::Config<f32>),
    /// One-variable fuzzy PD (the paper's rules).
    Fuzzy1(fuzzy1::Config<f32>),
    /// Two-variable fuzzy PD (the paper's rules, as `Fixed2`).
    Fuzzy2(fuzzy2::Config<f32, fuzzy2::Fixed2>),
    /// PDF.
    Pdf(pdf::Config<f32>),
}

impl ControllerSettings {
    /// The controller's name, as the laboratory's tables print it.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Pd(_) => "pd",
            Self::Fuzzy1(_) => "fuzzy1",
            Self::Fuzzy2(_) => "fuzzy2",
            Self::Pdf(_) => "pdf",
        }
    }

    /// The fuzzy controllers' gain bound `Kp_max/Kp0` (none for PD and PDF).
    pub const fn kp_max_ratio(&self) -> Option<f32> {
        match self {
            Self::Fuzzy1(c) => Some(c.kp_max_ratio),
            Self::Fuzzy2(c) => Some(c.kp_max_ratio),
            Self::Pd(_) | Self::Pdf(_) => None,
        }
    }

    /// Builds the controller (fresh: its adapted gains and estimates at their start).
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn build(&self) -> Result<Built, ConfigError> {
        Ok(match self {
            Self::Pd(c) => Built::Pd(c.build()?),
            Self::Fuzzy1(c) => Built::Fuzzy1(c.build()?),
            Self::Fuzzy2(c) => Built::Fuzzy2(c.build()?),
            Self::Pdf(c) => Built::Pdf(c.build()?),
        })
    }

    /// Checks the configuration as building it would.
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::Pd(c) => c.validate(),
            Self::Fuzzy1(c) => c.validate(),
            Self::Fuzzy2(c) => c.validate(),
            Self::Pdf(c) => c.validate(),
        }
    }
}

/// A built controller of [`ControllerSettings`].
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one lives on the board; no allocator to box it
pub enum Built {
    /// Fixed-gain PD.
    Pd(pd::Pd<f32>),
    /// One-variable fuzzy PD.
    Fuzzy1(fuzzy1::FuzzyPd1<f32>),
    /// Two-variable fuzzy PD.
    Fuzzy2(fuzzy2::FuzzyPd2<f32, fuzzy2::Fixed2>),
    /// PDF.
    Pdf(pdf::Pdf<f32>),
}

impl Controller<f32> for Built {
    fn set_target(&mut self, target: i64) {
        match self {
            Self::Pd(c) => c.set_target(target),
            Self::Fuzzy1(c) => c.set_target(target),
            Self::Fuzzy2(c) => c.set_target(target),
            Self::Pdf(c) => c.set_target(target),
        }
    }

    fn target(&self) -> i64 {
        match self {
            Self::Pd(c) => c.target(),
            Self::Fuzzy1(c) => c.target(),
            Self::Fuzzy2(c) => c.target(),
            Self::Pdf(c) => c.target(),
        }
    }

    fn update(&mut self, counts: i64) -> Output<f32> {
        match self {
            Self::Pd(c) => c.update(counts),
            Self::Fuzzy1(c) => c.update(counts),
            Self::Fuzzy2(c) => c.update(counts),
            Self::Pdf(c) => c.update(counts),
        }
    }
}

/// Everything a board is configured with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The controller of supervised moves.
    pub controller: ControllerSettings,
    /// The machine's safe gain bound, as a multiple of `Kp0`: the sampled loop's critical
    /// gain on the identified drive with the laboratory's 6 dB margin. A fuzzy controller's
    /// `kp_max_ratio` may not exceed it. Range `[1, 10⁴]`.
    pub gain_limit: f32,
    /// The supervisor's limits.
    pub limits: Limits<f32>,
    /// The fault monitor's model of the table (`None`: the monitor is off).
    pub monitor: Option<monitor::Bounds<f32>>,
    /// The wheel-against-motor encoder check, on a drive with a motor encoder.
    pub crosscheck: Option<crosscheck::Encoders<f32>>,
    /// The link watchdog: during a job, a frame from the host at least this often, ms
    /// (default 100, range 10 to 60 000), else the board stops and latches `LinkLost`.
    pub watchdog_ms: u32,
}

impl Default for Settings {
    /// The firmware's defaults: fuzzy-2 with the default tuning (gain bound 40), the
    /// default limits, no monitor, a 100 ms watchdog.
    fn default() -> Self {
        let fuzzy = fuzzy2::Config::<f32, fuzzy2::Fixed2>::fixed();
        Self {
            gain_limit: fuzzy.kp_max_ratio,
            controller: ControllerSettings::Fuzzy2(fuzzy),
            limits: Limits::default(),
            monitor: None,
            crosscheck: None,
            watchdog_ms: 100,
        }
    }
}

/// A setting out of its domain: which part, which field, what is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Invalid {
    /// The part of the settings (`controller`, `limits`, `monitor`, …).
    pub section: &'static str,
    /// The field, as named in its configuration struct.
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: Problem,
}

impl core::fmt::Display for Invalid {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "`{}.{}` {}",
            self.section,
            self.field,
            self.problem.describe()
        )
    }
}

impl core::error::Error for Invalid {}

fn invalid(section: &'static str) -> impl Fn(ConfigError) -> Invalid {
    move |e| Invalid {
        section,
        field: e.field,
        problem: e.problem,
    }
}

impl Settings {
    /// The watchdog's bounds, ms.
    pub const WATCHDOG_MS: core::ops::RangeInclusive<u32> = 10..=60_000;

    /// Checks everything, as building the board's loop from it would; the board calls it on
    /// every [`crate::wire::Command::SetSettings`] and on the record it loads from flash.
    ///
    /// # Errors
    /// The first setting out of its domain, named.
    pub fn validate(&self) -> Result<(), Invalid> {
        self.controller.validate().map_err(invalid("controller"))?;
        let gain = self.gain_limit;
        if !gain.is_finite() {
            return Err(Invalid {
                section: "settings",
                field: "gain_limit",
                problem: Problem::NotFinite,
            });
        }
        if !(1.0..=1e4).contains(&gain) {
            return Err(Invalid {
                section: "settings",
                field: "gain_limit",
                problem: Problem::OutOfRange,
            });
        }
        if let Some(ratio) = self.controller.kp_max_ratio()
            && ratio > gain
        {
            return Err(Invalid {
                section: "controller",
                field: "kp_max_ratio",
                problem: Problem::OutOfRange,
            });
        }
        let l = &self.limits;
        if !(l.max_velocity.is_finite() && l.max_velocity > 0.0) {
            return Err(Invalid {
                section: "limits",
                field: "max_velocity",
                problem: if l.max_velocity.is_finite() {
                    Problem::NotPositive
                } else {
                    Problem::NotFinite
                },
            });
        }
        if l.max_error_counts <= 0 {
            return Err(Invalid {
                section: "limits",
                field: "max_error_counts",
                problem: Problem::NotPositive,
            });
        }
        if l.stall_ticks == 0 {
            return Err(Invalid {
                section: "limits",
                field: "stall_ticks",
                problem: Problem::NotPositive,
            });
        }
        if let Some(m) = &self.monitor {
            monitor::Monitor::new(m).map_err(invalid("monitor"))?;
        }
        if let Some(c) = &self.crosscheck {
            c.validate().map_err(invalid("crosscheck"))?;
        }
        if !Self::WATCHDOG_MS.contains(&self.watchdog_ms) {
            return Err(Invalid {
                section: "settings",
                field: "watchdog_ms",
                problem: Problem::OutOfRange,
            });
        }
        Ok(())
    }

    /// The supervisor of a move: the limits, with the monitor and the cross-check when set.
    ///
    /// # Errors
    /// A monitor or cross-check model that is out of its domain (as [`Settings::validate`]).
    pub fn supervisor(&self) -> Result<Supervisor<f32>, Invalid> {
        let supervisor = match &self.monitor {
            Some(m) => Supervisor::with_monitor(
                self.limits,
                monitor::Monitor::new(m).map_err(invalid("monitor"))?,
            ),
            None => Supervisor::new(self.limits),
        };
        Ok(match &self.crosscheck {
            Some(c) => supervisor
                .with_crosscheck(crosscheck::CrossCheck::new(c).map_err(invalid("crosscheck"))?),
            None => supervisor,
        })
    }

    /// The watchdog's time in periods of `period_ns`, rounded up (at least 1).
    pub fn watchdog_ticks(&self, period_ns: u32) -> u32 {
        let ns = u64::from(self.watchdog_ms) * 1_000_000;
        let period = u64::from(period_ns.max(1));
        u32::try_from(ns.div_ceil(period).max(1)).unwrap_or(u32::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid() {
        assert_eq!(Settings::default().validate(), Ok(()));
    }

    #[test]
    fn a_refusal_names_the_field() {
        let mut s = Settings::default();
        if let ControllerSettings::Fuzzy2(c) = &mut s.controller {
            c.pd.zeta = f32::NAN;
        }
        let e = s.validate().unwrap_err();
        assert_eq!(
            (e.section, e.field, e.problem),
            ("controller", "zeta", Problem::NotFinite)
        );

        let s = Settings {
            gain_limit: 4.6,
            ..Settings::default()
        };
        let e = s.validate().unwrap_err();
        assert_eq!((e.section, e.field), ("controller", "kp_max_ratio"));

        let s = Settings {
            controller: ControllerSettings::Pdf(pdf::Config {
                pole: 1e4,
                ..pdf::Config::default()
            }),
            ..Settings::default()
        };
        let e = s.validate().unwrap_err();
        assert_eq!(
            (e.section, e.field, e.problem),
            ("controller", "pole", Problem::Unstable)
        );
    }

    #[test]
    fn the_watchdog_rounds_up_to_whole_periods() {
        let s = Settings::default();
        assert_eq!(s.watchdog_ticks(1_000_000), 100);
        assert_eq!(s.watchdog_ticks(300_000), 334);
    }
}
