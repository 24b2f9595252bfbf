//! The paper's two rule bases, ready to use, on normalised universes.
//!
//! *A Fuzzy Adjustable Controller for an Antibacklash Twin Worm Index Mechanism*, section 3:
//!
//! * **One input**, the normalised steady-state error `E ∈ [0, 1]`:
//!   E small → δKp large, E medium → δKp medium, E large → δKp small.
//! * **Two inputs**, the normalised error `e ∈ [0, 1]` and the normalised approach velocity
//!   `v ∈ [−1, 1]` (positive towards the target), eight rules, "no adjustment for other
//!   conditions" (`None`):
//!
//! | error \ velocity | NL    | NM     | S      | PM     | PL     |
//! |------------------|-------|--------|--------|--------|--------|
//! | small            | small | medium | –      | –      | small  |
//! | medium           | –     | –      | medium | medium | medium |
//! | large            | –     | –      | small  | –      | small  |
//!
//! Memberships (triangles `(a, b, c)`, shoulders at the ends of each universe):
//! error and `E` small/medium/large = `(0, 0, .5)`, `(0, .5, 1)`, `(.5, 1, 1)` on `[0, 1]`;
//! velocity NL/NM/S/PM/PL peaked at `−1, −.5, 0, .5, 1` with half-width `.5` on `[−1, 1]`;
//! δKp small/medium/large = `(0, 0, .5)`, `(0, .5, 1)`, `(.5, 1, 1)` on `[0, 1]`.
//! Inference is min-AND, min-implication, max-aggregation, exact centroid.
//!
//! ```
//! use twinworm_fuzzy::paper;
//! let fuzzy = paper::two_input::<f64>();
//! let dkp = fuzzy.evaluate(0.3, 0.6).ok_or("no rule fired")?; // 631/1290
//! assert!((dkp - 631.0 / 1290.0).abs() < 1e-12);
//! assert_eq!(fuzzy.evaluate(0.0, 0.0), None); // at the target and still: no adjustment
//! # Ok::<(), &str>(())
//! ```

use crate::mamdani1::{Mamdani1, Trace1};
use crate::mamdani2::{Mamdani2, Trace2};
use crate::membership::Term;
use crate::real::Real;
use crate::rules::{RuleTable1, RuleTable2, TermIndex};
use crate::system::{Config, Error};
use crate::variable::Variable;

/// Term index of "small" (error, `E`, δKp).
pub const SMALL: TermIndex = 0;
/// Term index of "medium" (error, `E`, δKp).
pub const MEDIUM: TermIndex = 1;
/// Term index of "large" (error, `E`, δKp).
pub const LARGE: TermIndex = 2;
/// Velocity term "negative large".
pub const NL: TermIndex = 0;
/// Velocity term "negative medium".
pub const NM: TermIndex = 1;
/// Velocity term "small".
pub const S: TermIndex = 2;
/// Velocity term "positive medium".
pub const PM: TermIndex = 3;
/// Velocity term "positive large".
pub const PL: TermIndex = 4;

/// The one-input rules, indexed by the term of `E`.
pub const ONE_INPUT_RULES: [Option<TermIndex>; 3] = [Some(LARGE), Some(MEDIUM), Some(SMALL)];

/// The eight two-input rules, `[error term][velocity term]`.
pub const TWO_INPUT_RULES: [[Option<TermIndex>; 5]; 3] = [
    //   NL           NM            S             PM            PL
    [Some(SMALL), Some(MEDIUM), None, None, Some(SMALL)], // error small
    [None, None, Some(MEDIUM), Some(MEDIUM), Some(MEDIUM)], // error medium
    [None, None, Some(SMALL), None, Some(SMALL)],         // error large
];

/// A triangle from constants known to be ordered.
///
/// Always inlined, so that the `f64 → F` conversions of the constants fold at compile time: a
/// Cortex-M4F would otherwise link compiler-builtins' `__aeabi_d2f` just to build the rules
/// (the folded value is the same correctly rounded one).
#[inline(always)]
fn tri<F: Real>(a: f64, b: f64, c: f64) -> Term<F> {
    Term::from_valid(F::of(a), F::of(b), F::of(b), F::of(c))
}

/// small/medium/large on `[0, 1]`.
fn three<F: Real>() -> Variable<F, 3> {
    Variable::from_valid(
        F::zero(),
        F::one(),
        [tri(0.0, 0.0, 0.5), tri(0.0, 0.5, 1.0), tri(0.5, 1.0, 1.0)],
    )
}

/// The normalised error (and the one-input `E`): small, medium, large on `[0, 1]`.
pub fn error<F: Real>() -> Variable<F, 3> {
    three()
}

/// The normalised approach velocity: NL, NM, S, PM, PL on `[−1, 1]`.
pub fn velocity<F: Real>() -> Variable<F, 5> {
    Variable::from_valid(
        -F::one(),
        F::one(),
        [
            tri(-1.0, -1.0, -0.5),
            tri(-1.0, -0.5, 0.0),
            tri(-0.5, 0.0, 0.5),
            tri(0.0, 0.5, 1.0),
            tri(0.5, 1.0, 1.0),
        ],
    )
}

