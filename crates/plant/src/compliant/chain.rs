//! The linear three-body chain between events: its vector field, the per-mode transition
//! matrices, and the Taylor expansion of the exact solution.
//!
//! State `x = [θ_r, θ_k, θ_w, ω_r, ω_k, ω_w]` (angles relative to a reference angle the plant
//! moves along, see [`super::Plant`]). In one contact mode — which bodies are stuck, whether
//! the clutch is engaged — and with the generalised forces `u = [u_r, u_k, u_w]` held, the
//! chain is `x' = A·x + B·u` with
//!
//! ```text
//! J_r ω_r' = u_r − e·(k₁(θ_r − θ_k) + c₁(ω_r − ω_k))
//! J_k ω_k' = u_k + e·(k₁(θ_r − θ_k) + c₁(ω_r − ω_k)) − k₂(θ_k − θ_w) − c₂(ω_k − ω_w) − B·ω_k
//! J_w ω_w' = u_w + k₂(θ_k − θ_w) + c₂(ω_k − ω_w)
//! ```
//!
//! `e = 1` engaged, 0 in the gap; a stuck body's two rows are zero (it keeps its angle and
//! `ω = 0`). The input carries the actuator torque, the friction levels and the dead-band
//! offset `±k₁·b`. The zero-order-hold solution over `h` is `x(h) = Φ·x + Γ·u` with
//! `[[Φ, Γ], [0, I]] = exp([[A, B], [0, 0]]·h)` (the augmented-matrix trick), precomputed per
//! mode. Inside a sub-step (event location, the remainder after an event) the solution is
//! the Taylor series `x(τ) = Σ τⁿ/n!·dₙ`, `d₀ = x`, `d₁ = A·x + B·u`, `dₙ = A·dₙ₋₁`, summed to
//! the first `n` terms with `(ρτ)ⁿ/n! ≤ 2⁻⁵⁶` ([`terms_for`]; at most [`TERMS`] = 26 for the
//! sub-step rule `ρ·h ≤ 2`, `ρ` a bound of the fastest rate), so the tail is below an ulp of
//! the leading term and both forms are exact to rounding (the largest term is at most
//! `2²/2! = 2` times the state, so the sum loses at most a bit to cancellation).

use super::expm::{self, Mat};

/// Most Taylor terms (`d₀ … d₂₅`): enough for `ρ·τ ≤ 2`.
pub(crate) const TERMS: usize = 26;

/// Rotor, worm group, wheel: body indices.
pub(crate) const ROTOR: usize = 0;
/// The worm group.
pub(crate) const WORMS: usize = 1;
/// The wheel and table.
pub(crate) const WHEEL: usize = 2;

/// `[θ_r, θ_k, θ_w, ω_r, ω_k, ω_w]`.
pub(crate) type X = [f64; 6];
/// Generalised forces on the three bodies, N·m.
pub(crate) type U = [f64; 3];

/// Which bodies are stuck and whether the clutch transmits: 16 linear modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Mode {
    pub(crate) stuck: [bool; 3],
    pub(crate) engaged: bool,
}

impl Mode {
    pub(crate) const fn index(self) -> usize {
        (self.stuck[0] as usize)
            | (self.stuck[1] as usize) << 1
            | (self.stuck[2] as usize) << 2
            | (self.engaged as usize) << 3
    }

    const fn from_index(i: usize) -> Self {
        Self {
            stuck: [i & 1 != 0, i & 2 != 0, i & 4 != 0],
            engaged: i & 8 != 0,
        }
    }
}

/// Physical coefficients of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coeffs {
    pub(crate) inertia: [f64; 3],
    pub(crate) inv_inertia: [f64; 3],
    pub(crate) k1: f64,
    pub(crate) c1: f64,
    pub(crate) k2: f64,
    pub(crate) c2: f64,
    /// Viscous friction of the worm group against the frame, N·m·s/rad.
    pub(crate) viscous: f64,
}

impl Coeffs {
    /// Shaft torque `k₁Δθ + c₁Δω` without the dead-band offset (linear part), N·m.
    #[inline]
    pub(crate) fn shaft(&self, x: &X) -> f64 {
        self.k1 * (x[0] - x[1]) + self.c1 * (x[3] - x[4])
    }

    /// Mesh torque `T₂ = k₂(θ_k − θ_w) + c₂(ω_k − ω_w)`, N·m.
    #[inline]
    pub(crate) fn mesh(&self, x: &X) -> f64 {
        self.k2 * (x[1] - x[2]) + self.c2 * (x[4] - x[5])
    }

