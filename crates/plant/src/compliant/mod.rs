//! A compliant three-body model of the drive (placeholder docs, expanded below).

mod chain;
mod events;
mod expm;
mod params;
mod plant;

pub use params::{Drive, Params};
pub use plant::{Clutch, Measurement, Plant};

#[cfg(test)]
mod tests;
