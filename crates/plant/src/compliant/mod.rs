//! A compliant three-body model of the drive: rotor, worm group and wheel on two springs, with
//! the clutch-handover dead band, friction per body, and the rigid plant's actuator, encoder,
//! friction profiles and randomness.
//!
//! The rigid wheel of [`crate::Plant`] reaches the target under every integrating or
//! gain-raising controller; the phenomena that separate controllers on the real table (a
//! sampled loop going unstable at a fraction of the rigid gain bound, breakaway slip, the
//! rattle of the handover) need the compliance of the drive.
//!
//! ```
//! use twinworm_plant::compliant::{Params, Plant};
//! let mut plant = Plant::new(Params::default(), 7)?;
//! plant.reset_to(1.0);
//! plant.begin_move(); // the rigid plant's per-move friction draw
//! let (kp, kd) = (16_200.0, 324.0); // PD, ωn = 100 rad/s on the rigid J
//! let target = 1.0 + 1f64.to_radians();
//! let q = plant.rad_per_count();
//! let (mut counts, mut last) = (plant.counts(), plant.counts());
//! for _ in 0..1500 {
//!     let omega = (counts - last) as f64 * q / plant.period();
//!     let m = plant.step(kp * (target - counts as f64 * q) - kd * omega);
//!     (last, counts) = (counts, m.counts);
//! }
//! // The mesh carries the wheel; the shaft and mesh torques are observable.
//! assert!((plant.wheel_angle() - target).abs() < 100.0 * q);
//! assert!(plant.shaft_torque().abs() < 180.0 && plant.mesh_torque().abs() < 180.0);
//! # Ok::<(), twinworm_plant::ParamError>(())
//! ```
//!
//! # Model
//!
//! Everything is reflected to the wheel side (rad, rad/s, N·m, kg·m², s):
//!
//! ```text
//! J_r θ_r'' = T_in − T₁ − F_r                    rotor: motor, coupling, gears
//! J_k θ_k'' = T₁ − T₂ − F_k − B·ω_k              worm group: both worms and their clutches
//! J_w θ_w'' = T₂ − F_w                           wheel and table (the encoder reads θ_w)
//! T₁ = k₁·dz(θ_r − θ_k, b) + c₁(ω_r − ω_k)        while engaged (|θ_r − θ_k| ≥ b), else 0
//! T₂ = k₂(θ_k − θ_w) + c₂(ω_k − ω_w)
//! dz(Δ, b) = Δ − b·sgn(Δ) outside the dead band
//! T_in = clamp(N·K·V(u), ±T_max) + T_off + T_c·sin(P·N·θ_r)
//! ```
//!
//! `J_r + J_k + J_w` is the rigid `J`. The control worm is the one whose one-way clutch is
//! engaged: A on the side `Δ = θ_r − θ_k ≥ b` (positive torque, as the rigid plant's sign of
//! `T_in`), B on `Δ ≤ −b`, kept while the clutch is in the gap (without a dead band, the sign
//! of `Δ`). It is not the sign of `T₁`: as the deflection shrinks back to `b` before a release,
//! the damper term `c₁(ω_r − ω_k)` pulls, and a rule by that sign would hand the drive to the
//! other worm just before every release.
//!
//! Friction, each a Karnopp law of its body's own velocity (stuck while the net non-friction
//! torque stays within `±T_s`, else Coulomb `T_d·sgn(ω)`), all scaled by the move factor `s`:
//!
//! - `F_k`, the **worm–wheel contact**: the rigid profiles of the control worm, evaluated at
//!   the wheel angle (tooth meshing and eccentricity are properties of the wheel position),
//!   times the contact share `1 − ρ_r − ρ_w`, plus the whole preload drag `T_pre` (the load
//!   worm's slipping torque clutch sits in the worm group). It opposes the worm group's own
//!   velocity: in a worm mesh the sliding speed at the flank is the worm's surface speed
//!   (`ω_worm·r_worm/cos λ`, tens of times the wheel's tooth speed), so the contact's sliding
//!   direction is that of the worms, not of the small mesh deflection `θ_k − θ_w`. The viscous
//!   term `B` of the rigid parameters acts here too.
//! - `F_r`, the **rotor share** `ρ_r` of the mean friction (motor bearings, seals, the gear
//!   stage), a constant Coulomb level: nothing on the motor side meshes with the wheel teeth.
//! - `F_w`, the **wheel share** `ρ_w` (table bearing), constant Coulomb likewise.
//!
//! With `ρ_r = ρ_w = 0`, no dead band and stiff springs the chain becomes the rigid plant
//! (a test checks closed-loop stops within one count, with both worms given the same profiles:
//! the rigid plant picks the control worm by the sign of `T_in`, this one by the sign of the
//! shaft's deflection, which differs while the rotor brakes). The rigid Karnopp band
//! `DV` is not used: velocity zeros are located exactly, so no band is needed.
//!
//! # Integration
//!
//! Within a control period `T_in` is held (zero-order hold). The period is cut into `n` equal
//! sub-steps `h = T/n`, the least `n ≥ 2` with `ρ·h ≤ 2`, `ρ` a Gershgorin bound of the
//! chain's fastest rate (≈ `√(2(k₁ + k₂)/J_k)`); with the defaults `n = 3`, `h = 333 µs`, and
//! the fastest mode (4222 rad/s) turns by 1.4 rad per sub-step, so it cannot reverse a
//! velocity twice in one. Between events every body is stuck or slides with a constant
//! friction level and the clutch is engaged or open, so the chain is linear with constant
//! input, in one of 16 modes:
//!
//! - a full sub-step is `x ← Φ·x + Γ·u` with `[[Φ, Γ], [0, I]] = exp([[A, B], [0, 0]]·h)`,
//!   precomputed per mode at construction (scaling and squaring of a balanced Taylor series;
//!   it agrees with the Taylor series of the solution to 1e-13 in every mode); a stuck body's
//!   rows are zero, so it keeps its angle and `ω = 0` exactly;
//! - events are screened at the ends of each sub-step (the value and slope of each event
//!   function: a sliding body's velocity, a stuck body's margin `T_s ∓ N`, the clutch's
//!   distance to `±b`; a sign change or a dip of their cubic Hermite interpolant), located on
//!   the Taylor polynomial of the same exact solution (to 1e-11 of the sub-step), and the
//!   rest of the sub-step continues from the event in the new mode on the Taylor series
//!   (summed until the terms fall below an ulp);
//! - friction levels are held per segment: static levels at the wheel angle at its start,
//!   Coulomb levels at the angle predicted for its middle (midpoint rule), from the same local
//!   expansions as the rigid plant. This is the only approximation in the linear phases: the
//!   profile error over a segment is second order in the wheel's travel, about
//!   `a·(kΔθ)²/24` for a harmonic of amplitude `a` and order `k` (≈ 6e-5 N·m at 1 rad/s with
//!   the defaults, growing with the square of the speed).
//!
//! Accuracy, checked against independent results in the tests: free-vibration frequencies
//! agree with the three-mass characteristic polynomial to 1e-5 (sampling only), the energy
//! balance (input work = kinetic + spring energy + damper, viscous and Coulomb dissipation)
//! holds to 1e-8, static deflections to 1e-9, and a breakaway slips `2(k₂δ − T_d)/k₂` to 1e-9.
//! Grazing velocity zeros shallower than about 1 % of the velocity's swing over a sub-step can
//! be missed by the screen (the body then keeps its friction sign through the graze).
//!
//! # Defaults
//!
//! One fixed set of engineering estimates (no published data exists for this mechanism);
//! [`Drive`] documents each field.
//!
//! | parameter | default | range | rationale |
//! |---|---|---|---|
//! | `J_r` rotor | 0.8 kg·m² | 0.4–1.2 | ~1e-4 kg·m² at the motor × 90² |
//! | `J_k` worms + clutches | 0.5 | 0.2–0.8 | two ~30 mm steel worms with clutches |
//! | `J_w` wheel + table | 0.32 (= J − J_r − J_k) | 0.1–0.5 | the rest of the rigid J = 1.62 |
//! | `k₁` shafts, clutches | 5e6 N·m/rad | 1e6–1e8 | ~600 N·m/rad at the motor × 90² |
//! | `k₂` mesh + thrust bearings | 1e6 N·m/rad | 0.5e6–3e6 | tooth contact and axial bearings |
//! | `ζ` per coupling | 0.05 | 0.02–0.1 | steel with oil-lubricated contacts |
//! | `2b` handover dead band | 3 counts | 0.6–12 counts | free travel of the one-way clutches |
//! | `ρ_r` rotor friction share | 0.1 | 0–0.3 | motor bearings and seals |
//! | `ρ_w` wheel friction share | 0.05 | 0–0.2 | table bearing |
//! | amplifier offset | 0 N·m | 0.1–0.4 untrimmed | a trimmed amplifier |
//! | cogging | 0 N·m, 24/rev | 0–0.5 N·m, 6–72/rev | off unless studied |
//!
//! Damping: `c = 2ζ·√(k·J_a·J_b/(J_a + J_b))` for each coupling over the pair it joins
//! ([`Params::damping`]); the free chain's two modes (1884 and 4222 rad/s) then have ratios
//! 0.040 and 0.057 for ζ = 0.05 (a test checks them); held against a stuck wheel, rotor and
//! worms swing together on the mesh spring (877 rad/s) with about 0.4·ζ. The
//! preload drag, `T_s`/`T_d` profiles, variation, DAC, amplifier, encoder and period are the
//! rigid plant's, defined once in [`Params::rigid`].
//!
//! # Cost
//!
//! The plant holds its 16 mode transitions and vector fields (about 12.5 KB in all, no
//! allocation). A period costs three table steps plus the events it contains: in the
//! closed-loop benchmark (`plant/period_compliant`, 1° PD moves) about 600–665 ns against
//! 65–71 ns for the rigid Karnopp plant in the same run, ≈ 9.2× (measured with
//! `cargo bench --bench latency -- plant/period` from the repository root, two runs on a
//! shared 2-core machine; the goal is ≤ 5×). Most of it is locating the clutch rattle and
//! the stick-slip of rotor and wheel (about 0.9 events per period, each a Taylor expansion,
//! a root and the rest of the sub-step on a second expansion); the time is bound by the
//! latency of those serial recursions (the Taylor terms, the Newton steps on the
//! polynomial) rather than by their instruction count. A chain at rest (every body stuck)
//! costs one test per body.
//!
//! # Determinism
//!
//! The same parameters and seed give the same trajectory bit for bit, as for the rigid plant:
//! the per-move variation and the encoder noise come from the rigid plant's two seeded
//! streams, and only IEEE-754 basic operations and `libm` are used.

mod chain;
mod events;
mod expm;
mod params;
mod plant;

pub use params::{Drive, Params};
pub use plant::{Clutch, Plant};

#[cfg(test)]
mod tests;
