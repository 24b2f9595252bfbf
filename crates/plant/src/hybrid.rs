//! Event-driven integration of stick-slip models with a Karnopp zero-velocity band.
//!
//! Within one control period the wheel torque `T_in` is constant, so the motion is a hybrid
//! automaton with three phases:
//!
//! ```text
//! Stuck      ω = 0, θ fixed                          while |T_in| ≤ T_s,eff(θ)
//! Band(d)    J·ω' = T_in − d·T_s,eff(θ)              |ω| < DV, d = sgn(T_in) (breakaway)
//! Slide(d)   J·ω' = T_in − d·F(θ, ω) − B·ω           d·ω ≥ DV, F the sliding law (T_d,eff for Karnopp)
//! ```
//!
//! and these events:
//!
//! ```text
//! Stuck    → Band(d)    |T_in| > T_s,eff(θ) at the start of a period (T_in only changes there)
//! Band(d)  → Slide(d)   d·ω reaches DV                            (ω set to d·DV exactly)
//! Band(d)  → Stuck      d·T_in − T_s,eff(θ) reaches 0              (ω reset to 0)
//! Slide(d) → Stuck      d·ω falls to DV and |T_in| ≤ T_s,eff(θ)     (ω reset to 0)
//! Slide(d) → Band(−d)   d·ω falls to DV and |T_in| > T_s,eff(θ)     (reversal)
//! ```
//!
//! A stuck period costs a comparison (the threshold is cached while θ stays put). Between
//! events the smooth ODE is advanced by classical RK4 on `(θ − θ0, ω)` in as few steps as the
//! friction expansion allows (one per period below ≈ 1.4 rad/s with the default profile); the
//! friction comes from the degree-7 local expansion of [`crate::profile`], never from `cos`.
//! An expansion is made ahead of a sliding wheel and kept until the wheel leaves its window
//! (every few periods at 0.5 rad/s; never while stuck), and each step advances the fastest
//! harmonic by at most 0.25 rad.
//! An event found at the end of a step is located inside it by the Illinois variant of regula
//! falsi on the RK4 solution of variable length `τ` (to ~1e-12 of the step), and the state is
//! taken at that `τ`. RK4 is exact while the acceleration is constant (no position or velocity
//! dependence), so the frictionless and flat-profile cases carry no truncation error at all.
//!
//! Why it is safe: validation guarantees `T_d,eff + B·DV ≤ T_s,eff` everywhere, so a wheel that
//! decelerates into the band can never be pushed out of it in the same direction, and the
//! automaton cannot chatter at the edge. A cap of [`MAX_TRANSITIONS`] events per period ends
//! the period stuck if rounding ever produced such a cycle (never reached in 5 M randomly
//! commanded periods, including `T_d = T_s` worms).

use crate::motion::{Contact, Motion};
use crate::params::Params;
use crate::profile::Local;
use crate::twin::{Kind, TwinWorm};
use crate::worm::Worm;

/// A sliding friction law `F(T_s,eff, T_d,eff, ω)` used in the `Slide` phase.
pub(crate) trait SlidingLaw {
    /// Whether the law reads the static profile (otherwise it is not expanded).
    const USES_STATIC: bool;
    /// Friction magnitude while sliding at velocity `omega`, N·m (viscous term excluded).
    fn magnitude(&self, ts: f64, td: f64, omega: f64) -> f64;
    /// Longest RK4 step that resolves the law from speed `speed` under accelerations up to
    /// `accel_bound`, s.
    fn max_step(&self, speed: f64, accel_bound: f64) -> f64;
}

/// Most phase changes in one period before the period is ended stuck.
const MAX_TRANSITIONS: usize = 64;
/// Most Illinois iterations for one event.
const MAX_ROOT_ITERATIONS: usize = 80;
/// Relative width of the bracket at which an event counts as located.
const ROOT_TOLERANCE: f64 = 1e-12;

#[derive(Debug, Clone, Copy)]
enum Phase {
    Stuck,
    Band(f64),
    Slide(f64),
}

enum Outcome {
    /// The period's time ran out in the phase.
    Elapsed,
    /// The band edge `|ω| = DV` was reached.
    Edge,
    /// The net torque in the band fell to zero: the wheel is held.
    Held,
}

/// State of an event-driven stick-slip model (Karnopp, Stribeck).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Hybrid {
    pub(crate) worms: TwinWorm,
    dv: f64,
    viscous: f64,
    inv_inertia: f64,
    worm: Worm,
    /// Local expansions of the control worm's `[static, dynamic]` profiles.
    locals: [Option<Local>; 2],
    /// Cached breakaway threshold per worm: `(θ, T_s,eff(θ))`.
    threshold: [Option<(f64, f64)>; 2],
}

#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 { 1.0 } else { -1.0 }
}

