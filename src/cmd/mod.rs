//! The subcommands, one module each.

pub mod fuzzy;
pub mod identify;
pub mod inspect;
pub mod reproduce;
pub mod simulate;
pub mod sweep;

/// What a subcommand returns: success, or an error printed as `error: …`.
pub type Result = std::result::Result<(), Box<dyn std::error::Error>>;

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
