//! `twinworm inspect`: a summary of an MCAP log.

use std::path::PathBuf;
use twinworm::mcap::read::Recording;

/// Arguments of `inspect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The log.
    file: PathBuf,
    /// List the moves one by one when there are at most this many.
    #[arg(long, default_value_t = 40)]
    moves: usize,
}

/// Runs `inspect`: channels, message counts, time span, per-move results.
pub fn run(args: Args) -> super::Result {
    let log =
        Recording::open_summary(&args.file).map_err(|e| format!("{}: {e}", args.file.display()))?;
    println!("{}", args.file.display());
    print!("{}", log.render(args.moves));
    Ok(())
}
