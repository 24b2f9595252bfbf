//! `pytwinworm.Board`: a board on the other end of its link, wherever a `Plant` works.
//!
//! The class binds the host's client of `twinworm-link` through `twinworm_lab::board`; the
//! protocol is never spoken in Python. `simulate`, `identify` and `run_table` take a `Board`
//! where they take a `Plant` and dispatch here on its type ([`run`]); the board's data cross
//! as Python objects ([`values`]); [`serve`] is the tests' board in this process.
//!
//! One call at a time uses a board's link: a second thread's call while one runs raises
//! `BoardError` at once rather than wait (it could not have the link anyway), and every wait
//! on the link has its deadline (`timeout`).

pub mod run;
pub mod serve;
pub mod values;

use crate::error::Error;
use crate::plant::PyPlant;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard, TryLockError, atomic::AtomicBool};
use std::time::Duration;
use twinworm_lab::board::{self as lab_board, Board, Check};
use twinworm_lab::experiment::{ComplianceFilter, Controllers};
use twinworm_lab::model::IdentifiedModel;
use twinworm_link::{
    settings::Settings,
    wire::{Command, Info},
};
use twinworm_plant::{Params, compliant};

/// What a `Board` holds besides its link: the table the host put it on, the model it was
/// configured from.
pub struct Session {
    /// The link; `None` once closed.
    pub board: Option<Board>,
    /// The simulated table this host put the board on (`select_plant`), for the checks.
    pub table: Check,
    /// The same as a `Plant`.
    pub plant: Option<PyPlant>,
    /// The model of the last `configure` (what `run_table(board)` designs from).
    pub model: Option<IdentifiedModel>,
}

/// A board, through its link: a serial device (``"/dev/ttyACM0"``, at ``baud``) or
/// ``"tcp:HOST:PORT"`` (the QEMU board of ``scripts/board-sim``, a serial-to-network bridge).
///
/// The link shakes hands on opening: a board speaking another protocol is refused, both
/// versions named. A ``Board`` works wherever a ``Plant`` works for :func:`simulate` (one
/// supervised move on the board), :func:`identify` (the identification experiments run by the
/// board) and :func:`run_table` (Table 1, every move run by the board); ``with Board(...) as
/// b:`` closes the link on leaving, an exception included.
///
/// Args:
///     port: ``"tcp:HOST:PORT"`` or a serial device.
///     baud: the serial line's baud rate (default 921600; ignored over TCP).
///     timeout: how long one request waits for its answer, s (default 2).
///
/// Raises:
///     BoardError: the port cannot be opened, the board does not answer, or it speaks another
///         protocol.
///     ValueError: a bad argument, named.
///
/// Nothing answers on a closed port:
///
/// >>> import pytwinworm as tw
/// >>> tw.Board("tcp:127.0.0.1:1", timeout=0.5)  # doctest: +ELLIPSIS
/// Traceback (most recent call last):
/// ...
/// pytwinworm.BoardError: connecting to 127.0.0.1:1: ...
/// >>> tw.Board("tcp:127.0.0.1:1", timeout=0.0)
/// Traceback (most recent call last):
/// ...
/// ValueError: timeout: must be in (0, 3600] s, got 0
///
/// With a board (the QEMU one of ``scripts/board-sim``; not run here, it needs the board):
///
/// >>> with tw.Board("tcp:127.0.0.1:4444") as b:              # doctest: +SKIP
/// ...     b.select_plant("rigid", seed=1)
/// ...     state = b.status()["state"]
/// ...     chosen = b.configure(tw.Model.of_plant(tw.Plant()))
/// ...     b.save()
/// ...     summary = b.move(10.0)
/// ...     b.clear_fault()
/// ...     b.reconnect()
/// ...     b.close()
#[pyclass(frozen, name = "Board", module = "pytwinworm")]
pub struct PyBoard {
    port: String,
    info: Info,
    /// Set to stop the board's work between two jobs (a Ctrl-C).
    interrupt: Arc<AtomicBool>,
    session: Mutex<Session>,
}