/// The normalised gain change δKp: small, medium, large on `[0, 1]`.
pub fn delta_kp<F: Real>() -> Variable<F, 3> {
    three()
}

/// The paper's one-input system, `E ↦ δKp`.
pub fn one_input<F: Real>() -> OneInput<F> {
    OneInput::default()
}

/// The paper's two-input system, `(error, velocity) ↦ δKp`.
pub fn two_input<F: Real>() -> TwoInput<F> {
    TwoInput::default()
}

/// The paper's one-input system (see the module docs); [`Default`] uses [`Config::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneInput<F>(Mamdani1<F, 3, 3>);

impl<F: Real> Default for OneInput<F> {
    fn default() -> Self {
        Self(Mamdani1::from_valid(
            error(),
            delta_kp(),
            RuleTable1::new(ONE_INPUT_RULES),
            Config::default(),
        ))
    }
}

impl<F: Real> OneInput<F> {
    /// The paper's rules with other inference options (for example a fallback of `0`).
    pub fn with_config(config: Config<F>) -> Result<Self, Error> {
        Mamdani1::new(
            error(),
            delta_kp(),
            RuleTable1::new(ONE_INPUT_RULES),
            config,
        )
        .map(Self)
    }

    /// Normalised δKp for the normalised steady-state error `e = |E|/E_max` (clamped into
    /// `[0, 1]`). Every `e` fires a rule, so this is `Some` except for NaN (`None`).
    #[inline]
    pub fn evaluate(&self, e: F) -> Option<F> {
        self.0.evaluate(e)
    }

    /// Every intermediate result of [`OneInput::evaluate`].
    pub fn trace(&self, e: F) -> Trace1<F, 3, 3> {
        self.0.trace(e)
    }

    /// The underlying system.
    pub fn system(&self) -> &Mamdani1<F, 3, 3> {
        &self.0
    }

    /// The underlying system, by value.
    pub fn into_inner(self) -> Mamdani1<F, 3, 3> {
        self.0
    }
}

/// The paper's two-input system (see the module docs); [`Default`] uses [`Config::default`].
///
/// The second field is `true` when the system is, by construction, the one [`Default`] builds
/// ([`Fixed2`]'s): [`TwoInput::evaluate`] then runs [`Fixed2`], whose constants are folded
/// into the code (the same bits, a test checks it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoInput<F>(Mamdani2<F, 3, 5, 3>, bool);

impl<F: Real> Default for TwoInput<F> {
    fn default() -> Self {
        Self(
            Mamdani2::from_valid(
                error(),
                velocity(),
                delta_kp(),
                RuleTable2::new(TWO_INPUT_RULES),
                Config::default(),
            ),
            true,
        )
    }
}

impl<F: Real> TwoInput<F> {
    /// Any two-input system of the paper's shape (3 error terms on `[0, 1]`, 5 velocity terms
    /// on `[−1, 1]`, 3 `δKp` terms), for example one read from a FIS, FCL or FLL file, in the
    /// place of the paper's rules: the controllers and Table 1 then run it.
    ///
    /// ```
    /// use twinworm_fuzzy::paper::TwoInput;
    /// let paper = TwoInput::<f64>::default();
    /// let same = TwoInput::from_system(*paper.system());
    /// assert_eq!(same.evaluate(0.3, -0.2), paper.evaluate(0.3, -0.2));
    /// ```
    pub fn from_system(system: Mamdani2<F, 3, 5, 3>) -> Self {
        // Equal values may still differ in bits (`-0.0 == 0.0`), so a given system always runs
        // the general path.
        Self(system, false)
    }

    /// The paper's rules with other inference options (for example a fallback of `0`).
    pub fn with_config(config: Config<F>) -> Result<Self, Error> {
        Mamdani2::new(
            error(),
            velocity(),
            delta_kp(),
            RuleTable2::new(TWO_INPUT_RULES),
            config,
        )
        .map(|system| Self(system, config == Config::default()))
    }

    /// Normalised δKp for the normalised error `error = |e|/E_max ∈ [0, 1]` and approach
    /// velocity `velocity = ω̂·sgn(e)/V_max ∈ [−1, 1]` (both clamped); `None` when no rule fires
    /// ("no adjustment"), also for a NaN input.
    #[inline]
    pub fn evaluate(&self, error: F, velocity: F) -> Option<F> {
        use core::any::TypeId;
        // `Real` is only `f32` and `f64`; the type tests fold at compile time, and the
        // conversions are exact both ways.
        if self.1 {
            if TypeId::of::<F>() == TypeId::of::<f64>() {
                return Fixed2
                    .evaluate(error.to_f64(), velocity.to_f64())
                    .map(F::of);
            }
            if TypeId::of::<F>() == TypeId::of::<f32>() {
                return Fixed2
                    .evaluate(error.to_f64() as f32, velocity.to_f64() as f32)
                    .map(|y| F::of(f64::from(y)));
            }
        }
        self.general(error, velocity)
    }

