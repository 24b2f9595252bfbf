//! The analysis of a recorded identification run (see the module docs of [`super`]).

use super::{
    Config, FitConfig, Identification, IdentifyError,
    fourier::{Fit, fit_profile},
    trace::{SegmentKind, Trace},
};
use crate::model::{FORMAT, IdentifiedModel, Report, WormModel};

/// The inertia from the pulse pairs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaEstimate {
    /// Mean over the pairs, kg·m².
    pub value: f64,
    /// Standard error of the mean, kg·m² (0 with a single pair).
    pub std_error: f64,
    /// Pairs used.
    pub pairs: usize,
}

/// `(travel, ω²)` samples of one pulse.
type PulseSamples = Vec<(f64, f64)>;

/// `(s, ω²)` samples of one pulse in its own direction: travel from the start (rad, at the
/// middle of each period) and the squared mean velocity over the period.
fn pulse_samples(trace: &Trace, readings: &[i64], direction: f64) -> PulseSamples {
    let (q, t) = (trace.rad_per_count, trace.period);
    let Some(&c0) = readings.first() else {
        return Vec::new();
    };
    readings
        .windows(2)
        .map(|w| {
            let s = direction * ((w[0] + w[1]) as f64 / 2.0 - c0 as f64) * q;
            let v = direction * (w[1] - w[0]) as f64 * q / t;
            (s, v * v)
        })
        .collect()
}