/// The error of a call on a closed board.
pub fn closed() -> PyErr {
    Error::Board("the board's link is closed (close(), or its with-block ended)".into()).into()
}

impl PyBoard {
    /// The session, if no other call holds it.
    pub fn session(&self) -> PyResult<MutexGuard<'_, Session>> {
        match self.session.try_lock() {
            Ok(g) => Ok(g),
            // Nothing panics while holding it; a poisoned lock still holds a whole session.
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => {
                Err(Error::Board("the board is busy: another call is using its link".into()).into())
            }
        }
    }

    /// Runs `f` on the open board.
    fn with_board<T>(&self, f: impl FnOnce(&mut Board) -> PyResult<T>) -> PyResult<T> {
        let mut session = self.session()?;
        let board = session.board.as_mut().ok_or_else(closed)?;
        f(board)
    }

    /// Sends `command` and expects `Done`, the GIL released.
    fn command(&self, py: Python<'_>, command: Command, what: &str) -> PyResult<()> {
        self.with_board(|b| {
            Ok(py
                .detach(|| b.command(command, what))
                .map_err(Error::from)?)
        })
    }
}

/// A duration argument in s: finite, positive, at most an hour.
fn seconds(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Duration> {
    let s = crate::convert::number(what, obj)?;
    if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
        return Err(crate::convert::value_error(format!(
            "{what}: must be in (0, 3600] s, got {s}"
        )));
    }
    Ok(Duration::from_secs_f64(s))
}

#[pymethods]
impl PyBoard {
    #[new]
    #[pyo3(signature = (port, baud=None, timeout=None))]
    fn py_new(
        py: Python<'_>,
        port: &Bound<'_, PyAny>,
        baud: Option<&Bound<'_, PyAny>>,
        timeout: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let port = crate::convert::string("port", port)?;
        let baud = match baud.filter(|b| !b.is_none()) {
            Some(b) => crate::convert::integer("baud", b, 1, i128::from(u32::MAX))? as u32,
            None => Board::BAUD,
        };
        let timeout = match timeout.filter(|t| !t.is_none()) {
            Some(t) => seconds("timeout", t)?,
            None => twinworm_link::host::Client::TIMEOUT,
        };
        let mut board = py
            .detach(|| Board::connect(&port, baud))
            .map_err(Error::from)?;
        board.client().timeout = timeout;
        let interrupt = Arc::new(AtomicBool::new(false));
        board.set_interrupt(Some(Arc::clone(&interrupt)));
        Ok(Self {
            port,
            info: *board.client().info(),
            interrupt,
            session: Mutex::new(Session {
                board: Some(board),
                table: Check::None,
                plant: None,
                model: None,
            }),
        })
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// Closes the link, also when the block raised (the exception goes on).
    #[pyo3(signature = (*_args))]
    fn __exit__(&self, py: Python<'_>, _args: &Bound<'_, PyTuple>) -> PyResult<bool> {
        self.close(py)?;
        Ok(false)
    }

    /// Closes the link (its heartbeat stops: a job still running on the board is stopped by
    /// the board's link watchdog). Closing twice is harmless.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        let board = self.session()?.board.take();
        py.detach(|| drop(board));
        Ok(())
    }

    /// Whether the link is closed.
    #[getter]
    fn closed(&self) -> PyResult<bool> {
        Ok(self.session()?.board.is_none())
    }

    /// The port it was opened on.
    #[getter]
    fn port(&self) -> &str {
        &self.port
    }