    /// Net torque on each body from the couplings, the viscous term and `u` (friction levels
    /// excluded from `u` for stick tests): `J·ω'` as if every body slid.
    #[inline]
    pub(crate) fn torques(&self, engaged: bool, x: &X, u: &U) -> [f64; 3] {
        let t1 = if engaged { self.shaft(x) } else { 0.0 };
        let t2 = self.mesh(x);
        [u[0] - t1, u[1] + t1 - t2 - self.viscous * x[4], u[2] + t2]
    }

    /// `x' = A·x + B·u` in `mode`.
    #[inline]
    pub(crate) fn deriv(&self, mode: Mode, x: &X, u: &U) -> X {
        let t = self.torques(mode.engaged, x, u);
        let mut d = [0.0; 6];
        for i in 0..3 {
            if !mode.stuck[i] {
                d[i] = x[3 + i];
                d[3 + i] = t[i] * self.inv_inertia[i];
            }
        }
        d
    }

    /// The Taylor terms `dₙ/n!` (`n < terms.len()`) in seconds, straight from the vector field:
    /// the reference the scaled [`Flow::taylor`] is checked against.
    #[cfg(test)]
    pub(crate) fn taylor(&self, mode: Mode, x: &X, u: &U, terms: &mut [X]) {
        terms[0] = *x;
        if terms.len() > 1 {
            terms[1] = self.deriv(mode, x, u);
        }
        for n in 2..terms.len() {
            let mut d = self.deriv(mode, &terms[n - 1], &[0.0; 3]);
            let inv = INV[n];
            for v in &mut d {
                *v *= inv;
            }
            terms[n] = d;
        }
    }
}

/// `1/n` for the Taylor recursion.
const INV: [f64; TERMS] = {
    let mut t = [0.0; TERMS];
    let mut n = 1;
    while n < TERMS {
        t[n] = 1.0 / n as f64;
        n += 1;
    }
    t
};

/// `1/n!`.
const INV_FACT: [f64; TERMS] = {
    let mut t = [1.0; TERMS];
    let mut n = 1;
    while n < TERMS {
        t[n] = t[n - 1] / n as f64;
        n += 1;
    }
    t
};

/// Terms needed over a segment with `ρ·τ = r ≤ 2`: the first `n` with `rⁿ/n! ≤ 2⁻⁵⁶`, so the
/// tail (bounded by `e^r` times it) stays below an ulp of the leading term.
#[inline]
pub(crate) fn terms_for(r: f64) -> usize {
    let mut term = 1.0;
    for (n, inv) in INV.iter().enumerate().skip(1) {
        term *= r * inv;
        if term <= 1.4e-17 {
            return n + 1;
        }
    }
    TERMS
}

/// Evaluates the Taylor terms at `tau`: Horner's rule in `τ²` on the even and odd terms
/// (twelve independent chains of half the length), `x = E(τ²) + τ·O(τ²)`.
#[inline]
pub(crate) fn eval(terms: &[X], tau: f64) -> X {
    let n = terms.len();
    let t2 = tau * tau;
    let mut even = [0.0; 6];
    let mut odd = [0.0; 6];
    for k in (0..n.div_ceil(2)).rev() {
        let i = 2 * k;
        for (e, t) in even.iter_mut().zip(terms[i].iter()) {
            *e = *e * t2 + t;
        }
        if i + 1 < n {
            for (o, t) in odd.iter_mut().zip(terms[i + 1].iter()) {
                *o = *o * t2 + t;
            }
        }
    }
    core::array::from_fn(|j| even[j] + tau * odd[j])
}

/// `Φ` and `Γ` of one mode for the sub-step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transition {
    phi: [[f64; 6]; 6],
    gamma: [[f64; 3]; 6],
}

impl Transition {
    /// `Φ·x + Γ·u`.
    #[inline]
    pub(crate) fn apply(&self, x: &X, u: &U) -> X {
        let mut y = [0.0; 6];
        for (yi, (p, g)) in y.iter_mut().zip(self.phi.iter().zip(self.gamma.iter())) {
            *yi = (p[0] * x[0] + p[1] * x[1] + p[2] * x[2])
                + (p[3] * x[3] + p[4] * x[4] + p[5] * x[5])
                + (g[0] * u[0] + g[1] * u[1] + g[2] * u[2]);
        }
        y
    }
}

