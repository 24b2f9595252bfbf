//! The sampled closed-loop stability limit of `Kp` for the PD law, on the rigid wheel and on
//! the linear compliant drive.
//!
//! The fuzzy controllers raise `Kp` (with `Kd = 2ζ·√(J·Kp)` following it) up to
//! `kp_max_ratio·Kp0`. `twinworm_control::pd` checks that bound against the rigid wheel only;
//! the compliant drive of `twinworm_plant::compliant` goes unstable at a small fraction of it.
//! This module computes the bound on either model, exactly for the linear sampled loop.
//!
//! ```
//! use twinworm_control::pd;
//! use twinworm_lab::stability::{self, ChainModel};
//! use twinworm_plant::compliant;
//!
//! let pd = pd::Config::<f64>::default(); // J = 1.62 kg·m², ωn = 100 rad/s, ζ = 1, T = 1 ms
//! let rigid = stability::critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
//! let drive = ChainModel::compliant(&compliant::Params::default());
//! let compliant = stability::critical_kp_ratio(&drive, &pd).unwrap();
//! assert!((49.0..49.5).contains(&rigid)); // the Jury bound of `pd::is_discrete_stable`
//! assert!(compliant < rigid / 4.0);
//! let safe = stability::safe_kp_max_ratio(&drive, &pd).unwrap();
//! assert_eq!(safe, stability::GAIN_MARGIN * compliant);
//! ```
//!
//! # Plant
//!
//! SI at the wheel (rad, rad/s, N·m, kg·m², s). [`ChainModel::Rigid`]: `J·θ'' = u`.
//! [`ChainModel::Compliant`]: the chain of the compliant plant with its nonlinear parts
//! removed (no friction, clutch engaged, no dead band, no cogging or amplifier offset, no
//! torque limit), six states `x = (θ_r, θ_k, θ_w, ω_r, ω_k, ω_w)`:
//!
//! ```text
//! J_r ω_r' = u − T₁
//! J_k ω_k' = T₁ − T₂ − B·ω_k
//! J_w ω_w' = T₂                       J_w = J − J_r − J_k
//! T₁ = k₁(θ_r − θ_k) + c₁(ω_r − ω_k),  T₂ = k₂(θ_k − θ_w) + c₂(ω_k − ω_w)
//! y  = θ_w
//! ```
//!
//! `(c₁, c₂)` are [`compliant::Params::damping`](twinworm_plant::compliant::Params::damping),
//! `B` the rigid parameters' viscous term (0 by default); the friction profiles, shares, dead band, actuator and encoder of the
//! parameters are not used. The bound is that of the linear chain about a sliding, engaged
//! operating point; stick-slip and the handover rattle are outside it.
//!
//! # Sampled loop
//!
//! The loop period `T` is the controller's (`pd.axis.period`). `u` is held over each period
//! (zero-order hold), so `x_{k+1} = Φ·x_k + Γ·u_k` exactly, with
//! `[[Φ, Γ], [0, 1]] = exp([[A, B], [0, 0]]·T)`. The matrix exponential is taken in
//! coordinates scaled by the period (angles in rad, velocities as `ω·T`, the input as
//! `u·T²/J`), where every entry is of order `k·T²/J` or less; the eigenvalues do not depend on
//! the scaling.
//!
//! The controller is the exact discrete law of `twinworm_control::pd` as the runner applies it
//! each tick (read, compute, write, hold), without encoder quantisation and at target `r = 0`:
//!
//! ```text
//! e_k  = r − y_k
//! ω̂_k  = ω̂_{k−1} + β((y_k − y_{k−1})/T − ω̂_{k−1}),  β = 1 − e^{−T/τ} (τ = velocity_filter_tau; β = 1 for τ = 0)
//! u_k  = Kp·e_k − Kd·ω̂_k,  Kd = 2ζ·√(J_design·Kp)   applied over [kT, (k+1)T)
//! ```
//!
//! The closed loop's state is `z_k = (x_k, y_{k−1}, ω̂_{k−1})`; `z_{k+1} = M(Kp)·z_k`, and the
//! loop is stable when the spectral radius of `M` is below 1. `J_design` and `ζ` are the
//! controller's (`pd.inertia`, `pd.zeta`), `Kp0 = pd.kp0()`; the plant's inertias are the
//! model's, so a mismatched design is analysed as it would run.
//!
//! # The critical ratio
//!
//! [`critical_kp_ratio`] scans `Kp/Kp0` on a geometric grid (8 points per octave) from
//! `1e-4` to `1e6`, takes the first stable point, and bisects between it and the next
//! unstable grid point for spectral radius 1 (to a relative 1e-10). It is the upper edge of
//! the first stable interval: a stable window above an unstable one is not reported, and an
//! unstable window narrower than a grid step (9 %) could be missed.
//!
//! # Margin
//!
//! [`safe_kp_max_ratio`] is [`GAIN_MARGIN`]` = 0.5` times the critical ratio: a 6 dB gain
//! margin, the textbook minimum for a loop whose plant is known only approximately. Here:
//! the model has no computation delay (a real board writes the torque some fraction of a
//! period after reading, which lowers the bound), the fuzzy controllers vary `Kp` in time,
//! which a frozen-gain eigenvalue test does not cover, and the stiffnesses and damping are
//! engineering estimates. The margin covers an error of a factor 2 in the bound, which the
//! mesh stiffness alone uses up: the critical ratio falls steeply with `k₂` (4.0 at
//! `k₂ = 0.7e6`, 25 % below the default's estimate, against the safe 4.66 of the default).
//! Nor does it cover the documented ranges of the drive: over them the critical ratio of the
//! default design spans about 1.2 (`k₁ = 1e6`) to 25 (`k₂ = 3e6`), so the bound is only as
//! good as the stiffnesses it is computed from, which are worth identifying. At the safe gain of the default drive the spectral radius is 0.908, below its 0.930 at `Kp0`
//! (where the slow, rigid-like poles dominate).
//!
//! # Filters in the loop
//!
//! [`Compensation`] adds second-order sections (`twinworm_control::filter::Coefficients`,
//! the sections `twinworm_control::filter::Biquad` runs) on the velocity estimate or on the
//! torque command; [`SampledLoop::closed_loop_compensated`] appends their states to `z`,
//! and [`critical_kp_ratio`] includes a configured `pd.torque_filter`. On the default
//! compliant drive (first mode `ω₁` ≈ 1884 rad/s, [`ChainModel::modes`]) the plain loop
//! goes unstable at 9.31·Kp0 through a pole near 1411 rad/s, between the loop's crossover
//! and the mode, not at the mode itself; hence what the survey finds (the example
//! `stability_survey` of this crate, `cargo run -p twinworm-lab --release --example
//! stability_survey`): a notch at `ω₁` (ζ_p 0.5, full depth) only reaches 13.3 (best over
//! frequency, width and depth ≈ 13.9, on either path), a first-order velocity low-pass 17.2
//! (τ = 1 ms), a second-order low-pass ≤ 12.3, a lag on the derivative path ≤ 28, and a lag
//! on the torque command, `(s/ω_z + 1)/(s/ω_p + 1)` with `ω_z = ω₁/4`,
//! `ω_p = ω_z/3`, 65.3: it keeps `Kp` at DC (the stiffness against friction) and cuts the
//! loop gain at and above the mode to a third.
//!
//! One concern per file: `chain` (the linear plant, [`ChainModel`]), `sampled` (the sampled
//! PD loop and the scan for its critical gain, [`SampledLoop`]) and `compensation` (filters in
//! the loop, [`Compensation`]).