    /// [`Mamdani2::evaluate`], kept out of line: inlined, its loops and tables would share
    /// [`TwoInput::evaluate`]'s registers and stack frame with the fixed path, which then
    /// saves and spills more on every call.
    #[inline(never)]
    fn general(&self, error: F, velocity: F) -> Option<F> {
        self.0.evaluate(error, velocity)
    }

    /// Every intermediate result of [`TwoInput::evaluate`].
    pub fn trace(&self, error: F, velocity: F) -> Trace2<F, 3, 5, 3> {
        self.0.trace(error, velocity)
    }

    /// The underlying system.
    pub fn system(&self) -> &Mamdani2<F, 3, 5, 3> {
        &self.0
    }

    /// The underlying system, by value.
    pub fn into_inner(self) -> Mamdani2<F, 3, 5, 3> {
        self.0
    }
}

impl<F: Fixed> TwoInput<F> {
    /// [`TwoInput::evaluate`] of every pair `(error[i], velocity[i])` into `out[i]`, NaN where
    /// no rule fires; returns how many it wrote (the shortest of the three lengths). The
    /// default system runs [`Fixed2::evaluate_batch`] (lanes the compiler vectorises), any
    /// other the single-point path: the same bits as [`TwoInput::evaluate`] either way.
    ///
    /// ```
    /// use twinworm_fuzzy::paper::TwoInput;
    /// let paper = TwoInput::<f64>::default();
    /// let mut out = [0.0; 2];
    /// assert_eq!(paper.evaluate_batch(&[0.3, 0.0], &[0.6, 0.0], &mut out), 2);
    /// assert_eq!(Some(out[0]), paper.evaluate(0.3, 0.6));
    /// assert!(out[1].is_nan()); // at the target and still: no rule fires
    /// ```
    pub fn evaluate_batch(&self, error: &[F], velocity: &[F], out: &mut [F]) -> usize {
        if self.1 {
            return Fixed2.evaluate_batch(error, velocity, out);
        }
        let mut n = 0;
        for ((o, &e), &v) in out.iter_mut().zip(error).zip(velocity) {
            *o = self.0.evaluate(e, v).unwrap_or(F::of(f64::NAN));
            n += 1;
        }
        n
    }
}

/// A float for which the paper's two-input system exists as a `static` (`f32` and `f64`).
///
/// [`Fixed2`] evaluates that static. Because the system is then known at compile time, the
/// compiler folds its constants into the inference (the segment kinds, slopes, rule groups)
/// and drops what the paper's system never runs (the general centroid walk), and nothing is
/// built at run time: on a Cortex-M4F this is most of the controller's code and time.
pub trait Fixed: Real {
    /// The paper's two-input system, bit for bit what [`two_input`] builds (a test checks it).
    fn paper_two_input() -> &'static TwoInput<Self>;
}

/// The paper's two-input system as a zero-sized, compile-time constant rule base: the same
/// results, bit for bit, as [`two_input`] (default [`Config`]), without building anything and
/// with its constants folded into the code. Use it where the default options are wanted and
/// code size or time matter (a microcontroller).
///
/// ```
/// use twinworm_fuzzy::paper::{self, Fixed2};
/// let built = paper::two_input::<f32>();
/// assert_eq!(Fixed2.evaluate(0.3f32, 0.6), built.evaluate(0.3, 0.6));
/// assert_eq!(core::mem::size_of::<Fixed2>(), 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Fixed2;

impl Fixed2 {
    /// [`TwoInput::evaluate`] of the paper's system.
    #[inline(always)]
    pub fn evaluate<F: Fixed>(self, error: F, velocity: F) -> Option<F> {
        let sys = &F::paper_two_input().0;
        sys.output
            .paper_centroid(&fixed_levels(sys, error, velocity))
    }

    /// [`Fixed2::evaluate`] of every pair `(error[i], velocity[i])` into `out[i]`, NaN where
    /// it is `None` (no rule fires, or a NaN input), over the first
    /// `n = min(error.len(), velocity.len(), out.len())` points; returns `n`.
    ///
    /// The same bits as one call per point (a test checks it), laid out for the compiler's
    /// vectoriser: lanes of 8 points, and no branch that depends on the data (every
    /// comparison is a select, and both results of the centroid are computed).
    ///
    /// ```
    /// use twinworm_fuzzy::paper::Fixed2;
    /// let (e, v) = ([0.3f32, 0.0], [0.6f32, 0.0]);
    /// let mut out = [0.0f32; 2];
    /// assert_eq!(Fixed2.evaluate_batch(&e, &v, &mut out), 2);
    /// assert_eq!(Some(out[0]), Fixed2.evaluate(0.3f32, 0.6));
    /// assert!(out[1].is_nan()); // at the target and still: no rule fires
    /// ```
    pub fn evaluate_batch<F: Fixed>(self, error: &[F], velocity: &[F], out: &mut [F]) -> usize {
        fixed_batch(error, velocity, out)
    }

    /// The system it evaluates.
    pub fn system<F: Fixed>(self) -> &'static TwoInput<F> {
        F::paper_two_input()
    }
}

