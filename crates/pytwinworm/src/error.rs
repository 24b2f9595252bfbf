//! The one error type of the bindings, [`Error`], and its mapping to Python exceptions.
//!
//! Every core error converts into [`Error`] with `?` (a `From` impl each), and [`Error`] into
//! `PyErr` (the orphan rule forbids `From<ParamError> for PyErr` here, so the enum is the
//! newtype): bad arguments and bad files are `ValueError`, I/O is `OSError`, a failed
//! experiment or fit `RuntimeError`, and whatever a board or its link does wrong
//! [`BoardError`] (an `OSError`). Messages name what is at fault: the Python keyword of a
//! plant parameter, the path of a log, the field of a configuration, what was happening on
//! the link.

use pyo3::PyErr;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use std::path::PathBuf;
use twinworm_control::ConfigError;
use twinworm_lab::board::TableError;
use twinworm_lab::experiment::{ExperimentError, UnknownName};
use twinworm_lab::identify::IdentifyError;
use twinworm_lab::model::ModelError;
use twinworm_link::host::HostError;
use twinworm_mcap::TelemetryError;
use twinworm_mcap::read::ReadError;
use twinworm_plant::{LuGreParams, ParamError};

/// Writes a whole output file (`twinworm_mcap::output::write`: an existing file is replaced
/// only once the new one is complete); an I/O error is an `OSError` naming the path.
pub fn write_output(path: &std::path::Path, bytes: impl AsRef<[u8]>) -> pyo3::PyResult<()> {
    twinworm_mcap::output::write(path, bytes)
        .map_err(|e| PyOSError::new_err(format!("{}: cannot write the file: {e}", path.display())))
}

pyo3::create_exception!(
    pytwinworm,
    BoardError,
    PyOSError,
    "A board or its link failed: no answer in time, a lost connection or a reset, a refusal \
     (a configuration out of its domain, with the field named; a job while a fault is \
     latched; a simulator command to real hardware), or a move that differs from the same \
     move in this process. The message is the Rust error's, naming what was happening.\n\n\
     >>> import pytwinworm as tw\n>>> issubclass(tw.BoardError, OSError)\nTrue\n\
     >>> try:  # doctest: +ELLIPSIS\n...     tw.Board(\"tcp:127.0.0.1:1\")\n... except tw.BoardError as e:\n\
     ...     print(e)\nconnecting to 127.0.0.1:1: ...\n"
);

/// Anything that goes wrong in a call of the bindings.
#[derive(Debug)]
pub enum Error {
    /// A bad argument; the message starts with its name (`ValueError`).
    Argument(String),
    /// An unknown controller or friction model name (`ValueError`).
    UnknownName(UnknownName),
    /// An invalid plant parameter, reported under its Python keyword (`ValueError`).
    Param(ParamError),
    /// An invalid controller configuration (`ValueError`).
    Config(ConfigError),
    /// An invalid experiment: plant, controller or protocol (`ValueError`).
    Experiment(ExperimentError),
    /// Identification: a bad configuration or log (`ValueError`), log I/O (`OSError`), a
    /// failed experiment or fit (`RuntimeError`).
    Identify(IdentifyError),
    /// A model file: unreadable (`OSError`) or invalid (`ValueError`).
    Model(ModelError),
    /// The MCAP log at this path could not be written: I/O (`OSError`), else `RuntimeError`.
    Write(PathBuf, TelemetryError),
    /// The MCAP log at this path could not be read (`OSError`) or is not a twinworm log
    /// (`ValueError`).
    Read(PathBuf, ReadError),
    /// A board or its link failed (what was happening, and why): [`BoardError`].
    Board(String),
    /// A bug of the bindings or the crates below, not of the caller (`RuntimeError`).
    Internal(String),
}

/// The bindings' result.
pub type Result<T, E = Error> = core::result::Result<T, E>;

impl From<String> for Error {
    fn from(msg: String) -> Self {
        Self::Argument(msg)
    }
}

impl From<UnknownName> for Error {
    fn from(e: UnknownName) -> Self {
        Self::UnknownName(e)
    }
}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<ExperimentError> for Error {
    fn from(e: ExperimentError) -> Self {
        match e {
            // The plant's and the controllers' errors read the same wherever they come from.
            ExperimentError::Plant(p) => Self::Param(p),
            ExperimentError::Controller(c) => Self::Config(c),
            other => Self::Experiment(other),
        }
    }
}

impl From<IdentifyError> for Error {
    fn from(e: IdentifyError) -> Self {
        Self::Identify(e)
    }
}

