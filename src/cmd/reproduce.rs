//! `twinworm reproduce`: the paper's Table 1 on the simulator, beside the paper's figures.

use super::progress_bar;
use std::path::{Path, PathBuf};
use twinworm::{
    lab::{
        experiment::{self, Controllers, FrictionModel, Protocol, TablePlan},
        log::{RunConfig, log_table},
        model::Model,
    },
    mcap::McapSink,
    plant::Params,
};

/// Arguments of `reproduce`.
#[derive(clap::Args, Debug)]
pub struct Args {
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
}

/// Runs `reproduce`: designs the controllers (from an identified model by default), runs
/// every move once, prints the table, and writes the JSON and the MCAP log if asked.
pub fn run(args: Args) -> super::Result {
    let protocol = Protocol {
        seed: args.seed,
        repeats: args.repeats,
        targets_per_class: args.targets,
        friction: args.friction,
        ..Protocol::default()
    };
    protocol.validate()?;
    let params = Params::default();
    let design = design_params(&params, args.model.as_deref(), args.true_model, args.seed)?;
    let controllers = Controllers::default().designed_for(&design);
    let plan = TablePlan::new(&params, &design, &controllers, &protocol)?;
    let bar = progress_bar(experiment::move_count(&protocol), "moves", args.quiet);
    let started = std::time::Instant::now();
    let table = match &args.mcap {
        None => experiment::run_plan(&params, &plan, &protocol, &|| bar.inc(1))?,
        Some(path) => {
            let config = RunConfig::new("reproduce")
                .with_seed(protocol.seed)
                .with_plant(&params)
                .with_design(&design)
                .with_controllers(&plan.controllers)
                .with_protocol(&protocol);
            let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
            let mut sink = McapSink::create(path, &config).map_err(|e| at(&e))?;
            let results = log_table(&mut sink, &params, &plan, &protocol, &|| bar.inc(1))
                .map_err(|e| at(&e))?;
            sink.finish().map_err(|e| at(&e))?;
            plan.table(&results, &protocol, params.period)
        }
    };
    bar.finish_and_clear();
    print!("{}", table.render());
    eprintln!(
        "{} moves in {:.2} s",
        experiment::move_count(&protocol),
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.mcap {
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = args.json {
        std::fs::write(&path, serde_json::to_string_pretty(&table)?)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// The design parameters of `reproduce`: a model file, the true plant, or (the default, as
/// the paper) a model identified on the simulator first.
pub fn design_params(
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
            let id = super::identify::identify_sim(plant, seed, None)?;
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
