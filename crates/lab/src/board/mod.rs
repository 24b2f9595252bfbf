//! The laboratory on a real table, through its board: the same jobs, fits, designs and logs as
//! on the simulator, with the board running the jobs (`twinworm_link`).
//!
//! - [`Board`]: a connection to a board (a serial device, or `tcp:HOST:PORT` for the QEMU
//!   board of `scripts/board-sim`), its capabilities, and the [`Rig`](crate::rig::Rig) that
//!   runs the laboratory's jobs on it: [`Board::rig`].
//!
//! A board runs each job in its control interrupt and streams every period back; the
//! identification ([`crate::identify::run_on`]) and Table 1 run on it exactly as they run on
//! the simulator in this process ([`crate::rig::HardwareRig`]). A board whose hardware is the
//! simulator (the QEMU board) gives the same samples, bit for bit, as the same jobs on the
//! same simulated table in this process with the board's float.

pub mod design;
pub mod moves;
mod replay;
mod rig;
pub mod table;

pub use design::{BoardDesign, design};
pub use moves::{BoardMove, run_move};
pub use replay::replay;
pub use rig::BoardRig;
pub use table::{BoardTable, Check, TableError, run_table};

use crate::identify;
use std::sync::{Arc, atomic::AtomicBool};
use twinworm_control::job::Setup;
use twinworm_link::{
    host::{Client, HostError},
    wire::{Capabilities, Command, SimCommand},
};

/// A board on the other end of the link.
pub struct Board {
    client: Client,
    interrupt: Option<Arc<AtomicBool>>,
}

impl Board {
    /// The default baud rate of a board's UART.
    pub const BAUD: u32 = 921_600;

    /// Connects to the board at `port` (a serial device at `baud`, or `tcp:HOST:PORT`) and
    /// checks that it speaks this host's protocol.
    ///
    /// # Errors
    /// The port cannot be opened, the board does not answer, or it speaks another protocol
    /// (the error names both versions).
    pub fn connect(port: &str, baud: u32) -> Result<Self, HostError> {
        Ok(Self::with_client(Client::open(port, baud)?))
    }

    /// A board behind an already connected client.
    pub fn with_client(client: Client) -> Self {
        Self {
            client,
            interrupt: None,
        }
    }

    /// From now on, every job through [`Board::rig`] (an identification's, a table's moves)
    /// is refused once `interrupt` is set ([`crate::rig::RigError::Interrupted`]), so a long
    /// sequence stops between two jobs with the board idle; `None` never refuses.
    pub fn set_interrupt(&mut self, interrupt: Option<Arc<AtomicBool>>) {
        self.interrupt = interrupt;
    }

    /// What the board has.
    pub fn capabilities(&self) -> Capabilities {
        self.client.info().capabilities
    }

    /// The period, encoder resolution and torque limit jobs run with on this board.
    pub fn setup(&self) -> Setup {
        let c = self.capabilities();
        Setup {
            period: c.period(),
            rad_per_count: c.rad_per_count(),
            torque_limit: c.torque_limit,
        }
    }

    /// The link's client, for requests of its own.
    pub fn client(&mut self) -> &mut Client {
        &mut self.client
    }

    /// A rig that runs jobs on this board; `motor` says whether the table's motor encoder is
    /// to be read (a board with one, or the QEMU board's compliant drive).
    pub fn rig(&mut self, motor: bool) -> BoardRig<'_> {
        let motor_rad_per_count = if motor {
            self.capabilities().motor_rad_per_count()
        } else {
            None
        };
        BoardRig::new(&mut self.client, motor_rad_per_count)
            .interruptible(self.interrupt.as_deref())
    }

    /// Puts a simulated board on the table `table` (a fresh one seeded with `seed`, at rest at
    /// 0): the table every move of [`run_table`] and [`run_move`] can then be checked against
    /// with the same `table`. [`Check::None`] selects nothing.
    ///
    /// # Errors
    /// A board that drives real hardware (refused here, without asking it), or the board's
    /// refusal of the parameters.
    pub fn select_table(&mut self, table: Check, seed: u64) -> Result<(), HostError> {
        let command = match table {
            Check::None => return Ok(()),
            Check::Rigid(params) => SimCommand::Rigid { params, seed },
            Check::Compliant(params) => SimCommand::Compliant { params, seed },
        };
        if !self.capabilities().simulated {
            return Err(HostError::Refused(
                "selecting the simulated table".into(),
                "it drives real hardware; only a board whose hardware is the simulator (the \
                 QEMU board of scripts/board-sim) has a table to select"
                    .into(),
            ));
        }
        self.command(Command::Simulator(command), "selecting the simulated table")
    }

    /// The identification's configuration for this board's hardware: its period, encoder
    /// resolution and torque limit, the motor encoder read when `motor` (and the board has
    /// one), shortened by [`identify::Config::quick`] when `quick`.
    pub fn identify_config(&self, motor: bool, quick: bool) -> identify::Config {
        let motor = motor
            .then(|| self.capabilities().motor_rad_per_count())
            .flatten();
        let config = identify::Config::for_setup(&self.setup(), motor);
        if quick { config.quick() } else { config }
    }

    /// Sends a command and expects `Done`.
    ///
    /// # Errors
    /// The board refused, or the link failed.
    pub fn command(&mut self, command: Command, what: &str) -> Result<(), HostError> {
        self.client.request(command, what).map(|_| ())
    }
}
