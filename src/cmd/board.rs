//! `twinworm board --port PORT <command>`: the laboratory on a table through its board.
//!
//! `PORT` is a serial device (`/dev/ttyACM0`, at `--baud`) or `tcp:HOST:PORT` (the QEMU board
//! of `scripts/board-sim`, a serial-to-network bridge). The commands, in the order of a
//! commissioning: `info`, `identify`, `configure`, `move`, `reproduce`, `watch`, `clear`.

use super::interrupt::{Interrupt, close_interrupted};
use std::{
    path::PathBuf,
    time::{Duration, Instant},
};
use twinworm::{
    control::job::{End, Job, MoveJob, Outcome, Sample, Setup},
    lab::{
        board::{self as lab_board, Board, BoardDesign, Check, TableError},
        experiment::{self, ComplianceFilter, ControllerKind, Controllers, Protocol},
        identify::{self, Identification},
        log::RunConfig,
        model::IdentifiedModel,
        rig::{Rig, RigError},
    },
    link::{
        settings::Settings,
        wire::{Command, Float, State},
    },
    mcap::McapSink,
    plant::{Params, compliant},
};

/// Arguments of `board`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The board: a serial device (`/dev/ttyACM0`) or `tcp:HOST:PORT`.
    #[arg(long, value_name = "PORT")]
    port: String,
    /// The serial line's baud rate (ignored over TCP).
    #[arg(long, default_value_t = Board::BAUD)]
    baud: u32,
    /// How long one request waits for the board's answer, in seconds (a simulated board on a
    /// loaded machine may need more than a real one).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, value_parser = timeout_seconds)]
    timeout: f64,
    /// Hide the progress bars.
    #[arg(long)]
    quiet: bool,
    #[command(subcommand)]
    command: BoardCommand,
}

#[derive(clap::Subcommand, Debug)]
enum BoardCommand {
    /// What the board is: firmware, protocol, capabilities, state, latched fault, counters.
    Info,
    /// Identify the table through the board and write the model file, as `identify` does.
    Identify(IdentifyArgs),
    /// Design for an identified model and upload it (in RAM), or show or save the settings.
    Configure(ConfigureArgs),
    /// One supervised move of the configured controller.
    Move(MoveArgs),
    /// The paper's Table 1 on the board, from an identified model, printed as `reproduce`.
    Reproduce(ReproduceArgs),
    /// One move of the configured controller, watched live: error, torque and Kp.
    Watch(MoveArgs),
    /// Clear a latched fault (a link-lost watchdog, a supervisor fault): the board re-arms.
    Clear,
}

/// A reply timeout: finite, from 0.1 s to an hour.
fn timeout_seconds(text: &str) -> Result<f64, String> {
    let s: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if (0.1..=3600.0).contains(&s) {
        Ok(s)
    } else {
        Err(format!("{s} s is outside 0.1 s ..= 3600 s"))
    }
}

/// Which simulated table a simulated board stands on.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum SimPlant {
    /// The rigid wheel (default parameters).
    Rigid,
    /// The compliant drive (default parameters, with its motor encoder).
    Compliant,
}

#[derive(clap::Args, Debug)]
struct IdentifyArgs {
    /// The model file to write (TOML).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also log the identification run to this MCAP file.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// On a simulated board: the table to put it on first (the model is then also compared
    /// with the true parameters).
    #[arg(long, value_enum)]
    plant: Option<SimPlant>,
    /// Seed of the simulated table (a simulated board only).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Short experiments (`identify::Config::quick`: faster sweeps, sparser and quicker
    /// breakaway tests, fewer multisine periods): a first look in under three minutes instead
    /// of a quarter of an hour.
    #[arg(long)]
    quick: bool,
}

/// The compliance filter `configure` and `reproduce` design with.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Filter {
    /// The laboratory's choice: the lag where the identified drive limits the gain.
    Auto,
    /// None: the paper's law.
    None,
    /// A lag below the first mode.
    Lag,
    /// A notch at the first mode.
    Notch,
}

impl Filter {
    fn choice(self) -> Option<ComplianceFilter> {
        match self {
            Self::Auto => None,
            Self::None => Some(ComplianceFilter::None),
            Self::Lag => Some(ComplianceFilter::Lag),
            Self::Notch => Some(ComplianceFilter::Notch),
        }
    }
}