/// The vector field of one mode in the time unit `h` (`A·h`, `B·h`), stored densely so that
/// the Taylor recursion is a branch-free product: acceleration rows in full, angle rows as
/// the factor `h` (sliding) or 0 (stuck) on the body's velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Flow {
    acc: [[f64; 6]; 3],
    pos: [f64; 3],
    input: [f64; 3],
    /// Bound of this mode's fastest rate `ρ`, 1/s (Gershgorin, as [`rate_bound`]): the gap and
    /// stuck modes are slower than the free engaged chain, so their series are shorter.
    pub(crate) rate: f64,
    /// The mode's index ([`Mode::index`]), which picks the recursion specialised to its
    /// structural zeros.
    mode: usize,
}

/// `Σ a[j]·x[j]` over the `j` with `inc[j]`, left to right: the dense sum without its terms
/// that are exactly zero (a zero coupling, or a stuck body's component of a Taylor term), so
/// the value is the dense sum's bit for bit (up to the sign of a zero result).
#[inline(always)]
fn dot3(a: &[f64], x: &[f64], inc: [bool; 3]) -> Option<f64> {
    let mut s: Option<f64> = None;
    for j in 0..3 {
        if inc[j] {
            let t = a[j] * x[j];
            s = Some(match s {
                Some(v) => v + t,
                None => t,
            });
        }
    }
    s
}

/// One step `raw ← (A·h)·raw` of the recursion in mode `M` for a Taylor term (`n ≥ 1`, so
/// a stuck body's angle and velocity components are zero): only the structurally nonzero
/// products of the dense [`Flow::apply`], in its order.
#[inline(always)]
fn step_in<const M: usize>(flow: &Flow, x: &X) -> X {
    let stuck = [M & 1 != 0, M & 2 != 0, M & 4 != 0];
    let engaged = M & 8 != 0;
    // Which bodies' components enter row `i`: neighbours in the chain (the rotor–worm link
    // only while engaged) that are not stuck.
    let link = |i: usize, b: usize| -> bool {
        !stuck[b]
            && match (i, b) {
                (0, 0) | (0, 1) | (1, 0) => engaged,
                (0, 2) | (2, 0) => false,
                _ => true,
            }
    };
    let mut d = [0.0; 6];
    for i in 0..3 {
        if stuck[i] {
            continue;
        }
        d[i] = flow.pos[i] * x[3 + i];
        let inc = [link(i, 0), link(i, 1), link(i, 2)];
        let a = &flow.acc[i];
        let lo = dot3(&a[..3], &x[..3], inc);
        let hi = dot3(&a[3..], &x[3..], inc);
        d[3 + i] = match (lo, hi) {
            (Some(l), Some(h)) => l + h,
            (Some(v), None) | (None, Some(v)) => v,
            (None, None) => 0.0,
        };
    }
    d
}

/// [`Flow::taylor`]'s recursion from the second term on, in mode `M`.
#[inline(never)]
fn recur_in<const M: usize>(flow: &Flow, first: X, terms: &mut [X]) {
    let mut raw = first;
    for (n, t) in terms.iter_mut().enumerate().skip(2) {
        raw = step_in::<M>(flow, &raw);
        let f = INV_FACT[n];
        *t = raw.map(|v| v * f);
    }
}

impl Flow {
    /// `(A·h)·x` (+ `(B·h)·u` when `u` is given).
    #[inline(always)]
    fn apply(&self, x: &X, u: Option<&U>) -> X {
        let mut d = [0.0; 6];
        for i in 0..3 {
            let a = &self.acc[i];
            d[i] = self.pos[i] * x[3 + i];
            d[3 + i] = (a[0] * x[0] + a[1] * x[1] + a[2] * x[2])
                + (a[3] * x[3] + a[4] * x[4] + a[5] * x[5]);
            if let Some(u) = u {
                d[3 + i] += self.input[i] * u[i];
            }
        }
        d
    }

    /// `(A·h)·x + (B·h)·u`: the rate of the state per sub-step `h`.
    #[inline]
    pub(crate) fn apply_input(&self, x: &X, u: &U) -> X {
        self.apply(x, Some(u))
    }

    /// The rate `f` of a state under input `from`, changed to the input `to` (the field is
    /// linear in the input).
    #[inline]
    pub(crate) fn reinput(&self, f: &X, from: &U, to: &U) -> X {
        let mut r = *f;
        for i in 0..3 {
            r[3 + i] += self.input[i] * (to[i] - from[i]);
        }
        r
    }

    /// The Taylor terms needed over `dt` s in this mode.
    #[inline]
    pub(crate) fn terms_over(&self, dt: f64) -> usize {
        terms_for(self.rate * dt)
    }

