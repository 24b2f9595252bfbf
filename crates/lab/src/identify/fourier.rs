//! Fourier fits of friction profiles with the harmonics chosen from the data.
//!
//! **Model.** `T(θ) = m + Σ_{k∈K} (a_k cos kθ + b_k sin kθ)`, fitted by linear least squares
//! (nalgebra SVD) and reported as `m + Σ A_k cos(kθ − φ_k)` with `A_k = √(a_k² + b_k²)`,
//! `φ_k = atan2(b_k, a_k)`.
//!
//! **Choosing `K`** (orthogonal matching pursuit). Starting from the mean alone: fit, take the
//! residuals, and for every candidate order `k = 1..=k_max` fit the residuals with that one
//! harmonic (a 2×2 least-squares problem, exact for non-uniform positions); the strongest
//! order joins `K` if its amplitude exceeds both `threshold ×` the median amplitude of the scan
//! (the noise floor: most orders carry only noise) and `min_relative ×` the mean level. Repeat
//! until no order stands out or `K` is full (`MAX_HARMONICS`). Dense data (sweeps) is averaged
//! into angle bins for the scan only; the final fit uses every sample.
//!
//! `k_max` is capped at half the number of distinct positions (bins), the Nyquist order of
//! evenly spread samples.

use super::{FitConfig, IdentifyError};
use crate::model::FitReport;
use core::f64::consts::TAU;
use nalgebra::{DMatrix, DVector};
use twinworm_plant::{Harmonic, MAX_HARMONICS, Profile};

/// Angle bins for the order scan of dense data.
const SCAN_BINS: usize = 4096;

/// A fitted profile and its goodness of fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The profile, N·m.
    pub profile: Profile,
    /// Goodness of fit.
    pub report: FitReport,
}

/// Least-squares coefficients `[m, a_1, b_1, ...]` of `y` on the orders `orders`.
fn solve(theta: &[f64], y: &[f64], orders: &[u16]) -> Result<Vec<f64>, IdentifyError> {
    let n = theta.len();
    let cols = 1 + 2 * orders.len();
    let a = DMatrix::from_fn(n, cols, |i, j| {
        if j == 0 {
            1.0
        } else {
            let k = f64::from(orders[(j - 1) / 2]);
            let x = k * theta[i];
            if j % 2 == 1 { x.cos() } else { x.sin() }
        }
    });
    let b = DVector::from_column_slice(y);
    let coef = a
        .svd(true, true)
        .solve(&b, 1e-12)
        .map_err(|_| IdentifyError::Fit("least-squares solve failed"))?;
    if coef.iter().any(|c| !c.is_finite()) {
        return Err(IdentifyError::Fit("least-squares solution is not finite"));
    }
    Ok(coef.iter().copied().collect())
}

fn evaluate(coef: &[f64], orders: &[u16], theta: f64) -> f64 {
    orders.iter().enumerate().fold(coef[0], |acc, (i, &k)| {
        let x = f64::from(k) * theta;
        acc + coef[1 + 2 * i] * x.cos() + coef[2 + 2 * i] * x.sin()
    })
}

