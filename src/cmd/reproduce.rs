//! `twinworm reproduce`: the paper's Table 1 on the simulator, beside the paper's figures.

use super::{
    check_writable, count_in,
    interrupt::{Interrupt, close_interrupted},
    progress_bar, write_output,
};
use std::path::PathBuf;
use twinworm::{
    lab::{
        defaults::{self, DesignNote, DesignSource, Designed, Setup},
        experiment::{self, ComplianceFilter, Controllers, FrictionModel, PlantModel, Protocol},
        limits,
        log::{RunConfig, log_table_until},
        model::IdentifiedModel,
        stability,
    },
    mcap::McapSink,
    plant::Params,
};

/// Which simulated table(s) `reproduce` runs.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plants {
    /// The rigid wheel.
    Rigid,
    /// The three-body compliant drive.
    Compliant,
    /// Both, printed side by side with the paper's figures.
    Both,
}

/// The `--compliance-filter` choices (see `Controllers::with_compliance_filter`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The paper's law, no filter.
    None,
    /// A notch at the compliant chain's first mode.
    Notch,
    /// A lag below the compliant chain's first mode.
    Lag,
}

/// Arguments of `reproduce`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Seed of target selection and per-move friction variation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Moves per target (M), 1 to 100,000.
    #[arg(long, default_value_t = 10, value_parser = count_in(&limits::REPEATS))]
    repeats: usize,
    /// Targets per position class (K), 1 to 100,000 (K·M at most 1,000,000).
    #[arg(long, default_value_t = 10, value_parser = count_in(&limits::TARGETS_PER_CLASS))]
    targets: usize,
    /// Simulated table: the rigid wheel, the compliant drive, or both side by side.
    #[arg(long, value_enum, default_value = "both")]
    plant: Plants,
    /// Friction model of the rigid plant: karnopp (the paper's), stribeck or lugre (the
    /// compliant drive has Karnopp contacts only).
    #[arg(long, default_value = "karnopp")]
    friction: FrictionModel,
    /// Also write the table as JSON to this file (with both plants: `{"rigid": …,
    /// "compliant": …}`).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Also write every move (samples, summaries, configuration) to this MCAP log. SIGINT or
    /// SIGTERM then stops the run after the moves in progress and closes the log properly.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Encoding of the MCAP log's samples: protobuf, or JSON as logs were written before.
    #[arg(long, value_enum, default_value = "protobuf", requires = "mcap")]
    mcap_encoding: super::McapEncoding,
    /// Design the controllers and pick the positions from this model file (written by
    /// `identify`) instead of identifying the simulated table first.
    #[arg(long, value_name = "FILE", conflicts_with = "true_model")]
    model: Option<PathBuf>,
    /// Design from the simulator's true parameters instead of an identified model.
    #[arg(long)]
    true_model: bool,
    /// Filter on the torque command of the PD family against the drive's compliance,
    /// designed from the first mode of the compliant chain, with the fuzzy gain bound
    /// re-derived with the filter in the loop (the rigid table is unchanged).
    #[arg(long, value_enum, default_value = "none")]
    compliance_filter: Filter,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `reproduce`: for each plant, designs the controllers by the lab's one default setup
