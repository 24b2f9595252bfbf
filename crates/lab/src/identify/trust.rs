//! Whether an identification can be trusted, judged by its own residuals and standard errors
//! (never by what the caller says the noise is): each identified quantity against the
//! accuracy the identification states for it.
//!
//! - **Inertia**: the standard error of the mean over the pulse pairs, against
//!   [`INERTIA_ACCURACY`] of `J` (2 %, what the identification tests hold it to).
//! - **Static friction**: the scatter of the breakaway tests about the fitted profile (its
//!   RMS residual), against [`PROFILE_ACCURACY`] of the profile's mean (5 %, the allowance
//!   the fault monitor grants the identified profiles). A test reads `T_s` at one position,
//!   and the profile is used position by position (the position classes, the monitor's
//!   breakaway bound), so a single test should be within the profile's accuracy; when read
//!   noise starts the motion onset early the tests scatter and read low together (at 3 counts
//!   of noise 14 % scatter with a 5 % bias, at 10 counts 85 % with 70 %).
//! - **Dynamic friction**: the standard error of the profile's mean level,
//!   `rms·√(w/n)` over `n` samples with `w = 2h + 1` (the acceleration's stencil: samples
//!   closer than that share counts and are not independent), against [`PROFILE_ACCURACY`] of
//!   the mean. Its residual is large even noise-free (the second difference of quantised
//!   counts), which averages out over a revolution; noise that does not average out shows.
//!
//! On the default table the figures are, with 0, 0.5, 3, 10 and 30 counts of read noise:
//! `J` 0.06, 0.15, 0.8, 4.6 and 20 %; the static scatter 0.2, 0.2, 14, 85 and 104 %; the
//! dynamic standard error 0.25, 0.5, 2.5, 8.6 and 36 %. So the model is trusted up to a few
//! counts and flagged from 3 (the static profile, 5 % off) and 10 (everything) on, where `J`
//! comes out 3 % (10 counts), 43 % (30) and 64 % (100) off.

use crate::model::{FitReport, IdentifiedModel};

/// The inertia's stated accuracy, relative: 2 %.
pub const INERTIA_ACCURACY: f64 = 0.02;

/// A friction profile's stated accuracy, relative to its mean: 5 %.
pub const PROFILE_ACCURACY: f64 = 0.05;

/// What a profile's fit is judged by (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ProfileKind {
    /// Breakaway tests: each sample on its own.
    Static,
    /// A sweep's samples, correlated over `window` periods.
    Dynamic {
        /// `2h + 1` of the acceleration's stencil, periods.
        window: usize,
    },
}

/// The checks `model` fails, one sentence each naming the quantity, its figure and the
/// bound; empty when every one holds (or the model has no report to judge by). `window` is
/// the dynamic samples' correlation length `2h + 1`, periods.
pub(super) fn untrusted(model: &IdentifiedModel, window: usize) -> Vec<String> {
    let Some(r) = &model.report else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let percent = |x: f64| 100.0 * x;
    let relative = r.inertia_std_error / model.inertia;
    // A NaN figure is no more trusted than a large one.
    if relative.is_nan() || relative > INERTIA_ACCURACY {
        out.push(format!(
            "inertia: standard error {:.1} % of J over {} pulse pairs (trusted up to {:.0} %)",
            percent(relative),
            r.inertia_pairs,
            percent(INERTIA_ACCURACY)
        ));
    }
    let profiles = [
        (
            "worm_a.static_friction",
            &r.worm_a_static,
            model.worm_a.static_friction.mean(),
            ProfileKind::Static,
        ),
        (
            "worm_a.dynamic_friction",
            &r.worm_a_dynamic,
            model.worm_a.dynamic_friction.mean(),
            ProfileKind::Dynamic { window },
        ),
        (
            "worm_b.static_friction",
            &r.worm_b_static,
            model.worm_b.static_friction.mean(),
            ProfileKind::Static,
        ),
        (
            "worm_b.dynamic_friction",
            &r.worm_b_dynamic,
            model.worm_b.dynamic_friction.mean(),
            ProfileKind::Dynamic { window },
        ),
    ];
    for (name, fit, mean, kind) in profiles {
        if let Some(why) = profile(fit, mean, kind) {
            out.push(format!("{name}: {why}"));
        }
    }
    out
}

/// Why the fit `fit` of a profile of mean `mean` (N·m) cannot be trusted, or `None`.
fn profile(fit: &FitReport, mean: f64, kind: ProfileKind) -> Option<String> {
    let (figure, what) = match kind {
        ProfileKind::Static => (fit.rms_residual, "the breakaway tests scatter"),
        ProfileKind::Dynamic { window } => (
            fit.rms_residual * (window as f64 / fit.samples.max(1) as f64).sqrt(),
            "standard error of the mean level",
        ),
    };
    let relative = figure / mean;
    (relative.is_nan() || relative > PROFILE_ACCURACY).then(|| {
        format!(
            "{what} {:.1} % of the mean {mean:.3} N·m over {} samples (trusted up to {:.0} %)",
            100.0 * relative,
            fit.samples,
            100.0 * PROFILE_ACCURACY
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Report;
    use twinworm_plant::Params;

    fn fit(samples: usize, rms_residual: f64) -> FitReport {
        FitReport {
            samples,
            orders: vec![1],
            rms_residual,
            r_squared: 0.9,
            noise_floor: 0.0,
        }
    }

    /// Each check flags its quantity just past its bound, and only then.
    #[test]
    fn each_check_holds_up_to_its_bound_and_names_what_fails() {
        let mut model = IdentifiedModel::of_params(&Params::default());
        let (j, ts, td) = (
            model.inertia,
            model.worm_a.static_friction.mean(),
            model.worm_a.dynamic_friction.mean(),
        );
        // 21 periods per independent sample: 2100 samples are 100 of them.
        let at = |over: f64| Report {
            inertia_pairs: 6,
            inertia_std_error: INERTIA_ACCURACY * j * over,
            untrusted: Vec::new(),
            worm_a_static: fit(700, PROFILE_ACCURACY * ts * over),
            worm_a_dynamic: fit(2100, 10.0 * PROFILE_ACCURACY * td * over),
            worm_b_static: fit(700, 0.0),
            worm_b_dynamic: fit(2100, 0.0),
        };
        model.report = Some(at(0.99));
        assert_eq!(untrusted(&model, 21), Vec::<String>::new());
        model.report = Some(at(1.01));
        let flags = untrusted(&model, 21);
        let names: Vec<&str> = flags
            .iter()
            .map(|f| f.split(':').next().unwrap_or(""))
            .collect();
        assert_eq!(
            names,
            [
                "inertia",
                "worm_a.static_friction",
                "worm_a.dynamic_friction"
            ],
            "{flags:?}"
        );
        // A NaN figure is not trusted either.
        model.report = Some(Report {
            inertia_std_error: f64::NAN,
            ..at(0.5)
        });
        assert_eq!(untrusted(&model, 21).len(), 1);
        model.report = None;
        assert!(untrusted(&model, 21).is_empty());
    }
}
