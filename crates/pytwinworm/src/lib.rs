//! Python bindings of twinworm.
//!
//! This crate will become the native module `pytwinworm._pytwinworm` of the maturin package
//! `pytwinworm` (pyo3 + numpy, abi3): the fuzzy engine, the plant, the controllers, the Table 1
//! experiment and telemetry reading, with numpy arrays in and out. Until then it only
//! re-exports the engine so that the crate boundary exists.

pub use twinworm_fuzzy as fuzzy;
