//! `twinworm sweep`: what explains the paper's numbers — the sensitivity of a reduced Table 1
//! to PDF's pole (fixed), the mesh stiffness, the dead band and `T_d/T_s`, beside the paper's
//! figures (`twinworm_lab::sensitivity`); or, with `--design KEY=V1,V2,...`, a design sweep:
//! Table 1 per point of the grid of named parameters, in parallel, as CSV
//! (`twinworm_lab::design_sweep`).

use super::progress_bar;
use std::path::PathBuf;
use twinworm::lab::{
    limits,
    sensitivity::{self, Config, Parameter},
};

/// Arguments of `sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Axes to sweep (repeatable): pole-rigid, pole-compliant, mesh-stiffness, dead-band,
    /// dynamic-ratio. Default: all.
    #[arg(long = "axis", value_name = "AXIS")]
    axes: Vec<Parameter>,
    /// Targets per position class of each point's reduced Table 1 (the paper: 10), 1 to
    /// 100,000.
    #[arg(long, default_value_t = 4, value_parser = super::count_in(&limits::TARGETS_PER_CLASS))]
    targets: usize,
    /// Moves per target (the paper: 10), 1 to 100,000.
    #[arg(long, default_value_t = 4, value_parser = super::count_in(&limits::REPEATS))]
    repeats: usize,
    /// Seeds per axis value, 1 to 10,000.
    #[arg(long, default_value_t = 3, value_parser = super::count_in(&limits::SENSITIVITY_SEEDS))]
    seeds: usize,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Relative half-span of the non-pole axes about their defaults.
    #[arg(long, default_value_t = 0.3)]
    span: f64,
    /// Values per non-pole axis, 1 to 41 (the pole axes always run 20, 30, …, 120 rad/s).
    #[arg(long, default_value_t = 5, value_parser = super::count_in(&limits::SENSITIVITY_STEPS))]
    steps: usize,
    /// Also write one CSV line per point (axis, value, seed) to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// A design axis (repeatable, each key once): `controller.parameter=V1,V2,...` (pd,
    /// fuzzy1, fuzzy2, pdf) or `plant.parameter=...`, e.g. `fuzzy2.gain_step=0.02,0.05`,
    /// `pdf.pole=40,60`. At most 10,000 designs (the product of the value counts).
    /// Runs Table 1 (K = `--targets`, M = `--repeats`, seed `--seed`, designed as
    /// `reproduce` designs) once per point of the grid and prints one CSV line per point,
    /// class and controller.
    #[arg(long = "design", value_name = "KEY=VALUES", value_parser = parse_axis,
          conflicts_with_all = ["axes", "seeds", "span", "steps"])]
    designs: Vec<(String, Vec<f64>)>,
    /// With `--design`: run on the compliant drive instead of the rigid wheel.
    #[arg(long, requires = "designs")]
    compliant: bool,
    /// With `--design`: design from the simulator's true parameters instead of a model
    /// identified first.
    #[arg(long, requires = "designs")]
    true_model: bool,
}

/// `KEY=V1,V2,...` as the key and its values.
fn parse_axis(text: &str) -> Result<(String, Vec<f64>), String> {
    let (key, values) = text
        .split_once('=')
        .ok_or_else(|| format!("expected KEY=V1,V2,..., got {text:?}"))?;
    let values = values
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{key}: {v:?} is not a finite number"))
        })
        .collect::<Result<Vec<f64>, String>>()?;
    Ok((key.trim().to_string(), values))
}

/// Runs a design sweep: every point of the grid in parallel, then the CSV.
fn run_designs(args: &Args) -> super::Result {
    use twinworm::lab::{
        defaults::{DesignSource, Setup},
        design_sweep,
        experiment::{PlantModel, Protocol},
    };
    let base = Setup {
        protocol: Protocol {
            targets_per_class: args.targets,
            repeats: args.repeats,
            seed: args.seed,
            plant: if args.compliant {
                PlantModel::COMPLIANT
            } else {
                PlantModel::Rigid
            },
            ..Protocol::default()
        },
        design: if args.true_model {
            DesignSource::TrueModel
        } else {
            DesignSource::Identified
        },
        ..Setup::default()
    };
    base.protocol.validate()?;
    if let Some(path) = &args.csv {
        super::check_writable("--csv", path)?;
    }
    // The grid's rule (each key once, at most `limits::DESIGNS` designs) is checked before
    // a design is built.
    let designs = design_sweep::grid(&args.designs).map_err(|e| format!("--design: {e}"))?;
    let moves = design_sweep::move_count(&base, designs.len());
    eprintln!(
        "{} designs x {} moves (each: {}, then Table 1 with {} targets x {} moves per class)",
        designs.len(),
        moves / designs.len().max(1) as u64,
        if args.true_model {
            "designed from the true model"
        } else {
            "its design model identified first"
        },
        args.targets,
        args.repeats
    );
    let bar = progress_bar(moves, "moves", args.quiet);
    // The bar moves per move and its clock ticks on its own, through each design's
    // identification too.
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    let started = std::time::Instant::now();
    let tables = design_sweep::run(&base, &designs, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "{} designs in {:.2} s",
        designs.len(),
        started.elapsed().as_secs_f64()
    );
    let csv = design_sweep::to_csv(&designs, &tables);
    match &args.csv {
        Some(path) => {
            super::write_output("--csv", path, csv)?;
            eprintln!("wrote {}", path.display());
        }
        None => print!("{csv}"),
    }
    Ok(())
}

/// Runs `sweep`: every point in parallel, then the table and the CSV (with `--design`, the
/// design sweep instead). The figure is Python's (`pytwinworm.plot.sweep_figure`).
pub fn run(args: Args) -> super::Result {
    if !args.designs.is_empty() {
        return run_designs(&args);
    }
    let config = Config {
        targets_per_class: args.targets,
        repeats: args.repeats,
        first_seed: args.seed,
        seeds: args.seeds,
        span: args.span,
        steps: args.steps,
    };
    let axes = if args.axes.is_empty() {
        Parameter::ALL.to_vec()
    } else {
        args.axes
    };
    limits::MOVES_PER_CLASS
        .check_usize(config.targets_per_class.saturating_mul(config.repeats))
        .map_err(|e| format!("--targets x --repeats: {e}"))?;
    let points = config.points(&axes)?;
    // The output is checked before the sweep runs.
    if let Some(path) = &args.csv {
        super::check_writable("--csv", path)?;
    }
    let bar = progress_bar(points.len() as u64, "points", args.quiet);
    let started = std::time::Instant::now();
    let outcomes = sensitivity::run(&points, &config, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let summaries = sensitivity::summarize(&outcomes);
    print!("{}", sensitivity::render(&summaries, &config));
    eprintln!(
        "{} points in {:.2} s",
        points.len(),
        started.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.csv {
        super::write_output("--csv", path, sensitivity::to_csv(&outcomes))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
