//! The `twinworm` command line: reproduce the paper's Table 1, simulate one move, print the
//! fuzzy rule surfaces.
use clap::{Parser, Subcommand};
use std::{path::PathBuf, process::ExitCode};
use twinworm::{
    control::experiment::{
        self, ControllerKind, Controllers, FrictionModel, MoveSpec, Protocol,
        classes::PositionClass,
    },
    plant::Params,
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
            let table =
                experiment::run_table(&params, &Controllers::default(), &protocol, &|| bar.inc(1))?;
            bar.finish_and_clear();
            print!("{}", table.render());
            eprintln!(
                "{} moves in {:.2} s",
                experiment::move_count(&protocol),
                started.elapsed().as_secs_f64()
            );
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
            let mut samples = Vec::new();
            let r = experiment::run_move(
                &Params::default(),
                &controllers,
                controller,
                &protocol,
                &spec,
                &mut samples,
            )?;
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
    }
    Ok(())
}
