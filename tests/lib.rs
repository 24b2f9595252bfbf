//! Integration tests: the paper's claims, and those of `docs/design.md`, checked on the simulator
//! and, over its link, on the QEMU board (`board`).
//!
//! One test crate (`tests/lib.rs` plus modules), so the simulator and the controllers are
//! compiled once for all of them.

mod board;
mod common;
mod determinism;
mod docs;
mod fault_monitor;
mod faults;
mod firmware;
mod fuzzy2_claims;
mod fuzzy_files;
mod golden;
mod identify;
mod pd_claims;
mod properties;
mod reliability;
mod telemetry;