/// The loop of [`Fixed2::evaluate_batch`]: lanes of 8 points (one AVX2 register of `f32`).
///
/// With the `simd-dispatch` feature it is also built for x86-64 with AVX2, and that build runs
/// where the CPU has it (checked at run time): 8 `f32` or 4 `f64` per instruction instead of
/// SSE2's 4 or 2. Only AVX2 (and the SSE/AVX levels it implies) is enabled, not FMA, so that
/// every product is rounded before it is added, as in the single call.
#[cfg_attr(
    feature = "simd-dispatch",
    multiversion::multiversion(targets("x86_64+avx2"))
)]
fn fixed_batch<F: Fixed>(error: &[F], velocity: &[F], out: &mut [F]) -> usize {
    const LANES: usize = 8;
    let n = out.len().min(error.len()).min(velocity.len());
    let (error, velocity, out) = (&error[..n], &velocity[..n], &mut out[..n]);
    let mut outs = out.chunks_exact_mut(LANES);
    let mut errors = error.chunks_exact(LANES);
    let mut velocities = velocity.chunks_exact(LANES);
    for ((o, e), v) in (&mut outs).zip(&mut errors).zip(&mut velocities) {
        for ((o, &e), &v) in o.iter_mut().zip(e).zip(v) {
            *o = fixed_point(e, v);
        }
    }
    let rest = outs.into_remainder();
    for ((o, &e), &v) in rest
        .iter_mut()
        .zip(errors.remainder())
        .zip(velocities.remainder())
    {
        *o = fixed_point(e, v);
    }
    n
}

/// [`Fixed2::evaluate`] of one point without branches, NaN for `None`.
#[inline(always)]
fn fixed_point<F: Fixed>(error: F, velocity: F) -> F {
    let sys = &F::paper_two_input().0;
    sys.output
        .paper_centroid_or_nan(&fixed_levels(sys, error, velocity))
}

/// `Mamdani2::levels` of the paper's system, written out: the same values, bit for bit
/// (min-AND; each clip level the `max` over the rules that conclude it, as a tree; weights 1),
/// only the 8 cells that hold a rule.
/// Straight-line code with constant indices, so that every load from the `static` folds (a
/// loop over terms or cells, which `opt-level = "z"` does not unroll, keeps loading them).
/// `fixed_equals_built` checks the bits against the generic path.
#[inline(always)]
fn fixed_levels<F: Real>(sys: &Mamdani2<F, 3, 5, 3>, e: F, v: F) -> [F; 3] {
    use crate::real::{max, min};
    let (x, y) = (sys.a.clamp(e), sys.b.clamp(v));
    let [e0, e1, e2] = &sys.a.terms;
    let [v0, v1, v2, v3, v4] = &sys.b.terms;
    // The shoulders at the ends of each universe have a step edge there, and the clamped
    // input never lies beyond it: `fixed_equals_built` checks these against `membership`.
    let de = [
        e0.membership_after_step_rise(x),
        e1.membership(x),
        e2.membership_before_step_fall(x),
    ];
    let dv = [
        v0.membership_after_step_rise(y),
        v1.membership(y),
        v2.membership(y),
        v3.membership(y),
        v4.membership_before_step_fall(y),
    ];
    let w = F::one();
    let s = |i: usize, j: usize| min(de[i], dv[j]) * w;
    // Small <- (small, NL), (small, PL), (large, S), (large, PL);
    // medium <- (small, NM), (medium, S), (medium, PM), (medium, PL); large <- none.
    //
    // The engine's running max, `max(max(max(max(0, s1), s2), s3), s4)`, as a tree of depth 2:
    // the same value, bit for bit. Every strength is in `[0, 1]` and never NaN or `-0.0` (a
    // membership is `clamp01` of an edge `t·slope + offset` with `offset ∈ {0, 1}`, which is
    // `+0.0` where it is zero, and NaN clamps to `+0.0`), and on such values `max` is
    // associative and commutative and `max(0, s) = s`. Half the sequential selects.
    let small = max(
        max(s(0, NL as usize), s(0, PL as usize)),
        max(s(2, S as usize), s(2, PL as usize)),
    );
    let medium = max(
        max(s(0, NM as usize), s(1, S as usize)),
        max(s(1, PM as usize), s(1, PL as usize)),
    );
    [small, medium, F::zero()]
}