#[derive(clap::Args, Debug)]
#[group(required = true, multiple = false)]
struct ConfigureArgs {
    /// Design for this identified model (a `board identify` or `identify` model file) and
    /// upload the settings (in RAM: `--save` commits them to flash).
    #[arg(long, value_name = "FILE", group = "what")]
    model: Option<PathBuf>,
    /// Print the settings in force.
    #[arg(long, group = "what")]
    show: bool,
    /// Commit the settings in force to the board's flash (refused while a job runs).
    #[arg(long, group = "what")]
    save: bool,
    /// Set the link watchdog alone: during a job the board stops and latches `LinkLost` when
    /// no frame comes for this long, ms (default 100; a design keeps the board's value).
    #[arg(long, value_name = "MS", group = "what")]
    watchdog_ms: Option<u32>,
    /// The controller of the board's moves.
    #[arg(long, default_value = "fuzzy2", requires = "model")]
    controller: String,
    /// The compliance filter.
    #[arg(long, value_enum, default_value = "auto", requires = "model")]
    compliance_filter: Filter,
}

#[derive(clap::Args, Debug)]
struct MoveArgs {
    /// Target, degrees of the wheel.
    #[arg(long, allow_negative_numbers = true)]
    target_deg: f64,
    /// The move's window, s.
    #[arg(long, default_value_t = 1.5)]
    window: f64,
}

#[derive(clap::Args, Debug)]
struct ReproduceArgs {
    /// The identified model the design comes from.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// Targets per position class (K).
    #[arg(long, default_value_t = 10, value_parser = super::count_in(&twinworm::lab::limits::TARGETS_PER_CLASS))]
    targets: usize,
    /// Moves per target (M).
    #[arg(long, default_value_t = 10, value_parser = super::count_in(&twinworm::lab::limits::REPEATS))]
    repeats: usize,
    /// Seed of the plan.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Log every move to this MCAP file (today's schema: `inspect`, Foxglove).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// On a simulated board: the table to put it on, and check every move against the same
    /// move in this process.
    #[arg(long, value_enum)]
    plant: Option<SimPlant>,
    /// The compliance filter of the design (`auto`: on a compliant model, the paper's law and
    /// the lag design, side by side).
    #[arg(long, value_enum, default_value = "auto")]
    compliance_filter: Filter,
}

/// Runs `board`.
pub fn run(args: Args) -> super::Result {
    let mut board = Board::connect(&args.port, args.baud)?;
    board.client().timeout = std::time::Duration::from_secs_f64(args.timeout);
    match args.command {
        BoardCommand::Info => info(&mut board),
        BoardCommand::Identify(a) => identify_on(&mut board, &a, args.quiet),
        BoardCommand::Configure(a) => configure(&mut board, &a),
        BoardCommand::Move(a) => move_on(&mut board, &a, false),
        BoardCommand::Watch(a) => move_on(&mut board, &a, true),
        BoardCommand::Reproduce(a) => reproduce(&mut board, &a, args.quiet),
        BoardCommand::Clear => {
            board.command(Command::ClearFault, "clearing the latched fault")?;
            println!("fault cleared: the board is armed");
            Ok(())
        }
    }
}

fn info(board: &mut Board) -> super::Result {
    let info = *board.client().info();
    let c = info.capabilities;
    println!("firmware       {}", info.firmware_name());
    println!(
        "protocol       {} (interface {:016x})",
        info.protocol, info.interface
    );
    println!(
        "controllers    {}",
        match c.float {
            Float::F32 => "f32",
            Float::F64 => "f64",
        }
    );
    println!(
        "period         {} µs; wheel encoder {} counts/rev; motor encoder {}",
        c.period_ns / 1000,
        c.counts_per_rev,
        if c.motor_counts_per_rev > 0 {
            format!("{} counts per wheel revolution", c.motor_counts_per_rev)
        } else {
            "none".into()
        }
    );
    println!(
        "torque limit   {} N·m; {} samples buffered; {}",
        c.torque_limit,
        c.sample_capacity,
        if c.simulated {
            "simulated table"
        } else {
            "real hardware"
        }
    );
    let s = board.client().status()?;
    println!(
        "state          {}",
        match s.state {
            State::Idle => "idle".to_string(),
            State::Running { run, job, tick } =>
                format!("running {job:?} (run {run}, period {tick})"),
        }
    );
    println!(
        "torque         {} N·m (the last command to the amplifier)",
        s.torque
    );
    match s.fault {
        Some(l) => println!(
            "fault          {} (latched at period {}; `board clear` re-arms)",
            l.fault, l.at
        ),
        None => println!("fault          none"),
    }
    println!("settings       {:?}", s.settings);
    let l = s.link;
    println!(
        "link           {} frames; rejected {} CRC, {} malformed, {} oversized, {} undecodable; \
         unsent {}; samples dropped {}",
        l.frames,
        l.crc_errors,
        l.malformed,
        l.oversized,
        l.undecodable,
        l.unsent,
        s.samples_dropped
    );
    Ok(())
}