    /// The Taylor terms `tₙ = (A·h)ⁿ·x̃/n!` (`n < terms.len()`) of the solution from `x` under
    /// `u` in the scaled time `σ = τ/h`: `x(σh) = Σ σⁿ·tₙ`. The recursion runs on the raw
    /// powers (at most `2ⁿ` times `x` by the sub-step rule) and the factorials are applied
    /// beside it, off the dependency chain.
    pub(crate) fn taylor(&self, x: &X, u: &U, terms: &mut [X]) {
        terms[0] = *x;
        if terms.len() < 2 {
            return;
        }
        let raw = self.apply(x, Some(u));
        terms[1] = raw;
        let len = TERMS.min(terms.len());
        let terms = &mut terms[..len];
        match self.mode {
            0 => recur_in::<0>(self, raw, terms),
            1 => recur_in::<1>(self, raw, terms),
            2 => recur_in::<2>(self, raw, terms),
            3 => recur_in::<3>(self, raw, terms),
            4 => recur_in::<4>(self, raw, terms),
            5 => recur_in::<5>(self, raw, terms),
            6 => recur_in::<6>(self, raw, terms),
            7 => recur_in::<7>(self, raw, terms),
            8 => recur_in::<8>(self, raw, terms),
            9 => recur_in::<9>(self, raw, terms),
            10 => recur_in::<10>(self, raw, terms),
            11 => recur_in::<11>(self, raw, terms),
            12 => recur_in::<12>(self, raw, terms),
            13 => recur_in::<13>(self, raw, terms),
            14 => recur_in::<14>(self, raw, terms),
            _ => recur_in::<15>(self, raw, terms),
        }
    }
}

/// The 16 transitions for the sub-step `h`, and the 16 vector fields.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Table {
    modes: [Transition; 16],
    flows: [Flow; 16],
}

impl Table {
    pub(crate) fn new(c: &Coeffs, h: f64) -> Self {
        let modes = core::array::from_fn(|i| {
            let mode = Mode::from_index(i);
            // Columns of [[A, B], [0, 0]]·h from the vector field itself, so the table and
            // the Taylor expansion cannot disagree about the model.
            let mut m: Mat<9> = [[0.0; 9]; 9];
            for j in 0..9 {
                let (mut x, mut u) = ([0.0; 6], [0.0; 3]);
                if j < 6 {
                    x[j] = 1.0;
                } else {
                    u[j - 6] = 1.0;
                }
                let col = c.deriv(mode, &x, &u);
                for (row, v) in m.iter_mut().zip(col) {
                    row[j] = v * h;
                }
            }
            let e = expm::expm(&m);
            let mut phi = [[0.0; 6]; 6];
            let mut gamma = [[0.0; 3]; 6];
            for i in 0..6 {
                phi[i].copy_from_slice(&e[i][..6]);
                gamma[i].copy_from_slice(&e[i][6..]);
            }
            Transition { phi, gamma }
        });
        let flows = core::array::from_fn(|i| {
            let mode = Mode::from_index(i);
            let mut flow = Flow {
                acc: [[0.0; 6]; 3],
                pos: [0.0; 3],
                input: [0.0; 3],
                rate: 0.0,
                mode: i,
            };
            for j in 0..6 {
                let mut x = [0.0; 6];
                x[j] = 1.0;
                let col = c.deriv(mode, &x, &[0.0; 3]);
                for b in 0..3 {
                    flow.acc[b][j] = col[3 + b] * h;
                }
            }
            for b in 0..3 {
                let mut u = [0.0; 3];
                u[b] = 1.0;
                flow.input[b] = c.deriv(mode, &[0.0; 6], &u)[3 + b] * h;
                flow.pos[b] = if mode.stuck[b] { 0.0 } else { h };
            }
            let (mut k, mut d) = (0.0f64, 0.0f64);
            for row in &flow.acc {
                k = k.max(row[..3].iter().map(|v| libm::fabs(*v)).sum::<f64>() / h);
                d = d.max(row[3..].iter().map(|v| libm::fabs(*v)).sum::<f64>() / h);
            }
            flow.rate = libm::sqrt(k).max(d);
            flow
        });
        Self { modes, flows }
    }

    #[inline]
    pub(crate) fn get(&self, mode: Mode) -> &Transition {
        &self.modes[mode.index()]
    }

    #[inline]
    pub(crate) fn flow(&self, mode: Mode) -> &Flow {
        &self.flows[mode.index()]
    }
}

