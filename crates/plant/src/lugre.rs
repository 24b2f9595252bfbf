//! The LuGre dynamic friction model (Canudas de Wit, Olsson, Åström & Lischinsky, "A new model
//! for control of systems with friction", IEEE TAC 40(3), 1995), position dependent.
//!
//! ```text
//! z' = v − σ0·|v|·z / g(θ, v)
//! g(θ, v) = F_c(θ) + (F_s(θ) − F_c(θ))·exp(−(v/v_s)²)        F_s = T_s,eff, F_c = T_d,eff
//! T_fric = σ0·z + σ1·z' + σ2·v                                v = ω, σ2 = B
//! ```
//!
//! # Integration
//!
//! Fixed sub-steps of `h ≤ lugre.substep` (default 10 µs, 100 per period). The bristle state
//! is stiff (`σ0·|v|/g` reaches 1e5 1/s at 3 rad/s), so each sub-step takes `z` by implicit
//! Euler with `v` frozen, `z₁ = (z + h·v)/(1 + h·σ0|v|/g)` (unconditionally stable, keeps
//! `|z| ≤ g/σ0`), then the wheel by symplectic Euler. Validation keeps `h·√(σ0/J) ≤ 1` and
//! `h·(σ1 + σ2)/J ≤ 1`, well inside the stability limit 2 of the bristle oscillator. The
//! scheme is first order: good for the qualitative stick-slip of the 1995 paper, not a
//! reference solution. Contact is reported `Stuck` while `|ω| < DV` (presliding).

use crate::friction::{Contact, Friction, Kind, Motion, TwinWorm, Worm};
use crate::params::{FrictionParams, Params};
use crate::profile::Local;

/// The LuGre model (see the module docs).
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
    /// `[worm][static, dynamic]`.
    locals: [[Option<Local>; 2]; 2],
}

impl LuGre {
    /// Bristle deflection `z`, rad.
    pub const fn bristle(&self) -> f64 {
        self.z
    }

    fn local(&mut self, kind: Kind, theta: f64) -> Local {
        let slot = &mut self.locals[self.worm.index()][kind as usize];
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
            locals: [[None; 2]; 2],
        }
    }

    fn advance(&mut self, motion: &mut Motion, drive: f64, dt: f64) -> Contact {
        self.worm = Worm::carrying(drive, self.worm);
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
        self.locals = [[None; 2]; 2];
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
