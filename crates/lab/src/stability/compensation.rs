//! Linear filters in the sampled loop: second-order sections on the velocity estimate or on
//! the torque command, their states appended to the closed loop's (module docs of
//! [`super`]).

use super::sampled::{SampledLoop, first_stable_edge, spectral_radius_of};
use nalgebra::DMatrix;
use twinworm_control::{filter::Coefficients, pd};

/// Linear filters added to the PD law, in series, in the order given (see
/// [`SampledLoop::closed_loop_compensated`]):
///
/// ```text
/// u_k = T(z)·(Kp·e_k − Kd·D(z)·ω̂_k)
/// ```
///
/// `derivative` is `D(z)` on the velocity estimate (it feeds the derivative term only, so
/// this is also "a filter on the velocity estimate"), `torque` is `T(z)` on the command.
/// Empty lists are the plain law of the module docs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Compensation {
    /// Sections on the velocity estimate, before `Kd`.
    pub derivative: Vec<Coefficients<f64>>,
    /// Sections on the torque command `Kp·e − Kd·ω̂`.
    pub torque: Vec<Coefficients<f64>>,
}

impl Compensation {
    /// The plain PD law (no filter).
    pub fn none() -> Self {
        Self::default()
    }

    /// The filters `pd` runs: its `torque_filter`, if any.
    pub fn of_pd(pd: &pd::Config<f64>) -> Self {
        Self {
            torque: pd
                .torque_filter
                .iter()
                .map(|f| f.coefficients(pd.axis.period))
                .collect(),
            ..Self::default()
        }
    }

    /// One section on the torque command.
    pub fn torque(section: Coefficients<f64>) -> Self {
        Self {
            torque: vec![section],
            ..Self::default()
        }
    }

    /// One section on the velocity estimate (the derivative path).
    pub fn derivative(section: Coefficients<f64>) -> Self {
        Self {
            derivative: vec![section],
            ..Self::default()
        }
    }

    pub(super) fn states(&self) -> usize {
        2 * (self.derivative.len() + self.torque.len())
    }
}

impl SampledLoop {
    /// The closed-loop matrix with `comp`'s filters, on
    /// `z = (x, y_{k−1}, ω̂_{k−1}, derivative sections' states, torque sections' states)` in
    /// scaled coordinates (the filters are linear, so their states carry the scaled units of
    /// their inputs). Each section runs `out = b₀·in + s₁`, `s₁' = b₁·in − a₁·out + s₂`,
    /// `s₂' = b₂·in − a₂·out`. With no filters it is the matrix of the plain law.
    pub fn closed_loop_compensated(&self, kp: f64, comp: &Compensation) -> DMatrix<f64> {
        let n = self.phi.nrows();
        let size = n + 2 + comp.states();
        let (p, w) = (n, n + 1);
        let kd = self.kd_factor * kp.sqrt();
        let kps = kp * self.input_scale;
        let kds = kd * self.input_scale / self.period;
        let b = self.beta;
        let unit = |i: usize| {
            let mut r = vec![0.0; size];
            r[i] = 1.0;
            r
        };
        let comb = |terms: &[(f64, &[f64])]| -> Vec<f64> {
            (0..size)
                .map(|j| terms.iter().map(|(c, r)| c * r[j]).sum())
                .collect()
        };
        // Rows of the next state, filled as the signals are formed.
        let mut next: Vec<Vec<f64>> = vec![vec![0.0; size]; size];
        let y = unit(self.output);
        // ω̂_k·T = β(y − p) + (1 − β)w.
        let vel = comb(&[(b, &y), (-b, &unit(p)), (1.0 - b, &unit(w))]);
        next[p] = y.clone();
        next[w] = vel.clone();
        let mut state = n + 2;
        let mut run =
            |sections: &[Coefficients<f64>], input: Vec<f64>, next: &mut Vec<Vec<f64>>| {
                let mut sig = input;
                for s in sections {
                    let (s1, s2) = (state, state + 1);
                    state += 2;
                    let out = comb(&[(s.b0, &sig), (1.0, &unit(s1))]);
                    next[s1] = comb(&[(s.b1, &sig), (-s.a1, &out), (1.0, &unit(s2))]);
                    next[s2] = comb(&[(s.b2, &sig), (-s.a2, &out)]);
                    sig = out;
                }
                sig
            };
        let d = run(&comp.derivative, vel, &mut next);
        let v = comb(&[(-kps, &y), (-kds, &d)]);
        let u = run(&comp.torque, v, &mut next);
        for (i, row) in next.iter_mut().enumerate().take(n) {
            for (j, r) in row.iter_mut().enumerate().take(n) {
                *r += self.phi[(i, j)];
            }
            for (j, uj) in u.iter().enumerate() {
                row[j] += self.gamma[i] * uj;
            }
        }
        DMatrix::from_fn(size, size, |i, j| next[i][j])
    }

    /// Spectral radius of the loop with `comp` at `kp` (N·m/rad); `None` as for
    /// [`SampledLoop::spectral_radius`].
    pub fn spectral_radius_compensated(&self, kp: f64, comp: &Compensation) -> Option<f64> {
        (kp.is_finite() && kp >= 0.0).then_some(())?;
        spectral_radius_of(self.closed_loop_compensated(kp, comp))
    }

    /// The critical `Kp / Kp0` of the loop with `comp`, found as [`SampledLoop::critical_kp_ratio`]
    /// finds the plain one.
    pub fn critical_kp_ratio_compensated(&self, comp: &Compensation) -> Option<f64> {
        let stable = |r: f64| {
            self.spectral_radius_compensated(r * self.kp0, comp)
                .map(|rho| rho < 1.0)
        };
        first_stable_edge(&stable)
    }
}
