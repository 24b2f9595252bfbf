//! The control-loop sink: [`McapSink`] writes a run's configuration, its samples and one
//! summary per move ([`MoveLabel`]) on the channels of [`crate::schema`].

use serde::Serialize;
use std::{
    io::{Seek, Write},
    path::Path,
};
use twinworm_control::{
    run::MoveResult,
    telemetry::{Sample, Sink},
};

use crate::schema::{
    self, CONFIG_TOPIC, LOG_TOPIC, LogLevel, LogMessage, MOVE_TOPIC, MoveMessage, SAMPLE_TOPIC,
    Saturation, Timestamp, Worm, control_worm,
};
use crate::{ChannelId, Log, Options, Output, RunRecord, SampleEncoding, TelemetryError, proto};

/// What a move is, for its summary on `/twinworm/move`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MoveLabel {
    /// Controller name.
    pub controller: String,
    /// Table 1 position class, if any.
    pub class: Option<String>,
    /// Index of the target within its class.
    pub target_index: Option<u32>,
    /// Repeat number.
    pub repeat: Option<u32>,
    /// Plant seed of the move.
    pub seed: Option<u64>,
    /// The simulator of the move when it is not the rigid wheel (`compliant`).
    pub plant: Option<String>,
}

impl MoveLabel {
    /// A move of `controller` with nothing else known.
    pub fn new(controller: &str) -> Self {
        Self {
            controller: controller.to_string(),
            ..Self::default()
        }
    }
}

/// The runner's [`Sink`] writing an MCAP log: samples, move summaries and the configuration.
///
/// Call [`McapSink::begin_move`] before and [`McapSink::end_move`] after each
/// [`twinworm_control::run::Runner::run_move`]; samples recorded without them still get a monotonic log
/// time (a tick index that does not grow starts a new move) but no summary.
pub struct McapSink<W: Write + Seek> {
    log: Log<W>,
    sample: ChannelId,
    /// How `sample` is encoded.
    encoding: SampleEncoding,
    summary: ChannelId,
    /// `/twinworm/log` (`foxglove.Log`).
    text: ChannelId,
    period_ns: u64,
    rad_per_count: f64,
    /// Log time of tick 0 of the current move, ns.
    origin_ns: u64,
    last_tick: Option<u32>,
    move_index: u32,
    label: MoveLabel,
    worm: Option<Worm>,
    ended: bool,
    /// `Kp0` of the current move (tick 0's `kp − delta_kp`), N·m/rad.
    kp0: f64,
    /// Whether the current move's latched fault has been written to `/twinworm/log`.
    fault_logged: bool,
    friction: Option<twinworm_plant::FrictionParams>,
    /// The first failed write: the runner may drop a sink error (the move goes on), so the
    /// sink keeps it for `end_move` and `finish`.
    failed: Option<TelemetryError>,
}

impl<W: Write + Seek> core::fmt::Debug for McapSink<W> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("McapSink")
            .field("move_index", &self.move_index)
            .field("origin_ns", &self.origin_ns)
            .finish_non_exhaustive()
    }
}

impl McapSink<Output> {
    /// A log to be written to `path` (as [`Log::create`]: into a partial file that the
    /// [`Output::persist`] of what [`McapSink::finish`] returns renames over `path`), with
    /// `config` written at once.
    pub fn create(path: &Path, config: &dyn RunRecord) -> Result<Self, TelemetryError> {
        Self::create_with_options(path, config, &Options::default())
    }

    /// [`McapSink::create`] with `options`.
    pub fn create_with_options(
        path: &Path,
        config: &dyn RunRecord,
        options: &Options,
    ) -> Result<Self, TelemetryError> {
        Self::with_options(Output::create(path)?, config, options)
    }
}

