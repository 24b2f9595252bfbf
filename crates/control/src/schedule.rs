//! Gain schedules: what the fuzzy adjustable controllers ask for `δKp`.
//!
//! A schedule maps normalised inputs to a normalised gain change in `[0, 1]`, or `None` for
//! "no adjustment" (no rule fired). The paper's rule bases of `twinworm-fuzzy` implement these
//! traits; any other rule base, or a plain function, can stand in.

/// One input: the normalised steady-state error `|E|/E_max ∈ [0, 1]`.
pub trait Schedule1<F> {
    /// Normalised `δKp` for the normalised error, `None` when no rule fires.
    fn delta(&self, error: F) -> Option<F>;
}

/// Two inputs: normalised error `|e|/E_max ∈ [0, 1]` and approach velocity
/// `ω̂·sgn(e)/V_max ∈ [−1, 1]` (positive when moving towards the target).
pub trait Schedule2<F> {
    /// Normalised `δKp` for the normalised inputs, `None` when no rule fires.
    fn delta(&self, error: F, velocity: F) -> Option<F>;
}

impl<F, T: Fn(F) -> Option<F>> Schedule1<F> for T {
    fn delta(&self, error: F) -> Option<F> {
        self(error)
    }
}

impl<F, T: Fn(F, F) -> Option<F>> Schedule2<F> for T {
    fn delta(&self, error: F, velocity: F) -> Option<F> {
        self(error, velocity)
    }
}

/// The paper's one-input rule base (E small/medium/large → δKp large/medium/small).
impl<F: twinworm_fuzzy::Real> Schedule1<F> for twinworm_fuzzy::paper::OneInput<F> {
    #[inline]
    fn delta(&self, error: F) -> Option<F> {
        self.evaluate(error)
    }
}

/// The paper's two-input rule base (8 rules, everything else "no adjustment").
impl<F: twinworm_fuzzy::Real> Schedule2<F> for twinworm_fuzzy::paper::TwoInput<F> {
    #[inline]
    fn delta(&self, error: F, velocity: F) -> Option<F> {
        self.evaluate(error, velocity)
    }
}

/// The paper's two-input rule base as a compile-time constant: the same bits as
/// [`twinworm_fuzzy::paper::TwoInput`] with default options, nothing built at run time, and
/// its constants folded into the controller's code (what a microcontroller wants).
impl<F: twinworm_fuzzy::paper::Fixed> Schedule2<F> for twinworm_fuzzy::paper::Fixed2 {
    #[inline]
    fn delta(&self, error: F, velocity: F) -> Option<F> {
        self.evaluate(error, velocity)
    }
}