    /// What the board said it is in the handshake: ``firmware`` (name and version),
    /// ``protocol`` and ``interface`` (the link's version and interface hash) and
    /// ``capabilities`` (``float``, ``period`` s, ``counts_per_rev``, ``motor_counts_per_rev``
    /// (0: no motor encoder), ``torque_limit`` N·m, ``simulated``, ``sample_capacity``).
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        values::info_to_py(py, &self.info)
    }

    /// How long one request waits for its answer, s.
    #[getter]
    fn timeout(&self) -> PyResult<f64> {
        self.with_board(|b| Ok(b.client().timeout.as_secs_f64()))
    }

    #[setter]
    fn set_timeout(&self, timeout: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = seconds("timeout", timeout)?;
        self.with_board(|b| {
            b.client().timeout = t;
            Ok(())
        })
    }

    /// The board's state now: ``state`` (``"idle"``, ``"running"``) and ``job``, ``fault``
    /// (``None``, or the latched ``{"fault", "message", "at"}``: ``clear_fault()`` re-arms),
    /// ``link`` (frames received and rejected: ``crc_errors``, ``malformed``, ``oversized``,
    /// ``undecodable``; ``unsent``), ``samples_dropped``, ``settings`` (where those in force
    /// come from: ``"defaults"``, ``"flash"``, ``"host"``), ``ticks`` (periods since boot).
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s =
            self.with_board(|b| Ok(py.detach(|| b.client().status()).map_err(Error::from)?))?;
        values::status_to_py(py, &s)
    }

    /// The settings in force, in the serde form of the Rust ``Settings`` (its floats the
    /// board's ``f32`` values): ``controller`` (``{"Fuzzy2": {...}}`` and its tuning),
    /// ``gain_limit`` (``Kp_max/Kp0``), ``limits``, ``monitor``, ``crosscheck``,
    /// ``watchdog_ms``. Setting it uploads new settings (in RAM: :meth:`save` commits them),
    /// validated on the board: a field out of its domain is refused with its name
    /// (``BoardError``) and the board keeps the old settings.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s =
            self.with_board(|b| Ok(py.detach(|| b.client().settings()).map_err(Error::from)?))?;
        values::settings_to_py(py, &s)
    }

    #[setter]
    fn set_settings(&self, py: Python<'_>, settings: &Bound<'_, PyAny>) -> PyResult<()> {
        let s = values::settings_from_py(settings)?;
        self.command(py, Command::SetSettings(s), "uploading the settings")
    }

    /// Designs the board's settings for the identified ``model`` (a :class:`Model`, or the
    /// path of a model file) as ``twinworm board configure --model`` does, and uploads them
    /// (in RAM: :meth:`save` commits them): ``controller`` (``"fuzzy2"`` default, ``"fuzzy1"``,
    /// ``"pd"``, ``"pdf"``) on the model's inertia and friction, the gain bound made safe on
    /// the identified chain, the fault monitor on the model's bounds; ``compliance_filter``
    /// ``None`` (default) for the laboratory's choice (the lag where the identified drive
    /// limits the gain), or ``"none"``, ``"lag"``, ``"notch"``. Later ``run_table(board)``
    /// designs from this model.
    ///
    /// Returns what was chosen and why: ``controller``, ``compliance_filter``, ``reason`` (a
    /// sentence), ``kp0`` (N·m/rad), ``gain_limit`` (``Kp_max/Kp0``), ``critical`` and
    /// ``critical_filtered`` (the sampled loop's critical gain without and with the filter,
    /// ``Kp/Kp0``, ``None`` if unbounded), ``plant`` (``"rigid"``, ``"compliant"``) and the
    /// ``settings`` uploaded.
    ///
    /// Raises:
    ///     ValueError: a bad argument or a model that makes no valid design.
    ///     BoardError: the board refused the settings (the field named) or the link failed.
    #[pyo3(signature = (model, controller=None, compliance_filter=None))]
    fn configure<'py>(
        &self,
        py: Python<'py>,
        model: &Bound<'py, PyAny>,
        controller: Option<&Bound<'py, PyAny>>,
        compliance_filter: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = model_arg(model)?;
        let kind = match controller.filter(|c| !c.is_none()) {
            Some(c) => run::controller_kind(c)?,
            None => twinworm_lab::experiment::ControllerKind::Fuzzy2,
        };
        let filter = filter_arg(compliance_filter)?;
        let mut session = self.session()?;
        let base = session.plant.as_ref().map_or(Params::DEFAULT, |p| p.params);
        let design = lab_board::design(&model, &base, &Controllers::default(), filter)
            .map_err(Error::from)?;
        let board = session.board.as_mut().ok_or_else(closed)?;
        let settings = py.detach(|| -> Result<Settings, Error> {
            // The design says nothing about the link: the board's watchdog time stays
            // what it is (a user may have set it for a slower link).
            let current = board.client().settings()?;
            let settings = Settings {
                watchdog_ms: current.watchdog_ms,
                ..design.settings(kind, None)
            };
            board.command(Command::SetSettings(settings), "uploading the settings")?;
            Ok(settings)
        })?;
        session.model = Some(model);
        let d = PyDict::new(py);
        d.set_item("controller", kind.name())?;
        d.set_item(
            "compliance_filter",
            match design.filter {
                ComplianceFilter::None => "none",
                ComplianceFilter::Notch => "notch",
                ComplianceFilter::Lag => "lag",
            },
        )?;
        d.set_item("reason", &design.reason)?;
        d.set_item("kp0", design.designed.controllers.pd.kp0())?;
        d.set_item("gain_limit", design.gain_limit)?;
        d.set_item("critical", design.critical)?;
        d.set_item("critical_filtered", design.critical_filtered)?;
        d.set_item("plant", design.plant.name())?;
        d.set_item("settings", values::settings_to_py(py, &settings)?)?;
        Ok(d)
    }

    /// Commits the settings in force to the board's flash (refused while a job runs).
    fn save(&self, py: Python<'_>) -> PyResult<()> {
        self.command(py, Command::SaveSettings, "saving the settings to flash")
    }

    /// Clears a latched fault (a link-lost watchdog, a supervisor fault): the board re-arms.
    fn clear_fault(&self, py: Python<'_>) -> PyResult<()> {
        self.command(py, Command::ClearFault, "clearing the latched fault")
    }

    /// Opens the same port again and shakes hands (after the board was reset, or the link was
    /// lost).
    fn reconnect(&self, py: Python<'_>) -> PyResult<()> {
        self.with_board(|b| Ok(py.detach(|| b.client().reconnect()).map_err(Error::from)?))
    }

    /// One supervised move of the configured controller from where the table is, to
    /// ``target_deg`` (degrees of the wheel) within ``window`` s (default 1.5), as ``twinworm
    /// board move`` runs it. Returns its summary: ``target_counts``, ``final_counts``,
    /// ``final_error`` (counts), ``settling_time`` (s or ``None``), ``overshoot``,
    /// ``limit_cycle``, ``final_kp``, ``fault``, ``fault_time``, ``ticks``, ``end`` (how the
    /// job ended) and ``hash`` (the trajectory hash). A fault the supervisor caught stays
    /// latched: :meth:`clear_fault` re-arms.
    #[pyo3(name = "move", signature = (target_deg, window=None))]
    fn move_to<'py>(
        &self,
        py: Python<'py>,
        target_deg: &Bound<'py, PyAny>,
        window: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let target = crate::convert::number("target_deg", target_deg)?;
        let window = match window.filter(|w| !w.is_none()) {
            Some(w) => crate::convert::number("window", w)?,
            None => 1.5,
        };
        run::move_from_here(py, self, target, window)
    }

    /// Puts a simulated board (``info["capabilities"]["simulated"]``) on a fresh table:
    /// ``"rigid"`` (the default parameters), ``"compliant"`` (the default compliant drive) or
    /// a ``Plant`` (Karnopp friction), seeded with ``seed`` (default 1), at rest at 0. From
    /// then on every move of :func:`simulate` and :func:`run_table` on this board is checked
    /// bit for bit against the same move on the same table in this process (a difference
    /// raises ``BoardError``), and ``identify`` reads the motor encoder on the compliant
    /// drive only.
    ///
    /// Raises:
    ///     BoardError: a board that drives real hardware (it has no table to select), or
    ///         the board refused the parameters.
    ///     ValueError: a bad argument.
    #[pyo3(signature = (plant, seed=None))]
    fn select_plant(
        &self,
        py: Python<'_>,
        plant: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let seed = match seed.filter(|s| !s.is_none()) {
            Some(s) => crate::convert::integer("seed", s, 0, i128::from(u64::MAX))? as u64,
            None => 1,
        };
        let chosen = plant_arg(plant)?;
        let table = match chosen.compliant_params() {
            Some(p) => Check::Compliant(p),
            None => Check::Rigid(chosen.params),
        };
        let mut session = self.session()?;
        let board = session.board.as_mut().ok_or_else(closed)?;
        py.detach(|| board.select_table(table, seed))
            .map_err(Error::from)?;
        session.table = table;
        session.plant = Some(chosen);
        Ok(())
    }

    /// The simulated table this host put the board on (:meth:`select_plant`), or ``None``.
    #[getter]
    fn plant(&self) -> PyResult<Option<PyPlant>> {
        Ok(self.session()?.plant.clone())
    }

    fn __repr__(&self) -> String {
        let open = match self.session.try_lock() {
            Ok(s) if s.board.is_none() => "closed",
            _ => "open",
        };
        format!(
            "Board({:?}, {}, {}, {open})",
            self.port,
            self.info.firmware_name(),
            if self.info.capabilities.simulated {
                "simulated"
            } else {
                "real hardware"
            }
        )
    }

    /// A board holds a live link: it does not pickle.
    fn __reduce__(&self) -> PyResult<()> {
        Err(PyTypeError::new_err(
            "a Board holds a live link to a board and cannot be pickled; open one in each \
             process instead",
        ))
    }
}

