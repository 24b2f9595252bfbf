//! `twinworm sweep`: what explains the paper's numbers — a reduced Table 1 swept over PDF's
//! pole (fixed), the mesh stiffness, the dead band and `T_d/T_s`, beside the paper's figures.

use super::progress_bar;
use std::path::PathBuf;
use twinworm::lab::{
    limits,
    sweep::{self, Axis, Config},
};

/// Arguments of `sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Axes to sweep (repeatable): pole-rigid, pole-compliant, mesh-stiffness, dead-band,
    /// dynamic-ratio. Default: all.
    #[arg(long = "axis", value_name = "AXIS")]
    axes: Vec<Axis>,
    /// Targets per position class of each point's reduced Table 1 (the paper: 10), 1 to
    /// 100,000.
    #[arg(long, default_value_t = 4, value_parser = super::count_in(&limits::TARGETS_PER_CLASS))]
    targets: usize,
    /// Moves per target (the paper: 10), 1 to 100,000.
    #[arg(long, default_value_t = 4, value_parser = super::count_in(&limits::REPEATS))]
    repeats: usize,
    /// Seeds per axis value, 1 to 10,000.
    #[arg(long, default_value_t = 3, value_parser = super::count_in(&limits::SWEEP_SEEDS))]
    seeds: usize,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Relative half-span of the non-pole axes about their defaults.
    #[arg(long, default_value_t = 0.3)]
    span: f64,
    /// Values per non-pole axis, 1 to 41 (the pole axes always run 20, 30, …, 120 rad/s).
    #[arg(long, default_value_t = 5, value_parser = super::count_in(&limits::SWEEP_STEPS))]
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
    limits::MOVES_PER_CLASS
        .check_usize(config.targets_per_class.saturating_mul(config.repeats))
        .map_err(|e| format!("--targets x --repeats: {e}"))?;
    let points = config.points(&axes)?;
    // The outputs are opened before the sweep runs.
    let csv = args
        .csv
        .as_deref()
        .map(|p| super::create_output("--csv", p))
        .transpose()?;
    let svg = args
        .svg
        .as_deref()
        .map(|p| super::create_output("--svg", p))
        .transpose()?;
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
    let write = |path: &PathBuf, mut file: std::fs::File, text: String| {
        std::io::Write::write_all(&mut file, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    if let (Some(path), Some(file)) = (&args.csv, csv) {
        write(path, file, sweep::to_csv(&outcomes))?;
        eprintln!("wrote {}", path.display());
    }
    if let (Some(path), Some(file)) = (&args.svg, svg) {
        write(path, file, sweep::to_svg(&summaries))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
