//! The linear plant the loop is closed on: the rigid wheel, or the compliant chain without its
//! nonlinear parts (module docs of [`super`]), in the period-scaled coordinates of the sampled
//! loop.

use nalgebra::DMatrix;
use twinworm_plant::compliant;

/// The linear plant the loop is closed on (SI at the wheel; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChainModel {
    /// The rigid wheel `J·θ'' = u`, `inertia` = `J` in kg·m².
    Rigid {
        /// `J`, kg·m².
        inertia: f64,
    },
    /// The compliant chain, frictionless, clutch engaged, no dead band: the linear part of
    /// [`compliant::Params`] (build it with [`ChainModel::compliant`]).
    Compliant {
        /// Total `J = J_r + J_k + J_w`, kg·m² (the rigid parameters' `inertia`).
        inertia: f64,
        /// Inertia split, stiffnesses and damping ratio; the dead band, friction shares,
        /// amplifier offset and cogging are not used.
        drive: compliant::Drive,
        /// Viscous term `B` on the worm group, N·m·s/rad (the rigid parameters'
        /// `friction.viscous`).
        viscous: f64,
    },
}

impl ChainModel {
    /// The rigid wheel of the rigid plant's parameters.
    pub fn rigid(params: &twinworm_plant::Params) -> Self {
        Self::Rigid {
            inertia: params.inertia,
        }
    }

    /// The linear chain of the compliant plant's parameters.
    pub fn compliant(params: &compliant::Params) -> Self {
        Self::Compliant {
            inertia: params.rigid.inertia,
            drive: params.drive,
            viscous: params.rigid.friction.viscous,
        }
    }

    /// Total inertia `J`, kg·m².
    pub fn total_inertia(&self) -> f64 {
        match *self {
            Self::Rigid { inertia } | Self::Compliant { inertia, .. } => inertia,
        }
    }

    /// The undamped natural frequencies of the chain, rad/s, ascending, without the rigid-body
    /// mode: the roots of `det(K − ω²·M)`, from the eigenvalues of `M^{−½}·K·M^{−½}` with
    /// `M = diag(J_r, J_k, J_w)` and the stiffness matrix `K` of the module docs. Empty for
    /// the rigid wheel or invalid parameters. The default drive: ≈ 1884 and 4222 rad/s.
    pub fn modes(&self) -> Vec<f64> {
        let Self::Compliant { inertia, drive, .. } = *self else {
            return Vec::new();
        };
        let j = [
            drive.rotor_inertia,
            drive.worm_inertia,
            inertia - drive.rotor_inertia - drive.worm_inertia,
        ];
        let (k1, k2) = (drive.shaft_stiffness, drive.mesh_stiffness);
        if j.into_iter().chain([k1, k2]).any(|v| positive(v).is_none()) {
            return Vec::new();
        }
        let k = [[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]];
        let m = DMatrix::from_fn(3, 3, |a, b| k[a][b] / (j[a] * j[b]).sqrt());
        let mut w: Vec<f64> = m
            .symmetric_eigenvalues()
            .iter()
            .map(|&l| l.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        // The rigid-body mode is zero up to rounding.
        w.into_iter().skip(1).collect()
    }

    /// `(A, B)` in period-scaled coordinates (time in periods, velocities as `ω·T`, input as
    /// `u·T²/J`); `None` if a parameter is not finite and positive (damping ≥ 0).
    pub(super) fn scaled(&self, period: f64) -> Option<(DMatrix<f64>, Vec<f64>)> {
        let t = period;
        match *self {
            Self::Rigid { inertia } => {
                positive(inertia)?;
                let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
                Some((a, vec![0.0, 1.0]))
            }
            Self::Compliant {
                inertia,
                drive,
                viscous,
            } => {
                // The plant's own damping law, on these inertias.
                let mut p = compliant::Params::DEFAULT;
                p.rigid.inertia = inertia;
                p.drive = drive;
                let d = &p.drive;
                let j = [d.rotor_inertia, d.worm_inertia, p.wheel_inertia()];
                let (c1, c2) = p.damping();
                let (k1, k2, b) = (d.shaft_stiffness, d.mesh_stiffness, viscous);
                for v in j.into_iter().chain([k1, k2, inertia]) {
                    positive(v)?;
                }
                for v in [c1, c2, b] {
                    (v.is_finite() && v >= 0.0).then_some(())?;
                }
                // Stiffness and damping matrices of the three bodies (ω' = −M⁻¹(K·θ + C·ω)).
                let k = [[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]];
                let c = [[c1, -c1, 0.0], [-c1, c1 + c2 + b, -c2], [0.0, -c2, c2]];
                let mut a = DMatrix::zeros(6, 6);
                for i in 0..3 {
                    a[(i, 3 + i)] = 1.0;
                    for m in 0..3 {
                        a[(3 + i, m)] = -k[i][m] * t * t / j[i];
                        a[(3 + i, 3 + m)] = -c[i][m] * t / j[i];
                    }
                }
                let mut bv = vec![0.0; 6];
                bv[3] = inertia / j[0];
                Some((a, bv))
            }
        }
    }
}

pub(super) fn positive(v: f64) -> Option<()> {
    (v.is_finite() && v > 0.0).then_some(())
}