/// Least-squares slope of `y` on `x`.
fn slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 5 {
        return None;
    }
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Experiment 1: `J = 2(u₂ − u₁)/(α₂ − α₁)` per pair, averaged.
pub(super) fn inertia(trace: &Trace, _config: &Config) -> Result<InertiaEstimate, IdentifyError> {
    // pair → [(|u|, samples)]
    let mut pairs: Vec<(u32, Vec<(f64, PulseSamples)>)> = Vec::new();
    for seg in &trace.segments {
        if let SegmentKind::Pulse { pair, amplitude } = seg.kind {
            let direction = amplitude.signum();
            let samples = pulse_samples(trace, trace.readings(seg), direction);
            let entry = match pairs.iter_mut().find(|(p, _)| *p == pair) {
                Some(e) => e,
                None => {
                    pairs.push((pair, Vec::new()));
                    let last = pairs.len() - 1;
                    &mut pairs[last]
                }
            };
            entry.1.push((amplitude.abs(), samples));
        }
    }
    let mut estimates = Vec::new();
    for (_, pulses) in &pairs {
        let [(u1, a), (u2, b)] = pulses.as_slice() else {
            continue;
        };
        let reach = |p: &[(f64, f64)]| p.iter().map(|x| x.0).fold(0.0f64, f64::max);
        let hi = reach(a).min(reach(b));
        let lo = 0.1 * hi;
        let within = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
            p.iter()
                .copied()
                .filter(|x| x.0 >= lo && x.0 <= hi)
                .collect()
        };
        let (Some(sa), Some(sb)) = (slope(&within(a)), slope(&within(b))) else {
            continue;
        };
        let j = 2.0 * (u2 - u1) / (sb - sa);
        if j.is_finite() && j > 0.0 {
            estimates.push(j);
        }
    }
    if estimates.is_empty() {
        return Err(IdentifyError::Fit(
            "no usable pair of torque pulses for the inertia",
        ));
    }
    let n = estimates.len() as f64;
    let value = estimates.iter().sum::<f64>() / n;
    let var = if estimates.len() > 1 {
        estimates.iter().map(|j| (j - value).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    Ok(InertiaEstimate {
        value,
        std_error: (var / n).sqrt(),
        pairs: estimates.len(),
    })
}

/// Half width of the second-difference stencil for the acceleration, periods.
const ACCEL_STENCIL: usize = 10;

/// Experiment 2: `T_d(θ) = ±(u − J·θ̈)` along the sweeps; `[worm A, worm B]`.
pub(super) fn dynamic(
    trace: &Trace,
    inertia: f64,
    fit: &FitConfig,
) -> Result<[Fit; 2], IdentifyError> {
    let (q, t) = (trace.rad_per_count, trace.period);
    let h = ACCEL_STENCIL;
    let c = &trace.counts;
    let mut data: [(Vec<f64>, Vec<f64>); 2] = Default::default();
    for seg in &trace.segments {
        let SegmentKind::Sweep { velocity } = seg.kind else {
            continue;
        };
        let (w, direction) = if velocity > 0.0 { (0, 1.0) } else { (1, -1.0) };
        let start = usize::try_from(seg.start).unwrap_or(usize::MAX);
        let end = start.saturating_add(usize::try_from(seg.len).unwrap_or(0));
        for k in start.max(h)..end.min(c.len().saturating_sub(h + 1)) {
            // Acceleration at the middle of period k: velocities over the h periods after
            // its end and before its start.
            let after = (c[k + 1 + h] - c[k + 1]) as f64 / (h as f64 * t);
            let before = (c[k] - c[k - h]) as f64 / (h as f64 * t);
            let accel = (after - before) * q / ((h + 1) as f64 * t);
            let theta = ((c[k] + c[k + 1]) as f64 / 2.0 + 0.5) * q;
            data[w].0.push(theta);
            data[w]
                .1
                .push(direction * (trace.torque[k] - inertia * accel));
        }
    }
    let [(ta, ya), (tb, yb)] = &data;
    if ta.is_empty() || tb.is_empty() {
        return Err(IdentifyError::Fit("no sweep in one of the two directions"));
    }
    Ok([fit_profile(ta, ya, fit)?, fit_profile(tb, yb, fit)?])
}

/// Readings after the last one at rest considered by the onset fit.
const ONSET_WINDOW: usize = 150;

/// The period in which the wheel broke away: the `j` minimising the squared error of
/// `d_k = 0 (k ≤ j), c·(k − j)² (k > j)` over the window.
fn onset(d: &[f64], first: usize) -> Option<usize> {
    let n = d.len();
    let mut best: Option<(usize, f64)> = None;
    for j in first..n.saturating_sub(1) {
        let stuck: f64 = d[first..=j].iter().map(|x| x * x).sum();
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (k, &x) in d.iter().enumerate().skip(j + 1) {
            let m = ((k - j) as f64).powi(2);
            sxy += x * m;
            sxx += m * m;
        }
        let c = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let moving: f64 = d
            .iter()
            .enumerate()
            .skip(j + 1)
            .map(|(k, &x)| (x - c * ((k - j) as f64).powi(2)).powi(2))
            .sum();
        let sse = stuck + moving;
        if best.is_none_or(|(_, b)| sse < b) {
            best = Some((j, sse));
        }
    }
    best.map(|(j, _)| j)
}

/// Experiment 3: `(θ, T_s)` of every ramp; `[worm A, worm B]`.
pub(super) fn breakaway_points(trace: &Trace) -> [(Vec<f64>, Vec<f64>); 2] {
    let q = trace.rad_per_count;
    let mut data: [(Vec<f64>, Vec<f64>); 2] = Default::default();
    for seg in &trace.segments {
        let SegmentKind::Breakaway { direction, rest } = seg.kind else {
            continue;
        };
        let r = trace.readings(seg);
        let u = trace.torques(seg);
        let rest = rest as usize;
        if rest == 0 || r.len() < rest + 3 || u.len() + 1 != r.len() {
            continue;
        }
        let dir = f64::from(direction.signum());
        let mean = r[..rest].iter().map(|&c| c as f64).sum::<f64>() / rest as f64;
        let d: Vec<f64> = r.iter().map(|&c| dir * (c as f64 - mean)).collect();
        let first = rest.max(d.len().saturating_sub(ONSET_WINDOW));
        let Some(j) = onset(&d, first) else { continue };
        if j == 0 || j >= u.len() {
            continue;
        }
        // T_s lies between the last torque that held and the first that moved the wheel.
        let ts = dir * (u[j - 1] + u[j]) / 2.0;
        let w = if direction > 0 { 0 } else { 1 };
        data[w].0.push((mean + 0.5) * q);
        data[w].1.push(ts);
    }
    data
}

fn worm(static_fit: &Fit, dynamic_fit: &Fit) -> WormModel {
    WormModel {
        static_friction: static_fit.profile,
        dynamic_friction: dynamic_fit.profile,
    }
}

/// Identifies the model from a recorded run.
///
/// # Errors
/// An inconsistent trace, or data that does not support one of the fits.
pub fn analyze(trace: &Trace, config: &Config) -> Result<Identification, IdentifyError> {
    config.validate()?;
    trace.check()?;
    let inertia = inertia(trace, config)?;
    let [da, db] = dynamic(trace, inertia.value, &config.fit)?;
    let [(ta, ya), (tb, yb)] = breakaway_points(trace);
    if ta.is_empty() || tb.is_empty() {
        return Err(IdentifyError::Fit(
            "no breakaway ramp in one of the two directions",
        ));
    }
    let sa = fit_profile(&ta, &ya, &config.fit)?;
    let sb = fit_profile(&tb, &yb, &config.fit)?;
    let mut model = IdentifiedModel {
        format: FORMAT,
        inertia: inertia.value,
        teeth: config.teeth,
        worm_a: worm(&sa, &da),
        worm_b: worm(&sb, &db),
        report: Some(Report {
            inertia_pairs: inertia.pairs,
            inertia_std_error: inertia.std_error,
            untrusted: Vec::new(),
            worm_a_static: sa.report.clone(),
            worm_a_dynamic: da.report.clone(),
            worm_b_static: sb.report.clone(),
            worm_b_dynamic: db.report.clone(),
        }),
        drive: None,
    };
    let untrusted = super::trust::untrusted(&model, 2 * ACCEL_STENCIL + 1);
    if let Some(r) = model.report.as_mut() {
        r.untrusted = untrusted;
    }
    model.validate().map_err(IdentifyError::Model)?;
    Ok(Identification {
        model,
        inertia,
        drive: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn onset_finds_the_kink() {
        let mut d = vec![0.0; 40];
        d.extend((1..30).map(|k| 0.05 * f64::from(k * k)));
        assert_eq!(onset(&d, 10), Some(39));
    }

    #[test]
    fn slope_of_a_line() {
        let p: Vec<(f64, f64)> = (0..10)
            .map(|i| (f64::from(i), 3.0 * f64::from(i) + 1.0))
            .collect();
        assert!((slope(&p).unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(slope(&p[..3]), None);
    }
}
