//! The control half: one call per control period, from the timer interrupt.

use super::{ControlEnds, FromControl, Shared, Simulate, Table, ToControl};
use crate::{
    settings::{Built, Settings},
    wire::{Capabilities, Ending, Fault, Finished, Latched, Summary},
};
use twinworm_control::{
    hw::{Error as _, ErrorType, Hardware},
    job::{End, NoController, Outcome, Running, Setup, Ticked},
    run::{MoveResult, Runner},
    supervisor::FaultCause,
};

/// A job under way, with what it borrowed.
struct Run<'t> {
    id: u32,
    running: Running<f32>,
    table: Option<&'t mut Table>,
    samples: u32,
    dropped: u32,
}

/// The hardware, with the torque last written to it (0 after a stop): what the board reports
/// as its commanded torque, exact by construction.
struct Commanded<H> {
    hw: H,
    torque: f32,
}

impl<H: ErrorType> ErrorType for Commanded<H> {
    type Error = H::Error;
}

impl<H: Hardware<f32>> Hardware<f32> for Commanded<H> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        self.hw.read_counts()
    }
    fn write_torque(&mut self, torque_nm: f32) -> Result<(), Self::Error> {
        self.hw.write_torque(torque_nm)?;
        self.torque = torque_nm;
        Ok(())
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        // A stop that fails may have left the torque as it was: report it as unknown.
        self.torque = f32::NAN;
        self.hw.stop()?;
        self.torque = 0.0;
        Ok(())
    }
    fn arm(&mut self) -> Result<(), Self::Error> {
        self.hw.arm()
    }
    fn read_motor_counts(&mut self) -> Option<Result<i64, Self::Error>> {
        self.hw.read_motor_counts()
    }
}

/// The control half of the service: the hardware, the job in progress, the watchdog.
pub struct Control<'q, 's, 't, H> {
    hw: Commanded<H>,
    setup: Setup,
    period_ns: u32,
    settings: Settings,
    /// The link watchdog's limit in periods, from `settings` (a 64-bit division, so not
    /// computed in every period).
    watchdog_ticks: u32,
    runner: Runner<f32>,
    controller: Option<Built>,
    run: Option<Run<'t>>,
    fault: Option<Latched>,
    ticks: u32,
    /// The frame count last seen, and the period it changed.
    heard: (u32, u32),
    ends: ControlEnds<'q, 't>,
    shared: &'s Shared,
}