/// Single-order least-squares amplitudes of `r` at orders `0..=k_max` (index = order).
fn scan(theta: &[f64], r: &[f64], k_max: usize) -> Vec<f64> {
    // Per order: Σcc, Σss, Σcs, Σrc, Σrs, accumulated with a rotating phasor per sample.
    let mut acc = vec![[0.0f64; 5]; k_max + 1];
    for (&t, &ri) in theta.iter().zip(r) {
        let (s1, c1) = t.sin_cos();
        let (mut c, mut s) = (1.0f64, 0.0f64);
        for a in acc.iter_mut().skip(1) {
            (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            a[0] += c * c;
            a[1] += s * s;
            a[2] += c * s;
            a[3] += ri * c;
            a[4] += ri * s;
        }
    }
    acc.iter()
        .map(|a| {
            let det = a[0] * a[1] - a[2] * a[2];
            if det.abs() <= 1e-12 * (a[0] * a[1]).max(1e-300) {
                return 0.0;
            }
            let ca = (a[1] * a[3] - a[2] * a[4]) / det;
            let sb = (a[0] * a[4] - a[2] * a[3]) / det;
            ca.hypot(sb)
        })
        .collect()
}

/// Averages dense samples into `SCAN_BINS` angle bins (positions wrapped into `[0, 2π)`).
fn bin(theta: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    if theta.len() <= 2 * SCAN_BINS {
        return (theta.to_vec(), y.to_vec());
    }
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); SCAN_BINS];
    for (&t, &v) in theta.iter().zip(y) {
        let w = t.rem_euclid(TAU);
        let i = ((w / TAU) * SCAN_BINS as f64) as usize;
        let s = &mut sums[i.min(SCAN_BINS - 1)];
        s.0 += w;
        s.1 += v;
        s.2 += 1;
    }
    sums.iter()
        .filter(|s| s.2 > 0)
        .map(|s| (s.0 / s.2 as f64, s.1 / s.2 as f64))
        .unzip()
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Fits a profile to samples `y` (N·m) at positions `theta` (rad), choosing its harmonics.
///
/// # Errors
/// [`IdentifyError::Fit`] with too few or non-finite samples.
pub fn fit_profile(theta: &[f64], y: &[f64], cfg: &FitConfig) -> Result<Fit, IdentifyError> {
    if theta.len() != y.len() || theta.len() < 8 {
        return Err(IdentifyError::Fit("too few samples for a profile fit"));
    }
    if theta.iter().chain(y).any(|x| !x.is_finite()) {
        return Err(IdentifyError::Fit("non-finite sample"));
    }
    let (bt, by) = bin(theta, y);
    let k_max = usize::from(cfg.max_order)
        .min((bt.len() / 2).saturating_sub(1))
        .max(1);
    let max_harmonics = cfg.max_harmonics.min(MAX_HARMONICS);
    let mut orders: Vec<u16> = Vec::new();
    let mut floor;
    loop {
        let coef = solve(&bt, &by, &orders)?;
        let r: Vec<f64> = bt
            .iter()
            .zip(&by)
            .map(|(&t, &v)| v - evaluate(&coef, &orders, t))
            .collect();
        let mut amps = scan(&bt, &r, k_max);
        for &k in &orders {
            amps[usize::from(k)] = 0.0;
        }
        floor = median(amps[1..].to_vec());
        let (best, amp) = amps
            .iter()
            .enumerate()
            .skip(1)
            .fold((0, 0.0f64), |b, (k, &a)| if a > b.1 { (k, a) } else { b });
        let stands_out = amp > cfg.threshold * floor && amp > cfg.min_relative * coef[0].abs();
        if orders.len() >= max_harmonics || best == 0 || !stands_out {
            break;
        }
        orders.push(best as u16);
    }
    let coef = solve(theta, y, &orders)?;
    let harmonics: Vec<Harmonic> = orders
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let (a, b) = (coef[1 + 2 * i], coef[2 + 2 * i]);
            Harmonic::new(k, a.hypot(b), b.atan2(a))
        })
        .collect();
    let profile = Profile::from_slice(coef[0], &harmonics)
        .map_err(|_| IdentifyError::Fit("too many harmonics"))?;
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let (mut ss_res, mut ss_tot) = (0.0, 0.0);
    for (&t, &v) in theta.iter().zip(y) {
        ss_res += (v - evaluate(&coef, &orders, t)).powi(2);
        ss_tot += (v - mean).powi(2);
    }
    Ok(Fit {
        profile,
        report: FitReport {
            samples: y.len(),
            orders,
            rms_residual: (ss_res / n).sqrt(),
            r_squared: if ss_tot > 0.0 {
                1.0 - ss_res / ss_tot
            } else {
                1.0
            },
            noise_floor: floor,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(t: f64) -> f64 {
        9.5 + 1.35 * (t - 0.5).cos() + 0.9 * (90.0 * t - 1.2).cos() + 0.27 * (180.0 * t - 2.6).cos()
    }

    /// xorshift noise in [-0.5, 0.5).
    fn noise(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    #[test]
    fn picks_the_meshing_orders_from_irregular_noisy_samples() {
        let mut s = 7u64;
        let theta: Vec<f64> = (0..900)
            .map(|i| (f64::from(i) + 0.4 * noise(&mut s)) * TAU / 900.0)
            .collect();
        let y: Vec<f64> = theta
            .iter()
            .map(|&t| truth(t) + 0.1 * noise(&mut s))
            .collect();
        let fit = fit_profile(&theta, &y, &FitConfig::default()).unwrap();
        let mut orders = fit.report.orders.clone();
        orders.sort_unstable();
        assert_eq!(orders, [1, 90, 180]);
        assert!(fit.report.r_squared > 0.99, "{:?}", fit.report);
        // Residual ≈ the uniform noise's σ = 0.1/√12.
        assert!((fit.report.rms_residual - 0.1 / 12f64.sqrt()).abs() < 0.005);
        for i in 0..500 {
            let t = f64::from(i) * 0.0126;
            assert!((fit.profile.value(t) - truth(t)).abs() < 0.02);
        }
    }

    #[test]
    fn dense_data_is_binned_for_the_scan_and_fitted_in_full() {
        let theta: Vec<f64> = (0..60_000).map(|i| f64::from(i) * TAU / 60_000.0).collect();
        let y: Vec<f64> = theta.iter().map(|&t| truth(t)).collect();
        let fit = fit_profile(&theta, &y, &FitConfig::default()).unwrap();
        assert_eq!(fit.report.orders.len(), 3);
        assert!(fit.report.rms_residual < 1e-9, "{:?}", fit.report);
        let h = fit.profile.harmonics();
        assert!((h.iter().find(|h| h.order == 180).unwrap().amplitude - 0.27).abs() < 1e-9);
    }

    #[test]
    fn a_flat_profile_gets_no_harmonics() {
        let mut s = 3u64;
        let theta: Vec<f64> = (0..500).map(|i| f64::from(i) * 0.0125).collect();
        let y: Vec<f64> = theta.iter().map(|_| 5.0 + 0.05 * noise(&mut s)).collect();
        let fit = fit_profile(&theta, &y, &FitConfig::default()).unwrap();
        assert!(fit.report.orders.is_empty(), "{:?}", fit.report.orders);
        assert!((fit.profile.mean() - 5.0).abs() < 0.01);
    }

    #[test]
    fn bad_samples_are_errors() {
        let cfg = FitConfig::default();
        assert!(fit_profile(&[0.0; 3], &[1.0; 3], &cfg).is_err());
        let mut y = vec![1.0; 20];
        y[3] = f64::NAN;
        assert!(fit_profile(&[0.1; 20], &y, &cfg).is_err());
    }
}
