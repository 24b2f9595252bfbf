//! SIGINT and SIGTERM during a logged run: the first asks the run to stop after the moves in
//! progress, so the log gets its last chunk, its summary and its footer and any MCAP reader
//! reads it; a second ends the process at once (status 130 for SIGINT, 143 for SIGTERM).

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::{
    Arc,
    atomic::{AtomicBool, Ordering},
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