/// Seconds to integer nanoseconds (non-finite or negative: 0).
fn nanos(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * 1e9).round() as u64
    } else {
        0
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// A sink writing into `w` with the default [`Options`]; writes `config` at once.
    pub fn new(w: W, config: &dyn RunRecord) -> Result<Self, TelemetryError> {
        Self::with_options(w, config, &Options::default())
    }

    /// A sink writing into `w` with `options`; writes `config` in a chunk of its own, and
    /// the samples in `options.samples`' encoding.
    ///
    /// The period and encoder resolution of `config` turn ticks into log times and counts
    /// into radians.
    pub fn with_options(
        w: W,
        config: &dyn RunRecord,
        options: &Options,
    ) -> Result<Self, TelemetryError> {
        let mut log = Log::with_options(w, options)?;
        let cfg = log.channel(
            CONFIG_TOPIC,
            schema::CONFIG_SCHEMA,
            &schema::config_schema(),
        )?;
        let sample = match options.samples {
            SampleEncoding::Protobuf => log.protobuf_channel(
                SAMPLE_TOPIC,
                schema::SAMPLE_SCHEMA,
                &proto::file_descriptor_set(),
            )?,
            SampleEncoding::Json => log.channel(
                SAMPLE_TOPIC,
                schema::SAMPLE_SCHEMA,
                &schema::sample_schema(),
            )?,
        };
        let summary = log.channel(MOVE_TOPIC, schema::MOVE_SCHEMA, &schema::move_schema())?;
        let text = log.channel(LOG_TOPIC, schema::LOG_SCHEMA, &schema::log_schema())?;
        let mut record = config.to_json();
        if let Some(object) = record.as_object_mut() {
            // The scale the samples' positions are restored with (protobuf samples carry
            // counts only) is the one this sink uses, whatever `to_json` said.
            object.insert("rad_per_count".into(), config.rad_per_count().into());
        }
        log.write(cfg, 0, &record)?;
        log.flush()?;
        Ok(Self {
            log,
            sample,
            encoding: options.samples,
            summary,
            text,
            period_ns: nanos(config.period()).max(1),
            rad_per_count: config.rad_per_count(),
            origin_ns: 0,
            last_tick: None,
            move_index: 0,
            label: MoveLabel::default(),
            worm: None,
            ended: true,
            kp0: f64::NAN,
            fault_logged: false,
            friction: config.friction(),
            failed: None,
        })
    }

    /// The underlying log, to add channels of one's own.
    pub fn log_mut(&mut self) -> &mut Log<W> {
        &mut self.log
    }

    /// Log time of the next move's first tick, ns of simulated time.
    pub fn clock_ns(&self) -> u64 {
        self.next_origin()
    }

    fn next_origin(&self) -> u64 {
        match self.last_tick {
            Some(t) => self
                .origin_ns
                .saturating_add((u64::from(t) + 1).saturating_mul(self.period_ns)),
            None => self.origin_ns,
        }
    }

    /// Starts a move labelled `label`: its ticks follow the previous move's on the log clock.
    pub fn begin_move(&mut self, label: &MoveLabel) {
        if !self.ended {
            // The previous move had no summary: count it anyway so indices stay unique.
            self.move_index = self.move_index.saturating_add(1);
        }
        self.origin_ns = self.next_origin();
        self.last_tick = None;
        self.label = label.clone();
        self.worm = None;
        self.ended = false;
        self.kp0 = f64::NAN;
        self.fault_logged = false;
    }

    /// Writes the summary of the move that just ran and flushes its chunk to the file.
    ///
    /// # Errors
    /// The first write error of the move (or of this call).
    pub fn end_move(&mut self, result: &MoveResult<f64>) -> Result<(), TelemetryError> {
        self.check()?;
        let period = self.period_ns as f64 * 1e-9;
        let end_ns = self
            .origin_ns
            .saturating_add(u64::from(result.ticks).saturating_mul(self.period_ns));
        let message = MoveMessage {
            move_index: self.move_index,
            controller: self.label.controller.clone(),
            class: self.label.class.clone(),
            target_index: self.label.target_index,
            repeat: self.label.repeat,
            seed: self.label.seed,
            plant: self.label.plant.clone(),
            start_time: self.origin_ns as f64 * 1e-9,
            target: result.target,
            final_counts: result.final_counts,
            final_error: result.final_error,
            settling_tick: result.settling_tick,
            settling_time: result.settling_tick.map(|t| f64::from(t) * period),
            overshoot: result.overshoot,
            limit_cycle: result.limit_cycle,
            final_kp: result.final_kp,
            fault: result.fault.map(|(_, cause)| cause.to_string()),
            fault_tick: result.fault.map(|(tick, _)| tick),
            ticks: result.ticks,
        };
        let line = self.log_message(end_ns, move_summary_level(&message), move_summary(&message));
        let written = self
            .log
            .write(self.summary, end_ns, &message)
            .and_then(|()| self.log.write(self.text, end_ns, &line))
            .and_then(|()| self.log.flush());
        self.remember(written)?;
        // The next move starts where this window ended.
        self.last_tick = result.ticks.checked_sub(1).or(self.last_tick);
        self.move_index = self.move_index.saturating_add(1);
        self.ended = true;
        Ok(())
    }

    /// Writes the summary and footer and returns the writer, flushed.
    ///
    /// # Errors
    /// The first write error of the log, or of this call.
    pub fn finish(self) -> Result<W, TelemetryError> {
        self.check()?;
        self.log.finish()
    }

    /// A `foxglove.Log` line of the current move at log time `ns`.
    fn log_message(&self, ns: u64, level: LogLevel, message: String) -> LogMessage {
        LogMessage {
            timestamp: Timestamp::from_nanos(ns),
            level: level as u8,
            message,
            name: format!("twinworm/{}", self.label.controller),
            file: String::new(),
            line: self.move_index,
        }
    }

    /// The first write error so far, if any.
    pub fn error(&self) -> Option<&TelemetryError> {
        self.failed.as_ref()
    }

    fn check(&self) -> Result<(), TelemetryError> {
        match &self.failed {
            Some(e) => Err(TelemetryError::Earlier(Box::new(e.clone()))),
            None => Ok(()),
        }
    }

    fn remember(&mut self, r: Result<(), TelemetryError>) -> Result<(), TelemetryError> {
        if let Err(e) = &r {
            self.failed.get_or_insert_with(|| e.clone());
        }
        r
    }
}

