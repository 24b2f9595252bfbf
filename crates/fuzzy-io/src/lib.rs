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
//! ## What a file may hold
//!
//! One rule for all three formats: what a reader accepts, every writer writes (or refuses,
//! naming what its format lacks) and reading it back gives the same model
//! ([`reads_back_everywhere`]). So a name is an ASCII identifier that is no keyword of any
//! format ([`is_name`]), variables and the terms of one variable are named apart, and a file
//! with no input or no output is no system. The sizes are bounded: [`load`] reads at most
//! [`MAX_FILE_BYTES`] (1 MiB), a system has at most [`MAX_VARIABLES`] inputs and outputs,
//! [`MAX_TERMS`] terms per variable, [`MAX_POINTS`] points per list and [`MAX_RULES`] rules,
//! and its evaluation at most [`twinworm_fuzzy::fis::cost::MAX_STEPS`] steps; readers check
//! where they read, in time linear in the text, and their errors name the bound.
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
//! [`number`] is the rule for one word, for values given outside a file (the CLI's
//! `fuzzy eval --input NAME=VALUE`).

mod check;
pub mod codegen;
pub mod fcl;
pub mod fixed;
pub mod fll;
pub mod matlab;
mod model;
mod tables;
mod text;

pub use check::{MAX_POINTS, MAX_RULES, MAX_TERMS, MAX_VARIABLES, NAME, is_name, model as check};
pub use model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, System,
    SystemError, TermDef,
};
pub use tables::{Narrowing, Place, Tables};
pub use text::{ParseError, number};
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
    let Some(format) = Format::of(path) else {
        return Err(LoadError::Format(file));
    };
    System::new(format.parse(&file, &text)?).map_err(LoadError::System)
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
    match Format::of(path) {
        Some(format) => format.write(model),
        None => Err(format!(
            "{}: unknown format (expected .fis, .fcl or .fll)",
            path.display()
        )),
    }
}

/// A file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MATLAB's `.fis` ([`matlab`]).
    Fis,
    /// IEC 61131-7 `.fcl` ([`fcl`]).
    Fcl,
    /// fuzzylite's `.fll` ([`fll`]).
    Fll,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 3] = [Format::Fis, Format::Fcl, Format::Fll];

    /// The format named by `path`'s extension (any case).
    pub fn of(path: &std::path::Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::ALL.into_iter().find(|f| f.extension() == ext)
    }

    /// The extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Fis => "fis",
            Self::Fcl => "fcl",
            Self::Fll => "fll",
        }
    }

    /// Reads a text of this format (`file` names it in errors).
    pub fn parse(self, file: &str, text: &str) -> Result<Model, ParseError> {
        match self {
            Self::Fis => matlab::parse(file, text),
            Self::Fcl => fcl::parse(file, text),
            Self::Fll => fll::parse(file, text),
        }
    }

    /// Writes `model` in this format; an error says what the format cannot express.
    pub fn write(self, model: &Model) -> Result<String, String> {
        match self {
            Self::Fis => matlab::write(model),
            Self::Fcl => fcl::write(model),
            Self::Fll => fll::write(model),
        }
    }

    /// `model` as this format reads back what its writer wrote: the same, but for what the
    /// format does not keep and the system's values do not depend on (`.fis` has one
    /// unnamed block, orders a rule's conclusions by output and its propositions by input:
    /// [`matlab::write`] refuses the rules whose value that order would change).
    pub fn kept(self, model: &Model) -> Model {
        match self {
            Self::Fis => matlab::as_read(model),
            Self::Fcl | Self::Fll => model.clone(),
        }
    }
}

/// The rule every reader and writer keeps: a model that a reader accepts is written by every
/// format that can express it (a writer may refuse, saying what its format lacks), and
/// reading what was written gives the same model ([`Format::kept`]), so the same system to
/// the bit. `Err` names the format that wrote a text its reader refuses, or reads as another
/// model.
pub fn reads_back_everywhere(model: &Model) -> Result<(), String> {
    for format in Format::ALL {
        let Ok(text) = format.write(model) else {
            continue;
        };
        let ext = format.extension();
        match format.parse(&format!("written.{ext}"), &text) {
            Ok(back) if back == format.kept(model) => {}
            Ok(back) => {
                return Err(format!(
                    ".{ext} reads what it wrote as another model:\n{text}\n{back:?}\n{model:?}"
                ));
            }
            Err(e) => return Err(format!(".{ext} refuses what it wrote: {e}\n{text}")),
        }
    }
    Ok(())
}

#[cfg(test)]
mod plan_tests;
#[cfg(test)]
mod roundtrip_tests;
#[cfg(test)]
mod tests;
