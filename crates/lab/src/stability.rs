//! The sampled closed-loop stability limit of `Kp` for the PD law, on the rigid wheel and on
//! the linear compliant drive.
//!
//! The fuzzy controllers raise `Kp` (with `Kd = 2ζ·√(J·Kp)` following it) up to
//! `kp_max_ratio·Kp0`. `twinworm_control::pd` checks that bound against the rigid wheel only;
//! the compliant drive of `twinworm_plant::compliant` goes unstable at a small fraction of it.
//! This module computes the bound on either model, exactly for the linear sampled loop.
//!
//! ```
//! use twinworm_control::pd;
//! use twinworm_lab::stability::{self, ChainModel};
//! use twinworm_plant::compliant;
//!
//! let pd = pd::Config::<f64>::default(); // J = 1.62 kg·m², ωn = 100 rad/s, ζ = 1, T = 1 ms
//! let rigid = stability::critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
//! let drive = ChainModel::compliant(&compliant::Params::default());
//! let compliant = stability::critical_kp_ratio(&drive, &pd).unwrap();
//! assert!((49.0..49.5).contains(&rigid)); // the Jury bound of `pd::is_discrete_stable`
//! assert!(compliant < rigid / 4.0);
//! let safe = stability::safe_kp_max_ratio(&drive, &pd).unwrap();
//! assert_eq!(safe, stability::GAIN_MARGIN * compliant);
//! ```
//!
//! # Plant
//!
//! SI at the wheel (rad, rad/s, N·m, kg·m², s). [`ChainModel::Rigid`]: `J·θ'' = u`.
//! [`ChainModel::Compliant`]: the chain of the compliant plant with its nonlinear parts
//! removed (no friction, clutch engaged, no dead band, no cogging or amplifier offset, no
//! torque limit), six states `x = (θ_r, θ_k, θ_w, ω_r, ω_k, ω_w)`:
//!
//! ```text
//! J_r ω_r' = u − T₁
//! J_k ω_k' = T₁ − T₂ − B·ω_k
//! J_w ω_w' = T₂                       J_w = J − J_r − J_k
//! T₁ = k₁(θ_r − θ_k) + c₁(ω_r − ω_k),  T₂ = k₂(θ_k − θ_w) + c₂(ω_k − ω_w)
//! y  = θ_w
//! ```
//!
//! `(c₁, c₂)` are [`compliant::Params::damping`], `B` the rigid parameters' viscous term
//! (0 by default); the friction profiles, shares, dead band, actuator and encoder of the
//! parameters are not used. The bound is that of the linear chain about a sliding, engaged
//! operating point; stick-slip and the handover rattle are outside it.
//!
//! # Sampled loop
//!
//! The loop period `T` is the controller's (`pd.axis.period`). `u` is held over each period
//! (zero-order hold), so `x_{k+1} = Φ·x_k + Γ·u_k` exactly, with
//! `[[Φ, Γ], [0, 1]] = exp([[A, B], [0, 0]]·T)`. The matrix exponential is taken in
//! coordinates scaled by the period (angles in rad, velocities as `ω·T`, the input as
//! `u·T²/J`), where every entry is of order `k·T²/J` or less; the eigenvalues do not depend on
//! the scaling.
//!
//! The controller is the exact discrete law of `twinworm_control::pd` as the runner applies it
//! each tick (read, compute, write, hold), without encoder quantisation and at target `r = 0`:
//!
//! ```text
//! e_k  = r − y_k
//! ω̂_k  = ω̂_{k−1} + β((y_k − y_{k−1})/T − ω̂_{k−1}),  β = 1 − e^{−T/τ} (τ = velocity_filter_tau; β = 1 for τ = 0)
//! u_k  = Kp·e_k − Kd·ω̂_k,  Kd = 2ζ·√(J_design·Kp)   applied over [kT, (k+1)T)
//! ```
//!
//! The closed loop's state is `z_k = (x_k, y_{k−1}, ω̂_{k−1})`; `z_{k+1} = M(Kp)·z_k`, and the
//! loop is stable when the spectral radius of `M` is below 1. `J_design` and `ζ` are the
//! controller's (`pd.inertia`, `pd.zeta`), `Kp0 = pd.kp0()`; the plant's inertias are the
//! model's, so a mismatched design is analysed as it would run.
//!
//! # The critical ratio
//!
//! [`critical_kp_ratio`] scans `Kp/Kp0` on a geometric grid (8 points per octave) from
//! `1e-4` to `1e6`, takes the first stable point, and bisects between it and the next
//! unstable grid point for spectral radius 1 (to a relative 1e-10). It is the upper edge of
//! the first stable interval: a stable window above an unstable one is not reported, and an
//! unstable window narrower than a grid step (9 %) could be missed.
//!
//! # Margin
//!
//! [`safe_kp_max_ratio`] is [`GAIN_MARGIN`]` = 0.5` times the critical ratio: a 6 dB gain
//! margin, the textbook minimum for a loop whose plant is known only approximately. Here:
//! the model has no computation delay (a real board writes the torque some fraction of a
//! period after reading, which lowers the bound), the fuzzy controllers vary `Kp` in time,
//! which a frozen-gain eigenvalue test does not cover, and the stiffnesses and damping are
//! engineering estimates. The margin covers an error of a factor 2 in the bound, which the
//! mesh stiffness alone uses up: the critical ratio falls steeply with `k₂` (4.0 at
//! `k₂ = 0.7e6`, 25 % below the default's estimate, against the safe 4.66 of the default).
//! Nor does it cover the documented ranges of the drive: over them the critical ratio of the
//! default design spans about 1.2 (`k₁ = 1e6`) to 25 (`k₂ = 3e6`), so the bound is only as
//! good as the stiffnesses it is computed from, which are worth identifying. At the safe gain of the default drive the spectral radius is 0.908, below its 0.930 at `Kp0`
//! (where the slow, rigid-like poles dominate).

