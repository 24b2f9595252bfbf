//! The `twinworm` command line.
use clap::Parser;

/// Fuzzy adjustable control of a twin-worm index table.
#[derive(Parser, Debug)]
#[command(version, about)]
enum Cli {}

fn main() {
    let _ = Cli::parse();
}