/// The paper's two-input system written out as a constant expression for float type `$f`.
/// Every value is the one [`TwoInput::default`] computes (the edges of the terms, their
/// centroids, the two centroid segments and the grouped rules); `fixed_equals_built` checks it
/// bit for bit.
macro_rules! fixed_two_input {
    ($f:ty) => {{
        use crate::centroid::{Kind, Segment, Segments};
        use crate::defuzz::Output;
        use crate::engine::Cell;
        const BIG: $f = <$f>::MAX;
        const fn edge(w: $f) -> ($f, $f) {
            // Exact for the widths used here (0 and 0.5): a step, or slope 1/w.
            if w > 0.0 { (1.0 / w, 0.0) } else { (BIG, 1.0) }
        }
        const fn tri(a: $f, b: $f, c: $f) -> Term<$f> {
            let (rise_slope, rise_offset) = edge(b - a);
            let (fall_slope, fall_offset) = edge(c - b);
            Term {
                a,
                b,
                c: b,
                d: c,
                rise_slope,
                rise_offset,
                fall_slope,
                fall_offset,
            }
        }
        /// `Term::centroid`, the same operations in the same order.
        const fn centroid(t: &Term<$f>) -> $f {
            let (a, b, c, d) = (t.a, t.b, t.c, t.d);
            let half: $f = 0.5;
            let third = (1.0f64 / 3.0) as $f;
            let (ar, xr) = ((b - a) * half, a + (b - a) * (1.0 - third));
            let (ap, xp) = (c - b, (b + c) * half);
            let (af, xf) = ((d - c) * half, c + (d - c) * third);
            let area = ar + ap + af;
            if area > 0.0 {
                (ar * xr + ap * xp + af * xf) / area
            } else {
                b
            }
        }
        const THREE: [Term<$f>; 3] = [tri(0.0, 0.0, 0.5), tri(0.0, 0.5, 1.0), tri(0.5, 1.0, 1.0)];
        const E: Segment<$f> = Segment {
            kind: Kind::Empty,
            k1: 0,
            k2: 0,
            x0: 0.0,
            x1: 0.0,
            w: 0.0,
            x0w3: 0.0,
            ww: 0.0,
            p0: 0.0,
            dp: 0.0,
            ip: 0.0,
            p1: 0.0,
            pmax: 0.0,
            q0: 0.0,
            dq: 0.0,
            q1: 0.0,
            iq: 0.0,
            tx: 0.0,
        };
        // [0, .5]: small falls, medium rises. [.5, 1]: medium alone (no rule concludes large).
        const CROSS: Segment<$f> = Segment {
            kind: Kind::Cross,
            k1: 0,
            k2: 1,
            x0: 0.0,
            x1: 0.5,
            w: 0.5,
            x0w3: 0.0,
            ww: 0.25,
            p0: 1.0,
            dp: -1.0,
            ip: -1.0,
            p1: 0.0,
            pmax: 1.0,
            q0: 0.0,
            dq: 1.0,
            q1: 1.0,
            iq: 1.0,
            tx: 0.5,
        };
        const ONE: Segment<$f> = Segment {
            kind: Kind::One,
            k1: 1,
            k2: 0,
            x0: 0.5,
            x1: 1.0,
            w: 0.5,
            x0w3: 0.75,
            ww: 0.25,
            p0: 1.0,
            dp: -1.0,
            ip: -1.0,
            p1: 0.0,
            pmax: 1.0,
            q0: 0.0,
            dq: 0.0,
            q1: 0.0,
            iq: 0.0,
            tx: 1.0,
        };
        const fn cell(rule: usize, weight: $f) -> Cell<$f> {
            Cell { rule, weight }
        }
        const B: Cell<$f> = cell(0, 0.0);
        TwoInput(
            Mamdani2 {
                a: Variable {
                    lo: 0.0,
                    hi: 1.0,
                    terms: THREE,
                },
                b: Variable {
                    lo: -1.0,
                    hi: 1.0,
                    terms: [
                        tri(-1.0, -1.0, -0.5),
                        tri(-1.0, -0.5, 0.0),
                        tri(-0.5, 0.0, 0.5),
                        tri(0.0, 0.5, 1.0),
                        tri(0.5, 1.0, 1.0),
                    ],
                },
                output: Output {
                    variable: Variable {
                        lo: 0.0,
                        hi: 1.0,
                        terms: THREE,
                    },
                    centroids: [
                        centroid(&THREE[0]),
                        centroid(&THREE[1]),
                        centroid(&THREE[2]),
                    ],
                    segments: Segments {
                        segs: [[CROSS, ONE, E, E], [E; 4], [E; 4]],
                        len: 2,
                    },
                },
                rules: RuleTable2::new(TWO_INPUT_RULES),
                config: Config {
                    and: crate::system::And::Min,
                    defuzzifier: crate::defuzz::Defuzzifier::Centroid,
                    fallback: None,
                },
                // Grouped by consequent: small <- cells 0, 4, 12, 14; medium <- 1, 7, 8, 9.
                cells: [
                    [
                        cell(0, 1.0),
                        cell(4, 1.0),
                        cell(12, 1.0),
                        cell(14, 1.0),
                        cell(1, 1.0),
                    ],
                    [cell(7, 1.0), cell(8, 1.0), cell(9, 1.0), B, B],
                    [B; 5],
                ],
                ends: [4, 8, 8],
            },
            true,
        )
    }};
}

// Constants, not statics: `&TWO_INPUT_F64` is then promoted to an anonymous constant in every
// crate that instantiates `Fixed2::evaluate`, so the compiler sees its values there and folds
// them (a `static` defined in this crate is an opaque symbol to a caller in another one,
// unless the build uses LTO, and every segment kind and slope would be loaded and dispatched).
const TWO_INPUT_F32: TwoInput<f32> = fixed_two_input!(f32);
const TWO_INPUT_F64: TwoInput<f64> = fixed_two_input!(f64);

