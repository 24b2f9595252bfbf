//! The LuGre dynamic friction model: see [`LuGre`].

use crate::friction::Friction;
use crate::motion::{Contact, Motion};
use crate::params::{FrictionParams, Params};
use crate::profile::Local;
use crate::twin::{Kind, TwinWorm};
use crate::worm::Worm;

/// The LuGre dynamic friction model (Canudas de Wit, Olsson, Åström & Lischinsky, "A new model
/// for control of systems with friction", IEEE TAC 40(3), 1995), position dependent.
///
/// ```text
/// z' = v − σ0·|v|·z / g(θ, v)
/// g(θ, v) = F_c(θ) + (F_s(θ) − F_c(θ))·exp(−(v/v_s)²)        F_s = T_s,eff, F_c = T_d,eff
/// T_fric = σ0·z + σ1·z' + σ2·v                                v = ω, σ2 = B
/// ```
///
/// # Integration
///
/// Fixed sub-steps of `h ≤ lugre.substep` (default 10 µs, 100 per period). The bristle state
/// is stiff (`σ0·|v|/g` reaches 1e5 1/s at 3 rad/s), so each sub-step takes `z` by implicit
/// Euler with `v` frozen, `z₁ = (z + h·v)/(1 + h·σ0|v|/g)` (unconditionally stable, keeps
/// `|z| ≤ g/σ0`), then the wheel by symplectic Euler. Validation keeps `h·√(σ0/J) ≤ 1` and
/// `h·(σ1 + σ2)/J ≤ 1`, well inside the stability limit 2 of the bristle oscillator. The
/// scheme is first order: good for the qualitative stick-slip of the 1995 paper, not a
/// reference solution. Contact is reported `Stuck` while `|ω| < DV` (presliding).
///
/// ```
/// use twinworm_plant::{Contact, LuGre, Params, Plant};
/// let mut plant = Plant::<LuGre>::with_model(Params::default(), 0)?;
/// // Far below breakaway: the bristles deflect, ring for a few ms, and hold.
/// let m = (0..50).map(|_| plant.step(2.0)).last().unwrap();
/// assert_eq!(m.contact, Contact::Stuck);
/// assert!(m.theta > 0.0 && m.theta < 1e-5);
/// # Ok::<(), twinworm_plant::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LuGre {
    worms: TwinWorm,
    sigma0: f64,
    sigma1: f64,
    sigma2: f64,
    inv_vs: f64,
    substep: f64,
    inv_inertia: f64,
    dv: f64,
    z: f64,
    worm: Worm,
    /// Local expansions of the control worm's `[static, dynamic]` profiles.
    locals: [Option<Local>; 2],
}

impl LuGre {
    /// Bristle deflection `z`, rad.
    pub const fn bristle(&self) -> f64 {
        self.z
    }

    fn local(&mut self, kind: Kind, theta: f64) -> Local {
        let slot = &mut self.locals[kind as usize];
        match slot {
            Some(l) if l.covers(theta) => *l,
            _ => {
                let l = self.worms.local(self.worm, kind, theta);
                *slot = Some(l);
                l
            }
        }
    }
}

impl Friction for LuGre {
    fn from_params(params: &Params) -> Self {
        let l = &params.lugre;
        Self {
            worms: TwinWorm::new(&params.friction),
            sigma0: l.stiffness,
            sigma1: l.damping,
            sigma2: params.friction.viscous,
            inv_vs: 1.0 / l.stribeck_velocity,
            substep: l.substep,
            inv_inertia: 1.0 / params.inertia,
            dv: params.friction.zero_velocity_band,
            z: 0.0,
            worm: Worm::A,
            locals: [None; 2],
        }
    }

    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact {
        let worm = Worm::carrying(drive, self.worm);
        if worm != self.worm {
            // The expansions belong to the control worm (two slots keep the state small).
            self.worm = worm;
            self.locals = [None; 2];
        }
        let n = libm::ceil(dt / self.substep).max(1.0);
        let h = dt / n;
        let inv_h = n / dt;
        let (mut ls, mut ld) = (
            self.local(Kind::Static, motion.theta),
            self.local(Kind::Dynamic, motion.theta),
        );
        let (mut theta, mut omega, mut z) = (motion.theta, motion.omega, self.z);
        // `n` is a positive integer below 2^53.
        for _ in 0..n as u64 {
            if !(ls.covers(theta) && ld.covers(theta)) {
                ls = self.local(Kind::Static, theta);
                ld = self.local(Kind::Dynamic, theta);
            }
            let v = omega;
            let fs = ls.eval(theta - ls.base);
            let fc = ld.eval(theta - ld.base);
            let r = v * self.inv_vs;
            let r2 = r * r;
            let g = if r2 > 40.0 {
                fc
            } else {
                fc + (fs - fc) * libm::exp(-r2)
            };
            // Implicit Euler with v frozen: z1 = (z + h·v)/(1 + h·σ0|v|/g), one division.
            let z1 = if g > 0.0 {
                (z + h * v) * g / (g + h * self.sigma0 * libm::fabs(v))
            } else {
                0.0
            };
            let zdot = (z1 - z) * inv_h;
            let f = self.sigma0 * z1 + self.sigma1 * zdot + self.sigma2 * v;
            omega = v + h * (drive - f) * self.inv_inertia;
            theta += h * omega;
            z = z1;
        }
        *motion = Motion { theta, omega };
        self.z = z;
        if libm::fabs(omega) < self.dv {
            Contact::Stuck
        } else {
            Contact::Sliding
        }
    }

