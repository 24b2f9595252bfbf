//! `twinworm sweep`: what explains the paper's numbers — a reduced Table 1 swept over PDF's
//! pole (fixed), the mesh stiffness, the dead band and `T_d/T_s`, beside the paper's figures.

use super::progress_bar;
use std::path::PathBuf;
use twinworm::lab::sweep::{self, Axis, Config};

/// Arguments of `sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Axes to sweep (repeatable): pole-rigid, pole-compliant, mesh-stiffness, dead-band,
    /// dynamic-ratio. Default: all.
    #[arg(long = "axis", value_name = "AXIS")]
    axes: Vec<Axis>,
    /// Targets per position class of each point's reduced Table 1 (the paper: 10).
    #[arg(long, default_value_t = 4)]
    targets: usize,
    /// Moves per target (the paper: 10).
    #[arg(long, default_value_t = 4)]
    repeats: usize,
    /// Seeds per axis value.
    #[arg(long, default_value_t = 3)]
    seeds: usize,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Relative half-span of the non-pole axes about their defaults.
    #[arg(long, default_value_t = 0.3)]
    span: f64,
    /// Values per non-pole axis (the pole axes always run 20, 30, …, 120 rad/s).
    #[arg(long, default_value_t = 5)]
    steps: usize,
    /// Also write one CSV line per point (axis, value, seed) to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Also write an SVG plot (PDF's untuned-class average vs each axis) to this file.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `sweep`: every point in parallel, then the table, the CSV and the SVG.
pub fn run(args: Args) -> super::Result {
    let config = Config {
        targets_per_class: args.targets,
        repeats: args.repeats,
        first_seed: args.seed,
        seeds: args.seeds,
        span: args.span,
        steps: args.steps,
    };
    let axes = if args.axes.is_empty() {
        Axis::ALL.to_vec()
    } else {
        args.axes
    };
    let points = config.points(&axes)?;
    let bar = progress_bar(points.len() as u64, "points", args.quiet);
    let started = std::time::Instant::now();
    let outcomes = sweep::run(&points, &config, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let summaries = sweep::summarize(&outcomes);
    print!("{}", sweep::render(&summaries, &config));
    eprintln!(
        "{} points in {:.2} s",
        points.len(),
        started.elapsed().as_secs_f64()
    );
    let write = |path: &PathBuf, text: String| {
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    if let Some(path) = &args.csv {
        write(path, sweep::to_csv(&outcomes))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.svg {
        write(path, sweep::to_svg(&summaries))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
