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

/// The output file of `flag`, created (or truncated) before any computation, so a path
/// that cannot be written is reported at once rather than after the whole run.
pub fn create_output(
    flag: &str,
    path: &std::path::Path,
) -> std::result::Result<std::fs::File, String> {
    std::fs::File::create(path)
        .map_err(|e| format!("{flag} {}: cannot create the file: {e}", path.display()))
}

/// Checks that `path` can be written without touching an existing file: an existing file
/// must open for writing, a new one's directory must take a file.
pub fn check_writable(flag: &str, path: &std::path::Path) -> std::result::Result<(), String> {
    let cannot =
        |e: std::io::Error| format!("{flag} {}: cannot write the file: {e}", path.display());
    if path.exists() {
        std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map(drop)
            .map_err(cannot)
    } else {
        std::fs::File::create(path).map_err(cannot)?;
        std::fs::remove_file(path).map_err(cannot)
    }
}

/// A command-line parser of a whole number within `limit` (the range shared with Python,
/// `twinworm::lab::limits`): the error names the range.
pub fn count_in(
    limit: &'static twinworm::lab::limits::Limit<u64>,
) -> impl Fn(&str) -> std::result::Result<usize, String> + Clone + Send + Sync + 'static {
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
