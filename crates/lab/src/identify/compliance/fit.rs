//! The fit: the exact sampled response of the linear chain, the weighted residuals against
//! the measured lines, and a Levenberg–Marquardt search over the logarithms of the unknowns
//! with the standard errors from its covariance.

use super::super::{IdentifyError, trace::Trace};
use super::{DriveConfig, Response, response};
use nalgebra::{Complex, DMatrix, DVector};

/// Parameters of the linear chain (SI at the wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainParams {
    /// Total `J`, kg·m².
    pub inertia: f64,
    /// `J_r`, kg·m².
    pub rotor_inertia: f64,
    /// `J_k`, kg·m².
    pub worm_inertia: f64,
    /// `k₁`, N·m/rad.
    pub shaft_stiffness: f64,
    /// `k₂`, N·m/rad.
    pub mesh_stiffness: f64,
    /// `ζ` per coupling.
    pub damping_ratio: f64,
}

impl ChainParams {
    /// `J_w = J − J_r − J_k`, kg·m².
    pub fn wheel_inertia(&self) -> f64 {
        self.inertia - self.rotor_inertia - self.worm_inertia
    }

    /// The undamped mode frequencies `(ω₁, ω₂)`, rad/s (NaN if invalid).
    pub fn modes(&self) -> (f64, f64) {
        let (jr, jk, jw) = (self.rotor_inertia, self.worm_inertia, self.wheel_inertia());
        let (k1, k2) = (self.shaft_stiffness, self.mesh_stiffness);
        // det(K − λM)/λ = a·λ² − b·λ + c.
        let a = jr * jk * jw;
        let b = k1 * jw * (jr + jk) + k2 * jr * (jk + jw);
        let c = k1 * k2 * self.inertia;
        let d = (b * b - 4.0 * a * c).sqrt();
        (((b - d) / (2.0 * a)).sqrt(), ((b + d) / (2.0 * a)).sqrt())
    }

    /// Sampled (zero-order hold, period `period`) response from the torque to the wheel angle
    /// at `omegas` (rad/s), rad/(N·m). `None` for invalid parameters.
    pub fn sampled_response(&self, period: f64, omegas: &[f64]) -> Option<Vec<Complex<f64>>> {
        self.sampled_responses(period, omegas)
            .map(|g| g.into_iter().map(|[_, wheel]| wheel).collect())
    }

    /// Sampled responses from the torque to `[θ_r, θ_w]` (rotor, wheel) at `omegas` (rad/s),
    /// rad/(N·m): `G(z) = C(zI − Φ)⁻¹Γ` of the exact zero-order-hold discretisation of the
    /// chain. `None` for invalid parameters.
    pub fn sampled_responses(&self, period: f64, omegas: &[f64]) -> Option<Vec<[Complex<f64>; 2]>> {
        let t = period;
        let j = [self.rotor_inertia, self.worm_inertia, self.wheel_inertia()];
        let (k1, k2, z) = (
            self.shaft_stiffness,
            self.mesh_stiffness,
            self.damping_ratio,
        );
        if j.iter()
            .chain(&[k1, k2, t])
            .any(|v| !(v.is_finite() && *v > 0.0))
            || !(z.is_finite() && z >= 0.0)
        {
            return None;
        }
        let red = |a: f64, b: f64| a * b / (a + b);
        let c1 = 2.0 * z * (k1 * red(j[0], j[1])).sqrt();
        let c2 = 2.0 * z * (k2 * red(j[1], j[2])).sqrt();
        let k = [[k1, -k1, 0.0], [-k1, k1 + k2, -k2], [0.0, -k2, k2]];
        let c = [[c1, -c1, 0.0], [-c1, c1 + c2, -c2], [0.0, -c2, c2]];
        // Time in periods, velocities as ω·T, input as u·T²/J (as in `stability`).
        let mut a = DMatrix::<f64>::zeros(7, 7);
        for i in 0..3 {
            a[(i, 3 + i)] = 1.0;
            for m in 0..3 {
                a[(3 + i, m)] = -k[i][m] * t * t / j[i];
                a[(3 + i, 3 + m)] = -c[i][m] * t / j[i];
            }
        }
        a[(3, 6)] = self.inertia / j[0];
        let e = a.exp();
        let scale = t * t / self.inertia;
        let phi = e.view((0, 0), (6, 6)).map(|v| Complex::new(v, 0.0));
        let gamma = DVector::from_fn(6, |i, _| Complex::new(e[(i, 6)] * scale, 0.0));
        omegas
            .iter()
            .map(|&w| {
                let z = Complex::new((w * t).cos(), (w * t).sin());
                let m = DMatrix::<Complex<f64>>::identity(6, 6) * z - &phi;
                let x = m.lu().solve(&gamma)?;
                (x[0].re.is_finite() && x[2].re.is_finite()).then_some([x[0], x[2]])
            })
            .collect()
    }
}

