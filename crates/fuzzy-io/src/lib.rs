//! # twinworm-fuzzy-io
//!
//! Fuzzy systems from the files users already have, evaluated by the general engine of
//! `twinworm-fuzzy` ([`twinworm_fuzzy::fis`]): MATLAB's Fuzzy Logic Toolbox (`.fis`,
//! [`matlab`]), IEC 61131-7 FCL with the common jFuzzyLogic extensions (`.fcl`, [`fcl`]) and
//! the fuzzylite language (`.fll`, [`fll`]); and back to text, or to a `no_std` Rust module
//! ([`codegen`]).
//!
//! A file is read into a [`Model`] (names, variables, terms, rule blocks, rules as
//! expression trees), which [`System::new`] checks and compiles into the engine's tables;
//! [`System::fis`] borrows them as a [`Fis`], which evaluates without allocating. Writers
//! turn a model back into text; reading what a writer wrote gives the same model.
//!
//! Errors name the file, the line and column, and what was expected ([`ParseError`]); no
//! input makes a reader panic.
//!
//! ## Numbers
//!
//! The three readers share one number rule: an optional sign, decimal digits with at most
//! one point and at least one digit, an optional exponent (`[+-]? (D+ (. D*)? | . D+)
//! ([eE] [+-]? D+)?`, ASCII digits), rounded to the nearest `f64`, which must be finite
//! (`1e999` is refused, `1e-400` reads as `0`). `nan`, `inf` and `infinity` are not numbers
//! in any case or sign; FLL alone reads the two words fuzzylite writes where it writes them:
//! `default: nan` (no default) and `inf`/`-inf` as a `Binary` term's direction.

pub mod codegen;
pub mod fcl;
pub mod fixed;
pub mod fll;
pub mod matlab;
mod model;
mod text;

pub use model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, System,
    SystemError, TermDef,
};
pub use text::ParseError;
pub use twinworm_fuzzy::fis::{Fis, Hedge, Method, SNorm, Shape, TNorm};

/// The longest file [`load`] reads, bytes (1 MiB, the model file's limit): the largest
/// systems shipped with fuzzylite and MATLAB are a few kilobytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Reads a system from a file, choosing the format by its extension (`.fis`, `.fcl`, `.fll`);
/// a file (or stream, such as a device) longer than [`MAX_FILE_BYTES`] is refused without
/// being read whole.
pub fn load(path: &std::path::Path) -> Result<System, LoadError> {
    use std::io::Read as _;
    let file = path.display().to_string();
    let io = |e: std::io::Error| LoadError::Io(file.clone(), e);
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(LoadError::TooLarge {
            file,
            limit: MAX_FILE_BYTES,
        });
    }
    let text = String::from_utf8(bytes).map_err(|_| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "not UTF-8 text",
        ))
    })?;
    let model = match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("fll") => fll::parse(&file, &text)?,
        Some("fis") => matlab::parse(&file, &text)?,
        Some("fcl") => fcl::parse(&file, &text)?,
        _ => return Err(LoadError::Format(file)),
    };
    System::new(model).map_err(LoadError::System)
}

/// Why [`load`] failed.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read.
    Io(String, std::io::Error),
    /// The file is longer than `limit` ([`MAX_FILE_BYTES`]).
    TooLarge {
        /// The file.
        file: String,
        /// The limit, bytes.
        limit: u64,
    },
    /// The extension names no known format.
    Format(String),
    /// The text does not parse.
    Parse(ParseError),
    /// The system is inconsistent.
    System(SystemError),
}

impl From<ParseError> for LoadError {
    fn from(e: ParseError) -> Self {
        Self::Parse(e)
    }
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Io(p, e) => write!(f, "{p}: {e}"),
            Self::TooLarge { file, limit } => write!(
                f,
                "fuzzy system file: {file} is longer than {limit} bytes: not a fuzzy system"
            ),
            Self::Format(p) => write!(f, "{p}: unknown format (expected .fis, .fcl or .fll)"),
            Self::Parse(e) => e.fmt(f),
            Self::System(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for LoadError {}

/// Writes `model` in the format named by `path`'s extension (`.fis`, `.fcl`, `.fll`); an error
/// says what the format cannot express.
pub fn to_text(model: &Model, path: &std::path::Path) -> Result<String, String> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("fll") => fll::write(model),
        Some("fis") => matlab::write(model),
        Some("fcl") => fcl::write(model),
        _ => Err(format!(
            "{}: unknown format (expected .fis, .fcl or .fll)",
            path.display()
        )),
    }
}

#[cfg(test)]
mod tests;
