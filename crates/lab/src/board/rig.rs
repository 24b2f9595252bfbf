//! [`BoardRig`]: the laboratory's jobs on a board.

use crate::rig::{Rig, RigError};
use std::{
    sync::atomic::{AtomicBool, Ordering},
    time::Duration,
};
use twinworm_control::{
    job::{Job, Outcome, Sample, Setup},
    run::MoveResult,
};
use twinworm_link::{
    host::{Answer, Client, HostError, JobEvent},
    wire::{Command, Ending, Finished},
};

/// How long a job may go without a sample before the host gives up on the board.
const SILENCE: Duration = Duration::from_secs(5);

/// Runs jobs on a board: each job is started, its samples collected in order (a gap, a
/// dropped sample or an end that does not count them all is an error: the laboratory never
/// fits a record with holes), and its end returned as the job's outcome.
pub struct BoardRig<'c> {
    client: &'c mut Client,
    motor_rad_per_count: Option<f64>,
    interrupt: Option<&'c AtomicBool>,
}

impl<'c> BoardRig<'c> {
    /// Jobs through `client`; `motor_rad_per_count` is the motor encoder's resolution when
    /// the experiments read it.
    pub fn new(client: &'c mut Client, motor_rad_per_count: Option<f64>) -> Self {
        Self {
            client,
            motor_rad_per_count,
            interrupt: None,
        }
    }

    /// The same rig refusing to start a job once `interrupt` is set
    /// ([`RigError::Interrupted`]): a sequence of jobs (an identification, a table) then
    /// stops between two of them, the board idle.
    #[must_use]
    pub fn interruptible(mut self, interrupt: Option<&'c AtomicBool>) -> Self {
        self.interrupt = interrupt;
        self
    }
}

fn link(e: HostError) -> RigError {
    RigError::Link(e.to_string())
}

/// A board's end of a job as the laboratory's outcome.
fn outcome(f: &Finished) -> Result<Outcome<f64>, RigError> {
    let end = match f.end {
        Ending::Job(end) => end,
        Ending::Stopped => {
            return Err(RigError::Link("the job was stopped on the board".into()));
        }
        Ending::LinkLost => {
            return Err(RigError::Link(
                "the board's link watchdog stopped the job (no frame from this host in time); \
                 it stays latched until cleared"
                    .into(),
            ));
        }
    };
    Ok(Outcome {
        ticks: f.ticks,
        last: f.last,
        end,
        summary: f.summary.map(|s| MoveResult {
            target: s.target,
            final_counts: s.final_counts,
            final_error: s.target.saturating_sub(s.final_counts),
            settling_tick: s.settling_tick,
            overshoot: s.overshoot,
            limit_cycle: s.limit_cycle,
            final_kp: s.final_kp,
            fault: s.fault,
            ticks: s.ticks,
        }),
        hash: f.hash,
    })
}

impl Rig for BoardRig<'_> {
    fn setup(&self) -> Setup {
        let c = self.client.info().capabilities;
        Setup {
            period: c.period(),
            rad_per_count: c.rad_per_count(),
            torque_limit: c.torque_limit,
        }
    }

    fn motor_rad_per_count(&self) -> Option<f64> {
        self.motor_rad_per_count
    }

    fn run(
        &mut self,
        job: &Job,
        sample: &mut dyn FnMut(&Sample),
    ) -> Result<Outcome<f64>, RigError> {
        if self.interrupt.is_some_and(|i| i.load(Ordering::Relaxed)) {
            return Err(RigError::Interrupted(job.name()));
        }
        let what = format!("starting a {} job", job.name());
        let run = match self
            .client
            .request(Command::Start(job.clone()), &what)
            .map_err(link)?
        {
            Answer::Started(run) => run,
            other => {
                return Err(RigError::Link(format!(
                    "{what}: the board answered {other:?}"
                )));
            }
        };
        let collected = self.collect(job, run, sample);
        if collected.is_err() {
            // The job may still run on the board: stop it now rather than at its end (or the
            // watchdog's). Best effort: the error that got here is the one to report.
            let _ = self.client.request(Command::Stop, "stopping the table");
        }
        collected
    }

    fn stop(&mut self) -> Result<(), RigError> {
        self.client
            .request(Command::Stop, "stopping the table")
            .map(|_| ())
            .map_err(link)
    }
}

impl BoardRig<'_> {
    /// The samples and the end of run `run` of `job`, in order and complete.
    fn collect(
        &mut self,
        job: &Job,
        run: u32,
        sample: &mut dyn FnMut(&Sample),
    ) -> Result<Outcome<f64>, RigError> {
        let mut next = 0u32;
        loop {
            let event = self.client.next_event(SILENCE).map_err(link)?;
            match event {
                Some(JobEvent::Samples { run: r, samples }) if r == run => {
                    for s in &samples {
                        if s.tick != next {
                            let c = self.client.counters();
                            return Err(RigError::Link(format!(
                                "the {} job's samples jump from period {next} to {}: the link \
                                 dropped some (this host rejected {} frames: {} CRC, {} \
                                 malformed, {} oversized)",
                                job.name(),
                                s.tick,
                                c.rejected(),
                                c.crc_errors,
                                c.malformed,
                                c.oversized
                            )));
                        }
                        next += 1;
                        sample(s);
                    }
                }
                Some(JobEvent::Finished(f)) if f.run == run => {
                    if f.dropped > 0 || f.samples != next {
                        return Err(RigError::Link(format!(
                            "the board dropped {} of the {} job's {} samples (its buffer to the \
                             link was full), and {} arrived",
                            f.dropped,
                            job.name(),
                            f.samples + f.dropped,
                            next
                        )));
                    }
                    return outcome(&f);
                }
                Some(_) => {} // another run's leftovers
                None => {
                    return Err(RigError::Link(format!(
                        "no sample from the board for {} s during a {} job (at period {next})",
                        SILENCE.as_secs(),
                        job.name()
                    )));
                }
            }
        }
    }
}