//!
//! # Filters in the loop
//!
//! [`Compensation`] adds second-order sections ([`Biquad`]) on the velocity estimate or on
//! the torque command; [`SampledLoop::closed_loop_compensated`] appends their states to `z`,
//! and [`critical_kp_ratio`] includes a configured `pd.torque_filter`. On the default
//! compliant drive (first mode `ω₁` ≈ 1884 rad/s, [`ChainModel::modes`]) the plain loop
//! goes unstable at 9.31·Kp0 through a pole near 1411 rad/s, between the loop's crossover
//! and the mode, not at the mode itself; hence what the survey (the ignored tests of the
//! `candidates` modules) finds: a notch at `ω₁` (ζ_p 0.5, full depth) only reaches 13.3
//! (best over frequency, width and depth ≈ 13.9, on either path), a first-order velocity
//! low-pass 17.2 (τ = 1 ms), a second-order low-pass ≤ 12.3, a lag on the derivative path
//! ≤ 28, and a lag on the torque command, `(s/ω_z + 1)/(s/ω_p + 1)` with `ω_z = ω₁/4`,
//! `ω_p = ω_z/3`, 65.3: it keeps `Kp` at DC (the stiffness against friction) and cuts the
//! loop gain at and above the mode to a third.

use nalgebra::{DMatrix, Schur};
use twinworm_control::{filter::TorqueFilter, pd};
use twinworm_plant::compliant;

/// `Kp / Kp0` margin of [`safe_kp_max_ratio`]: 0.5, a 6 dB gain margin (see the module docs).
pub const GAIN_MARGIN: f64 = 0.5;

