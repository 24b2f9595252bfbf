//! The board's side of the link: a service beside the control loop, in two halves that share
//! only lock-free queues, so the control loop never waits on the link.
//!
//! - [`Control`] runs in the control period's interrupt (1 kHz): it owns the hardware, runs
//!   the job in progress one period per call (`twinworm_control::job`), captures every period
//!   into the sample queue (a sample that does not fit is dropped whole and counted), and
//!   keeps the **link watchdog**: during a job, a period count without a frame from the host
//!   longer than [`Settings::watchdog_ms`] stops the hardware ([`Hardware::stop`]), ends the
//!   job and latches [`Fault::LinkLost`]. Only [`Command::ClearFault`] re-arms.
//! - [`Link`] runs in the background (the main loop, RTIC's idle): it reads and writes the
//!   byte stream ([`Port`]), decodes frames ([`crate::frame`]) and requests, checks settings
//!   and jobs before they reach the loop (a refusal names the field; the loop keeps its
//!   settings), tabulates a track's multisine between periods, answers, and streams the
//!   samples in [`Batch`](crate::samples::Batch)es.
//!
//! [`Queues`] holds what passes between them; [`Queues::split`] gives each half its ends.
//! Every frame that arrives whole and unharmed counts as a heartbeat ([`Shared::heard`]).
//!
//! ```
//! use core::convert::Infallible;
//! use twinworm_control::hw::{ErrorType, Hardware};
//! use twinworm_link::board::{Control, Link, Port, Queues, Shared, Simulate, Table};
//! use twinworm_link::wire::{Capabilities, Float, Source};
//!
//! /// A board whose encoder reads 0 and whose DAC is a variable.
//! struct Board(f32);
//! impl ErrorType for Board { type Error = Infallible; }
//! impl Hardware<f32> for Board {
//!     fn read_counts(&mut self) -> Result<i64, Infallible> { Ok(0) }
//!     fn write_torque(&mut self, t: f32) -> Result<(), Infallible> { self.0 = t; Ok(()) }
//! }
//! impl Simulate for Board {} // a real board: no simulator commands
//!
//! /// A UART with nothing on the line.
//! struct Quiet;
//! impl Port for Quiet {
//!     fn read(&mut self, _: &mut [u8]) -> usize { 0 }
//!     fn write(&mut self, bytes: &[u8]) -> usize { bytes.len() }
//! }
//!
//! let caps = Capabilities {
//!     float: Float::F32, period_ns: 1_000_000, counts_per_rev: 200_000,
//!     motor_counts_per_rev: 0, torque_limit: 180.0, simulated: false, sample_capacity: 63,
//! };
//! let mut table = Table::new();
//! let shared = Shared::new();
//! let mut queues = Queues::<64>::new();
//! let (control_ends, link_ends) = queues.split();
//! let settings = Default::default();
//! let mut control = Control::new(Board(0.0), &caps, settings, control_ends, &shared);
//! let mut link = Link::new("doc", caps, (settings, Source::Defaults), link_ends, &shared, &mut table);
//! control.tick(); // in the 1 kHz timer interrupt
//! link.poll(&mut Quiet); // in the main loop
//! assert!(control.is_idle());
//! //! ```

mod control;
mod link;
#[cfg(feature = "sim")]
#[cfg_attr(docsrs, doc(cfg(feature = "sim")))]
pub mod sim;
pub mod store;

pub use control::Control;
pub use link::{Link, Port};

use crate::{
    settings::Settings,
    wire::{Finished, Latched, Refusal, SimCommand},
};
use core::sync::atomic::{AtomicU32, Ordering};
use heapless::spsc::{Consumer, Producer, Queue};
use twinworm_control::{
    job::{Job, Sample},
    primitive::MAX_MULTISINE_LEN,
};

#[allow(unused_imports)] // for the docs
use crate::wire::{Command, Fault};
#[allow(unused_imports)]
use twinworm_control::hw::Hardware;

/// One period of a multisine, as a track runs it.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    values: [f64; MAX_MULTISINE_LEN],
    len: usize,
}

impl Default for Table {
    fn default() -> Self {
        Self::new()
    }
}

impl Table {
    /// An empty table.
    pub const fn new() -> Self {
        Self {
            values: [0.0; MAX_MULTISINE_LEN],
            len: 0,
        }
    }

    /// The values in use.
    pub fn values(&self) -> &[f64] {
        self.values.get(..self.len).unwrap_or(&[])
    }
}