impl Fixed for f32 {
    #[inline(always)]
    fn paper_two_input() -> &'static TwoInput<Self> {
        &TWO_INPUT_F32
    }
}

impl Fixed for f64 {
    #[inline(always)]
    fn paper_two_input() -> &'static TwoInput<Self> {
        &TWO_INPUT_F64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defuzz::Defuzzifier;
    use crate::testing::{Rng, isclose, reference_centroid, trapezoid};

    /// (error, velocity) -> δKp, computed by hand from the memberships and the eight rules.
    const HAND: &[(f64, f64, Option<f64>)] = &[
        (0.0, -0.8, Some(169.0 / 410.0)),
        (0.3, 0.6, Some(631.0 / 1290.0)),
        (0.4, -0.8, Some(271.0 / 570.0)),
        (0.5, 0.0, Some(0.5)),
        (1.0, 1.0, Some(1.0 / 6.0)),
        (0.0, 0.0, None),
    ];

    #[test]
    fn two_input_hand_values() {
        let f64s = two_input::<f64>();
        let f32s = two_input::<f32>();
        for &(e, v, want) in HAND {
            let got = f64s.evaluate(e, v);
            match (got, want) {
                (Some(g), Some(w)) => assert!(isclose(g, w, 0.0, 1e-15), "({e}, {v}): {g} vs {w}"),
                _ => assert_eq!(got, want, "({e}, {v})"),
            }
            let got = f32s.evaluate(e as f32, v as f32).map(f64::from);
            match (got, want) {
                (Some(g), Some(w)) => {
                    assert!(isclose(g, w, 0.0, 1e-6), "f32 ({e}, {v}): {g} vs {w}")
                }
                _ => assert_eq!(got, want, "f32 ({e}, {v})"),
            }
        }
    }

    #[test]
    fn one_input_hand_values() {
        let s = one_input::<f64>();
        // E = 0: only "small" -> δKp large at 1: centroid of (.5, 1, 1).
        assert!(isclose(s.evaluate(0.0).unwrap(), 5.0 / 6.0, 0.0, 1e-15));
        assert!(isclose(s.evaluate(0.5).unwrap(), 0.5, 0.0, 1e-15));
        assert!(isclose(s.evaluate(1.0).unwrap(), 1.0 / 6.0, 0.0, 1e-15));
        // E = 0.25: large and medium at 0.5 each.
        assert!(isclose(s.evaluate(0.25).unwrap(), 47.0 / 84.0, 0.0, 1e-15));
        // Out of range clamps, NaN fires nothing.
        assert_eq!(s.evaluate(-3.0), s.evaluate(0.0));
        assert_eq!(s.evaluate(f64::NAN), None);
    }

    #[test]
    fn nan_inputs_fire_no_rule() {
        let s = two_input::<f64>();
        assert_eq!(s.evaluate(f64::NAN, 0.3), None);
        assert_eq!(s.evaluate(0.3, f64::NAN), None);
        assert!(!s.trace(f64::NAN, f64::NAN).fired());
        let z = TwoInput::with_config(Config {
            fallback: Some(0.0),
            ..Config::default()
        })
        .unwrap();
        assert_eq!(z.evaluate(f64::NAN, 0.3), Some(0.0));
    }

    #[test]
    fn ready_constructors_equal_the_checked_path() {
        assert_eq!(
            TwoInput::<f64>::with_config(Config::default()),
            Ok(two_input())
        );
        assert_eq!(
            OneInput::<f32>::with_config(Config::default()),
            Ok(one_input())
        );
        let v = velocity::<f64>();
        let checked = Variable::new(
            -1.0,
            1.0,
            [
                Term::triangle(-1.0, -1.0, -0.5).unwrap(),
                Term::triangle(-1.0, -0.5, 0.0).unwrap(),
                Term::triangle(-0.5, 0.0, 0.5).unwrap(),
                Term::triangle(0.0, 0.5, 1.0).unwrap(),
                Term::triangle(0.5, 1.0, 1.0).unwrap(),
            ],
        );
        assert_eq!(checked, Ok(v));
    }

