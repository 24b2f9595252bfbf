//! SIGINT and SIGTERM during a logged run: the first asks the run to stop after the moves in
//! progress (an identification: at its next period, [`StopOnSignal`]), so the log gets its
//! last chunk, its summary and its footer, replaces the file it is written to, and any MCAP
//! reader reads it; a second ends the process at once (status 130 for SIGINT, 143 for
//! SIGTERM), leaving the partial log beside that file and the file as it was.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::path::Path;
use std::sync::{
    Arc,
    atomic::{AtomicBool, Ordering},
};
use twinworm::{
    lab::identify::{Segment, TraceLog},
    mcap::{McapSink, Output, TelemetryError},
};

/// The exit status of a run stopped by a signal (128 + SIGINT, as a shell reports it).
pub const EXIT_STATUS: u8 = 130;

/// Whether a stop was asked for.
#[derive(Debug, Clone)]
pub struct Interrupt {
    requested: Arc<AtomicBool>,
}

impl Interrupt {
    /// Catches SIGINT and SIGTERM from now on.
    ///
    /// # Errors
    /// The handlers could not be installed.
    pub fn install() -> std::io::Result<Self> {
        let requested = Arc::new(AtomicBool::new(false));
        for (signal, status) in [(SIGINT, 130), (SIGTERM, 143)] {
            // Registered first, so it sees the flag as it was before this signal: it exits
            // only on the second one.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                status,
                Arc::clone(&requested),
            )?;
            signal_hook::flag::register(signal, Arc::clone(&requested))?;
        }
        Ok(Self { requested })
    }

    /// True once a signal has arrived.
    pub fn requested(&self) -> bool {
        self.requested.load(Ordering::Relaxed)
    }
}

/// The error of a run that stopped early on a signal, after its log was closed properly.
#[derive(Debug)]
pub struct Interrupted {
    /// What was kept, for the message.
    pub kept: String,
}

impl core::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "interrupted by a signal: {}", self.kept)
    }
}

impl std::error::Error for Interrupted {}

/// Finishes the log of a run stopped by a signal (its last chunk, summary and footer) and
/// the error that says what it holds.
pub fn close_interrupted(
    sink: Option<McapSink<Output>>,
    path: Option<&Path>,
    moves: usize,
) -> Box<dyn std::error::Error> {
    let (Some(sink), Some(path)) = (sink, path) else {
        return Box::new(Interrupted {
            kept: "no log was open".to_string(),
        });
    };
    match sink
        .finish()
        .and_then(|out| out.persist().map_err(Into::into))
    {
        Ok(_) => Box::new(Interrupted {
            kept: format!(
                "{} holds the {moves} moves run before it, with its summary and footer",
                path.display()
            ),
        }),
        Err(e) => format!(
            "{}: interrupted, and closing the log failed: {e}",
            path.display()
        )
        .into(),
    }
}

/// An identification's log that ends the run at the first period after a signal: from then
/// on its writes fail (an I/O error of kind `Interrupted`), so the identification stops as
/// on a failed write, with the table at rest, and the caller closes the log with what was
/// recorded.
pub struct StopOnSignal<'a> {
    log: &'a mut dyn TraceLog,
    interrupt: &'a Interrupt,
    /// Periods passed on to `log`.
    pub periods: u64,
    /// The end of the periods of the current record passed on (their last index + 1).
    logged_end: u64,
}

impl<'a> StopOnSignal<'a> {
    /// `log`, stopped by `interrupt`.
    pub fn new(log: &'a mut dyn TraceLog, interrupt: &'a Interrupt) -> Self {
        Self {
            log,
            interrupt,
            periods: 0,
            logged_end: 0,
        }
    }

    fn go_on(&self) -> Result<(), TelemetryError> {
        if self.interrupt.requested() {
            Err(
                std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted by a signal")
                    .into(),
            )
        } else {
            Ok(())
        }
    }
}

impl TraceLog for StopOnSignal<'_> {
    fn tick(
        &mut self,
        index: u64,
        segment: u32,
        counts: i64,
        motor_counts: Option<i64>,
        torque: f64,
    ) -> Result<(), TelemetryError> {
        self.go_on()?;
        self.log
            .tick(index, segment, counts, motor_counts, torque)?;
        self.periods += 1;
        self.logged_end = self.logged_end.max(index.saturating_add(1));
        Ok(())
    }

    fn begin_drive(&mut self) -> Result<(), TelemetryError> {
        self.go_on()?;
        self.logged_end = 0;
        self.log.begin_drive()
    }

    fn segment(&mut self, segment: &Segment) -> Result<(), TelemetryError> {
        // The run goes on recording after a signal until its job ends; the log's segments
        // cover the periods it holds, no more, so that it reads back as a consistent run.
        if segment.start >= self.logged_end {
            return Ok(());
        }
        let logged = Segment {
            len: segment.len.min(self.logged_end - segment.start),
            ..*segment
        };
        self.log.segment(&logged)
    }

    fn checkpoint(&mut self) -> Result<(), TelemetryError> {
        self.log.checkpoint()
    }
}