/// An upper bound of the chain's fastest rate `ρ(A)`, 1/s: the larger of `√(‖M⁻¹K‖∞)` and
/// `‖M⁻¹C‖∞` (Gershgorin), over the engaged mode (the gap and stuck modes are slower).
pub(crate) fn rate_bound(c: &Coeffs) -> f64 {
    let [ir, ik, iw] = c.inv_inertia;
    let k = (2.0 * c.k1 * ir)
        .max(2.0 * (c.k1 + c.k2) * ik)
        .max(2.0 * c.k2 * iw);
    let d = (2.0 * c.c1 * ir)
        .max((2.0 * (c.c1 + c.c2) + c.viscous) * ik)
        .max(2.0 * c.c2 * iw);
    libm::sqrt(k).max(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coeffs() -> Coeffs {
        let inertia = [0.8, 0.5, 0.32];
        Coeffs {
            inertia,
            inv_inertia: inertia.map(|j| 1.0 / j),
            k1: 5e6,
            c1: 300.0,
            k2: 1e6,
            c2: 100.0,
            viscous: 2.0,
        }
    }

    /// The table (matrix exponential) and the Taylor series are two computations of the same
    /// solution: they agree to rounding in every mode.
    #[test]
    fn table_and_taylor_agree_in_every_mode() {
        let c = coeffs();
        let h = 4e-4;
        assert!(rate_bound(&c) * h <= 2.0);
        let table = Table::new(&c, h);
        let x = [3e-5, -1e-5, 2e-6, 0.3, -0.2, 0.1];
        let u = [40.0, -7.0, 1.5];
        for i in 0..16 {
            let mode = Mode::from_index(i);
            assert_eq!(mode.index(), i);
            let mut x = x;
            for s in 0..3 {
                if mode.stuck[s] {
                    x[3 + s] = 0.0;
                }
            }
            let a = table.get(mode).apply(&x, &u);
            let mut t = [[0.0; 6]; TERMS];
            c.taylor(mode, &x, &u, &mut t);
            let b = eval(&t, h);
            let mut ts = [[0.0; 6]; TERMS];
            table.flow(mode).taylor(&x, &u, &mut ts);
            let bs = eval(&ts, 1.0);
            for j in 0..6 {
                let scale = if j < 3 { 1e-4 } else { 1.0 };
                assert!(
                    (bs[j] - b[j]).abs() < 1e-13 * scale,
                    "{i} {j}: {bs:?} {b:?}"
                );
            }
            for j in 0..6 {
                let scale = if j < 3 { 1e-4 } else { 1.0 };
                assert!((a[j] - b[j]).abs() < 1e-13 * scale, "{i} {j}: {a:?} {b:?}");
            }
            for s in 0..3 {
                if mode.stuck[s] {
                    assert_eq!((a[s], a[3 + s]), (x[s], 0.0));
                }
            }
        }
    }

    /// Each mode's bound is at most the free engaged chain's (the sub-step rule), and the gap
    /// and stuck modes are slower.
    #[test]
    fn mode_rates_are_bounded_by_the_free_chain() {
        let c = coeffs();
        let table = Table::new(&c, 2e-4);
        let free = Mode {
            stuck: [false; 3],
            engaged: true,
        };
        assert!((table.flow(free).rate - rate_bound(&c)).abs() < 1e-9 * rate_bound(&c));
        for i in 0..16 {
            assert!(table.flows[i].rate <= rate_bound(&c) * (1.0 + 1e-12));
        }
        let gap = Mode {
            stuck: [false; 3],
            engaged: false,
        };
        assert!(table.flow(gap).rate < 0.6 * rate_bound(&c));
    }

    /// A constant torque on the free chain: the centre of mass moves as `T·t²/(2ΣJ)`.
    #[test]
    fn centre_of_mass_follows_the_total_torque() {
        let mut c = coeffs();
        c.viscous = 0.0;
        let h = 2e-4;
        let table = Table::new(&c, h);
        let mode = Mode {
            stuck: [false; 3],
            engaged: true,
        };
        let mut x = [0.0; 6];
        let u = [100.0, 0.0, 0.0];
        let total: f64 = c.inertia.iter().sum();
        for n in 1..=50 {
            x = table.get(mode).apply(&x, &u);
            let t = f64::from(n) * h;
            let com: f64 = (0..3).map(|i| c.inertia[i] * x[i]).sum::<f64>() / total;
            let expected = 100.0 * t * t / (2.0 * total);
            assert!(
                (com - expected).abs() < 1e-12 * expected,
                "{n}: {com} vs {expected}"
            );
        }
    }
}