impl<W: Write + Seek> Sink<f64> for McapSink<W> {
    type Error = TelemetryError;

    fn record(&mut self, s: &Sample<f64>) -> Result<(), TelemetryError> {
        if self.ended {
            // Samples outside begin_move/end_move: an unlabelled move.
            self.begin_move(&MoveLabel::default());
        } else if self.last_tick.is_some_and(|last| s.tick <= last) {
            // The tick index restarted: a new move without begin_move.
            let label = self.label.clone();
            self.begin_move(&label);
        }
        let time_ns = self
            .origin_ns
            .saturating_add(u64::from(s.tick).saturating_mul(self.period_ns));
        self.last_tick = Some(s.tick);
        let o = &s.output;
        self.worm = control_worm(o.torque, self.worm);
        if s.tick == 0 || self.kp0.is_nan() {
            self.kp0 = o.kp - o.delta_kp;
        }
        let position = s.counts as f64 * self.rad_per_count;
        let friction_level = match (&self.friction, self.worm) {
            (Some(f), Some(worm)) => Some(f.static_friction(worm, position)),
            _ => None,
        }
        .filter(|x| x.is_finite());
        let kp_ratio = Some(o.kp / self.kp0).filter(|x| x.is_finite());
        if self.failed.is_some() {
            // Keep the log a clean prefix: nothing after the first failure.
            return self.check();
        }
        let error_counts = s.target.saturating_sub(s.counts);
        let mut written = match self.encoding {
            SampleEncoding::Protobuf => {
                use proto::Derived;
                let message = proto::Sample {
                    move_index: self.move_index,
                    tick: s.tick,
                    counts: s.counts,
                    error_counts,
                    error: Derived::unless(
                        o.error,
                        Derived::error(error_counts, self.rad_per_count),
                    ),
                    velocity: o.velocity,
                    torque: o.torque,
                    p: Derived::unless(o.p, Derived::p(o.kp, o.error)),
                    d: Derived::unless(o.d, Derived::d(o.kd, o.velocity)),
                    i: o.i,
                    kp: o.kp,
                    kd: o.kd,
                    delta_kp: o.delta_kp,
                    kp_ratio,
                    friction_level,
                    saturation: proto::SaturationCode::from(o.saturation) as i32,
                    worm: proto::worm_code(self.worm) as i32,
                    fault: s.fault.map(|f| f.to_string()).unwrap_or_default(),
                    target: proto::target_field(s.target, s.counts, error_counts),
                };
                self.log.write_protobuf(self.sample, time_ns, &message)
            }
            SampleEncoding::Json => {
                let message = SampleRef {
                    move_index: self.move_index,
                    tick: s.tick,
                    time: time_ns as f64 * 1e-9,
                    target: s.target,
                    counts: s.counts,
                    position,
                    error_counts,
                    error: o.error,
                    velocity: o.velocity,
                    torque: o.torque,
                    p: o.p,
                    d: o.d,
                    i: o.i,
                    kp: o.kp,
                    kd: o.kd,
                    delta_kp: o.delta_kp,
                    kp_ratio,
                    friction_level,
                    saturation: o.saturation,
                    worm: self.worm,
                    fault: s.fault.map(FaultText),
                };
                self.log.write(self.sample, time_ns, &message)
            }
        };
        if let (Some(cause), false, Ok(())) = (s.fault, self.fault_logged, &written) {
            self.fault_logged = true;
            let text = format!(
                "move {}: fault latched at tick {}: {cause}",
                self.move_index, s.tick
            );
            let line = self.log_message(time_ns, LogLevel::Error, text);
            written = self.log.write(self.text, time_ns, &line);
        }
        self.remember(written)
    }
}