/// Puts a simulated board on the table `plant` (seeded); its parameters, for comparisons.
fn select(
    board: &mut Board,
    plant: SimPlant,
    seed: u64,
) -> Result<Check, Box<dyn std::error::Error>> {
    let check = match plant {
        SimPlant::Rigid => Check::Rigid(Params::default()),
        SimPlant::Compliant => Check::Compliant(compliant::Params::DEFAULT),
    };
    board.select_table(check, seed)?;
    Ok(check)
}

fn identify_on(board: &mut Board, args: &IdentifyArgs, quiet: bool) -> super::Result {
    super::check_writable("--out", &args.out)?;
    if let Some(path) = &args.mcap {
        super::check_writable("--mcap", path)?;
    }
    let check = match args.plant {
        Some(p) => select(board, p, args.seed)?,
        None => Check::None,
    };
    // The motor encoder is read where the table has one (the simulated rigid wheel has none).
    let motor =
        !matches!(check, Check::Rigid(_)) && board.capabilities().motor_rad_per_count().is_some();
    let config = board.identify_config(motor, args.quick);
    let bar = super::progress_bar(0, "identifying: jobs", quiet);
    let started = Instant::now();
    let mut rig = Progress {
        inner: board.rig(motor),
        bar: &bar,
        jobs: 0,
    };
    let id = match &args.mcap {
        None => identify::run_on(&mut rig, &config, None)?,
        Some(path) => {
            let plant = match check {
                Check::Rigid(p) => Some(p),
                Check::Compliant(p) => Some(p.rigid),
                Check::None => None,
            };
            super::identify::log_identification(
                path,
                &config,
                plant.as_ref(),
                super::identify::OnError::Keep,
                &mut |log| identify::run_on(&mut rig, &config, Some(log)),
            )?
        }
    };
    bar.finish_and_clear();
    eprintln!(
        "identified through the board in {:.1} s ({} jobs)",
        started.elapsed().as_secs_f64(),
        rig.jobs
    );
    print_identification(&id, check);
    for why in id.model.report.iter().flat_map(|r| &r.untrusted) {
        eprintln!("warning: the fit cannot be trusted: {why}");
    }
    id.model.save(&args.out)?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

fn print_identification(id: &Identification, check: Check) {
    let truth = match check {
        Check::Rigid(p) => Some(p),
        Check::Compliant(p) => Some(p.rigid),
        Check::None => None,
    };
    match truth {
        Some(t) => print!("{}", super::identify::render_identification(id, &t)),
        None => {
            let m = &id.model;
            println!(
                "inertia J       {:.5} kg·m² ± {:.5} ({} pulse pairs)",
                m.inertia, id.inertia.std_error, id.inertia.pairs
            );
        }
    }
    if let (Some(e), Check::Compliant(p)) = (&id.drive, check) {
        print!("{}", super::identify::render_drive(e, &p));
    } else if let Some(e) = &id.drive {
        println!(
            "drive: J_r {:.4}, J_k {:.4} kg·m²; k1 {:.4e}, k2 {:.4e} N·m/rad; modes {:.0}, {:.0} rad/s",
            e.rotor_inertia,
            e.worm_inertia,
            e.shaft_stiffness,
            e.mesh_stiffness,
            e.modes.0,
            e.modes.1
        );
    }
}

/// A rig that shows its progress: jobs run, and the current one.
struct Progress<'b, R: Rig> {
    inner: R,
    bar: &'b indicatif::ProgressBar,
    jobs: usize,
}