impl Hybrid {
    pub(crate) fn new(params: &Params) -> Self {
        Self {
            worms: TwinWorm::new(&params.friction),
            dv: params.friction.zero_velocity_band,
            viscous: params.friction.viscous,
            inv_inertia: 1.0 / params.inertia,
            worm: Worm::A,
            locals: [None; 2],
            threshold: [None; 2],
        }
    }

    pub(crate) fn set_scale(&mut self, scale: f64) {
        self.worms.scale = scale;
        self.locals = [None; 2];
        self.threshold = [None; 2];
    }

    pub(crate) fn worm(&self) -> Worm {
        self.worm
    }

    /// `T_s,eff(θ)` of the control worm, exact, cached while θ does not move.
    fn threshold(&mut self, theta: f64) -> f64 {
        let i = self.worm.index();
        if let Some((t, v)) = self.threshold[i]
            && t.to_bits() == theta.to_bits()
        {
            return v;
        }
        let v = self.worms.value(self.worm, Kind::Static, theta);
        self.threshold[i] = Some((theta, v));
        v
    }

    /// At the band (ω already set): stuck, or breakaway towards `sgn(T_in)`. `from` is the
    /// direction of the slide that just ended, if any.
    fn enter_band(&mut self, m: &mut Motion, drive: f64, from: Option<f64>) -> Phase {
        let d = sign(drive);
        if libm::fabs(drive) <= self.threshold(m.theta) || from == Some(d) {
            m.omega = 0.0;
            Phase::Stuck
        } else {
            Phase::Band(d)
        }
    }

    /// Advances `m` by `dt` under the constant torque `drive`.
    pub(crate) fn advance<L: SlidingLaw>(
        &mut self,
        law: &L,
        m: &mut Motion,
        drive: f64,
        dt: f64,
    ) -> Contact {
        let worm = Worm::carrying(drive, self.worm);
        if worm != self.worm {
            // The expansions belong to the control worm (two slots keep the state small).
            self.worm = worm;
            self.locals = [None; 2];
        }
        let mut phase = if libm::fabs(m.omega) >= self.dv {
            Phase::Slide(sign(m.omega))
        } else {
            self.enter_band(m, drive, None)
        };
        let mut rem = dt;
        for _ in 0..MAX_TRANSITIONS {
            phase = match phase {
                Phase::Stuck => {
                    m.omega = 0.0;
                    return Contact::Stuck;
                }
                Phase::Band(d) => match self.run(law, m, drive, d, false, &mut rem) {
                    Outcome::Elapsed => return Contact::Sliding,
                    Outcome::Edge => {
                        m.omega = d * self.dv;
                        Phase::Slide(d)
                    }
                    Outcome::Held => Phase::Stuck,
                },
                Phase::Slide(d) => match self.run(law, m, drive, d, true, &mut rem) {
                    Outcome::Elapsed => return Contact::Sliding,
                    Outcome::Edge | Outcome::Held => {
                        m.omega = d * self.dv;
                        self.enter_band(m, drive, Some(d))
                    }
                },
            };
        }
        m.omega = 0.0;
        Contact::Stuck
    }

    /// The expansion of `kind` for the control worm, valid for the coming motion: `ahead` rad
    /// along the direction `d` and `behind` rad against it, from `theta`. A new expansion is
    /// centred ahead of the wheel (90 % of the spare half window), so that a slide keeps it
    /// about twice as long as a centred one. Returns it and its margin along `d`.
    fn local(&mut self, kind: Kind, theta: f64, d: f64, ahead: f64, behind: f64) -> (Local, f64) {
        let offset = |l: &Local| d * (theta - l.base);
        let fits =
            |l: &Local| offset(l) - behind >= -l.half_width && offset(l) + ahead <= l.half_width;
        let slot = &mut self.locals[kind as usize];
        let local = match slot {
            Some(l) if fits(l) => *l,
            _ => {
                let hw = crate::profile::half_width(self.worms.profile(self.worm, kind));
                let lead = if hw.is_finite() {
                    0.9 * (hw - behind).max(0.0)
                } else {
                    0.0
                };
                let l = self.worms.local(self.worm, kind, theta + d * lead);
                *slot = Some(l);
                l
            }
        };
        (local, local.half_width - offset(&local))
    }

