//! `twinworm identify`: identification of the simulated table, or of a logged run, through
//! the hardware interface; writes the model file.

use super::interrupt::{Interrupt, Interrupted, StopOnSignal};
use std::path::{Path, PathBuf};
use twinworm::{
    lab::{
        identify::{self, Identification, IdentifyError, TraceLog, compliance},
        limits,
    },
    mcap,
    plant::{Params, Worm, compliant},
};

/// Arguments of `identify`.
#[derive(clap::Args, Debug)]
pub struct Args {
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
    /// Encoder read noise of the simulated plant, counts (1σ), 0 to 200,000.
    #[arg(long, default_value_t = 0.0, value_parser = super::value_in(&limits::ENCODER_NOISE))]
    noise: f64,
    /// The simulated plant: the rigid wheel, or the compliant drive (whose motor encoder
    /// lets the identification fit the drive too: the model file gets a `[drive]` section).
    #[arg(long, value_enum, default_value = "rigid")]
    plant: super::PlantKind,
}

/// Runs `identify`.
pub fn run(args: Args) -> super::Result {
    // The outputs must be writable before the identification runs.
    super::check_writable("--out", &args.out)?;
    if let Some(path) = &args.mcap {
        super::check_writable("--mcap", path)?;
    }
    let truth = Params::default();
    let id = match args.from_mcap {
        Some(path) => {
            let bytes = twinworm::mcap::read::read_log_file(&path)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            let logged =
                identify::log::read_run(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            if let Some(why) = &logged.truncated {
                eprintln!(
                    "warning: {}: the log is incomplete ({why}); identifying from the periods \
                     before it",
                    path.display()
                );
            }
            eprintln!(
                "analysing {} periods ({} segments) from {}",
                logged.trace.counts.len(),
                logged.trace.segments.len(),
                path.display()
            );
            if let Some(drive) = &logged.drive {
                eprintln!(
                    "and the drive identification's {} periods with the motor encoder",
                    drive.counts.len()
                );
            }
            identify::analyze_run(&logged)?
        }
        None => {
            let mut plant = truth;
            plant.encoder.noise = args.noise;
            let drive = (args.plant == super::PlantKind::Compliant).then_some(compliant::Params {
                rigid: plant,
                ..compliant::Params::DEFAULT
            });
            identify_sim(&plant, drive.as_ref(), args.seed, args.mcap.as_deref())?
        }
    };
    print!("{}", render_identification(&id, &truth));
    if let Some(e) = &id.drive {
        print!("{}", render_drive(e, &compliant::Params::DEFAULT));
    }
    let untrusted = id
        .model
        .report
        .as_ref()
        .map_or(&[][..], |r| &r.untrusted[..]);
    if !untrusted.is_empty() {
        // The fit's own residuals say it cannot be trusted (`lab::identify::trust`): said
        // here and in the model file's `report.untrusted`, which `reproduce --model` repeats.
        eprintln!(
            "warning: the identification cannot be trusted (the model file's report.untrusted \
             says so):"
        );
        for why in untrusted {
            eprintln!("  {why}");
        }
    }
    id.model.save(&args.out)?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

/// Runs the identification on the simulated `plant` (the compliant drive `drive` when given:
/// then also the drive's, with its motor encoder), logging it to `mcap` if given.
pub fn identify_sim(
    plant: &Params,
    drive: Option<&compliant::Params>,
    seed: u64,
    mcap: Option<&Path>,
) -> Result<Identification, Box<dyn std::error::Error>> {
    let config = drive.map_or_else(
        || identify::Config::for_plant(plant),
        identify::Config::for_compliant,
    );
    let run = |log: Option<&mut dyn identify::TraceLog>| match drive {
        None => identify::run_on_sim(plant, seed, &config, log),
        Some(d) => identify::run_on_compliant_sim(d, seed, &config, log),
    };
    let Some(path) = mcap else {
        return Ok(run(None)?);
    };
    log_identification(path, &config, Some(plant), OnError::Discard, &mut |log| {
        run(Some(log))
    })
}

/// What a failed identification does with its log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnError {
    /// Leave `path` as it was (a simulated run can simply be run again).
    Discard,
    /// Close the log with what arrived and replace `path` with it (a board's run of a real
    /// table cannot be repeated for free, and its log shows where it failed).
    Keep,
}

/// Runs an identification (`run`, on the trace log it is given) logged to the MCAP file
/// `path` with its `config` and simulated `plant` (if any). The log replaces `path` once
/// complete. A signal stops the run at its next period: the log is closed with what was
/// recorded, and the error is [`Interrupted`] (so nothing else is written); after any other
/// error `path` is left as it was, or replaced by the log of what arrived (`on_error`).
///
/// # Errors
/// The identification's, the log's, or [`Interrupted`].
pub fn log_identification(
    path: &Path,
    config: &identify::Config,
    plant: Option<&Params>,
    on_error: OnError,
    run: &mut dyn FnMut(&mut dyn TraceLog) -> Result<Identification, IdentifyError>,
) -> Result<Identification, Box<dyn std::error::Error>> {
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let interrupt = Interrupt::install()?;
    let log = mcap::Log::create(path, &mcap::Options::default()).map_err(|e| at(&e))?;
    let mut trace_log = identify::log::McapTraceLog::new(log, config, plant).map_err(|e| at(&e))?;
    let mut stoppable = StopOnSignal::new(&mut trace_log, &interrupt);
    let result = run(&mut stoppable);
    let periods = stoppable.periods;
    let close = |trace_log: identify::log::McapTraceLog<mcap::Output>| {
        trace_log
            .finish()
            .and_then(|out| out.persist().map_err(Into::into))
            .map_err(|e| at(&e))
    };
    let id = match result {
        Err(e) if interrupt.requested() => {
            // Not a failure of the run: a signal stopped it. The log keeps what was run.
            drop(e);
            close(trace_log)?;
            return Err(Box::new(Interrupted {
                kept: format!(
                    "{} holds the {periods} periods recorded before it, with its summary and \
                     footer",
                    path.display()
                ),
            }));
        }
        Err(e) if on_error == OnError::Keep => {
            close(trace_log)?;
            eprintln!(
                "wrote {} (the {periods} periods before the error)",
                path.display()
            );
            return Err(e.into());
        }
        result => result?,
    };
    trace_log.write_model(0, &id.model).map_err(|e| at(&e))?;
    close(trace_log)?;
    eprintln!("wrote {}", path.display());
    if interrupt.requested() {
        return Err(Box::new(Interrupted {
            kept: format!("{} holds the whole identification", path.display()),
        }));
    }
    Ok(id)
}

/// The identified drive against the simulator's true one.
pub fn render_drive(e: &compliance::DriveEstimate, truth: &compliant::Params) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let d = &truth.drive;
    let q = truth.rigid.encoder.rad_per_count();
    let _ = writeln!(
        out,
        "{:<22} {:>12} {:>12} {:>9}",
        "drive", "identified", "true", "error"
    );
    for (name, got, want) in [
        ("rotor J_r, kg·m²", e.rotor_inertia, d.rotor_inertia),
        ("worms J_k, kg·m²", e.worm_inertia, d.worm_inertia),
        ("wheel J_w, kg·m²", e.wheel_inertia, truth.wheel_inertia()),
        ("shaft k1, N·m/rad", e.shaft_stiffness, d.shaft_stiffness),
        ("mesh k2, N·m/rad", e.mesh_stiffness, d.mesh_stiffness),
        ("damping ratio", e.damping_ratio, d.damping_ratio),
    ] {
        let _ = writeln!(
            out,
            "{name:<22} {got:>12.5e} {want:>12.5e} {:>8.2} %",
            100.0 * (got / want - 1.0)
        );
    }
    if let Some(band) = e.dead_band {
        let _ = writeln!(
            out,
            "{:<22} {:>12.3} {:>12.3} {:>8.3} counts",
            "dead band 2b, counts",
            band / q,
            d.dead_band / q,
            (band - d.dead_band) / q
        );
    }
    let _ = writeln!(
        out,
        "modes, rad/s           {:.0} and {:.0}; fit rms {:.2} over {} lines per channel",
        e.modes.0, e.modes.1, e.rms_residual, e.lines
    );
    out
}

/// The identified values, their goodness of fit, and their errors against the simulator's
/// true parameters `truth`.
pub fn render_identification(id: &Identification, truth: &Params) -> String {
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
            .harmonics()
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
            profile.mean()
        );
    }
    out
}