/// What the link half sends the control half.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // a few slots of a static queue; no allocator
pub enum ToControl<'t> {
    /// Start `job` as run `run`, with its multisine tabulated in `table`.
    Start {
        /// The run's number.
        run: u32,
        /// The job (checked).
        job: Job,
        /// The table, lent while the job runs (given back with its end).
        table: Option<&'t mut Table>,
    },
    /// End the job at once.
    Stop,
    /// Clear the latched fault.
    Clear,
    /// New settings (checked), from the next job on.
    Configure(Settings),
    /// A command for the simulated table.
    Simulator(SimCommand),
}

/// What the control half tells the link half.
#[derive(Debug)]
pub enum FromControl<'t> {
    /// A job ended.
    Finished {
        /// Its end.
        finished: Finished,
        /// The table it borrowed.
        table: Option<&'t mut Table>,
    },
    /// A fault latched (also when it ended a job, before the job's end).
    Fault(Latched),
    /// The simulated table did (or refused) a simulator command.
    Simulated(Result<(), Refusal<'static>>),
}

/// Hardware that may stand on a simulator: [`Command::Simulator`] goes here. A real board
/// implements it empty (the default refuses).
pub trait Simulate {
    /// Carries out `command` on the simulated table.
    ///
    /// # Errors
    /// [`Refusal::NotSimulated`] by default; a simulator refuses what it cannot build.
    fn simulate(&mut self, command: &SimCommand) -> Result<(), Refusal<'static>> {
        let _ = command;
        Err(Refusal::NotSimulated)
    }
}

/// Counters both halves read and one writes: atomic, so neither waits.
#[derive(Debug, Default)]
pub struct Shared {
    heard: AtomicU32,
    ticks: AtomicU32,
    torque: AtomicU32,
}

impl Shared {
    /// Nothing heard, no period yet.
    pub const fn new() -> Self {
        Self {
            heard: AtomicU32::new(0),
            ticks: AtomicU32::new(0),
            torque: AtomicU32::new(0),
        }
    }

    /// Frames heard from the host (the link half counts them).
    pub fn heard(&self) -> u32 {
        self.heard.load(Ordering::Relaxed)
    }

    /// Counts a frame from the host.
    pub(crate) fn hear(&self) {
        self.heard.fetch_add(1, Ordering::Relaxed);
    }

    /// Periods since boot (the control half counts them).
    pub fn ticks(&self) -> u32 {
        self.ticks.load(Ordering::Relaxed)
    }

    pub(crate) fn set_ticks(&self, ticks: u32) {
        self.ticks.store(ticks, Ordering::Relaxed);
    }

    /// The torque last written to the hardware at the end of the latest period, N·m (0 after
    /// a stop; NaN if a stop failed).
    pub fn torque(&self) -> f32 {
        f32::from_bits(self.torque.load(Ordering::Relaxed))
    }

    pub(crate) fn set_torque(&self, torque: f32) {
        self.torque.store(torque.to_bits(), Ordering::Relaxed);
    }
}

/// The queues between the halves: commands and events (a few each), and `S − 1` samples.
pub struct Queues<'t, const S: usize> {
    commands: Queue<ToControl<'t>, 4>,
    events: Queue<FromControl<'t>, 8>,
    samples: Queue<Sample, S>,
}

impl<'t, const S: usize> Default for Queues<'t, S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'t, const S: usize> Queues<'t, S> {
    /// Empty queues.
    pub const fn new() -> Self {
        Self {
            commands: Queue::new(),
            events: Queue::new(),
            samples: Queue::new(),
        }
    }

    /// Each half's ends.
    pub fn split(&mut self) -> (ControlEnds<'_, 't>, LinkEnds<'_, 't>) {
        let (command_tx, command_rx) = self.commands.split();
        let (event_tx, event_rx) = self.events.split();
        let (sample_tx, sample_rx) = self.samples.split();
        (
            ControlEnds {
                commands: command_rx,
                events: event_tx,
                samples: sample_tx,
            },
            LinkEnds {
                commands: command_tx,
                events: event_rx,
                samples: sample_rx,
            },
        )
    }
}

/// The control half's ends of the [`Queues`].
pub struct ControlEnds<'q, 't> {
    commands: Consumer<'q, ToControl<'t>>,
    events: Producer<'q, FromControl<'t>>,
    samples: Producer<'q, Sample>,
}

/// The link half's ends of the [`Queues`].
pub struct LinkEnds<'q, 't> {
    commands: Producer<'q, ToControl<'t>>,
    events: Consumer<'q, FromControl<'t>>,
    samples: Consumer<'q, Sample>,
}