impl<'q, 's, 't, H> Control<'q, 's, 't, H>
where
    H: Hardware<f32> + Simulate,
{
    /// The control half over `hw` (a board of `capabilities`), with `settings` in force
    /// (the link half's: from flash, or the firmware's defaults).
    pub fn new(
        hw: H,
        capabilities: &Capabilities,
        settings: Settings,
        ends: ControlEnds<'q, 't>,
        shared: &'s Shared,
    ) -> Self {
        Self {
            hw: Commanded { hw, torque: 0.0 },
            setup: Setup {
                period: capabilities.period(),
                rad_per_count: capabilities.rad_per_count(),
                torque_limit: capabilities.torque_limit,
            },
            period_ns: capabilities.period_ns,
            watchdog_ticks: settings.watchdog_ticks(capabilities.period_ns),
            settings,
            runner: Runner::default(),
            controller: None,
            run: None,
            fault: None,
            ticks: 0,
            heard: (shared.heard(), 0),
            ends,
            shared,
        }
    }

    /// Whether no job runs.
    pub fn is_idle(&self) -> bool {
        self.run.is_none()
    }

    /// The hardware (for a board's own checks between jobs).
    pub fn hardware(&mut self) -> &mut H {
        &mut self.hw.hw
    }

    /// One control period: the link's commands, the watchdog, then one period of the job.
    /// Bounded work, no waiting: a full queue drops the sample (counted) or the event.
    pub fn tick(&mut self) {
        self.ticks = self.ticks.wrapping_add(1);
        self.shared.set_ticks(self.ticks);
        while let Some(command) = self.ends.commands.dequeue() {
            self.command(command);
        }
        self.period();
        self.shared.set_torque(self.hw.torque);
    }

    fn period(&mut self) {
        let heard = self.shared.heard();
        if heard != self.heard.0 {
            self.heard = (heard, self.ticks);
        }
        if self.run.is_none() {
            return;
        }
        if self.ticks.wrapping_sub(self.heard.1) >= self.watchdog_ticks {
            let _ = self.hw.stop();
            self.latch(Fault::LinkLost {
                last_heard: self.heard.1,
                timeout_ms: self.settings.watchdog_ms,
            });
            self.end(Ending::LinkLost, None);
            return;
        }
        let Some(run) = self.run.as_mut() else {
            return;
        };
        let controller = self.controller.as_mut();
        let table = run.table.as_deref().map_or(&[][..], Table::values);
        let ticked = match controller {
            Some(c) => run.running.tick(&mut self.hw, &mut self.runner, c, table),
            // Only moves use the controller, and a move always has one (`start`).
            None => run
                .running
                .tick(&mut self.hw, &mut self.runner, &mut NoController, table),
        };
        match ticked {
            Ticked::Sample(sample) => {
                if self.ends.samples.enqueue(sample).is_ok() {
                    run.samples = run.samples.saturating_add(1);
                } else {
                    run.dropped = run.dropped.saturating_add(1);
                }
            }
            Ticked::Finished(outcome) => {
                if let End::Fault(cause) = outcome.end {
                    self.latch(Fault::Loop(cause));
                }
                self.end(Ending::Job(outcome.end), Some(outcome));
            }
        }
    }

    // The rare paths (a command, a job's start and end, a fault) are out of line: inlined into
    // the period's code, they made the interrupt handler's frame and its prologue larger on
    // every period, job or not.
    #[cold]
    #[inline(never)]
    fn command(&mut self, command: ToControl<'t>) {
        match command {
            ToControl::Start { run, job, table } => {
                if self.run.is_some() || self.fault.is_some() {
                    // The link half refuses these; a race gives the table back unused.
                    self.give_back(run, table);
                    return;
                }
                self.start(run, &job, table);
            }
            ToControl::Stop => {
                let _ = self.hw.stop();
                if self.run.is_some() {
                    self.end(Ending::Stopped, None);
                }
            }
            ToControl::Clear => {
                self.fault = None;
                self.runner.supervisor.clear();
            }
            ToControl::Configure(settings) => {
                self.watchdog_ticks = settings.watchdog_ticks(self.period_ns);
                self.settings = settings;
            }
            ToControl::Simulator(command) => {
                let result = if self.run.is_some() {
                    Err(crate::wire::Refusal::Busy)
                } else {
                    // A simulator command puts a fresh table there, at rest and unpowered.
                    self.hw
                        .hw
                        .simulate(&command)
                        .inspect(|()| self.hw.torque = 0.0)
                };
                let _ = self.ends.events.enqueue(FromControl::Simulated(result));
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn start(&mut self, id: u32, job: &twinworm_control::job::Job, table: Option<&'t mut Table>) {
        let running = match Running::<f32>::start(job, &self.setup) {
            Ok(r) => r,
            Err(_) => {
                self.give_back(id, table);
                return;
            }
        };
        if let twinworm_control::job::Job::Move(_) = job {
            // A move runs a fresh controller under a fresh supervisor, as the laboratory's.
            match (self.settings.controller.build(), self.settings.supervisor()) {
                (Ok(c), Ok(s)) => {
                    self.controller = Some(c);
                    self.runner = Runner::new(s);
                }
                _ => {
                    self.give_back(id, table);
                    return;
                }
            }
        }
        if let Err(e) = self.hw.arm() {
            self.latch(Fault::Loop(FaultCause::Hardware(e.kind())));
            self.give_back(id, table);
            return;
        }
        self.run = Some(Run {
            id,
            running,
            table,
            samples: 0,
            dropped: 0,
        });
        // The watchdog counts from the start of the job.
        self.heard.1 = self.ticks;
    }

    /// Reports a job that never started, and returns its table.
    #[cold]
    #[inline(never)]
    fn give_back(&mut self, run: u32, table: Option<&'t mut Table>) {
        let finished = Finished {
            run,
            ticks: 0,
            last: Default::default(),
            end: Ending::Stopped,
            summary: None,
            hash: 0,
            samples: 0,
            dropped: 0,
        };
        let _ = self
            .ends
            .events
            .enqueue(FromControl::Finished { finished, table });
    }

    #[cold]
    #[inline(never)]
    fn latch(&mut self, fault: Fault) {
        if self.fault.is_none() {
            let latched = Latched {
                fault,
                at: self.ticks,
            };
            self.fault = Some(latched);
            let _ = self.ends.events.enqueue(FromControl::Fault(latched));
        }
    }

    /// Ends the job in progress with `ending`.
    #[cold]
    #[inline(never)]
    fn end(&mut self, ending: Ending, outcome: Option<Outcome<f32>>) {
        let Some(mut run) = self.run.take() else {
            return;
        };
        let outcome = outcome.unwrap_or_else(|| {
            run.running.abort(match ending {
                Ending::Job(end) => end,
                Ending::Stopped | Ending::LinkLost => End::Completed,
            })
        });
        let finished = Finished {
            run: run.id,
            ticks: outcome.ticks,
            last: outcome.last,
            end: ending,
            summary: outcome.summary.map(summary),
            hash: outcome.hash,
            samples: run.samples,
            dropped: run.dropped,
        };
        let _ = self.ends.events.enqueue(FromControl::Finished {
            finished,
            table: run.table.take(),
        });
    }
}

/// A move's summary on the wire.
fn summary(r: MoveResult<f32>) -> Summary {
    Summary {
        target: r.target,
        final_counts: r.final_counts,
        settling_tick: r.settling_tick,
        overshoot: r.overshoot,
        limit_cycle: r.limit_cycle,
        final_kp: f64::from(r.final_kp),
        fault: r.fault,
        ticks: r.ticks,
    }
}
