//! The one float trait the controllers are generic over: `twinworm_fuzzy::Real`, re-exported so
//! that `twinworm_control::Real` keeps naming it (`sqrt`/`exp` through `libm`, `of`,
//! `of_counts`, `to_f64`, and the compare-and-select `at_most`/`at_least`/`within`/
//! `sign_or_zero`).

pub use twinworm_fuzzy::Real;