    /// Integrates one smooth phase until its event or the end of `rem`.
    fn run<L: SlidingLaw>(
        &mut self,
        law: &L,
        m: &mut Motion,
        drive: f64,
        d: f64,
        slide: bool,
        rem: &mut f64,
    ) -> Outcome {
        let (dv, viscous, inv_j) = (self.dv, self.viscous, self.inv_inertia);
        let a_max = (libm::fabs(drive) + self.worms.force_bound(self.worm)) * inv_j;
        while *rem > 0.0 {
            let w0 = m.omega;
            let speed = libm::fabs(w0);
            // Bounds of the displacement along d over the rest of the period (|ω'| ≤ a_max;
            // backwards only by RK4's stage excursions, and in the band by |ω| < DV).
            let reach = speed * *rem + 0.5 * a_max * *rem * *rem;
            let behind = 0.5 * a_max * *rem * *rem + if slide { 0.0 } else { dv * *rem };
            let (ls, ms) = if !slide || L::USES_STATIC {
                self.local(Kind::Static, m.theta, d, reach, behind)
            } else {
                (Local::ZERO, f64::INFINITY)
            };
            let (ld, md) = if slide {
                self.local(Kind::Dynamic, m.theta, d, reach, behind)
            } else {
                (Local::ZERO, f64::INFINITY)
            };
            // One step advances the fastest harmonic by at most ρ (RK4's accuracy), even where
            // the window ahead is longer.
            let margin = ms.min(md).min(ls.half_width).min(ld.half_width);
            let mut h = if reach <= margin {
                *rem
            } else {
                step_within(margin, speed, a_max).min(*rem)
            };
            if slide {
                h = h.min(law.max_step(speed, a_max));
            }
            let (os, od) = (m.theta - ls.base, m.theta - ld.base);
            let acc = |x: f64, w: f64| -> f64 {
                let f = if slide {
                    let ts = if L::USES_STATIC { ls.eval(os + x) } else { 0.0 };
                    d * law.magnitude(ts, ld.eval(od + x), w) + viscous * w
                } else {
                    d * ls.eval(os + x)
                };
                (drive - f) * inv_j
            };
            let net = |x: f64| d * drive - ls.eval(os + x);

            // An event already due at the start (rounding at a phase change) ends the phase.
            let (g0, n0) = if slide {
                (d * w0 - dv, 1.0)
            } else {
                (1.0, net(0.0))
            };
            if g0 < 0.0 {
                return Outcome::Edge;
            }
            if n0 <= 0.0 {
                return Outcome::Held;
            }
            let (dx, w1) = rk4(&acc, w0, h);
            if slide {
                let gh = d * w1 - dv;
                if gh <= 0.0 {
                    let tau = locate(|t| d * rk4_cold(&acc, w0, t).1 - dv, h, g0, gh);
                    finish(m, rem, &acc, tau);
                    return Outcome::Edge;
                }
            } else {
                let (nh, eh) = (net(dx), dv - d * w1);
                if nh <= 0.0 || eh <= 0.0 {
                    let held = if nh <= 0.0 {
                        locate(|t| net(rk4_cold(&acc, w0, t).0), h, n0, nh)
                    } else {
                        f64::INFINITY
                    };
                    let edge = if eh <= 0.0 {
                        locate(|t| dv - d * rk4_cold(&acc, w0, t).1, h, dv - d * w0, eh)
                    } else {
                        f64::INFINITY
                    };
                    let (tau, outcome) = if held <= edge {
                        (held, Outcome::Held)
                    } else {
                        (edge, Outcome::Edge)
                    };
                    finish(m, rem, &acc, tau);
                    return outcome;
                }
            }
            m.theta += dx;
            m.omega = w1;
            *rem -= h;
        }
        Outcome::Elapsed
    }
}

/// Takes the RK4 step of length `tau` that ends at a located event.
fn finish(m: &mut Motion, rem: &mut f64, acc: &impl Fn(f64, f64) -> f64, tau: f64) {
    let (dx, w) = rk4_cold(acc, m.omega, tau);
    m.theta += dx;
    m.omega = w;
    *rem = (*rem - tau).max(0.0);
}

/// Longest `h` with `speed·h + a·h²/2 ≤ margin` (the displacement bound stays in the window).
#[inline]
fn step_within(margin: f64, speed: f64, a: f64) -> f64 {
    let den = speed + libm::sqrt(speed * speed + 2.0 * a * margin);
    if den > 0.0 {
        2.0 * margin / den
    } else {
        f64::INFINITY
    }
}

/// One classical RK4 step of `x' = ω, ω' = acc(x, ω)` from `(0, w0)` over `h`: `(x, ω)`.
#[inline(always)]
fn rk4(acc: &impl Fn(f64, f64) -> f64, w0: f64, h: f64) -> (f64, f64) {
    let hh = 0.5 * h;
    let a1 = acc(0.0, w0);
    let w2 = w0 + hh * a1;
    let a2 = acc(hh * w0, w2);
    let w3 = w0 + hh * a2;
    let a3 = acc(hh * w2, w3);
    let w4 = w0 + h * a3;
    let a4 = acc(h * w3, w4);
    let h6 = h * (1.0 / 6.0);
    (
        h6 * (w0 + 2.0 * (w2 + w3) + w4),
        w0 + h6 * (a1 + 2.0 * (a2 + a3) + a4),
    )
}