/// Weighted residuals of the chain `p` against `r` (re and im of each line, the wheel's
/// lines first, then the motor's when measured).
pub(super) fn residuals(p: &ChainParams, r: &Response, period: f64) -> Option<DVector<f64>> {
    let g = p.sampled_responses(period, &r.omega)?;
    let channels = if r.motor.is_empty() { 1 } else { 2 };
    let mut out = DVector::zeros(2 * channels * g.len());
    for (m, [g_rotor, g_wheel]) in g.iter().enumerate() {
        let z = Complex::new((r.omega[m] * period).cos(), (r.omega[m] * period).sin());
        let e = (r.dy[m] - (z - 1.0) * g_wheel * r.u[m]) / r.sigma[m];
        out[2 * m] = e.re;
        out[2 * m + 1] = e.im;
        if let Some(&(dr, sigma)) = r.motor.get(m) {
            let e = (dr - (z - 1.0) * g_rotor * r.u[m]) / sigma;
            out[2 * (g.len() + m)] = e.re;
            out[2 * (g.len() + m) + 1] = e.im;
        }
    }
    Some(out)
}

/// The forward-difference Jacobian of `residual` at `x` (step 1e-6 in each coordinate, the
/// logarithms), from its value `e0` there; `None` where the residual cannot be evaluated.
fn forward_jacobian(
    residual: &dyn Fn(&[f64]) -> Option<DVector<f64>>,
    x: &[f64],
    e0: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    let mut jac = DMatrix::zeros(e0.len(), x.len());
    for i in 0..x.len() {
        let mut y = x.to_vec();
        y[i] += 1e-6;
        let e = residual(&y)?;
        jac.set_column(i, &((e - e0) / 1e-6));
    }
    Some(jac)
}

/// Levenberg–Marquardt on `cost = |e(x)|²` from each of `starts`; the best end point and its
/// cost. Steps are clamped to ±0.5 per coordinate (the coordinates are logarithms).
fn least_squares(
    residual: &dyn Fn(&[f64]) -> Option<DVector<f64>>,
    starts: &[Vec<f64>],
) -> Option<(Vec<f64>, f64)> {
    let jacobian = |x: &[f64], e0: &DVector<f64>| forward_jacobian(residual, x, e0);
    let mut best: Option<(Vec<f64>, f64)> = None;
    for start in starts {
        let mut x = start.clone();
        let Some(mut c) = residual(&x).map(|e| e.norm_squared()) else {
            continue;
        };
        let mut lambda = 1e-2;
        for _ in 0..200 {
            let Some(e0) = residual(&x) else { break };
            let Some(jac) = jacobian(&x, &e0) else { break };
            let jtj = jac.transpose() * &jac;
            let g = jac.transpose() * &e0;
            let mut improved = false;
            for _ in 0..20 {
                let mut a = jtj.clone();
                for i in 0..x.len() {
                    a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
                }
                let Some(step) = a.lu().solve(&(-&g)) else {
                    break;
                };
                let y: Vec<f64> = x
                    .iter()
                    .zip(step.iter())
                    .map(|(xi, si)| xi + si.clamp(-0.5, 0.5))
                    .collect();
                match residual(&y).map(|e| e.norm_squared()) {
                    Some(cy) if cy < c => {
                        let done = (c - cy) < 1e-10 * c;
                        x = y;
                        c = cy;
                        lambda = (lambda / 3.0).max(1e-9);
                        improved = !done;
                        break;
                    }
                    _ => lambda *= 4.0,
                }
            }
            if !improved {
                break;
            }
        }
        if best.as_ref().is_none_or(|(_, cb)| c < *cb) {
            best = Some((x, c));
        }
    }
    best.filter(|(_, c)| c.is_finite())
}

