//! The `twinworm` command line: reproduce the paper's Table 1, simulate one move, print the
//! fuzzy rule surfaces, identify the simulated table, and write and inspect MCAP logs.
use clap::{Parser, Subcommand};
use std::{
    path::{Path, PathBuf},
    process::ExitCode,
};
use twinworm::{
    control::{
        experiment::{
            self, ControllerKind, Controllers, FrictionModel, MoveSpec, Protocol,
            classes::PositionClass,
        },
        identify::{self, Identification},
        model::Model,
        telemetry::mcap::{self, McapSink, MoveLabel, RunConfig},
    },
    plant::{Params, Worm},
};

/// Fuzzy adjustable control of an antibacklash twin-worm index table.
#[derive(Parser, Debug)]
#[command(version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the paper's Table 1 protocol on the simulator and print it beside the paper's.
    Reproduce {
        /// Seed of target selection and per-move friction variation.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Moves per target (M).
        #[arg(long, default_value_t = 10)]
        repeats: usize,
        /// Targets per position class (K).
        #[arg(long, default_value_t = 10)]
        targets: usize,
        /// Friction model of the simulated plant: karnopp (the paper's), stribeck or lugre.
        #[arg(long, default_value = "karnopp")]
        friction: FrictionModel,
        /// Also write the table as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Also write every move (samples, summaries, configuration) to this MCAP log.
        #[arg(long, value_name = "FILE")]
        mcap: Option<PathBuf>,
        /// Design the controllers and pick the positions from this model file (written by
        /// `identify`) instead of identifying the simulated table first.
        #[arg(long, value_name = "FILE", conflicts_with = "true_model")]
        model: Option<PathBuf>,
        /// Design from the simulator's true parameters instead of an identified model.
        #[arg(long)]
        true_model: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Simulate one move and print its summary.
    Simulate {
        /// Controller: pd, fuzzy1, fuzzy2 or pdf.
        #[arg(long, default_value = "fuzzy2")]
        controller: ControllerKind,
        /// Target angle, degrees.
        #[arg(long, default_value_t = 90.0)]
        target_deg: f64,
        /// Index step before the target, degrees.
        #[arg(long, default_value_t = 1.0)]
        step_deg: f64,
        /// Move window, s.
        #[arg(long, default_value_t = 1.5)]
        window: f64,
        /// Seed of the per-move friction variation.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Friction model of the simulated plant: karnopp, stribeck or lugre.
        #[arg(long, default_value = "karnopp")]
        friction: FrictionModel,
        /// PDF pole, rad/s (PDF only).
        #[arg(long, default_value_t = 60.0)]
        pdf_pole: f64,
        /// Also write the move (every tick, its summary, the configuration) to this MCAP log.
        #[arg(long, value_name = "FILE")]
        mcap: Option<PathBuf>,
    },
    /// Summarise an MCAP log: channels, message counts, time span, per-move results.
    Inspect {
        /// The log.
        file: PathBuf,
        /// List the moves one by one when there are at most this many.
        #[arg(long, default_value_t = 40)]
        moves: usize,
    },
    /// Identify the simulated table (inertia, friction profiles of both worms) through the
    /// hardware interface, or from a logged identification run, and write the model file.
    Identify {
        /// The model file to write (TOML).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Also log the identification run to this MCAP file.
        #[arg(long, value_name = "FILE")]
        mcap: Option<PathBuf>,
        /// Do not run the experiments: analyse the run logged in this MCAP file.
        #[arg(long, value_name = "FILE", conflicts_with = "mcap")]
        from_mcap: Option<PathBuf>,
        /// Seed of the simulated plant (encoder noise).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Encoder read noise of the simulated plant, counts (1σ).
        #[arg(long, default_value_t = 0.0)]
        noise: f64,
    },
    /// Print the paper's fuzzy rule surfaces (one and two inputs) as tables.
    Surface,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Reproduce {
            seed,
            repeats,
            targets,
            friction,
            json,
            mcap,
            model,
            true_model,
            quiet,
        } => {
            let protocol = Protocol {
                seed,
                repeats,
                targets_per_class: targets,
                friction,
                ..Protocol::default()
            };
            protocol.validate()?;
            let params = Params::default();
            let design = design_params(&params, model.as_deref(), true_model, seed)?;
            let bar = if quiet {
                indicatif::ProgressBar::hidden()
            } else {
                indicatif::ProgressBar::new(experiment::move_count(&protocol))
            };
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} moves {pos}/{len} [{bar:40}] {elapsed_precise}",
                )?
                .progress_chars("=> "),
            );
            let started = std::time::Instant::now();
            let table = experiment::run_table_with_design(
                &params,
                &design,
                &Controllers::default(),
                &protocol,
                &|| bar.inc(1),
            )?;
            bar.finish_and_clear();
            print!("{}", table.render());
            eprintln!(
                "{} moves in {:.2} s",
                experiment::move_count(&protocol),
                started.elapsed().as_secs_f64()
            );
            if let Some(path) = mcap {
                log_table(&path, &params, &design, &protocol, table.pdf_pole, quiet)?;
            }
            if let Some(path) = json {
                std::fs::write(&path, serde_json::to_string_pretty(&table)?)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
        }
        Command::Simulate {
            controller,
            target_deg,
            step_deg,
            window,
            seed,
            friction,
            pdf_pole,
            mcap,
        } => {
            let protocol = Protocol {
                step: step_deg.to_radians(),
                window,
                seed,
                friction,
                ..Protocol::default()
            };
            protocol.validate()?;
            if !target_deg.is_finite() {
                return Err("--target-deg must be finite".into());
            }
            let mut controllers = Controllers::default();
            controllers.pdf.pole = pdf_pole;
            let spec = MoveSpec {
                class: PositionClass::Random,
                target_index: 0,
                repeat: 0,
                target: target_deg.to_radians(),
                seed,
            };
            let params = Params::default();
            let r = match &mcap {
                None => experiment::run_move(
                    &params,
                    &controllers,
                    controller,
                    &protocol,
                    &spec,
                    &mut twinworm::control::telemetry::Discard,
                )?,
                Some(path) => {
                    let config = RunConfig::new("simulate")
                        .with_seed(seed)
                        .with_plant(&params)
                        .with_controllers(&controllers)
                        .with_protocol(&protocol);
                    let mut sink = McapSink::create(path, &config)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    sink.begin_move(&MoveLabel {
                        seed: Some(seed),
                        ..MoveLabel::new(controller.name())
                    });
                    let r = experiment::run_move(
                        &params,
                        &controllers,
                        controller,
                        &protocol,
                        &spec,
                        &mut sink,
                    )?;
                    sink.end_move(&r)
                        .and_then(|()| sink.finish().map(drop))
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    eprintln!("wrote {} ({} ticks)", path.display(), r.ticks);
                    r
                }
            };
            println!("controller      {controller}");
            println!(
                "target          {:.4} deg = {} counts",
                target_deg, r.target
            );
            println!("final error     {} counts", r.final_error);
            match r.settling_tick {
                Some(t) => println!("settled (±1)    {:.3} s", f64::from(t) * 1e-3),
                None => println!("settled (±1)    no"),
            }
            println!("overshoot       {} counts", r.overshoot);
            println!(
                "limit cycle     {}",
                if r.limit_cycle { "yes" } else { "no" }
            );
            println!(
                "final Kp        {:.1} N·m/rad ({:.2} × Kp0)",
                r.final_kp,
                r.final_kp / controllers.pd.kp0()
            );
            match r.fault {
                Some((tick, cause)) => println!("fault           {cause} at tick {tick}"),
                None => println!("fault           none"),
            }
        }
        Command::Surface => print!("{}", twinworm::surface::render_paper_surfaces()),
        Command::Inspect { file, moves } => {
            let log = mcap::read::Recording::open_summary(&file)
                .map_err(|e| format!("{}: {e}", file.display()))?;
            println!("{}", file.display());
            print!("{}", log.render(moves));
        }
        Command::Identify {
            out,
            mcap,
            from_mcap,
            seed,
            noise,
        } => {
            let truth = Params::default();
            let id = match from_mcap {
                Some(path) => {
                    let bytes =
                        std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                    let (config, trace) = identify::log::read_trace(&bytes)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    eprintln!(
                        "analysing {} periods ({} segments) from {}",
                        trace.counts.len(),
                        trace.segments.len(),
                        path.display()
                    );
                    identify::analyze(&trace, &config)?
                }
                None => {
                    let mut plant = truth;
                    plant.encoder.noise = noise;
                    identify_sim(&plant, seed, mcap.as_deref())?
                }
            };
            print!("{}", render_identification(&id, &truth));
            id.model.save(&out)?;
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

/// The design parameters of `reproduce`: a model file, the true plant, or (the default, as
/// the paper) a model identified on the simulator first.
fn design_params(
    plant: &Params,
    model: Option<&Path>,
    true_model: bool,
    seed: u64,
) -> Result<Params, Box<dyn std::error::Error>> {
    if true_model {
        eprintln!("design: the simulator's true parameters");
        return Ok(*plant);
    }
    let model = match model {
        Some(path) => {
            eprintln!("design: model file {}", path.display());
            Model::load(path)?
        }
        None => {
            let started = std::time::Instant::now();
            let id = identify_sim(plant, seed, None)?;
            eprintln!(
                "design: identified on the simulator in {:.2} s: J = {:.4} kg·m² ({:+.2} % off the truth)",
                started.elapsed().as_secs_f64(),
                id.model.inertia,
                100.0 * (id.model.inertia / plant.inertia - 1.0)
            );
            id.model
        }
    };
    Ok(model.to_params(plant)?)
}

/// Runs the identification on the simulated `plant`, logging it to `mcap` if given.
fn identify_sim(
    plant: &Params,
    seed: u64,
    mcap: Option<&Path>,
) -> Result<Identification, Box<dyn std::error::Error>> {
    let config = identify::Config::for_plant(plant);
    let Some(path) = mcap else {
        return Ok(identify::run_on_sim(plant, seed, &config, None)?);
    };
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let log = mcap::Log::create(path, &mcap::Options::default()).map_err(|e| at(&e))?;
    let mut trace_log =
        identify::log::McapTraceLog::new(log, &config, Some(plant)).map_err(|e| at(&e))?;
    let id = identify::run_on_sim(plant, seed, &config, Some(&mut trace_log))?;
    trace_log.write_model(0, &id.model).map_err(|e| at(&e))?;
    trace_log.finish().map_err(|e| at(&e))?;
    eprintln!("wrote {}", path.display());
    Ok(id)
}

/// The identified values, their goodness of fit, and their errors against the simulator's
/// true parameters `truth`.
fn render_identification(id: &Identification, truth: &Params) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let m = &id.model;
    let _ = writeln!(
        out,
        "inertia J       {:.5} kg·m² ± {:.5} ({} pulse pairs); true {:.5}: {:+.3} %",
        m.inertia,
        id.inertia.std_error,
        id.inertia.pairs,
        truth.inertia,
        100.0 * (m.inertia / truth.inertia - 1.0)
    );
    let ts0 = truth.friction.worm_a.static_friction.mean();
    let _ = writeln!(
        out,
        "{:<18} {:>8} {:<16} {:>8} {:>10} {:>8} | {:>14}",
        "profile", "mean", "orders", "R²", "rms N·m", "samples", "rms err % Ts0"
    );
    let f = &truth.friction;
    let report = m.report.as_ref();
    let rows = [
        (
            "worm A static",
            &m.worm_a.static_friction,
            report.map(|r| &r.worm_a_static),
            Worm::A,
            true,
        ),
        (
            "worm A dynamic",
            &m.worm_a.dynamic_friction,
            report.map(|r| &r.worm_a_dynamic),
            Worm::A,
            false,
        ),
        (
            "worm B static",
            &m.worm_b.static_friction,
            report.map(|r| &r.worm_b_static),
            Worm::B,
            true,
        ),
        (
            "worm B dynamic",
            &m.worm_b.dynamic_friction,
            report.map(|r| &r.worm_b_dynamic),
            Worm::B,
            false,
        ),
    ];
    for (name, profile, fit, worm, is_static) in rows {
        let n = 20_000;
        let sq: f64 = (0..n)
            .map(|i| {
                let th = std::f64::consts::TAU * f64::from(i) / f64::from(n);
                let t = if is_static {
                    f.static_friction(worm, th)
                } else {
                    f.dynamic_friction(worm, th)
                };
                (profile.value(th) - t).powi(2)
            })
            .sum();
        let err = 100.0 * (sq / f64::from(n)).sqrt() / ts0;
        let orders = profile
            .harmonics
            .iter()
            .map(|h| h.order.to_string())
            .collect::<Vec<_>>()
            .join(",");
        let (r2, rms, samples) = fit.map_or(("-".into(), "-".into(), "-".into()), |r| {
            (
                format!("{:.4}", r.r_squared),
                format!("{:.4}", r.rms_residual),
                r.samples.to_string(),
            )
        });
        let _ = writeln!(
            out,
            "{name:<18} {:>8.4} {orders:<16} {r2:>8} {rms:>10} {samples:>8} | {err:>14.3}",
            profile.mean
        );
    }
    out
}

/// Runs the moves of the table again and writes them to the MCAP log at `path`.
fn log_table(
    path: &Path,
    plant: &Params,
    design: &Params,
    protocol: &Protocol,
    pdf_pole: f64,
    quiet: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut controllers = Controllers::default().designed_for(design);
    controllers.pdf.pole = pdf_pole;
    let config = RunConfig::new("reproduce")
        .with_seed(protocol.seed)
        .with_plant(plant)
        .with_design(design)
        .with_controllers(&controllers)
        .with_protocol(protocol);
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let mut sink = McapSink::create(path, &config).map_err(|e| at(&e))?;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(experiment::move_count(protocol))
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} logging moves {pos}/{len} [{bar:40}] {elapsed_precise}",
        )?
        .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let results = mcap::log_table(&mut sink, plant, design, &controllers, protocol, &|| {
        bar.inc(1)
    })
    .map_err(|e| at(&e))?;
    sink.finish().map_err(|e| at(&e))?;
    bar.finish_and_clear();
    eprintln!(
        "wrote {} ({} moves in {:.2} s)",
        path.display(),
        results.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
