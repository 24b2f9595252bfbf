//! The subcommands, one module each.

pub mod board;
pub mod fuzzy;
pub mod identify;
pub mod inspect;
pub mod interrupt;
pub mod reproduce;
pub mod simulate;
pub mod sweep;

/// What a subcommand returns: success, or an error printed as `error: …`.
pub type Result = std::result::Result<(), Box<dyn std::error::Error>>;

/// Checks, before any computation, that the output of `flag` can be written at `path`,
/// without touching an existing file there: every output is written into a partial file
/// beside it and renamed over it only when complete ([`twinworm::mcap::output`]), so a
/// command that fails or is killed leaves an existing file as it was.
pub fn check_writable(flag: &str, path: &std::path::Path) -> std::result::Result<(), String> {
    twinworm::mcap::output::check(path).map_err(|e| cannot(flag, path, &e))
}

/// Writes the whole output `bytes` of `flag` to `path`, replacing an existing file only
/// once they are all written ([`twinworm::mcap::output::write`]).
pub fn write_output(
    flag: &str,
    path: &std::path::Path,
    bytes: impl AsRef<[u8]>,
) -> std::result::Result<(), String> {
    twinworm::mcap::output::write(path, bytes).map_err(|e| cannot(flag, path, &e))
}

/// The error of an output that cannot be written: `--flag PATH: cannot create the file: …`
/// for a new file, `cannot write the file` for an existing one.
fn cannot(flag: &str, path: &std::path::Path, e: &std::io::Error) -> String {
    let what = if path.exists() { "write" } else { "create" };
    format!("{flag} {}: cannot {what} the file: {e}", path.display())
}

/// The `--mcap-encoding` choices: how the samples of an MCAP log are written (every other
/// channel is JSON).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum McapEncoding {
    /// Protobuf `twinworm.Sample`, its descriptor in the log (Foxglove and
    /// `mcap-protobuf-support` decode it).
    #[default]
    Protobuf,
    /// One JSON object per sample, as logs were written before (about three times larger).
    Json,
}

impl McapEncoding {
    /// The log options of this encoding (the default chunking and compression).
    pub fn options(self) -> twinworm::mcap::Options {
        twinworm::mcap::Options {
            samples: match self {
                Self::Protobuf => twinworm::mcap::SampleEncoding::Protobuf,
                Self::Json => twinworm::mcap::SampleEncoding::Json,
            },
            ..twinworm::mcap::Options::default()
        }
    }
}

/// A command-line parser of a whole number within `limit` (the range shared with Python,
/// `twinworm::lab::limits`): the error names the range.
pub fn count_in(
    limit: &'static twinworm::lab::limits::Limit<u64>,
) -> impl Fn(&str) -> std::result::Result<usize, String> + Clone + Send + Sync + 'static {
    move |text| limit.parse(text).map_err(|e| e.to_string())
}

/// A command-line parser of a number within `limit` (the range shared with Python,
/// `twinworm::lab::limits`): the error names the range, as Python's does.
pub fn value_in(
    limit: &'static twinworm::lab::limits::Limit<f64>,
) -> impl Fn(&str) -> std::result::Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| limit.parse(text).map_err(|e| e.to_string())
}

/// A progress bar of `len` moves with `label`, hidden when `quiet`.
pub fn progress_bar(len: u64, label: &str, quiet: bool) -> indicatif::ProgressBar {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(len)
    };
    let template = format!("{{spinner}} {label} {{pos}}/{{len}} [{{bar:40}}] {{elapsed_precise}}");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Which simulated plant a command runs on.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    /// The rigid wheel.
    Rigid,
    /// The compliant drive with its default parameters.
    Compliant,
}