/// [`rk4`] out of line, for the rare event searches: keeps the flash image small on the MCU.
#[inline(never)]
fn rk4_cold(acc: &impl Fn(f64, f64) -> f64, w0: f64, h: f64) -> (f64, f64) {
    rk4(acc, w0, h)
}

/// The first `τ ∈ (0, h]` with `g(τ) ≤ 0`, given `g(0) = g0 ≥ 0 ≥ g(h) = gh`, by the Illinois
/// method; the result is on the `g ≤ 0` side, within `ROOT_TOLERANCE·h` of the root.
fn locate(g: impl Fn(f64) -> f64, h: f64, g0: f64, gh: f64) -> f64 {
    let (mut a, mut fa, mut b, mut fb) = (0.0, g0, h, gh);
    let tol = ROOT_TOLERANCE * h;
    let mut side = 0i8;
    for _ in 0..MAX_ROOT_ITERATIONS {
        if b - a <= tol || fb == 0.0 {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = g(c);
        if fc <= 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{design_dynamic_integral, reference_slide};
    use crate::{DacResolution, Plant};

    fn ideal_dac() -> Params {
        let mut p = Params::DEFAULT;
        p.actuator.dac = DacResolution::Continuous;
        p
    }

    /// Slides on the default position-dependent profile, compared with a 1 µs RK4 reference
    /// that evaluates the default profile formula with std `cos` at every stage.
    #[test]
    fn sliding_matches_a_fine_reference_integration() {
        // (θ0, ω0, torque, duration): slow with re-expansions every ~2 periods; fast with
        // ~10 windows per period (k_max·ω·1 ms = 3.6 rad).
        for (theta0, omega0, torque, t) in [
            (0.3, 0.8, 12.0, 0.2),
            (-2.0, 20.0, 180.0, 0.05),
            (1.0, 0.05, 11.0, 0.3),
        ] {
            let p = ideal_dac();
            let mut plant = Plant::new(p, 0).unwrap();
            plant.set_motion(theta0, omega0);
            let n = (t / p.period).round() as u32;
            for _ in 0..n {
                plant.step(torque);
            }
            let s = plant.state();
            let (theta, omega) = reference_slide(theta0, omega0, torque, p.inertia, t, 1e-6);
            assert!((s.theta - theta).abs() < 1e-10, "θ: {} vs {theta}", s.theta);
            assert!((s.omega - omega).abs() < 1e-9, "ω: {} vs {omega}", s.omega);
        }
    }

    /// Work-energy balance of a slide: `½J(ω² − ω0²) = T·Δθ − ∫T_d dθ`, closed form.
    #[test]
    fn sliding_conserves_the_work_energy_balance() {
        let p = ideal_dac();
        let (theta0, omega0, torque) = (0.7, 0.4, 10.5);
        let mut plant = Plant::new(p, 0).unwrap();
        plant.set_motion(theta0, omega0);
        for _ in 0..500 {
            let m = plant.step(torque);
            let kinetic = 0.5 * p.inertia * (m.omega * m.omega - omega0 * omega0);
            let work = torque * (m.theta - theta0)
                - (design_dynamic_integral(m.theta) - design_dynamic_integral(theta0));
            assert!(
                (kinetic - work).abs() < 1e-9 * (0.5 * p.inertia * m.omega * m.omega),
                "{kinetic} vs {work}"
            );
        }
    }

    #[test]
    fn rk4_is_exact_for_constant_acceleration() {
        let (x, w) = rk4(&|_, _| 3.0, 0.5, 0.25);
        assert_eq!(x, 0.5 * 0.25 + 0.5 * 3.0 * 0.25 * 0.25);
        assert_eq!(w, 0.5 + 3.0 * 0.25);
    }

    #[test]
    fn locate_finds_a_root_from_either_shape() {
        // Linear, convex and concave functions, root at 0.3.
        for g in [
            |t: f64| 0.3 - t,
            |t: f64| 0.09 - t * t,
            |t: f64| (0.3f64).sqrt() - t.sqrt(),
        ] {
            let tau = locate(g, 1.0, g(0.0), g(1.0));
            assert!(g(tau) <= 0.0);
            assert!((tau - 0.3).abs() < 1e-11, "{tau}");
        }
    }

    #[test]
    fn locate_handles_a_root_at_the_start() {
        let tau = locate(|t| -t, 1.0, 0.0, -1.0);
        assert!(tau <= 1e-11);
    }

    #[test]
    fn step_within_keeps_the_displacement_bound() {
        let h = step_within(1e-3, 0.7, 100.0);
        assert!((0.7 * h + 50.0 * h * h - 1e-3).abs() < 1e-15);
        assert_eq!(step_within(1e-3, 0.0, 0.0), f64::INFINITY);
    }
}
