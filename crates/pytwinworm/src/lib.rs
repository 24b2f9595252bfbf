//! Python bindings of twinworm: the native module `pytwinworm._pytwinworm`.
//!
//! The maturin package `pytwinworm` (see `pyproject.toml` and `python/pytwinworm/`) wraps this
//! module in a pure-Python package. Each file keeps its logic in plain Rust functions and types,
//! with thin `#[pyclass]`/`#[pyfunction]` wrappers on top:
//!
//! - [`fuzzy`]: `Mamdani` systems of any size over the const-generic engine of
//!   `twinworm-fuzzy`, and the paper's two rule bases (which run `twinworm_fuzzy::paper`);
//! - [`plant`]: `Plant`, every parameter of `twinworm-plant` by keyword, and the friction model;
//!   `Plant(compliant=True, ...)` the compliant drive, with the `compliant::Drive` keywords;
//! - [`control`]: the controller configurations `PD`, `Fuzzy1`, `Fuzzy2`, `PDF`;
//! - [`sim`]: one simulated move, every tick recorded (`simulate`), on the rigid plant or the
//!   compliant drive (its rotor, worms and spring torques too);
//! - [`experiment`]: the paper's Table 1 (`run_table`);
//! - [`sweep`]: the lab's sensitivity study of Table 1 to PDF's pole and the drive's physics
//!   (`paper_sweep`);
//! - [`telemetry`]: MCAP logs (`read_mcap`, the `mcap=` option of `simulate`/`run_table`);
//! - [`identify`]: system identification on the simulator and the model file;
//! - [`board`]: `Board`, a board through its link, which `simulate`, `identify` and
//!   `run_table` take wherever they take a `Plant`;
//! - [`limits`]: the laboratory's parameter ranges (`parameter_limits`), as the CLI checks them;
//! - [`convert`]: argument conversion; every bad argument is a `ValueError` naming it, every
//!   string option read by one rule ([`convert::choice`]);
//! - [`error`]: the one error type, [`error::Error`], and its mapping to Python exceptions.
//!
//! Long calls (`evaluate_many`, `simulate`, `run_table`, `paper_sweep`, everything a board
//! does) release the GIL. No
//! code path panics on bad input: everything is checked and reported as `ValueError` first.
//! The references the tests compare the bindings with are in the submodule `_testing`, not
//! among the module's names (`pytwinworm._testing` reads them).
//!
//! Build it with `pip install ./crates/pytwinworm`; `scripts/python-test` runs its tests.

pub mod board;
pub mod control;
pub mod convert;
pub mod error;
pub mod experiment;
pub mod fuzzy;
pub mod identify;
pub mod limits;
pub mod plant;
pub mod sim;
pub mod sweep;
pub mod telemetry;

use pyo3::prelude::*;

/// The native module; `pytwinworm/__init__.py` re-exports it.
#[pymodule]
mod _pytwinworm {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::fuzzy::{PyMamdani, paper_one_input, paper_two_input};

    #[pymodule_export]
    use crate::fuzzy::file::{PyFuzzySystem, load_fuzzy};

    #[pymodule_export]
    use crate::plant::PyPlant;

    #[pymodule_export]
    use crate::board::PyBoard;

    #[pymodule_export]
    use crate::convert::choose;

    #[pymodule_export]
    use crate::control::{PyFuzzy1, PyFuzzy2, PyPd, PyPdf};

    #[pymodule_export]
    use crate::sim::{simulate_columns, write_torque_probe};

    #[pymodule_export]
    use crate::experiment::{
        PyTableData, paper_table, render_side_by_side, run_table_py, tables_from_json,
    };

    #[pymodule_export]
    use crate::sweep::{paper_sweep, sweep_axes, sweep_paper_ranges};

    #[pymodule_export]
    use crate::telemetry::read_mcap_columns;

    #[pymodule_export]
    use crate::limits::parameter_limits;

    #[pymodule_export]
    use crate::identify::{
        identify_mcap_py, identify_py, model_dict, model_of_plant, model_to_plant, save_model_file,
    };

    /// Test support: the Rust computations the tests compare the bindings with.
    #[pymodule]
    mod _testing {
        #[pymodule_export]
        use crate::fuzzy::{reference_paper_one_input, reference_paper_two_input};

        #[pymodule_export]
        use crate::experiment::reference_run_move;

        #[pymodule_export]
        use crate::sweep::reference_sweep;

        #[pymodule_export]
        use crate::plant::plant_serde_fields;

        #[pymodule_export]
        use crate::board::serve::serve_board;
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        use twinworm_control::sim::PositionClass;
        use twinworm_lab::experiment::ControllerKind;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("BoardError", m.py().get_type::<crate::error::BoardError>())?;
        // The names the Python package shares (`pytwinworm.vocabulary`), in table order, from
        // the crates that define them.
        m.add(
            "TABLE_STATS",
            twinworm_lab::design_sweep::STATS_ORDER.to_vec(),
        )?;
        m.add(
            "POSITION_CLASSES",
            PositionClass::ALL.map(PositionClass::name),
        )?;
        m.add("CONTROLLERS", ControllerKind::ALL.map(ControllerKind::name))?;
        let plants = twinworm_lab::defaults::DEFAULT_PLANTS.map(|p| p.name());
        m.add("PLANTS", plants)?;
        let designs = [
            twinworm_lab::defaults::DesignSource::Identified,
            twinworm_lab::defaults::DesignSource::TrueModel,
        ];
        m.add("DESIGNS", designs.map(|d| d.name()))?;
        Ok(())
    }
}