mod chain;
mod compensation;
mod sampled;
#[cfg(test)]
mod tests;

pub use chain::ChainModel;
pub use compensation::Compensation;
pub use sampled::SampledLoop;

use twinworm_control::pd;

/// `Kp / Kp0` margin of [`safe_kp_max_ratio`]: 0.5, a 6 dB gain margin (see the module docs).
pub const GAIN_MARGIN: f64 = 0.5;

/// The critical `Kp / Kp0` of the PD law of `pd` on `design`: the spectral radius of the
/// sampled closed loop reaches 1 there (see the module docs). `None` if an input is invalid
/// or no stable-to-unstable edge lies in `[1e-4, 1e6]`. A `pd.torque_filter` is in the
/// loop ([`Compensation::of_pd`]); without one this is the plain law of the module docs.
pub fn critical_kp_ratio(design: &ChainModel, pd: &pd::Config<f64>) -> Option<f64> {
    let lp = SampledLoop::new(design, pd)?;
    match pd.torque_filter {
        None => lp.critical_kp_ratio(),
        Some(_) => lp.critical_kp_ratio_compensated(&Compensation::of_pd(pd)),
    }
}

/// The safe `kp_max_ratio`: [`GAIN_MARGIN`] × [`critical_kp_ratio`] (6 dB). `None` as for
/// [`critical_kp_ratio`]. It can be below 1 (a design whose nominal `Kp0` is itself beyond
/// the safe bound), which the fuzzy controllers' `kp_max_ratio ≥ 1` cannot express.
pub fn safe_kp_max_ratio(design: &ChainModel, pd: &pd::Config<f64>) -> Option<f64> {
    critical_kp_ratio(design, pd).map(|r| GAIN_MARGIN * r)
}

/// [`critical_kp_ratio`] with the filters of `comp` in the loop.
pub fn critical_kp_ratio_with(
    design: &ChainModel,
    pd: &pd::Config<f64>,
    comp: &Compensation,
) -> Option<f64> {
    SampledLoop::new(design, pd)?.critical_kp_ratio_compensated(comp)
}

/// [`safe_kp_max_ratio`] with the filters of `comp` in the loop.
pub fn safe_kp_max_ratio_with(
    design: &ChainModel,
    pd: &pd::Config<f64>,
    comp: &Compensation,
) -> Option<f64> {
    critical_kp_ratio_with(design, pd, comp).map(|r| GAIN_MARGIN * r)
}
