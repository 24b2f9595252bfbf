//! Deterministic simulator of the antibacklash twin-worm index mechanism.
//!
//! A rotary index table driven through a 90:1 twin-worm gear (two worms, one-way and torque
//! clutches, no backlash) whose friction depends on the wheel angle. `no_std`, no allocation,
//! no `unsafe`, concrete `f64`, every transcendental in portable software (`libm`, and
//! `libm`'s own sin/cos without the huge-argument reduction in `trig`): the same parameters
//! and seed give the same trajectory bit for bit on the host and on a Cortex-M4F.
//!
//! ```
//! use twinworm_plant::{Params, Plant};
//! let mut plant = Plant::new(Params::default(), 7)?;
//! plant.reset_to(1.0);
//! plant.begin_move(); // draws this move's friction variation
//! let (kp, kd) = (16_200.0, 324.0); // PD, ωn = 100 rad/s, critically damped
//! let target = 1.0 + 1f64.to_radians();
//! let q = plant.rad_per_count();
//! let (mut counts, mut last) = (plant.counts(), plant.counts());
//! for _ in 0..1500 {
//!     let omega = (counts - last) as f64 * q / plant.period();
//!     let m = plant.step(kp * (target - counts as f64 * q) - kd * omega);
//!     (last, counts) = (counts, m.counts);
//! }
//! // Friction stops a plain PD short of the target by about T_s/Kp (≈ 10–20 counts).
//! let short = ((target - plant.state().theta) / q).round();
//! assert!((3.0..30.0).contains(&short), "{short}");
//! # Ok::<(), twinworm_plant::ParamError>(())
//! ```
//!
//! # Model
//!
//! State `x = [θ, ω]` at the worm wheel, SI units (rad, rad/s, N·m, s); [`Params`] documents
//! every parameter with its default.
//!
//! ```text
//! J·ω' = T_in − T_fric,   θ' = ω                                   J = 1.62 kg·m²
//! T_in = clamp(N·K·V(u), ±T_max)                                    actuator, below
//! T_s,w(θ) = T_s0·[1 + 0.15 cos(θ−φ1) + 0.10 cos(Zθ−φZ) + 0.03 cos(2Zθ−φ2Z)],  T_s0 = 9 N·m, Z = 90
//! T_d,w(θ) = 0.8·T_s,w(θ)                                           per worm w ∈ {A, B}
//! T_s,eff = s·(T_s,w(θ) + T_pre),   T_d,eff = s·(T_d,w(θ) + T_pre)  w = control worm
//! counts = ⌊θ / (2π/200000)⌋                                        i64, multi-turn
//! ```
//!
//! - **Actuator** ([`Actuator`]): the command `u` (N·m at the wheel) becomes a 12-bit DAC code
//!   over ±10 V, a voltage `V`, and a wheel torque `N·K·V` (K = 0.2 N·m/V at the motor, N =
//!   90), saturating at ±180 N·m. Quantisation is real: one code is 0.0879 N·m.
//! - **Twin-worm power flow** ([`Worm`]): worm A carries positive torque, worm B negative; the
//!   control worm's profiles (own phases) give the friction, and the load worm's slipping
//!   torque clutch adds the preload drag `T_pre` (0.5 N·m). `s` is the move factor: per-move
//!   variation `1 + 0.02·N(0,1)` ([`Plant::begin_move`]) times an injected jump
//!   ([`Plant::scale_friction`]).
//! - **Friction**, behind the [`Friction`] trait:
//!   - [`Karnopp`] (default, the paper's simulation model), zero-velocity band `DV`:
//!     `|ω| < DV`: `T_fric = clamp(T_in, ±T_s,eff(θ))`, `ω` held at 0 while `|T_in| ≤ T_s,eff`;
//!     otherwise `T_fric = T_d,eff(θ)·sgn(ω) + B·ω` (`B = 0` by default, as the paper).
//!   - [`Stribeck`]: as Karnopp, sliding friction
//!     `T_d,eff + (T_s,eff − T_d,eff)·exp(−(ω/v_s)²)`.
//!   - [`LuGre`] (Canudas de Wit et al. 1995): `z' = v − σ0|v|z/g(v)`,
//!     `T_fric = σ0 z + σ1 z' + σ2 v`, `g(v) = F_c + (F_s − F_c)·exp(−(v/v_s)²)`, with
//!     `F_s = T_s,eff(θ)`, `F_c = T_d,eff(θ)`.
//!   - [`Frictionless`]: `J·ω' = T_in`, for tests and identification.
//! - **Encoder** ([`Encoder`]): 50,000 lines × 4 = 200,000 counts/rev (1 count = 6.48″ =
//!   3.1416e-5 rad), floor towards −∞ for negative angles, optional Gaussian read noise.
//!
//! # Integration
//!
//! [`Plant::step`] holds the actuator torque over one control period (1 ms). Karnopp and
//! Stribeck are integrated **event by event** rather than by fixed 10 µs sub-steps: inside a
//! period the motion is a hybrid automaton (stuck / breaking away inside the band / sliding)
//! whose smooth phases are advanced by RK4 and whose events (band edge reached, net torque
//! zero) are located inside the step by regula falsi (Illinois). Consequences:
//!
//! - a **stuck** period costs one comparison against a cached threshold, no integration; `ω`
//!   is exactly 0 and `θ` does not change, so nothing chatters through zero velocity;
//! - a **sliding** period is usually one RK4 step; the friction comes from a degree-7 Taylor
//!   expansion of the profile (one `sincos` per harmonic, re-expanded only when the wheel
//!   leaves a window of `0.25/k_max` rad), so no `cos` is evaluated per step;
//! - `DV` needs no `h·T_max/J` margin (there is no fixed `h` that could jump over the band);
//!   its default 1e-4 rad/s is kept small because the band is a model artefact: a wheel breaking
//!   away under the net torque `ΔT` creeps `J·DV²/(2ΔT)` at full static friction before it slides,
//!   0.006 counts for half a DAC step (and ω snaps from `DV` to 0 when it stops).
//!
//! Accuracy (checked by the tests against independent references):
//!
//! - constant acceleration (no friction, flat profiles): RK4 is exact, so a torque step matches
//!   `θ = T·t²/(2J)` and a sampled linear feedback matches its closed form to rounding;
//! - position-dependent sliding: the friction expansion errs by at most `3.8e-10·Σ|aᵢ|`
//!   (≈ 1e-10 N·m with the defaults). RK4 dominates: its local error grows as the fourth power
//!   of the fastest harmonic's phase advance per step (≤ 0.25 rad, 0.14 rad for a 0.8 rad/s
//!   period). Over 0.2–0.3 s slides at 0.05, 0.8 and 20 rad/s the angle agrees with a 1 µs
//!   reference integration (std `cos`) to 2e-11 rad (6e-7 counts) and the velocity to
//!   4e-10 rad/s; the work-energy balance holds to 5e-10 relative;
//! - events are located to 1e-12 of the step (sub-picosecond).
//!
//! [`LuGre`] is stiff and smooth; it uses fixed sub-steps (default 10 µs) with an implicit
//! bristle update (see its docs).
//!
//! # Determinism
//!
//! [`Rng`] (xoshiro256**, seeded by SplitMix64) is the only randomness: one stream for the
//! per-move variation, an independent one for encoder noise (so turning noise on does not
//! change the friction drawn). Only IEEE-754 basic operations and `libm`'s algorithms are used; Rust does
//! not contract `a·b + c` into FMA, so host and MCU agree bit for bit.
//!
//! # Features
//!
//! None by default, and none pulls in `std`.
//! - `serde`: `Serialize`/`Deserialize` for [`Params`] and everything in it, for model files;
//!   still `no_std`. [`Params`] documents the file format.
//!
//! # Module layering
//!
//! The modules are private (everything public is re-exported here) and import one way only,
//! from a lower layer to a higher one; no two modules import each other:
//!
//! ```text
//! 0  error (ParamError), worm (Worm), motion (Motion, Contact), trig      import nothing
//! 1  rng → trig;  profile → error, trig
//! 2  encoder → rng;  params → error, worm, profile, encoder
//! 3  actuator → params;  twin (TwinWorm, Kind) → params, profile, worm
//! 4  hybrid (event-driven integrator) → twin, motion, params, profile, worm
//! 5  friction (Friction, Karnopp, Frictionless) → hybrid, twin, motion, params, worm
//! 6  stribeck → friction, hybrid, …;  lugre → friction, twin, …
//! 7  plant → actuator, encoder, friction, rng, params, error, motion, worm
//! ```
//!
//! Vocabulary that several layers need (a worm, a motion, a contact, a validation error) lives
//! in its own leaf module rather than next to its first user. Unit tests and the test-only
//! `testing` module may use anything, and doc links may point anywhere.
#![cfg_attr(not(test), no_std)]

mod actuator;
pub mod compliant;
mod encoder;
mod error;
mod friction;
mod hybrid;
mod lugre;
mod motion;
mod params;
mod plant;
mod profile;
mod rng;
mod simulator;
mod stribeck;
mod twin;
mod worm;

pub use actuator::{Actuator, Drive};
pub use encoder::{COUNTS_PER_REV, Encoder, RAD_PER_COUNT};
pub use error::ParamError;
pub use friction::{Friction, Frictionless, Karnopp};
pub use lugre::LuGre;
pub use motion::{Contact, Motion};
pub use params::{
    ActuatorParams, DacResolution, EncoderParams, FrictionParams, LuGreParams, Params,
    StribeckParams, WormFriction,
};
pub use plant::{Measurement, Plant, State};
pub use rng::{Rng, SplitMix64, mix64};
pub use simulator::Simulator;
pub use stribeck::Stribeck;
pub use twinworm_profile::{Harmonic, MAX_HARMONICS, Profile, TooManyHarmonics};
pub use worm::Worm;

#[cfg(test)]
mod testing;