impl From<twinworm_lab::defaults::SetupError> for Error {
    fn from(e: twinworm_lab::defaults::SetupError) -> Self {
        match e {
            twinworm_lab::defaults::SetupError::Experiment(e) => e.into(),
            twinworm_lab::defaults::SetupError::Identify(e) => e.into(),
        }
    }
}

impl From<HostError> for Error {
    fn from(e: HostError) -> Self {
        Self::Board(e.to_string())
    }
}

/// Table 1 on a board: its plan's errors read as the simulator's; the board's, the link's and
/// a move that differs from the host's are [`Error::Board`]. (A log error is mapped where the
/// log's path is known.)
impl From<TableError> for Error {
    fn from(e: TableError) -> Self {
        match e {
            TableError::Experiment(e) => e.into(),
            other => Self::Board(other.to_string()),
        }
    }
}

impl From<ModelError> for Error {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

/// A plant validation error under the Python keyword of the field: the plant crate names the
/// model-file path (`actuator.torque_limit`), Python calls it `torque_limit`. An error of a
/// rule between fields names each of them, so it names the one the user gave.
fn param_message(e: ParamError) -> String {
    let text = e.to_string();
    let what = text.strip_prefix(e.field()).unwrap_or(&text).trim_start();
    let keyword = crate::plant::keyword_of(e.field());
    match e {
        // A `min`/`max` pair in the wrong order: either keyword may be the one to fix.
        ParamError::InvertedLimits(min) => match min.replace("_min", "_max") {
            max if max != min => {
                format!("{keyword}/{} {what}", crate::plant::keyword_of(&max))
            }
            _ => format!("{keyword} {what}"),
        },
        // The sub-step's only range is the one the period sets.
        ParamError::OutOfRange(LUGRE_SUBSTEP) => format!(
            "{}/{keyword}: a control period takes at most {MAX} LuGre sub-steps \
             ({keyword} must be at least period / {MAX})",
            crate::plant::keyword_of("period"),
            MAX = LuGreParams::MAX_SUBSTEPS,
        ),
        ParamError::StepTooLarge(LUGRE_SUBSTEP) => format!(
            "{keyword} {what}: h·√({stiffness}/{inertia}) and h·({damping} + {viscous})/{inertia} \
             must be at most 1",
            stiffness = crate::plant::keyword_of("lugre.stiffness"),
            damping = crate::plant::keyword_of("lugre.damping"),
            viscous = crate::plant::keyword_of("friction.viscous"),
            inertia = crate::plant::keyword_of("inertia"),
        ),
        _ => format!("{keyword} {what}"),
    }
}

/// The field of the LuGre sub-step in the plant's validation errors.
const LUGRE_SUBSTEP: &str = "lugre.substep";

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        match e {
            Error::Argument(msg) => PyValueError::new_err(msg),
            Error::UnknownName(e) => PyValueError::new_err(e.to_string()),
            Error::Param(p) => PyValueError::new_err(param_message(p)),
            Error::Config(c) => PyValueError::new_err(c.to_string()),
            Error::Experiment(ExperimentError::Protocol(field)) => {
                PyValueError::new_err(format!("{field}: invalid protocol parameter"))
            }
            Error::Experiment(other) => PyValueError::new_err(other.to_string()),
            Error::Identify(e) => match &e {
                IdentifyError::Config(field) => {
                    PyValueError::new_err(format!("config.{field}: {e}"))
                }
                IdentifyError::Log(TelemetryError::Io(_))
                | IdentifyError::Read(ReadError::Io(_)) => PyOSError::new_err(e.to_string()),
                IdentifyError::Read(_) | IdentifyError::Inconsistent(_) => {
                    PyValueError::new_err(e.to_string())
                }
                _ => PyRuntimeError::new_err(e.to_string()),
            },
            Error::Model(e @ ModelError::Io { .. }) => PyOSError::new_err(e.to_string()),
            Error::Model(other) => PyValueError::new_err(other.to_string()),
            Error::Write(path, e) => {
                let msg = format!("mcap: cannot write {}: {e}", path.display());
                match e {
                    TelemetryError::Io(_) => PyOSError::new_err(msg),
                    _ => PyRuntimeError::new_err(msg),
                }
            }
            Error::Read(path, e) => {
                let msg = format!("path: {}: {e}", path.display());
                match e {
                    ReadError::Io(_) => PyOSError::new_err(msg),
                    _ => PyValueError::new_err(msg),
                }
            }
            Error::Board(msg) => BoardError::new_err(msg),
            Error::Internal(msg) => PyRuntimeError::new_err(msg),
        }
    }
}