/// [`SampleMessage`] as written in JSON: no allocation per tick.
#[derive(Serialize)]
struct SampleRef {
    #[serde(rename = "move")]
    move_index: u32,
    tick: u32,
    time: f64,
    target: i64,
    counts: i64,
    position: f64,
    error_counts: i64,
    error: f64,
    velocity: f64,
    torque: f64,
    p: f64,
    d: f64,
    i: f64,
    kp: f64,
    kd: f64,
    delta_kp: f64,
    kp_ratio: Option<f64>,
    friction_level: Option<f64>,
    saturation: Saturation,
    worm: Option<Worm>,
    fault: Option<FaultText>,
}

/// The severity of a move summary: error on a fault, warning on a limit cycle or a move that
/// never settled, else info.
fn move_summary_level(m: &MoveMessage) -> LogLevel {
    if m.fault.is_some() {
        LogLevel::Error
    } else if m.limit_cycle || m.settling_time.is_none() {
        LogLevel::Warning
    } else {
        LogLevel::Info
    }
}

/// A move summary in words: controller, class, target, final error, settling, overshoot,
/// limit cycle and fault.
fn move_summary(m: &MoveMessage) -> String {
    use core::fmt::Write as _;
    let mut out = format!("move {} {}", m.move_index, m.controller);
    if let Some(class) = &m.class {
        let _ = write!(out, " {class}");
    }
    if let Some(plant) = &m.plant {
        let _ = write!(out, " ({plant})");
    }
    let _ = write!(
        out,
        ": target {} counts, final error {} counts, ",
        m.target, m.final_error
    );
    match m.settling_time {
        Some(t) => {
            let _ = write!(out, "settled in {t:.3} s");
        }
        None => out.push_str("never settled"),
    }
    let _ = write!(out, ", overshoot {} counts", m.overshoot);
    if m.limit_cycle {
        out.push_str(", limit cycle");
    }
    if let Some(fault) = &m.fault {
        let _ = write!(out, ", fault: {fault}");
    }
    out
}

/// A fault cause serialised through its `Display`.
struct FaultText(twinworm_control::supervisor::FaultCause);

impl Serialize for FaultText {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}
