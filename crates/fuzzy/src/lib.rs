//! # twinworm-fuzzy
//!
//! `no_std`, allocation-free, panic-free Mamdani fuzzy inference with an **exact** centroid,
//! generic over `f32` and `f64`. It carries the fuzzy rule bases of *A Fuzzy Adjustable
//! Controller for an Antibacklash Twin Worm Index Mechanism* ([`paper`]) and runs the same on a
//! host and on a Cortex-M4F.
//!
//! ## Method
//!
//! * **Memberships** ([`Term`], [`Triangle`], [`Trapezoid`]): piecewise-linear, validated at
//!   construction; shoulders (`a == b`, `b == c`) are exactly `1` at their edge peak.
//! * **Fuzzification** ([`Variable`]): inputs are clamped into the universe `[lo, hi]`; a NaN
//!   input has membership `0` in every term, so no rule using it fires.
//! * **Rules** ([`RuleTable1`], [`RuleTable2`], [`RuleList`]): the strength of rule `r` is
//!   `s_r = w_r · AND_k μ_k(x_k)`, with AND = min (default) or product ([`And`]).
//! * **Implication and aggregation**: min and max, so output term `j` is clipped at
//!   `h_j = max_{r → j} s_r` and the output set is `μ(y) = max_j min(h_j, μ_j(y))`.
//! * **Defuzzification** ([`Defuzzifier`]): the centroid `ȳ = ∫ y μ(y) dy / ∫ μ(y) dy` over the
//!   output universe, computed *exactly* by splitting `μ` into linear pieces (at the vertices, the
//!   clip points and the crossings of clipped terms) and integrating each in closed form, area
//!   `h (f1 + f2)/2` and moment `h (y1 (2 f1 + f2) + y2 (f1 + 2 f2))/6`. A sampled centroid
//!   (N points, the MATLAB/scikit-fuzzy convention) and a weighted average of term centroids are
//!   options.
//! * **No rule fired**: the result is `None`, or a configured fallback ([`Config::fallback`]);
//!   never NaN and never a silent mid-range value.
//!
//! Shapes live in types (term and rule counts are const generics), values at run time.
//!
//! ## One engine, fixed or run-time sizes
//!
//! Every system compiles its rules the same way, grouped by consequent, and one loop aggregates
//! them ([`engine`]). A rule list is compiled into an [`engine::RuleBaseInner`] over a storage
//! type, as heapless's `VecInner<T, S>` is: arrays sized by const generics
//! ([`engine::RuleBase`], what a [`MamdaniN`] holds), a borrowed view
//! ([`engine::RuleBaseView`]), or containers the caller brings ([`engine::RuleBaseIn`], for
//! systems sized at run time; the Python bindings keep them in `Vec`s). The crate itself
//! never allocates and has no `alloc` feature.
//!
//! ## General systems
//!
//! What the usual file formats describe (OR/NOT/hedges, any t-/s-norm, product implication,
//! several outputs, Takagi–Sugeno outputs, bisector and maxima, smooth membership shapes) is
//! the separate [`fis`] engine: a size-erased system over borrowed tables, exact on
//! piecewise-linear sets, closed forms in `erf` on sets of Gaussians and adaptive-quadrature
//! accurate on other smooth ones, equally
//! allocation-free. The `twinworm-fuzzy-io` crate reads and writes the files.
//!
//! ## Names
//!
//! The rule tables are [`RuleTable1`] and [`RuleTable2`] (one and two inputs), so that "table"
//! alone never competes with the paper's Table 1, the experiment of `twinworm-lab`.
//!
//! ## Features
//!
//! * `serde`: `Serialize`/`Deserialize` for [`Config`], [`And`], [`Defuzzifier`] and the
//!   membership terms ([`Term`], [`Triangle`], [`Trapezoid`] as their parameter tuples,
//!   validated when read). `no_std`, like the rest of the crate.
//! * `simd-dispatch`: [`paper::Fixed2::evaluate_batch`] (and so
//!   [`paper::TwoInput::evaluate_batch`]) also built for x86-64 with AVX2, that build chosen at
//!   run time where the CPU has it; the same bits. Links `std` for the CPU check.
//!
//! ## Cost and accuracy
//!
//! Systems are compiled when built: rules are grouped by consequent, output terms no rule
//! concludes are left out of the centroid, and all slopes are stored as reciprocals. An
//! evaluation of the paper's two-input system then has no branch on the data and one division;
//! it takes about 40 ns in `f64` on a 2-core x86-64 server (`cargo bench --bench latency`),
//! and uses compare-and-select instead of `f32::min`/`max`, which on a Cortex-M4F are calls to
//! `fminf`/`fmaxf`. The exact centroid agrees with an independent `2^20`-cell integral to better
//! than `1e-14`; `f32` agrees with `f64` to about `2e-7`.
//!
//! ## Example
//!
//! ```
//! use twinworm_fuzzy::{Config, Mamdani2, RuleTable2, Term, Variable};
//!
//! let tri = Term::<f64>::triangle;
//! let error = Variable::new(0.0, 1.0, [tri(0.0, 0.0, 0.5)?, tri(0.0, 0.5, 1.0)?, tri(0.5, 1.0, 1.0)?])?;
//! let velocity = Variable::new(-1.0, 1.0, [tri(-1.0, -1.0, 0.0)?, tri(-1.0, 0.0, 1.0)?, tri(0.0, 1.0, 1.0)?])?;
//! let gain = Variable::new(0.0, 1.0, [tri(0.0, 0.0, 0.5)?, tri(0.0, 0.5, 1.0)?, tri(0.5, 1.0, 1.0)?])?;
//! // Rows: error small/medium/large; columns: velocity negative/zero/positive.
//! let rules = RuleTable2::new([
//!     [Some(2), Some(2), None],
//!     [Some(1), Some(1), Some(0)],
//!     [None, Some(0), Some(0)],
//! ]);
//! let fuzzy = Mamdani2::new(error, velocity, gain, rules, Config::default())?;
//! let dkp = fuzzy.evaluate(0.5, 0.0).ok_or("no rule fired")?;
//! assert!((dkp - 0.5).abs() < 1e-15);
//! assert_eq!(fuzzy.evaluate(0.0, 1.0), None);
//! let trace = fuzzy.trace(0.25, -0.5); // firing strengths and clip levels for a log
//! assert_eq!(trace.levels, [0.0, 0.5, 0.5]);
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```
//!
//! The paper's systems are one call away: [`paper::two_input`] and [`paper::one_input`].
#![cfg_attr(not(test), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]

// The run-time CPU check of `simd-dispatch` (multiversion's generated code names `std`).
#[cfg(all(feature = "simd-dispatch", not(test)))]
extern crate std;

mod centroid;
pub mod defuzz;
pub mod engine;
pub mod fis;
mod mamdani1;
mod mamdani2;
mod mamdani_n;
pub mod membership;
pub mod paper;
mod real;
pub mod rules;
#[cfg(all(test, feature = "serde"))]
mod serde_tests;
pub mod system;
#[cfg(test)]
mod testing;
pub mod variable;

pub use defuzz::{Defuzzifier, Output};
pub use mamdani_n::{MamdaniN, TraceN};
pub use mamdani1::{Mamdani1, Trace1};
pub use mamdani2::{Mamdani2, Trace2};
pub use membership::{Error as MembershipError, Membership, Term, Trapezoid, Triangle};
pub use real::Real;
pub use rules::{Rule, RuleList, RuleTable1, RuleTable2, TermIndex};
pub use system::{And, Config, Error as SystemError};
pub use variable::{Error as VariableError, Variable, max_universe};