/// ([`Setup`]: from a model identified on that plant by default), runs every move once,
/// prints the table; then the tables side by
/// side; writes the JSON and the MCAP log if asked.
pub fn run(args: Args) -> super::Result {
    let models: &[PlantModel] = match args.plant {
        Plants::Rigid => &[PlantModel::Rigid],
        Plants::Compliant => &[PlantModel::COMPLIANT],
        Plants::Both => &defaults::DEFAULT_PLANTS,
    };
    let params = Params::default();
    let protocol_for = |plant: PlantModel| Protocol {
        seed: args.seed,
        repeats: args.repeats,
        targets_per_class: args.targets,
        friction: args.friction,
        plant,
        ..Protocol::default()
    };
    // Every protocol and every output is checked before anything is computed.
    for model in models {
        protocol_for(*model).validate()?;
    }
    if let Some(path) = &args.json {
        check_writable("--json", path)?;
    }
    if let Some(path) = &args.mcap {
        check_writable("--mcap", path)?;
    }
    let interrupt = match &args.mcap {
        Some(_) => Some(Interrupt::install()?),
        None => None,
    };
    let stop = || interrupt.as_ref().is_some_and(Interrupt::requested);
    let source = match (&args.model, args.true_model) {
        (_, true) => DesignSource::TrueModel,
        (Some(path), false) => {
            eprintln!("design: model file {}", path.display());
            let model = IdentifiedModel::load(path)?;
            for why in model.report.iter().flat_map(|r| &r.untrusted) {
                eprintln!("warning: {}: report.untrusted: {why}", path.display());
            }
            // A `[drive]` section (identified with a motor encoder) designs the compliant
            // drive's chain; the drive's other fields are the simulated drive's defaults (as
            // the model file reads them).
            DesignSource::Given(Box::new(model.to_params(&params)?), model.drive)
        }
        (None, false) => DesignSource::Identified,
    };
    let mut sink = None;
    let mut tables = Vec::new();
    let mut logged_moves = 0;
    for (i, model) in models.iter().enumerate() {
        let setup = Setup {
            plant: params,
            protocol: protocol_for(*model),
            design: source.clone(),
            compliance_filter: match args.compliance_filter {
                Filter::None => ComplianceFilter::None,
                Filter::Notch => ComplianceFilter::Notch,
                Filter::Lag => ComplianceFilter::Lag,
            },
            controllers: Controllers::default(),
            pdf_pole: None,
        };
        let protocol = setup.protocol;
        let started = std::time::Instant::now();
        let designed = setup.design()?;
        report_design(&designed, model, &params, started.elapsed().as_secs_f64());
        let (design, controllers) = (designed.params, designed.controllers);
        eprintln!(
            "design: Kp_max = {:.2}·Kp0 on the {} plant (sampled-loop limit {:.2}·Kp0, margin {})",
            controllers.fuzzy2.kp_max_ratio,
            model.name(),
            stability::critical_kp_ratio(&designed.chain, &controllers.fuzzy2.pd)
                .unwrap_or(f64::NAN),
            stability::GAIN_MARGIN
        );
        let plan = setup.plan(&designed)?;
        if let (None, Some(path)) = (&sink, &args.mcap) {
            // The log's configuration is the first run's; the moves of every plant follow,
            // those of the compliant drive labelled `plant: compliant`.
            let mut config = RunConfig::new("reproduce")
                .with_seed(protocol.seed)
                .with_plant(&params)
                .with_design(&design)
                .with_controllers(&plan.controllers)
                .with_protocol(&protocol);
            config.extra = Some(serde_json::json!({ "plants": models }));
            sink = Some(
                McapSink::create_with_options(path, &config, &args.mcap_encoding.options())
                    .map_err(|e| format!("{}: {e}", path.display()))?,
            );
        }
        let bar = progress_bar(experiment::move_count(&protocol), "moves", args.quiet);
        let started = std::time::Instant::now();
        let table = match (&mut sink, &args.mcap) {
            (Some(sink), Some(path)) => {
                let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
                let results =
                    log_table_until(sink, &params, &plan, &protocol, &|| bar.inc(1), &stop)
                        .map_err(|e| at(&e))?;
                logged_moves += results.len();
                (results.len() == plan.jobs.len())
                    .then(|| plan.table(&results, &protocol, params.period))
            }
            _ => Some(experiment::run_plan(&params, &plan, &protocol, &|| {
                bar.inc(1)
            })?),
        };
        bar.finish_and_clear();
        let Some(table) = table else {
            // A signal: close the log with what was run, write nothing else (an existing
            // `--json` file stays as it was).
            return Err(close_interrupted(sink, args.mcap.as_deref(), logged_moves));
        };
        if i > 0 {
            println!();
        }
        print!("{}", table.render());
        eprintln!(
            "{} moves on the {} plant in {:.2} s",
            experiment::move_count(&protocol),
            model.name(),
            started.elapsed().as_secs_f64()
        );
        tables.push(table);
    }
    if tables.len() > 1 {
        println!();
        print!(
            "{}",
            experiment::table::render_side_by_side(&tables.iter().collect::<Vec<_>>())
        );
    }
    if let (Some(sink), Some(path)) = (sink, &args.mcap) {
        sink.finish()
            .and_then(|out| out.persist().map_err(Into::into))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.json {
        let text = match tables.as_slice() {
            [one] => serde_json::to_string_pretty(one)?,
            _ => serde_json::to_string_pretty(&serde_json::json!({
                "rigid": tables[0],
                "compliant": tables[1],
            }))?,
        };
        write_output("--json", path, text)?;
    }
    Ok(())
}

/// Prints how the design model of `reproduce` was obtained (`seconds`: the design's time).
fn report_design(designed: &Designed, on: &PlantModel, plant: &Params, seconds: f64) {
    match &designed.note {
        DesignNote::TrueModel => eprintln!("design: the simulator's true parameters"),
        DesignNote::Given | DesignNote::AsGiven => {}
        DesignNote::Identified { inertia, modes } => {
            eprintln!(
                "design: identified on the {} simulator in {seconds:.2} s: J = {inertia:.4} kg·m² ({:+.2} % off the truth)",
                on.name(),
                100.0 * (inertia / plant.inertia - 1.0)
            );
            if let Some(((w1, w2), truth)) = modes {
                eprintln!(
                    "design: drive modes identified at {w1:.0} and {w2:.0} rad/s (the truth: {truth:.0?} rad/s)"
                );
            }
        }
    }
}
