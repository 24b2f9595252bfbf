//! `twinworm simulate`: one move of the protocol and its summary.

use std::path::PathBuf;
use twinworm::{
    control::{hw::fault::Fault, telemetry::Discard},
    lab::{
        experiment::{
            self, ControllerKind, Controllers, FrictionModel, MoveSpec, PlantModel, Protocol, fault,
        },
        log::RunConfig,
    },
    mcap::{McapSink, MoveLabel},
    plant::Params,
};

/// Arguments of `simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Controller: pd, fuzzy1, fuzzy2 or pdf.
    #[arg(long, default_value = "fuzzy2")]
    controller: ControllerKind,
    /// Target angle, degrees.
    #[arg(long, default_value_t = 90.0)]
    target_deg: f64,
    /// Index step before the target, degrees (default the paper's 1°).
    #[arg(long, default_value_t = twinworm::control::sim::PAPER_STEP.to_degrees())]
    step_deg: f64,
    /// Move window, s (at least one control period, at most 3,600 s; default the paper's).
    #[arg(long, default_value_t = twinworm::control::sim::PAPER_WINDOW)]
    window: f64,
    /// Seed of the per-move friction variation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Friction model of the simulated plant: karnopp, stribeck or lugre.
    #[arg(long, default_value = "karnopp")]
    friction: FrictionModel,
    /// PDF pole, rad/s (PDF only): the sampled loop is stable below 0.41809/period (418 rad/s
    /// at 1 ms), larger poles are refused.
    #[arg(long, default_value_t = 60.0)]
    pdf_pole: f64,
    /// Also write the move (every tick, its summary, the configuration) to this MCAP log.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Encoding of the MCAP log's samples: protobuf, or JSON as logs were written before.
    #[arg(long, value_enum, default_value = "protobuf", requires = "mcap")]
    mcap_encoding: super::McapEncoding,
    /// The simulated table: the rigid wheel, or the compliant drive (with its motor encoder,
    /// which the supervisor cross-checks the wheel encoder against).
    #[arg(long, value_enum, default_value = "rigid")]
    plant: super::PlantKind,
    /// Inject a fault into the move, to see what the supervisor makes of it: stuck-encoder,
    /// reversed-motor, encoder-jump=COUNTS, read-error, write-error, nan-command or
    /// friction-jump=FACTOR.
    #[arg(long, value_name = "FAULT", value_parser = fault::parse)]
    fault: Option<Fault>,
    /// When the fault strikes, s from the move's start (within the window).
    #[arg(long, value_name = "S", default_value_t = 0.1, requires = "fault")]
    fault_at: f64,
}

/// Runs `simulate`.
pub fn run(args: Args) -> super::Result {
    let Args {
        controller,
        target_deg,
        step_deg,
        window,
        seed,
        friction,
        pdf_pole,
        mcap,
        mcap_encoding,
        plant,
        fault,
        fault_at,
    } = args;
    let protocol = Protocol {
        step: step_deg.to_radians(),
        window,
        seed,
        friction,
        plant: match plant {
            super::PlantKind::Rigid => PlantModel::Rigid,
            super::PlantKind::Compliant => PlantModel::COMPLIANT,
        },
        ..Protocol::default()
    };
    protocol.validate()?;
    let params = Params::default();
    let ticks = protocol.ticks(params.period)?;
    let injected = match fault {
        Some(f) => Some((
            f,
            fault::period_of(fault_at, params.period, ticks)
                .map_err(|e| format!("--fault-at: {e}"))?,
        )),
        None => None,
    };
    twinworm::lab::limits::ANGLE
        .check(target_deg.to_radians())
        .map_err(|e| format!("--target-deg: {e}"))?;
    let mut controllers = Controllers::default();
    controllers.pdf.pole = pdf_pole;
    let spec = MoveSpec::single(target_deg.to_radians(), seed);
    let r = match &mcap {
        None => experiment::run_faulty_move(
            &params,
            &controllers,
            controller,
            &protocol,
            &spec,
            injected,
            &mut Discard,
        )?,
        Some(path) => {
            let config = RunConfig::new("simulate")
                .with_seed(seed)
                .with_plant(&params)
                .with_controllers(&controllers)
                .with_protocol(&protocol);
            // A signal during the move lets it end and the log close: a valid file.
            let interrupt = super::interrupt::Interrupt::install()?;
            let mut sink = McapSink::create_with_options(path, &config, &mcap_encoding.options())
                .map_err(|e| format!("{}: {e}", path.display()))?;
            sink.begin_move(&MoveLabel {
                seed: Some(seed),
                ..MoveLabel::new(controller.name())
            });
            let r = experiment::run_faulty_move(
                &params,
                &controllers,
                controller,
                &protocol,
                &spec,
                injected,
                &mut sink,
            )?;
            sink.end_move(&r)
                .and_then(|()| sink.finish())
                .and_then(|out| out.persist().map_err(Into::into))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            eprintln!("wrote {} ({} ticks)", path.display(), r.ticks);
            if interrupt.requested() {
                return Err(Box::new(super::interrupt::Interrupted {
                    kept: format!("{} holds the whole move", path.display()),
                }));
            }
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
        Some(t) => println!("settled (±1)    {:.3} s", f64::from(t) * params.period),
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
    if let Some((f, at)) = injected {
        println!(
            "injected        {} at {:.3} s (tick {at})",
            f.name(),
            f64::from(at) * params.period
        );
    }
    match (r.fault, injected) {
        (Some((tick, cause)), Some((_, at))) if tick >= at => println!(
            "fault           {cause} at tick {tick}, {} ticks after the injection",
            tick - at
        ),
        (Some((tick, cause)), _) => println!("fault           {cause} at tick {tick}"),
        (None, _) => println!("fault           none"),
    }
    Ok(())
}