/// `model=`: a `pytwinworm.Model` (its `to_toml()`) or the path of a model file.
fn model_arg(obj: &Bound<'_, PyAny>) -> PyResult<IdentifiedModel> {
    if let Ok(text) = obj
        .call_method0("to_toml")
        .and_then(|t| t.extract::<String>())
    {
        return Ok(IdentifiedModel::from_toml_str(&text).map_err(Error::from)?);
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        crate::convert::value_error(format!(
            "model: expected a pytwinworm.Model or the path of a model file, got {}",
            crate::convert::type_name(obj)
        ))
    })?;
    Ok(IdentifiedModel::load(&path).map_err(Error::from)?)
}

/// `compliance_filter=`: `None` for the laboratory's choice, or a filter by name.
pub fn filter_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<ComplianceFilter>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let names = ["none", "notch", "lag"];
    Ok(Some(
        match crate::convert::choice("compliance_filter", obj, &names)? {
            0 => ComplianceFilter::None,
            1 => ComplianceFilter::Notch,
            _ => ComplianceFilter::Lag,
        },
    ))
}

/// `plant=` of `select_plant`: `"rigid"`, `"compliant"` or a Karnopp `Plant`.
fn plant_arg(obj: &Bound<'_, PyAny>) -> PyResult<PyPlant> {
    if let Ok(p) = obj.cast::<PyPlant>() {
        let p = p.get();
        if p.model
            != crate::plant::Model::Friction(twinworm_lab::experiment::FrictionModel::Karnopp)
        {
            return Err(crate::convert::value_error(format!(
                "plant: a simulated board's table has Karnopp friction, got model={:?}",
                p.model.name()
            )));
        }
        return Ok(p.clone());
    }
    let params = Params::DEFAULT;
    match crate::convert::choice("plant", obj, &["rigid", "compliant"])? {
        0 => PyPlant::new_checked(params, crate::plant::Model::default()),
        _ => PyPlant::with_drive_checked(
            params,
            crate::plant::Model::default(),
            Some(compliant::Params::DEFAULT.drive),
        ),
    }
}
