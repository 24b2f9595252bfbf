//! # twinworm-lab
//!
//! The host laboratory of twinworm: everything that runs the controllers of
//! `twinworm-control` on the simulator of `twinworm-plant` to answer a question, and needs
//! `std` to do it.
//!
//! - [`defaults`]: the one default Table 1 run and design rule of the CLI and Python;
//! - [`design_sweep`]: design sweeps, Table 1 per design of named parameters, in parallel;
//! - [`experiment`]: the paper's Table 1 (position classes, repeated moves, statistics, PDF
//!   tuned at one position), each move run by the one protocol of `twinworm_control::sim::Move`;
//! - [`identify`]: system identification through the `Hardware` trait (inertia, friction
//!   profiles), on the simulator or on a board;
//! - [`model`]: the identified model as a TOML file;
//! - [`rig`]: where a job runs: in this process, or on a board through the link;
//! - [`board`]: the laboratory on a real table, through its board;
//! - [`limits`]: the valid range of every numeric parameter, shared by the CLI and Python;
//! - [`log`]: MCAP records of a run (its configuration, a whole Table 1) on top of the
//!   experiment-agnostic `twinworm-mcap`;
//! - [`sensitivity`]: the sensitivity of Table 1 to the plant, against the paper's figures
//!   (`twinworm sweep`);
//! - [`stability`]: the sampled closed loop's stability limit of `Kp` on the rigid wheel and
//!   the compliant drive (the fuzzy controllers' gain bound).
//!
//! Dependencies run one way: `lab → mcap → control → {fuzzy, plant}`; nothing here is needed
//! on a board.
//!
//! ```
//! use twinworm_lab::experiment::{self, Controllers, Protocol};
//! use twinworm_plant::Params;
//!
//! let protocol = Protocol { targets_per_class: 1, repeats: 1, ..Protocol::default() };
//! let table = experiment::run_table(&Params::default(), &Controllers::default(), &protocol, &|| ())?;
//! assert_eq!(table.rows.len(), 12); // 3 classes × 4 controllers
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod board;
pub mod defaults;
pub mod design_sweep;
pub mod experiment;
pub mod identify;
pub mod limits;
pub mod log;
pub mod model;
pub mod rig;
pub mod sensitivity;
pub mod stability;