/// The chain fitted to a multisine response, with the fit's statistics.
pub(crate) struct ChainFit {
    pub(crate) chain: ChainParams,
    pub(super) rel_std_error: [f64; 4],
    pub(super) rotor_inertia_rel_std_error: Option<f64>,
    pub(super) rms_residual: f64,
    pub(super) lines: usize,
}

/// Fits the chain to the multisine response of `trace` with `J = inertia`: over
/// `ln(J_k, k₁, k₂, ζ)` with `J_r` held at [`DriveConfig::rotor_inertia`] when the trace has
/// no motor readings, over `ln(J_k, k₁, k₂, ζ, J_r)` when it has.
pub(crate) fn fit_chain(
    trace: &Trace,
    inertia: f64,
    drive: &DriveConfig,
) -> Result<ChainFit, IdentifyError> {
    let r = response(trace, drive)?;
    let period = trace.period;
    let with_motor = !r.motor.is_empty();
    let make = |x: &[f64]| ChainParams {
        inertia,
        rotor_inertia: x.get(4).map_or(drive.rotor_inertia, |v| v.exp()),
        worm_inertia: x[0].exp(),
        shaft_stiffness: x[1].exp(),
        mesh_stiffness: x[2].exp(),
        damping_ratio: x[3].exp(),
    };
    let residual = |x: &[f64]| residuals(&make(x), &r, period);
    let s = drive.start;
    // A few starts spread over the first mode (the fit has local minima a line apart); with
    // a motor encoder also over the rotor's share of `J` (no prior on the split).
    let rotor_shares: &[f64] = if with_motor { &[0.3, 0.5, 0.7] } else { &[0.0] };
    let mut starts = Vec::new();
    for &share in rotor_shares {
        for scale in [1.0, 0.7, 1.4, 0.5, 2.0] {
            let mut x = vec![
                s[0].ln(),
                (s[1] * scale).ln(),
                (s[2] * scale).ln(),
                s[3].ln(),
            ];
            if with_motor {
                x[0] = s[0].min(0.9 * (1.0 - share) * inertia).ln();
                x.push((share * inertia).ln());
            }
            starts.push(x);
        }
    }
    let (x, c) = least_squares(&residual, &starts)
        .ok_or(IdentifyError::Fit("the drive model could not be evaluated"))?;
    let chain = make(&x);
    if chain.wheel_inertia().is_nan() || chain.wheel_inertia() <= 0.0 {
        return Err(IdentifyError::Fit("the fitted inertias leave no wheel"));
    }
    let e0 = residual(&x).ok_or(IdentifyError::Fit("bad fitted drive"))?;
    let dof = (e0.len() as f64 - x.len() as f64).max(1.0);
    let s2 = c / dof;
    let jac = forward_jacobian(&residual, &x, &e0).ok_or(IdentifyError::Fit("bad fitted drive"))?;
    let cov = (jac.transpose() * jac)
        .try_inverse()
        .ok_or(IdentifyError::Fit("the drive fit is singular"))?
        * s2;
    let sd = |i: usize| cov[(i, i)].max(0.0).sqrt();
    Ok(ChainFit {
        chain,
        rel_std_error: core::array::from_fn(sd),
        rotor_inertia_rel_std_error: with_motor.then(|| sd(4)),
        rms_residual: s2.sqrt(),
        lines: r.omega.len(),
    })
}