/// Lowest `Kp / Kp0` of the scan.
const RATIO_MIN: f64 = 1e-4;
/// Highest `Kp / Kp0` of the scan.
const RATIO_MAX: f64 = 1e6;
/// Grid points per octave of the scan.
const PER_OCTAVE: f64 = 8.0;
/// Relative width at which the bisection stops.
const BISECT_TOL: f64 = 1e-10;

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
    fn scaled(&self, period: f64) -> Option<(DMatrix<f64>, Vec<f64>)> {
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

/// The sampled PD loop on one plant, discretised once; the gain is a parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    /// `Φ` in scaled coordinates, `n × n`.
    phi: DMatrix<f64>,
    /// `Γ` in scaled coordinates.
    gamma: Vec<f64>,
    /// Index of the output `y = θ_wheel` in the state.
    output: usize,
    /// `T²/J` of the input scaling, s²/(kg·m²).
    input_scale: f64,
    period: f64,
    beta: f64,
    kp0: f64,
    kd_factor: f64,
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
    fn closed_loop(&self, kp: f64) -> DMatrix<f64> {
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
        let m = self.closed_loop(kp);
        let n = m.nrows();
        let schur = Schur::try_new(m, f64::EPSILON, 1000 * n)?;
        let rho = schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        rho.is_finite().then_some(rho)
    }

    fn stable_at_ratio(&self, ratio: f64) -> Option<bool> {
        self.spectral_radius(ratio * self.kp0).map(|rho| rho < 1.0)
    }

    /// The critical `Kp / Kp0` (see the module docs); `None` if the loop is unstable over the
    /// whole scan, stable up to its top (`1e6`), or an eigenvalue problem fails.
    pub fn critical_kp_ratio(&self) -> Option<f64> {
        let step = 2f64.powf(1.0 / PER_OCTAVE);
        let mut ratio = RATIO_MIN;
        let mut last_stable = None;
        while ratio <= RATIO_MAX {
            let stable = self.stable_at_ratio(ratio)?;
            match (stable, last_stable) {
                (true, _) => last_stable = Some(ratio),
                (false, Some(lo)) => return self.bisect(lo, ratio),
                (false, None) => {}
            }
            ratio *= step;
        }
        None
    }

    /// Bisects `[lo, hi]`, stable at `lo`, unstable at `hi`.
    fn bisect(&self, mut lo: f64, mut hi: f64) -> Option<f64> {
        while hi - lo > BISECT_TOL * hi {
            let mid = 0.5 * (lo + hi);
            if self.stable_at_ratio(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

/// The critical `Kp / Kp0` of the PD law of `pd` on `design`: the spectral radius of the
/// sampled closed loop reaches 1 there (see the module docs). `None` if an input is invalid
/// or no stable-to-unstable edge lies in `[1e-4, 1e6]`. A `pd.torque_filter` is in the
/// loop ([`Compensation::of_pd`]); without one this is the plain law of the module docs.
pub fn critical_kp_ratio(design: &ChainModel, pd: &pd::Config<f64>) -> Option<f64> {
    let lp = SampledLoop::new(design, pd)?;
    match pd.torque_filter {
        None => lp.critical_kp_ratio(),
        Some(_) => lp.critical_kp_ratio_compensated(&Compensation::of_pd(pd)),
    }
}

/// The safe `kp_max_ratio`: [`GAIN_MARGIN`] × [`critical_kp_ratio`] (6 dB). `None` as for
/// [`critical_kp_ratio`]. It can be below 1 (a design whose nominal `Kp0` is itself beyond
/// the safe bound), which the fuzzy controllers' `kp_max_ratio ≥ 1` cannot express.
pub fn safe_kp_max_ratio(design: &ChainModel, pd: &pd::Config<f64>) -> Option<f64> {
    critical_kp_ratio(design, pd).map(|r| GAIN_MARGIN * r)
}

/// A discrete second-order section in the loop (coefficients per sample, `a₀ = 1`):
///
/// ```text
/// H(z) = (b₀ + b₁z⁻¹ + b₂z⁻²) / (1 + a₁z⁻¹ + a₂z⁻²)
/// ```
///
/// A first-order section has `b₂ = a₂ = 0`. It is realised in the transposed direct form II,
/// two states per section, as `twinworm_control::filter` runs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// `(b₀, b₁, b₂)`.
    pub b: [f64; 3],
    /// `(a₁, a₂)`.
    pub a: [f64; 2],
}

impl Biquad {
    /// The section of a `twinworm_control::filter::NotchConfig`.
    pub fn of_notch(notch: &twinworm_control::filter::NotchConfig<f64>, period: f64) -> Self {
        Self::of_filter(&TorqueFilter::Notch(*notch), period)
    }

    /// The section a `twinworm_control::filter::TorqueFilter` runs at `period` (s).
    pub fn of_filter(filter: &TorqueFilter<f64>, period: f64) -> Self {
        let c = filter.coefficients(period);
        Self {
            b: [c.b0, c.b1, c.b2],
            a: [c.a1, c.a2],
        }
    }

    /// `H(e^{jωT})` as `(re, im)`.
    pub fn response(&self, omega: f64, period: f64) -> (f64, f64) {
        let w = omega * period;
        let z1 = nalgebra::Complex::new(w.cos(), -w.sin()); // z⁻¹
        let z2 = z1 * z1;
        let one = nalgebra::Complex::new(1.0, 0.0);
        let num = one * self.b[0] + z1 * self.b[1] + z2 * self.b[2];
        let den = one + z1 * self.a[0] + z2 * self.a[1];
        let h = num / den;
        (h.re, h.im)
    }
}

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
    pub derivative: Vec<Biquad>,
    /// Sections on the torque command `Kp·e − Kd·ω̂`.
    pub torque: Vec<Biquad>,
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
                .map(|f| Biquad::of_filter(f, pd.axis.period))
                .collect(),
            ..Self::default()
        }
    }

    /// One section on the torque command.
    pub fn torque(section: Biquad) -> Self {
        Self {
            torque: vec![section],
            ..Self::default()
        }
    }

    /// One section on the velocity estimate (the derivative path).
    pub fn derivative(section: Biquad) -> Self {
        Self {
            derivative: vec![section],
            ..Self::default()
        }
    }

    fn states(&self) -> usize {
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
        let mut run = |sections: &[Biquad], input: Vec<f64>, next: &mut Vec<Vec<f64>>| {
            let mut sig = input;
            for s in sections {
                let (s1, s2) = (state, state + 1);
                state += 2;
                let out = comb(&[(s.b[0], &sig), (1.0, &unit(s1))]);
                next[s1] = comb(&[(s.b[1], &sig), (-s.a[0], &out), (1.0, &unit(s2))]);
                next[s2] = comb(&[(s.b[2], &sig), (-s.a[1], &out)]);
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

/// [`critical_kp_ratio`] with the filters of `comp` in the loop.
pub fn critical_kp_ratio_with(
    design: &ChainModel,
    pd: &pd::Config<f64>,
    comp: &Compensation,
) -> Option<f64> {
    SampledLoop::new(design, pd)?.critical_kp_ratio_compensated(comp)
}

/// [`safe_kp_max_ratio`] with the filters of `comp` in the loop.
pub fn safe_kp_max_ratio_with(
    design: &ChainModel,
    pd: &pd::Config<f64>,
    comp: &Compensation,
) -> Option<f64> {
    critical_kp_ratio_with(design, pd, comp).map(|r| GAIN_MARGIN * r)
}

fn spectral_radius_of(m: DMatrix<f64>) -> Option<f64> {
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
fn first_stable_edge(stable: &dyn Fn(f64) -> Option<bool>) -> Option<f64> {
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

fn positive(v: f64) -> Option<()> {
    (v.is_finite() && v > 0.0).then_some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use twinworm_control::pd::is_discrete_stable;

    /// The rigid bound of `pd::is_discrete_stable` (Jury test), by bisection.
    fn jury_ratio(pd: &pd::Config<f64>) -> f64 {
        let stable = |r: f64| {
            let kp = r * pd.kp0();
            is_discrete_stable(pd.inertia, kp, pd.kd_for(kp), pd.axis.period)
        };
        let (mut lo, mut hi) = (1.0, 1e5);
        assert!(stable(lo) && !stable(hi));
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if stable(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    #[test]
    fn stability_rigid_bound_matches_the_jury_test() {
        for zeta in [1.0, 1.5, 3.0] {
            for period in [1e-3, 2e-4] {
                for inertia in [1.62, 0.5] {
                    let mut pd = pd::Config::<f64> {
                        zeta,
                        inertia,
                        ..Default::default()
                    };
                    pd.axis.period = period;
                    let ours = critical_kp_ratio(&ChainModel::Rigid { inertia }, &pd).unwrap();
                    let jury = jury_ratio(&pd);
                    assert!(
                        (ours / jury - 1.0).abs() < 1e-6,
                        "ζ {zeta}, T {period}, J {inertia}: {ours} vs {jury}"
                    );
                }
            }
        }
        let pd = pd::Config::<f64>::default();
        let r = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
        eprintln!("rigid critical Kp/Kp0 (J 1.62, T 1 ms, ζ 1): {r:.4}");
        assert!((r / jury_ratio(&pd) - 1.0).abs() < 0.01);
    }

    /// The zero-order-hold step agrees with a fine RK4 integration of the same chain.
    #[test]
    fn stability_discretisation_matches_fine_integration() {
        let p = compliant::Params::default();
        let pd = pd::Config::<f64>::default();
        let l = SampledLoop::new(&ChainModel::compliant(&p), &pd).unwrap();
        let (a, b) = ChainModel::compliant(&p).scaled(1e-3).unwrap();
        let f = |x: &[f64], u: f64| -> Vec<f64> {
            (0..6)
                .map(|i| (0..6).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[i] * u)
                .collect()
        };
        let x0 = [1e-3, -2e-3, 0.5e-3, 1e-3, 0.0, -1e-3];
        let u = 0.7;
        let steps = 20_000;
        let h = 1.0 / f64::from(steps);
        let mut x = x0.to_vec();
        for _ in 0..steps {
            let at = |k: &[f64], s: f64| -> Vec<f64> {
                x.iter().zip(k).map(|(xi, ki)| xi + s * h * ki).collect()
            };
            let k1 = f(&x, u);
            let k2 = f(&at(&k1, 0.5), u);
            let k3 = f(&at(&k2, 0.5), u);
            let k4 = f(&at(&k3, 1.0), u);
            x = (0..6)
                .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
                .collect();
        }
        for (i, xi) in x.iter().enumerate() {
            let zoh: f64 = (0..6).map(|j| l.phi[(i, j)] * x0[j]).sum::<f64>() + l.gamma[i] * u;
            assert!((zoh - xi).abs() < 1e-10, "state {i}: {zoh} vs {xi}");
        }
    }

    /// The filtered estimator lowers the rigid bound (phase lag), and the loop with the filter
    /// agrees with a direct simulation of the estimator's recursion.
    #[test]
    fn stability_velocity_filter_is_modelled() {
        let mut pd = pd::Config::<f64>::default();
        pd.axis.velocity_filter_tau = 2e-3;
        let model = ChainModel::Rigid { inertia: 1.62 };
        let r = critical_kp_ratio(&model, &pd).unwrap();
        let plain = critical_kp_ratio(&model, &pd::Config::default()).unwrap();
        eprintln!("rigid critical with τ = 2 ms: {r:.3} (plain {plain:.3})");
        assert!(r < plain);
        let (t, j) = (pd.axis.period, 1.62);
        let beta = 1.0 - (-t / pd.axis.velocity_filter_tau).exp();
        let run = |ratio: f64| {
            let kp = ratio * pd.kp0();
            let kd = pd.kd_for(kp);
            let (mut th, mut om, mut prev, mut w) = (1e-3f64, 0.0f64, 1e-3f64, 0.0f64);
            let mut peak = [0.0f64; 2];
            for k in 0..4000 {
                w += beta * ((th - prev) / t - w);
                let u = -kp * th - kd * w;
                prev = th;
                th += t * om + t * t / (2.0 * j) * u;
                om += t / j * u;
                let half = usize::from(k >= 2000);
                peak[half] = peak[half].max(th.abs());
            }
            peak[1] / peak[0]
        };
        assert!(run(0.95 * r) < 1.0 && run(1.05 * r) > 1.0);
    }

    /// Sensitivity of the compliant bound to the drive estimates (reported, for the margin).
    #[test]
    fn stability_compliant_bound_and_its_sensitivity() {
        let pd = pd::Config::<f64>::default();
        let p = compliant::Params::default();
        let r = critical_kp_ratio(&ChainModel::compliant(&p), &pd).unwrap();
        eprintln!("compliant critical Kp/Kp0 (defaults): {r:.4}");
        let rigid = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
        assert!(r > 1.0 && r < rigid);
        let lp = SampledLoop::new(&ChainModel::compliant(&p), &pd).unwrap();
        let rho_safe = lp.spectral_radius(GAIN_MARGIN * r * pd.kp0()).unwrap();
        let rho_kp0 = lp.spectral_radius(pd.kp0()).unwrap();
        eprintln!(
            "  ρ at the safe gain {:.3}: {rho_safe:.5}, at Kp0: {rho_kp0:.5}",
            GAIN_MARGIN * r
        );
        assert!(rho_safe < 0.95 && rho_kp0 < 0.95);
        let vary = |f: &dyn Fn(&mut compliant::Params)| {
            let mut q = p;
            f(&mut q);
            critical_kp_ratio(&ChainModel::compliant(&q), &pd).unwrap()
        };
        for (name, v) in [
            ("k2 0.5e6", vary(&|q| q.drive.mesh_stiffness = 0.5e6)),
            ("k2 3e6", vary(&|q| q.drive.mesh_stiffness = 3e6)),
            ("k2 0.7e6", vary(&|q| q.drive.mesh_stiffness = 0.7e6)),
            ("k2 1.3e6", vary(&|q| q.drive.mesh_stiffness = 1.3e6)),
            ("k1 1e6", vary(&|q| q.drive.shaft_stiffness = 1e6)),
            ("k1 1e8", vary(&|q| q.drive.shaft_stiffness = 1e8)),
            ("ζ 0.02", vary(&|q| q.drive.damping_ratio = 0.02)),
            ("ζ 0.1", vary(&|q| q.drive.damping_ratio = 0.1)),
        ] {
            eprintln!("  {name}: {v:.4}");
            assert!(v > 0.0 && v < rigid, "{name}");
        }
        // Stiff springs approach the rigid wheel.
        let stiff = vary(&|q| {
            q.drive.mesh_stiffness = 1e10;
            q.drive.shaft_stiffness = 1e10;
            q.drive.damping_ratio = 0.5;
        });
        eprintln!("  stiff (1e10): {stiff:.4}");
        assert!((stiff / rigid - 1.0).abs() < 0.05, "{stiff} vs {rigid}");
    }

    #[test]
    fn stability_invalid_inputs_give_none() {
        let pd = pd::Config::<f64>::default();
        assert_eq!(
            critical_kp_ratio(&ChainModel::Rigid { inertia: -1.0 }, &pd),
            None
        );
        let mut p = compliant::Params::default();
        p.drive.mesh_stiffness = f64::NAN;
        assert_eq!(critical_kp_ratio(&ChainModel::compliant(&p), &pd), None);
        let mut bad = pd;
        bad.axis.period = 0.0;
        assert_eq!(
            critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &bad),
            None
        );
        let safe = safe_kp_max_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
        let crit = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
        assert_eq!(safe, GAIN_MARGIN * crit);
    }
}

#[cfg(test)]
mod candidates_support {
    use super::*;
    use twinworm_control::filter::NotchConfig;

    pub fn notch(w0: f64, zeta: f64, depth: f64) -> Biquad {
        Biquad::of_notch(
            &NotchConfig {
                frequency: w0,
                damping: zeta,
                depth,
            },
            1e-3,
        )
    }

    /// First-order section of `(s/z + 1)/(s/p + 1)` (unit DC gain) by the bilinear transform.
    pub fn lead_lag(zero: f64, pole: f64, t: f64) -> Biquad {
        let c = 2.0 / t;
        let (n0, n1) = (c / zero + 1.0, 1.0 - c / zero);
        let (d0, d1) = (c / pole + 1.0, 1.0 - c / pole);
        Biquad {
            b: [n0 / d0, n1 / d0, 0.0],
            a: [d1 / d0, 0.0],
        }
    }

    /// Second-order low-pass `ωc²/(s² + 2ζωc·s + ωc²)`, bilinear, prewarped at `ωc`.
    pub fn low_pass2(wc: f64, zeta: f64, t: f64) -> Biquad {
        let k = wc / (0.5 * wc * t).tan();
        let d0 = k * k + 2.0 * zeta * wc * k + wc * wc;
        let w2 = wc * wc;
        Biquad {
            b: [w2 / d0, 2.0 * w2 / d0, w2 / d0],
            a: [
                2.0 * (w2 - k * k) / d0,
                (k * k - 2.0 * zeta * wc * k + w2) / d0,
            ],
        }
    }
}

#[cfg(test)]
mod candidates {
    //! The compensators weighed for the compliant drive (printed; run with `--nocapture`).
    use super::candidates_support::*;
    use super::*;

    #[test]
    #[ignore = "survey; prints the critical Kp/Kp0 of each candidate"]
    fn stability_candidate_survey() {
        let p = compliant::Params::default();
        let model = ChainModel::compliant(&p);
        let pd = pd::Config::<f64>::default();
        let lp = SampledLoop::new(&model, &pd).unwrap();
        let modes = model.modes();
        eprintln!("modes {modes:?} rad/s");
        let w1 = modes[0];
        let t = 1e-3;
        let crit = |c: &Compensation| lp.critical_kp_ratio_compensated(c).unwrap_or(f64::NAN);
        eprintln!("plain {:.3}", crit(&Compensation::none()));
        let aliased = 2.0 * core::f64::consts::PI / t - modes[1];
        eprintln!("second mode aliased to {aliased:.0} rad/s");
        for &w in &[0.8 * w1, 0.9 * w1, w1, 1.1 * w1, aliased] {
            for &z in &[0.1, 0.2, 0.3, 0.5, 0.7, 1.0] {
                for &d in &[0.0, 0.1] {
                    let n = notch(w, z, d);
                    eprintln!(
                        "notch ω {w:.0} ζ {z} d {d}: torque {:.3}, derivative {:.3}",
                        crit(&Compensation::torque(n)),
                        crit(&Compensation::derivative(n))
                    );
                }
            }
        }
        for &(z, pl) in &[
            (50.0, 500.0),
            (100.0, 1000.0),
            (300.0, 3000.0),
            (500.0, 1500.0),
            (1000.0, 300.0),
            (2000.0, 500.0),
            (1500.0, 700.0),
            (3000.0, 1000.0),
        ] {
            let l = lead_lag(z, pl, t);
            eprintln!(
                "lead/lag zero {z} pole {pl}: derivative {:.3}, torque {:.3}",
                crit(&Compensation::derivative(l)),
                crit(&Compensation::torque(l))
            );
        }
        for &tau in &[1e-4, 3e-4, 5e-4, 1e-3, 2e-3] {
            let mut q = pd;
            q.axis.velocity_filter_tau = tau;
            eprintln!(
                "velocity τ {tau}: {:.3}",
                critical_kp_ratio(&model, &q).unwrap_or(f64::NAN)
            );
        }
        for &wc in &[300.0, 600.0, 1000.0, 1500.0, 2500.0] {
            for &z in &[0.5, 0.7, 1.0] {
                let l = low_pass2(wc, z, t);
                eprintln!(
                    "2nd-order low-pass ωc {wc} ζ {z}: derivative {:.3}, torque {:.3}",
                    crit(&Compensation::derivative(l)),
                    crit(&Compensation::torque(l))
                );
            }
        }
        let both = Compensation {
            torque: vec![notch(w1, 0.5, 0.0), notch(aliased, 0.3, 0.0)],
            derivative: vec![],
        };
        eprintln!("two notches (ω1, aliased ω2) on torque: {:.3}", crit(&both));
    }
}

#[cfg(test)]
mod candidates2 {
    use super::candidates_support::*;
    use super::*;

    #[test]
    #[ignore = "survey"]
    fn stability_candidate_survey_lag() {
        let p = compliant::Params::default();
        let model = ChainModel::compliant(&p);
        let pd = pd::Config::<f64>::default();
        let lp = SampledLoop::new(&model, &pd).unwrap();
        let w1 = model.modes()[0];
        let t = 1e-3;
        let crit = |c: &Compensation| lp.critical_kp_ratio_compensated(c).unwrap_or(f64::NAN);
        for &zero in &[500.0, 700.0, 1000.0, 1500.0, 2000.0, 3000.0] {
            for &ratio in &[0.1, 0.2, 0.3, 0.5] {
                let l = lead_lag(zero, ratio * zero, t);
                let c = Compensation::torque(l);
                let r = crit(&c);
                let rho20 = lp
                    .spectral_radius_compensated(20.0 * pd.kp0(), &c)
                    .unwrap_or(f64::NAN);
                let cn = Compensation {
                    torque: vec![l, notch(w1, 0.5, 0.0)],
                    derivative: vec![],
                };
                let cd = Compensation::derivative(l);
                eprintln!(
                    "lag z {zero} p {:.0}: torque {r:.2} (ρ@20 {rho20:.4}), +notch {:.2}, on derivative {:.2}",
                    ratio * zero,
                    crit(&cn),
                    crit(&cd)
                );
            }
        }
        for &(wc, z) in &[(1000.0, 0.5), (1500.0, 0.3), (800.0, 0.7)] {
            let l = low_pass2(wc, z, t);
            let c = Compensation {
                torque: vec![l],
                derivative: vec![],
            };
            eprintln!("lp2 torque {wc} {z}: {:.2}", crit(&c));
        }
        // Where the instability is: eigenvalue angle at the critical gain.
        for (name, c) in [
            ("plain", Compensation::none()),
            ("notch", Compensation::torque(notch(w1, 0.5, 0.0))),
            (
                "lag 1000/300",
                Compensation::torque(lead_lag(1000.0, 300.0, t)),
            ),
        ] {
            let r = crit(&c);
            let m = lp.closed_loop_compensated(r * pd.kp0() * 1.001, &c);
            let ev = m.complex_eigenvalues();
            let worst = ev
                .iter()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                .unwrap();
            eprintln!(
                "{name}: critical {r:.2}, unstable pole |z| {:.4} at {:.0} rad/s",
                worst.norm(),
                worst.arg().abs() / t
            );
        }
    }
}

#[cfg(test)]
mod compensated_tests {
    use super::*;
    use twinworm_control::filter::{LeadLagConfig, NotchConfig};

    #[test]
    fn stability_compensated_loop_without_filters_is_the_plain_one() {
        let pd = pd::Config::<f64>::default();
        let model = ChainModel::compliant(&compliant::Params::default());
        let lp = SampledLoop::new(&model, &pd).unwrap();
        let kp = 3.0 * pd.kp0();
        assert_eq!(
            lp.closed_loop_compensated(kp, &Compensation::none()),
            lp.closed_loop(kp)
        );
        // A unit section (H = 1) on either path changes no eigenvalue.
        let unit = Biquad {
            b: [1.0, 0.0, 0.0],
            a: [0.0, 0.0],
        };
        let rho = lp.spectral_radius(kp).unwrap();
        for c in [Compensation::torque(unit), Compensation::derivative(unit)] {
            let r = lp.spectral_radius_compensated(kp, &c).unwrap();
            assert!((r - rho).abs() < 1e-12, "{r} vs {rho}");
        }
    }

    #[test]
    fn stability_modes_of_the_default_chain() {
        let model = ChainModel::compliant(&compliant::Params::default());
        let w = model.modes();
        assert_eq!(w.len(), 2);
        // Independent: det(K − ω²M) = 0 at each mode.
        let (j, k1, k2) = ([0.8, 0.5, 0.32], 5e6, 1e6);
        for wi in &w {
            let l = wi * wi;
            let m = nalgebra::Matrix3::new(
                k1 - l * j[0],
                -k1,
                0.0,
                -k1,
                k1 + k2 - l * j[1],
                -k2,
                0.0,
                -k2,
                k2 - l * j[2],
            );
            assert!(
                m.determinant().abs() < 1e-9 * k1 * k1 * k2,
                "{wi}: {}",
                m.determinant()
            );
        }
        assert!(
            (w[0] - 1884.0).abs() < 1.0 && (w[1] - 4222.0).abs() < 1.0,
            "{w:?}"
        );
        assert!(ChainModel::Rigid { inertia: 1.62 }.modes().is_empty());
    }

    /// The lag raises the critical gain far more than the notch (the survey of the module
    /// `candidates`), and `critical_kp_ratio` sees a configured `torque_filter`.
    #[test]
    fn stability_filters_raise_the_compliant_bound() {
        let model = ChainModel::compliant(&compliant::Params::default());
        let w1 = model.modes()[0];
        let plain = critical_kp_ratio(&model, &pd::Config::default()).unwrap();
        let with = |f: TorqueFilter<f64>| {
            let pd = pd::Config::<f64> {
                torque_filter: Some(f),
                ..Default::default()
            };
            let r = critical_kp_ratio(&model, &pd).unwrap();
            let lp = SampledLoop::new(&model, &pd).unwrap();
            assert_eq!(
                Some(r),
                lp.critical_kp_ratio_compensated(&Compensation::of_pd(&pd))
            );
            r
        };
        let notch = with(TorqueFilter::Notch(NotchConfig {
            frequency: w1,
            damping: 0.5,
            depth: 0.0,
        }));
        let lag = with(TorqueFilter::LeadLag(LeadLagConfig {
            zero: w1 / 4.0,
            pole: w1 / 12.0,
        }));
        eprintln!("compliant critical Kp/Kp0: plain {plain:.3}, notch {notch:.3}, lag {lag:.3}");
        assert!(notch > 1.3 * plain && lag > 6.0 * plain && lag > 4.0 * notch);
    }
}