    /// The static systems are, bit for bit, what the constructors build.
    #[test]
    fn fixed_equals_built() {
        // `Debug` prints every float so that it reads back to the same bits (and `-0.0` as
        // such), so equal texts are equal bits.
        assert_eq!(
            format!("{:?}", Fixed2.system::<f32>()),
            format!("{:?}", two_input::<f32>())
        );
        assert_eq!(
            format!("{:?}", Fixed2.system::<f64>()),
            format!("{:?}", two_input::<f64>())
        );
        let mut rng = Rng::new(22);
        let grid = [
            f64::NAN,
            -0.0,
            0.0,
            -1.0,
            -0.75,
            -0.5,
            -0.25,
            0.25,
            0.5,
            0.75,
            1.0,
            2.0,
        ];
        let special = grid.iter().flat_map(|&e| grid.iter().map(move |&v| (e, v)));
        let random = (0..100_000).map(|_| (rng.range(-0.1, 1.1), rng.range(-1.1, 1.1)));
        // `TwoInput::evaluate` of the default system runs `Fixed2` itself, so the reference is
        // the general engine, `Mamdani2::evaluate`.
        let (built64, built32) = (two_input::<f64>(), two_input::<f32>());
        let (general64, general32) = (built64.system(), built32.system());
        for (e, v) in special.chain(random) {
            let want = general64.evaluate(e, v).map(f64::to_bits);
            assert_eq!(Fixed2.evaluate(e, v).map(f64::to_bits), want, "({e}, {v})");
            assert_eq!(built64.evaluate(e, v).map(f64::to_bits), want, "({e}, {v})");
            let (e, v) = (e as f32, v as f32);
            let want = general32.evaluate(e, v).map(f32::to_bits);
            assert_eq!(Fixed2.evaluate(e, v).map(f32::to_bits), want, "({e}, {v})");
            assert_eq!(built32.evaluate(e, v).map(f32::to_bits), want, "({e}, {v})");
        }
    }

