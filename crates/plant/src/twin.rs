//! What every friction model shares: the profiles of both worms, the preload drag and the move
//! factor ([`TwinWorm`]).

use crate::params::FrictionParams;
use crate::profile::Local;
use crate::worm::Worm;
use twinworm_profile::Profile;

/// Profiles of both worms, the preload drag and the move factor: the part every model shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TwinWorm {
    pub(crate) params: FrictionParams,
    pub(crate) scale: f64,
    /// Nominal upper bound of any friction of each worm (static or dynamic, preload included).
    bound: [f64; 2],
}

/// Which profile of a worm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Static,
    Dynamic,
}

impl TwinWorm {
    pub(crate) fn new(params: &FrictionParams) -> Self {
        let bound = |w: Worm| {
            let p = params.worm(w);
            p.static_friction
                .upper_bound()
                .max(p.dynamic_friction.upper_bound())
                + params.preload_drag
        };
        Self {
            params: *params,
            scale: 1.0,
            bound: [bound(Worm::A), bound(Worm::B)],
        }
    }

    pub(crate) fn profile(&self, worm: Worm, kind: Kind) -> &Profile {
        let w = self.params.worm(worm);
        match kind {
            Kind::Static => &w.static_friction,
            Kind::Dynamic => &w.dynamic_friction,
        }
    }

    /// `s·(T(θ) + T_pre)`, exact (libm).
    pub(crate) fn value(&self, worm: Worm, kind: Kind, theta: f64) -> f64 {
        self.scale * (self.profile(worm, kind).value(theta) + self.params.preload_drag)
    }

    /// Local expansion of `s·(T(θ) + T_pre)` around `base`.
    pub(crate) fn local(&self, worm: Worm, kind: Kind, base: f64) -> Local {
        Local::new(
            self.profile(worm, kind),
            base,
            self.scale,
            self.params.preload_drag,
        )
    }

    /// Upper bound of `|T_fric|` (Coulomb part) for `worm`, N·m.
    pub(crate) fn force_bound(&self, worm: Worm) -> f64 {
        self.scale * self.bound[worm.index()]
    }
}