    fn settle(&mut self) {
        self.z = 0.0;
    }

    fn set_scale(&mut self, scale: f64) {
        self.worms.scale = scale;
        self.locals = [None; 2];
    }

    fn worm(&self) -> Worm {
        self.worm
    }

    fn static_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.worms.value(worm, Kind::Static, theta)
    }

    fn dynamic_friction(&self, worm: Worm, theta: f64) -> f64 {
        self.worms.value(worm, Kind::Dynamic, theta)
    }

    fn params(&self) -> &FrictionParams {
        &self.worms.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::flat;
    use crate::{LuGreParams, Plant};

    /// The stick-slip experiment of Canudas de Wit et al. (1995), section on stick-slip: a unit
    /// mass with `F_s = 1.5`, `F_c = 1`, `σ0 = 1e5`, `σ1 = √1e5`, `σ2 = 0.4`, `v_s = 0.001`
    /// pulled through a spring `k = 2` whose end moves at 0.1 (here rotary: rad, N·m, kg·m²).
    /// The paper shows periodic stick-slip: the spring force climbs while the mass sticks,
    /// the mass breaks away near `F_s`, slips faster than the pull, and sticks again. Checked:
    /// at least 4 slips in 40 s, each breaking away at a spring force within 5 % of `F_s`,
    /// peak slip velocity above twice the pull velocity, near-zero velocity while sticking,
    /// and cycles of equal length (within 2 %) once the first one is over.
    #[test]
    fn reproduces_the_stick_slip_of_the_1995_paper() {
        let mut p = flat(1.5, 1.0);
        p.inertia = 1.0;
        p.friction.viscous = 0.4;
        p.lugre = LuGreParams {
            stiffness: 1e5,
            damping: 1e5f64.sqrt(),
            stribeck_velocity: 1e-3,
            substep: 1e-5,
        };
        let mut plant = Plant::<LuGre>::with_model(p, 0).unwrap();
        let (k, v_pull) = (2.0, 0.1);
        let mut sliding = false;
        let mut ended = f64::INFINITY;
        let (mut starts, mut breakaway, mut peak) = (Vec::new(), Vec::new(), Vec::new());
        let mut stuck_speed: f64 = 0.0;
        let mut force = 0.0;
        for n in 0..40_000u32 {
            let t = f64::from(n) * p.period;
            force = k * (v_pull * t - plant.state().theta);
            let m = plant.step(force);
            if !sliding && m.omega > 0.5 * v_pull {
                sliding = true;
                starts.push(m.time);
                breakaway.push(force);
                peak.push(m.omega);
            } else if sliding && m.omega < 0.1 * v_pull {
                sliding = false;
                ended = m.time;
            }
            if sliding {
                let last = peak.len() - 1;
                peak[last] = peak[last].max(m.omega);
            } else if m.time > ended + 0.5 && force < 1.3 {
                // Well inside a stick phase: after the slip has died out, before breakaway.
                stuck_speed = stuck_speed.max(m.omega.abs());
            }
        }
        assert!(force.is_finite());
        assert!(starts.len() >= 4, "slips at {starts:?}");
        for &f in &breakaway {
            assert!(
                (f - 1.5).abs() < 0.075,
                "breakaway at {f} (F_s = 1.5): {breakaway:?}"
            );
        }
        for &v in &peak {
            assert!(v > 2.0 * v_pull, "peak slip speed {v}");
        }
        assert!(
            stuck_speed < 0.01 * v_pull,
            "creep while stuck {stuck_speed}"
        );
        let periods: Vec<f64> = starts.windows(2).map(|w| w[1] - w[0]).collect();
        for w in periods.windows(2) {
            assert!(
                (w[1] - w[0]).abs() < 0.02 * w[0],
                "cycle lengths {periods:?}"
            );
        }
    }

    /// Below breakaway, LuGre only deflects its bristles: at rest `F = σ0·z` must balance the
    /// torque, so the steady deflection is `z = T/σ0` (independent of the integration). The
    /// wheel moves by that plus the small creep `∫σ0|v|z/g dt` while the bristles load.
    #[test]
    fn presliding_deflection_is_torque_over_stiffness() {
        let p = crate::Params::DEFAULT;
        let mut plant = Plant::<LuGre>::with_model(p, 0).unwrap();
        plant.reset_to(0.5);
        let t_in = 5.0 * 0.087890625;
        let mut m = plant.step(t_in);
        for _ in 0..2000 {
            m = plant.step(t_in);
        }
        let z = plant.friction().bristle();
        assert!((z - t_in / p.lugre.stiffness).abs() < 1e-6 * z, "{z}");
        let moved = m.theta - 0.5;
        assert!(z <= moved && moved < 1.1 * z, "moved {moved}, z {z}");
        assert_eq!(m.contact, Contact::Stuck);
        plant.reset_to(0.0);
        assert_eq!(plant.friction().bristle(), 0.0);
    }
}