    /// The batch path gives the bits of one call per point (NaN for `None`), in `f32` and
    /// `f64`, at every length around the lane width, on the edge grid and seeded inputs.
    #[test]
    fn batch_equals_single_calls() {
        let grid = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            -1.0,
            -0.5,
            0.25,
            0.5,
            1.0,
            2.0,
        ];
        let mut rng = Rng::new(11);
        let special = grid.iter().flat_map(|&e| grid.iter().map(move |&v| (e, v)));
        let random = (0..4_000).map(|_| (rng.range(-0.1, 1.1), rng.range(-1.1, 1.1)));
        let (e, v): (Vec<f64>, Vec<f64>) = special.chain(random).unzip();
        let (e32, v32): (Vec<f32>, Vec<f32>) = e
            .iter()
            .zip(&v)
            .map(|(&e, &v)| (e as f32, v as f32))
            .unzip();
        let one64 = |e, v| Fixed2.evaluate(e, v).unwrap_or(f64::NAN).to_bits();
        let one32 = |e, v| Fixed2.evaluate(e, v).unwrap_or(f32::NAN).to_bits();
        for n in (0..=17).chain([e.len()]) {
            let mut out = vec![0.0f64; n + 3];
            assert_eq!(Fixed2.evaluate_batch(&e[..n], &v, &mut out), n);
            for ((y, &e), &v) in out.iter().zip(&e[..n]).zip(&v) {
                assert_eq!(y.to_bits(), one64(e, v), "f64 ({e}, {v})");
            }
            assert!(out[n..].iter().all(|&y| y == 0.0), "writes past n");
            let mut out = vec![0.0f32; n];
            assert_eq!(Fixed2.evaluate_batch(&e32, &v32, &mut out), n);
            for ((y, &e), &v) in out.iter().zip(&e32).zip(&v32) {
                assert_eq!(y.to_bits(), one32(e, v), "f32 ({e}, {v})");
            }
        }
        // `TwoInput::evaluate_batch`: the default system's lanes and any other system's
        // single-point path give `TwoInput::evaluate`'s bits (NaN for "no rule fired").
        let zero = Config {
            fallback: Some(0.0),
            ..Config::default()
        };
        for system in [two_input::<f64>(), TwoInput::with_config(zero).unwrap()] {
            let mut out = vec![0.0f64; e.len() + 1];
            assert_eq!(system.evaluate_batch(&e, &v, &mut out), e.len());
            for ((y, &e), &v) in out.iter().zip(&e).zip(&v) {
                let want = system.evaluate(e, v).unwrap_or(f64::NAN);
                assert_eq!(y.to_bits(), want.to_bits(), "TwoInput ({e}, {v})");
            }
        }
    }

    /// Only the default system takes the fixed path; another configuration or a given system
    /// runs the general engine, and the paper's system given back runs it with the same bits.
    #[test]
    fn fixed_path_only_for_the_default_system() {
        assert!(two_input::<f64>().1);
        assert!(TwoInput::<f32>::with_config(Config::default()).unwrap().1);
        let zero = Config {
            fallback: Some(0.0),
            ..Config::default()
        };
        let z = TwoInput::with_config(zero).unwrap();
        assert!(!z.1);
        assert_eq!(z.evaluate(0.0, 0.0), Some(0.0));
        let given = TwoInput::from_system(*two_input::<f64>().system());
        assert!(!given.1);
        let mut rng = Rng::new(7);
        for _ in 0..10_000 {
            let (e, v) = (rng.range(-0.1, 1.1), rng.range(-1.1, 1.1));
            assert_eq!(
                given.evaluate(e, v).map(f64::to_bits),
                two_input::<f64>().evaluate(e, v).map(f64::to_bits)
            );
        }
    }

    #[test]
    fn exactly_eight_rules() {
        let n = TWO_INPUT_RULES
            .iter()
            .flatten()
            .filter(|c| c.is_some())
            .count();
        assert_eq!(n, 8);
    }

    #[test]
    fn types_are_copy_send_sync() {
        fn check<T: Copy + Clone + core::fmt::Debug + PartialEq + Send + Sync>() {}
        check::<TwoInput<f64>>();
        check::<TwoInput<f32>>();
        check::<OneInput<f32>>();
        check::<Trace2<f64, 3, 5, 3>>();
        check::<crate::MamdaniN<f32, 2, 5, 3, 8>>();
        check::<crate::system::Error>();
    }

    /// The clip levels of the two-input system, computed from the raw membership parameters
    /// with divisions: independent of the engine except for the rule table.
    fn reference_levels(e: f64, v: f64) -> [f64; 3] {
        let tri = |a: f64, b: f64, c: f64, x: f64| trapezoid(&[a, b, b, c], x);
        let (e, v) = (e.clamp(0.0, 1.0), v.clamp(-1.0, 1.0));
        let de = [
            tri(0.0, 0.0, 0.5, e),
            tri(0.0, 0.5, 1.0, e),
            tri(0.5, 1.0, 1.0, e),
        ];
        let dv: Vec<f64> = [-1.0, -0.5, 0.0, 0.5, 1.0]
            .iter()
            .map(|&p: &f64| tri((p - 0.5).max(-1.0), p, (p + 0.5).min(1.0), v))
            .collect();
        let mut levels = [0.0f64; 3];
        for (i, row) in TWO_INPUT_RULES.iter().enumerate() {
            for (j, cell) in row.iter().enumerate() {
                if let Some(k) = *cell {
                    levels[k as usize] = levels[k as usize].max(de[i].min(dv[j]));
                }
            }
        }
        levels
    }

    /// The exact centroid against the independent 2^20-cell integral at 1000 random inputs
    /// at which some rule fires.
    #[test]
    fn exact_centroid_matches_reference_integral() {
        let sys = two_input::<f64>();
        let dkp = [
            [0.0, 0.0, 0.0, 0.5],
            [0.0, 0.5, 0.5, 1.0],
            [0.5, 1.0, 1.0, 1.0],
        ];
        let mut rng = Rng::new(0x7477_6f72_6d32);
        let (mut worst, mut cases, mut none) = (0.0f64, 0, 0);
        while cases < 1000 {
            let (e, v) = (rng.unit(), rng.range(-1.0, 1.0));
            let levels = reference_levels(e, v);
            let reference = reference_centroid(&dkp, &levels, 0.0, 1.0);
            let exact = sys.evaluate(e, v);
            match (exact, reference) {
                (Some(x), Some(r)) => {
                    worst = worst.max((x - r).abs());
                    cases += 1;
                }
                (None, None) => none += 1,
                other => panic!("({e}, {v}): {other:?}"),
            }
        }
        println!(
            "paper two-input: max |exact - reference| = {worst:.3e} over {cases} inputs ({none} without a rule)"
        );
        assert!(worst < 1e-9, "{worst}");
    }

    /// f32 and f64 see the same (f32-representable) inputs and agree within f32 precision.
    #[test]
    fn f32_agrees_with_f64() {
        let (s32, s64) = (two_input::<f32>(), two_input::<f64>());
        let (o32, o64) = (one_input::<f32>(), one_input::<f64>());
        let mut rng = Rng::new(32);
        let mut worst = 0.0f64;
        for _ in 0..100_000 {
            let (e, v) = (rng.range(-0.1, 1.1) as f32, rng.range(-1.1, 1.1) as f32);
            let (a, b) = (s32.evaluate(e, v), s64.evaluate(f64::from(e), f64::from(v)));
            assert_eq!(a.is_some(), b.is_some(), "({e}, {v})");
            if let (Some(a), Some(b)) = (a, b) {
                worst = worst.max((f64::from(a) - b).abs());
            }
            let (a, b) = (o32.evaluate(e), o64.evaluate(f64::from(e)));
            worst = worst.max((f64::from(a.unwrap()) - b.unwrap()).abs());
        }
        println!("f32 vs f64: max deviation {worst:.3e}");
        assert!(worst < 16.0 * f64::from(f32::EPSILON), "{worst}");
    }

    #[test]
    fn other_defuzzifiers_on_the_paper_system() {
        let sampled = TwoInput::with_config(Config {
            defuzzifier: Defuzzifier::Sampled { points: 1001 },
            ..Config::default()
        })
        .unwrap();
        let exact = two_input::<f64>();
        let mut rng = Rng::new(5);
        for _ in 0..200 {
            let (e, v) = (rng.unit(), rng.range(-1.0, 1.0));
            if let (Some(x), Some(s)) = (exact.evaluate(e, v), sampled.evaluate(e, v)) {
                assert!((x - s).abs() < 2e-3, "({e}, {v}): {x} vs {s}");
            }
        }
        let wa = TwoInput::with_config(Config {
            defuzzifier: Defuzzifier::WeightedAverage,
            ..Config::default()
        })
        .unwrap();
        assert!(isclose(
            wa.evaluate(1.0, 1.0).unwrap(),
            1.0 / 6.0,
            0.0,
            1e-15
        ));
    }
}