impl<R: Rig> Rig for Progress<'_, R> {
    fn setup(&self) -> Setup {
        self.inner.setup()
    }
    fn motor_rad_per_count(&self) -> Option<f64> {
        self.inner.motor_rad_per_count()
    }
    fn run(
        &mut self,
        job: &Job,
        sample: &mut dyn FnMut(&Sample),
    ) -> Result<Outcome<f64>, RigError> {
        self.jobs += 1;
        self.bar.set_position(self.jobs as u64);
        self.bar.set_message(job.name());
        let bar = self.bar;
        let mut n = 0u64;
        self.inner.run(job, &mut |s| {
            n += 1;
            if n.is_multiple_of(250) {
                bar.tick();
            }
            sample(s);
        })
    }
    fn stop(&mut self) -> Result<(), RigError> {
        self.inner.stop()
    }
}

fn controller_kind(name: &str) -> Result<ControllerKind, Box<dyn std::error::Error>> {
    Ok(name.parse::<ControllerKind>()?)
}

fn configure(board: &mut Board, args: &ConfigureArgs) -> super::Result {
    if args.show {
        let s = board.client().settings()?;
        println!("{s:#?}");
        return Ok(());
    }
    if args.save {
        board.command(Command::SaveSettings, "saving the settings to flash")?;
        println!("saved: the settings in force are in the board's flash");
        return Ok(());
    }
    let watchdog_ms = board.client().settings()?.watchdog_ms;
    if let Some(ms) = args.watchdog_ms {
        let settings = Settings {
            watchdog_ms: ms,
            ..board.client().settings()?
        };
        settings.validate()?;
        board.command(Command::SetSettings(settings), "setting the link watchdog")?;
        println!("link watchdog: {ms} ms (was {watchdog_ms} ms); in RAM until `configure --save`");
        return Ok(());
    }
    let Some(path) = &args.model else {
        return Err("configure needs --model, --show, --save or --watchdog-ms".into());
    };
    let model = IdentifiedModel::load(path)?;
    let kind = controller_kind(&args.controller)?;
    let design = lab_board::design(
        &model,
        &Params::default(),
        &Controllers::default(),
        args.compliance_filter.choice(),
    )?;
    let settings = Settings {
        watchdog_ms,
        ..design.settings(kind, None)
    };
    settings.validate()?;
    board.command(Command::SetSettings(settings), "uploading the settings")?;
    println!("design: {}", design.reason);
    println!(
        "uploaded: {} with Kp0 = {:.0} N·m/rad, gain bound {:.1}·Kp0, the fault monitor on the \
         model's bounds{}; in RAM until `configure --save`",
        kind,
        design.designed.controllers.pd.kp0(),
        design.gain_limit,
        if settings.crosscheck.is_some() {
            " and the encoder cross-check"
        } else {
            ""
        }
    );
    Ok(())
}

fn move_on(board: &mut Board, args: &MoveArgs, watch: bool) -> super::Result {
    let setup = board.setup();
    if !(args.target_deg.is_finite() && args.window.is_finite() && args.window > 0.0) {
        return Err("--target-deg and --window must be finite, the window positive".into());
    }
    let target = (args.target_deg.to_radians() / setup.rad_per_count).round() as i64;
    let ticks = twinworm::lab::limits::WINDOW_TICKS
        .check((args.window / setup.period).round() as u64)
        .map_err(|e| e.to_string())? as u32;
    let job = Job::Move(MoveJob { target, ticks });
    let mut last = Instant::now();
    let q = setup.rad_per_count;
    let outcome = board.rig(false).run(&job, &mut |s| {
        if watch && last.elapsed() >= Duration::from_millis(100) {
            last = Instant::now();
            eprint!(
                "\r  t {:6.3} s  error {:7} counts  torque {:8.2} N·m  Kp {:9.0} N·m/rad   ",
                f64::from(s.tick) * setup.period,
                target - s.reading.counts,
                s.torque,
                s.kp
            );
        }
    })?;
    if watch {
        eprintln!();
    }
    let Some(r) = outcome.summary else {
        return Err("the board's move ended without a summary".into());
    };
    println!(
        "move to {:.4}° ({} counts): final error {} counts ({:.2}″), settled {}, overshoot {} counts, Kp {:.0} N·m/rad{}",
        args.target_deg,
        target,
        r.final_error,
        r.final_error as f64 * q.to_degrees() * 3600.0,
        r.settling_tick.map_or("never".into(), |t| format!(
            "at {:.3} s",
            f64::from(t) * setup.period
        )),
        r.overshoot,
        r.final_kp,
        match outcome.end {
            End::Completed => String::new(),
            end => format!("; ended {end:?}"),
        }
    );
    Ok(())
}

