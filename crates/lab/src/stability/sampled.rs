//! The sampled PD loop on one plant: the zero-order-hold discretisation, the closed-loop
//! matrix of the discrete law, its spectral radius, and the scan and bisection for the
//! critical gain (module docs of [`super`]).

use super::chain::{ChainModel, positive};
use nalgebra::{DMatrix, Schur};
use twinworm_control::pd;

/// Lowest `Kp / Kp0` of the scan.
const RATIO_MIN: f64 = 1e-4;
/// Highest `Kp / Kp0` of the scan.
const RATIO_MAX: f64 = 1e6;
/// Grid points per octave of the scan.
const PER_OCTAVE: f64 = 8.0;
/// Relative width at which the bisection stops.
const BISECT_TOL: f64 = 1e-10;

/// The sampled PD loop on one plant, discretised once; the gain is a parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    /// `Φ` in scaled coordinates, `n × n`.
    pub(super) phi: DMatrix<f64>,
    /// `Γ` in scaled coordinates.
    pub(super) gamma: Vec<f64>,
    /// Index of the output `y = θ_wheel` in the state.
    pub(super) output: usize,
    /// `T²/J` of the input scaling, s²/(kg·m²).
    pub(super) input_scale: f64,
    pub(super) period: f64,
    pub(super) beta: f64,
    pub(super) kp0: f64,
    pub(super) kd_factor: f64,
}

impl SampledLoop {
    /// The loop of `pd` on `model`, discretised with zero-order hold at `pd.axis.period`.
    ///
    /// `None` if the model or a used field of `pd` (period, inertia, `ωn`, `ζ`, filter time
    /// constant) is not finite and positive (`τ ≥ 0`).
    pub fn new(model: &ChainModel, pd: &pd::Config<f64>) -> Option<Self> {
        let t = pd.axis.period;
        for v in [t, pd.inertia, pd.omega_n, pd.zeta] {
            positive(v)?;
        }
        let tau = pd.axis.velocity_filter_tau;
        (tau.is_finite() && tau >= 0.0).then_some(())?;
        let beta = if tau > 0.0 {
            1.0 - (-t / tau).exp()
        } else {
            1.0
        };
        let (a, b) = model.scaled(t)?;
        let n = a.nrows();
        let mut aug = DMatrix::zeros(n + 1, n + 1);
        aug.view_mut((0, 0), (n, n)).copy_from(&a);
        for (i, bi) in b.iter().enumerate() {
            aug[(i, n)] = *bi;
        }
        // One period is one unit of scaled time.
        let e = aug.exp();
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma: Vec<f64> = (0..n).map(|i| e[(i, n)]).collect();
        if phi.iter().chain(&gamma).any(|v| !v.is_finite()) {
            return None;
        }
        Some(Self {
            phi,
            gamma,
            output: n / 2 - 1,
            input_scale: t * t / model.total_inertia(),
            period: t,
            beta,
            kp0: pd.kp0(),
            kd_factor: pd.kd_for(1.0),
        })
    }

    /// `Kp0` of the design, N·m/rad.
    pub fn kp0(&self) -> f64 {
        self.kp0
    }

    /// The closed-loop matrix `M(Kp)` on `(x, y_{k−1}, ω̂_{k−1})`, in scaled coordinates.
    pub(super) fn closed_loop(&self, kp: f64) -> DMatrix<f64> {
        let n = self.phi.nrows();
        let (p, w) = (n, n + 1);
        let kd = self.kd_factor * kp.sqrt();
        // Scaled gains: ũ = u·T²/J, velocity estimate as ω̂·T.
        let kps = kp * self.input_scale;
        let kds = kd * self.input_scale / self.period;
        let b = self.beta;
        // ω̂·T = (1 − β)·w + β(y − p);  ũ = −kps·y − kds·(ω̂·T).
        let mut u = vec![0.0; n + 2];
        u[self.output] = -kps - kds * b;
        u[p] = kds * b;
        u[w] = -kds * (1.0 - b);
        let mut m = DMatrix::zeros(n + 2, n + 2);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = self.phi[(i, j)];
            }
            for (j, uj) in u.iter().enumerate() {
                m[(i, j)] += self.gamma[i] * uj;
            }
        }
        m[(p, self.output)] = 1.0;
        m[(w, self.output)] = b;
        m[(w, p)] = -b;
        m[(w, w)] = 1.0 - b;
        m
    }

    /// Spectral radius of the closed loop at `kp` (N·m/rad); `None` if the eigenvalues do not
    /// converge or `kp` is not finite and ≥ 0.
    pub fn spectral_radius(&self, kp: f64) -> Option<f64> {
        (kp.is_finite() && kp >= 0.0).then_some(())?;
        spectral_radius_of(self.closed_loop(kp))
    }

    fn stable_at_ratio(&self, ratio: f64) -> Option<bool> {
        self.spectral_radius(ratio * self.kp0).map(|rho| rho < 1.0)
    }

    /// The critical `Kp / Kp0` (see the module docs); `None` if the loop is unstable over the
    /// whole scan, stable up to its top (`1e6`), or an eigenvalue problem fails.
    pub fn critical_kp_ratio(&self) -> Option<f64> {
        first_stable_edge(&|ratio| self.stable_at_ratio(ratio))
    }
}

pub(super) fn spectral_radius_of(m: DMatrix<f64>) -> Option<f64> {
    let n = m.nrows();
    let schur = Schur::try_new(m, f64::EPSILON, 1000 * n)?;
    let rho = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    rho.is_finite().then_some(rho)
}

/// The scan and bisection of the module docs on a stability predicate of `Kp / Kp0`.
pub(super) fn first_stable_edge(stable: &dyn Fn(f64) -> Option<bool>) -> Option<f64> {
    let step = 2f64.powf(1.0 / PER_OCTAVE);
    let mut ratio = RATIO_MIN;
    let mut last_stable = None;
    while ratio <= RATIO_MAX {
        match (stable(ratio)?, last_stable) {
            (true, _) => last_stable = Some(ratio),
            (false, Some(mut lo)) => {
                let mut hi = ratio;
                while hi - lo > BISECT_TOL * hi {
                    let mid = 0.5 * (lo + hi);
                    if stable(mid)? {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            (false, None) => {}
        }
        ratio *= step;
    }
    None
}
