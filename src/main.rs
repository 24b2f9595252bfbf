//! The `twinworm` command line: reproduce the paper's Table 1, simulate one move, print the
//! fuzzy rule surfaces, identify the simulated table, and write and inspect MCAP logs.
//!
//! One module per subcommand under `cmd/`; each owns its arguments (a clap `Args` struct) and
//! a `run` function.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cmd;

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
    Reproduce(cmd::reproduce::Args),
    /// Simulate one move and print its summary.
    Simulate(cmd::simulate::Args),
    /// Summarise an MCAP log: channels, message counts, time span, per-move results.
    Inspect(cmd::inspect::Args),
    /// Identify the simulated table (inertia, friction profiles of both worms) through the
    /// hardware interface, or from a logged identification run, and write the model file.
    Identify(cmd::identify::Args),
    /// Sweep a reduced Table 1 over PDF's pole, mesh stiffness, dead band and T_d/T_s.
    Sweep(cmd::sweep::Args),
    /// Print the paper's fuzzy rule surfaces (one and two inputs) as tables.
    Surface,
    /// Fuzzy systems from FIS, FCL and FLL files: eval, surface, convert, codegen.
    Fuzzy(cmd::fuzzy::Args),
    /// A real table through its board (or the QEMU board of scripts/board-sim): info,
    /// identify, configure, move, reproduce, watch, clear.
    Board(cmd::board::Args),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Reproduce(args) => cmd::reproduce::run(args),
        Command::Simulate(args) => cmd::simulate::run(args),
        Command::Inspect(args) => cmd::inspect::run(args),
        Command::Identify(args) => cmd::identify::run(args),
        Command::Sweep(args) => cmd::sweep::run(args),
        Command::Fuzzy(args) => cmd::fuzzy::run(args),
        Command::Board(args) => cmd::board::run(args),
        Command::Surface => {
            print!("{}", twinworm::surface::render_paper_surfaces());
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            if e.is::<cmd::interrupt::Interrupted>() {
                ExitCode::from(cmd::interrupt::EXIT_STATUS)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