fn reproduce(board: &mut Board, args: &ReproduceArgs, quiet: bool) -> super::Result {
    if let Some(path) = &args.mcap {
        super::check_writable("--mcap", path)?;
    }
    let check = match args.plant {
        Some(p) => select(board, p, 1)?,
        None => Check::None,
    };
    let model = IdentifiedModel::load(&args.model)?;
    let filters: Vec<Option<ComplianceFilter>> = match (args.compliance_filter, model.drive) {
        (Filter::Auto, Some(_)) => vec![Some(ComplianceFilter::None), None],
        (f, _) => vec![f.choice()],
    };
    // A signal stops the run before its next move; the log is closed with the moves run.
    let interrupt = match &args.mcap {
        Some(_) => Some(Interrupt::install()?),
        None => None,
    };
    let mut sink = None;
    let mut tables = Vec::new();
    // A failure mid-run still closes the log: the moves that arrived are kept, footer
    // written, and the error is reported after (a board's moves on a real table cannot be
    // repeated for free, and the log shows where it failed).
    let ran = (|| -> Result<(), RunEnd> {
        for filter in filters {
            let design: BoardDesign =
                lab_board::design(&model, &Params::default(), &Controllers::default(), filter)?;
            eprintln!("design: {}", design.reason);
            let protocol = Protocol {
                targets_per_class: args.targets,
                repeats: args.repeats,
                seed: args.seed,
                plant: design.plant,
                ..Protocol::default()
            };
            protocol.validate()?;
            if let (None, Some(path)) = (&sink, &args.mcap) {
                let config = RunConfig::new("board-reproduce")
                    .with_seed(protocol.seed)
                    .with_design(&design.designed.params)
                    .with_controllers(&design.designed.controllers)
                    .with_protocol(&protocol);
                sink = Some(
                    McapSink::create(path, &config)
                        .map_err(|e| format!("{}: {e}", path.display()))?,
                );
            }
            let bar = super::progress_bar(0, "moves on the board", quiet);
            let started = Instant::now();
            let run = lab_board::run_table(
                board,
                &design,
                &protocol,
                check,
                sink.as_mut(),
                &mut |done, total| {
                    bar.set_length(total as u64);
                    bar.set_position(done as u64);
                },
                &|| interrupt.as_ref().is_some_and(Interrupt::requested),
            );
            bar.finish_and_clear();
            let run = match run {
                Err(TableError::Stopped { logged }) => return Err(RunEnd::Stopped(logged)),
                run => run.map_err(|e| RunEnd::Failed(e.into()))?,
            };
            if !tables.is_empty() {
                println!();
            }
            print!("{}", run.table.render_on_board());
            eprintln!(
                "{} moves on the board in {:.1} s{}",
                run.moves,
                started.elapsed().as_secs_f64(),
                match run.checked {
                    (0, _) => String::new(),
                    (n, same) =>
                        format!("; {same} of {n} bit-identical to the same moves in this process"),
                }
            );
            tables.push((design, run.table));
        }
        Ok(())
    })();
    let failed = match ran {
        Err(RunEnd::Stopped(logged)) => {
            return Err(close_interrupted(sink, args.mcap.as_deref(), logged));
        }
        Err(RunEnd::Failed(e)) => Some(e),
        Ok(()) => None,
    };
    if let (Some(sink), Some(path)) = (sink, &args.mcap) {
        sink.finish()
            .and_then(|out| out.persist().map_err(Into::into))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let note = if failed.is_some() {
            " (the moves before the error)"
        } else {
            ""
        };
        eprintln!("wrote {}{note}", path.display());
    }
    if let Some(e) = failed {
        return Err(e);
    }
    if tables.len() > 1 {
        println!();
        println!("the paper's law and the lag design, side by side:");
        print!(
            "{}",
            experiment::table::render_side_by_side(
                &tables.iter().map(|(_, t)| t).collect::<Vec<_>>()
            )
        );
    }
    Ok(())
}

/// How a board's Table 1 run ended early: a signal (with the moves logged), or an error.
enum RunEnd {
    Stopped(usize),
    Failed(Box<dyn std::error::Error>),
}

impl<E: Into<Box<dyn std::error::Error>>> From<E> for RunEnd {
    fn from(e: E) -> Self {
        Self::Failed(e.into())
    }
}
