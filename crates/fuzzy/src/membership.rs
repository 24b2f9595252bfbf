//! Membership functions: triangles and trapezoids, shoulders included.
//!
//! A trapezoid `(a, b, c, d)` with `a <= b <= c <= d` has the membership
//!
//! ```text
//!         ⎧ (x − a)/(b − a)   a <= x < b
//! μ(x) =  ⎨ 1                 b <= x <= c
//!         ⎪ (d − x)/(d − c)   c < x <= d
//!         ⎩ 0                 otherwise
//! ```
//!
//! and a triangle `(a, b, c)` is the trapezoid `(a, b, b, c)`. A shoulder (`a == b` or `c == d`)
//! is exactly `1` at its edge peak and a degenerate set `a == b == c == d` is a singleton: `1` at
//! `a`, `0` elsewhere. (Edge-peaked sets that evaluate to `0/0` or `0` at their own peak are a
//! known bug in other fuzzy libraries.) Evaluation is `clamp(min(rise, fall), 0, 1)` with both
//! edges in affine form and no branch; see [`Term`] for how the vertices stay exact.
//!
//! Construction validates the parameters ([`Error`]); evaluation never panics and never returns
//! NaN: NaN input has membership `0`, `±∞` have `0` (a finite trapezoid reaches neither).

use core::fmt;

use crate::real::{Real, clamp01, max, min};

/// Why a membership function was rejected. Each variant names the offending parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// The named parameter (`"a"`, `"b"`, `"c"` or `"d"`) is NaN or infinite.
    NonFinite(&'static str),
    /// `param` is less than `previous`, the parameter before it (`a <= b <= c <= d` is required).
    OutOfOrder {
        /// The parameter that is too small.
        param: &'static str,
        /// The parameter it must not be less than.
        previous: &'static str,
    },
    /// The support `d − a` is not representable (it overflows to infinity).
    SupportOverflow,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite(p) => write!(f, "membership parameter `{p}` is not finite"),
            Self::OutOfOrder { param, previous } => {
                write!(
                    f,
                    "membership parameter `{param}` is less than `{previous}`"
                )
            }
            Self::SupportOverflow => f.write_str("membership support `d - a` overflows"),
        }
    }
}

impl core::error::Error for Error {}

/// Anything with a membership degree in `[0, 1]` for every input, NaN included.
pub trait Membership<F> {
    /// The degree of membership of `x`, in `[0, 1]`; `0` for NaN.
    fn membership(&self, x: F) -> F;
}

/// A validated triangle `(a, b, c)`, `a <= b <= c`, peak `1` at `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
// With serde, the vertices as a tuple `(a, b, c)`, validated when read.
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        try_from = "[F; 3]",
        into = "[F; 3]",
        bound(
            serialize = "F: Real + serde::Serialize",
            deserialize = "F: Real + serde::Deserialize<'de>"
        )
    )
)]
pub struct Triangle<F> {
    a: F,
    b: F,
    c: F,
}

impl<F: Real> Triangle<F> {
    /// A triangle with feet `a`, `c` and peak `b`. `a == b` or `b == c` gives a shoulder,
    /// `a == b == c` a singleton.
    ///
    /// ```
    /// use twinworm_fuzzy::{Membership, Triangle};
    /// let small = Triangle::new(0.0, 0.0, 0.5)?; // left shoulder
    /// assert_eq!(small.membership(0.0), 1.0);
    /// assert_eq!(small.membership(0.25), 0.5);
    /// assert!(Triangle::new(0.0, -1.0, 1.0).is_err());
    /// # Ok::<(), twinworm_fuzzy::membership::Error>(())
    /// ```
    pub fn new(a: F, b: F, c: F) -> Result<Self, Error> {
        validate(&[("a", a), ("b", b), ("c", c)])?;
        Ok(Self { a, b, c })
    }

    /// Left foot.
    pub fn a(&self) -> F {
        self.a
    }
    /// Peak.
    pub fn b(&self) -> F {
        self.b
    }
    /// Right foot.
    pub fn c(&self) -> F {
        self.c
    }
}

impl<F: Real> Membership<F> for Triangle<F> {
    fn membership(&self, x: F) -> F {
        Term::from(*self).membership(x)
    }
}

/// A validated trapezoid `(a, b, c, d)`, `a <= b <= c <= d`, plateau `1` on `[b, c]`.
#[derive(Debug, Clone, Copy, PartialEq)]
// With serde, the vertices as a tuple `(a, b, c, d)`, validated when read.
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        try_from = "[F; 4]",
        into = "[F; 4]",
        bound(
            serialize = "F: Real + serde::Serialize",
            deserialize = "F: Real + serde::Deserialize<'de>"
        )
    )
)]
pub struct Trapezoid<F> {
    a: F,
    b: F,
    c: F,
    d: F,
}

impl<F: Real> Trapezoid<F> {
    /// A trapezoid with feet `a`, `d` and plateau `[b, c]`.
    ///
    /// ```
    /// use twinworm_fuzzy::{Membership, Trapezoid};
    /// let t = Trapezoid::new(0.0, 1.0, 2.0, 4.0)?;
    /// assert_eq!(t.membership(1.5), 1.0);
    /// assert_eq!(t.membership(3.0), 0.5);
    /// # Ok::<(), twinworm_fuzzy::membership::Error>(())
    /// ```
    pub fn new(a: F, b: F, c: F, d: F) -> Result<Self, Error> {
        validate(&[("a", a), ("b", b), ("c", c), ("d", d)])?;
        Ok(Self { a, b, c, d })
    }

    /// Left foot.
    pub fn a(&self) -> F {
        self.a
    }
    /// Start of the plateau.
    pub fn b(&self) -> F {
        self.b
    }
    /// End of the plateau.
    pub fn c(&self) -> F {
        self.c
    }
    /// Right foot.
    pub fn d(&self) -> F {
        self.d
    }
}

impl<F: Real> Membership<F> for Trapezoid<F> {
    fn membership(&self, x: F) -> F {
        Term::from(*self).membership(x)
    }
}

/// Checks finiteness, order and a representable support.
fn validate<F: Real>(params: &[(&'static str, F)]) -> Result<(), Error> {
    for &(name, v) in params {
        if !v.is_finite() {
            return Err(Error::NonFinite(name));
        }
    }
    for w in params.windows(2) {
        if let [(previous, lo), (param, hi)] = *w
            && hi < lo
        {
            return Err(Error::OutOfOrder { param, previous });
        }
    }
    if let (Some(&(_, first)), Some(&(_, last))) = (params.first(), params.last())
        && !(last - first).is_finite()
    {
        return Err(Error::SupportOverflow);
    }
    Ok(())
}

/// A term of a linguistic variable: a trapezoid (a triangle is one with `b == c`) with cached
/// edges in affine form, so that evaluating it costs no division and no branch.
///
/// The rising edge is `rise(x) = (x − a)·s + o` and the falling edge `fall(x) = (d − x)·s' + o'`,
/// and `μ(x) = clamp(min(rise, fall), 0, 1)`. For a sloped edge `o = 0` and `s = 1/(b − a)`,
/// rounded up until `(b − a)·s >= 1`, so that the edge reaches exactly `1` at its peak and the
/// clamp makes the plateau exactly `1`. A shoulder (`a == b`) is a step: `s` is the largest
/// finite value and `o = 1`, so `rise = 1` at `a` and `rise <= 0` left of it, except within
/// `1/F::MAX` (`5.6e-309` in `f64`, `2.9e-39` in `f32`) of `a`, where the step is a steep ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
// With serde, the vertices as a tuple `(a, b, c, d)` (a triangle has `b == c`), validated
// when read; the edge slopes are derived again.
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        try_from = "[F; 4]",
        into = "[F; 4]",
        bound(
            serialize = "F: Real + serde::Serialize",
            deserialize = "F: Real + serde::Deserialize<'de>"
        )
    )
)]
pub struct Term<F> {
    pub(crate) a: F,
    pub(crate) b: F,
    pub(crate) c: F,
    pub(crate) d: F,
    pub(crate) rise_slope: F,
    pub(crate) rise_offset: F,
    pub(crate) fall_slope: F,
    pub(crate) fall_offset: F,
}

/// Slope and offset of an edge of width `w >= 0`; see [`Term`].
fn edge<F: Real>(w: F) -> (F, F) {
    let big = F::max_value();
    if w > F::zero() {
        let mut s = min(w.recip(), big);
        // 1/w is within an ulp of the exact reciprocal; two nudges always suffice.
        for _ in 0..2 {
            if w * s < F::one() {
                s = min(s + s * F::epsilon(), big);
            }
        }
        if w * s >= F::one() {
            return (s, F::zero());
        }
    }
    // A shoulder, or an edge narrower than 1/F::MAX: a step.
    (big, F::one())
}

impl<F: Real> Term<F> {
    /// A triangular term; see [`Triangle::new`].
    pub fn triangle(a: F, b: F, c: F) -> Result<Self, Error> {
        Triangle::new(a, b, c).map(Self::from)
    }

    /// A trapezoidal term; see [`Trapezoid::new`].
    pub fn trapezoid(a: F, b: F, c: F, d: F) -> Result<Self, Error> {
        Trapezoid::new(a, b, c, d).map(Self::from)
    }

    /// A term from parameters already known to be valid (finite, ordered).
    pub(crate) fn from_valid(a: F, b: F, c: F, d: F) -> Self {
        let (rise_slope, rise_offset) = edge(b - a);
        let (fall_slope, fall_offset) = edge(d - c);
        Self {
            a,
            b,
            c,
            d,
            rise_slope,
            rise_offset,
            fall_slope,
            fall_offset,
        }
    }

    /// Left foot.
    pub fn a(&self) -> F {
        self.a
    }
    /// Start of the plateau (the peak of a triangle).
    pub fn b(&self) -> F {
        self.b
    }
    /// End of the plateau (the peak of a triangle).
    pub fn c(&self) -> F {
        self.c
    }
    /// Right foot.
    pub fn d(&self) -> F {
        self.d
    }

    /// The vertices `[a, b, c, d]`, where the membership may bend.
    pub fn vertices(&self) -> [F; 4] {
        [self.a, self.b, self.c, self.d]
    }

    /// Area under the unclipped membership, `((d − a) + (c − b))/2`.
    pub fn area(&self) -> F {
        ((self.d - self.a) + (self.c - self.b)) * F::of(0.5)
    }

    /// Centroid of the unclipped membership, `∫xμ dx / ∫μ dx`; the peak for a singleton.
    ///
    /// ```
    /// use twinworm_fuzzy::Term;
    /// let small = Term::<f64>::triangle(0.0, 0.0, 0.5)?;
    /// assert!((small.centroid() - 1.0 / 6.0).abs() < 1e-15);
    /// # Ok::<(), twinworm_fuzzy::membership::Error>(())
    /// ```
    pub fn centroid(&self) -> F {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let half = F::of(0.5);
        let third = F::of(1.0 / 3.0);
        // Rising triangle, plateau rectangle, falling triangle: area and centroid of each.
        let (ar, xr) = ((b - a) * half, a + (b - a) * (F::one() - third));
        let (ap, xp) = (c - b, (b + c) * half);
        let (af, xf) = ((d - c) * half, c + (d - c) * third);
        let area = ar + ap + af;
        if area.partial_cmp(&F::zero()) != Some(core::cmp::Ordering::Greater) {
            return b;
        }
        let direct = (ar * xr + ap * xp + af * xf) / area;
        if direct.is_finite() {
            return direct;
        }
        // Far feet (|a| near 1e200) overflow the products: the same sums in coordinates
        // relative to `a`, scaled by the (finite) support `d − a`.
        let s = d - a;
        let (u, v, w) = ((b - a) / s, (c - a) / s, F::one());
        let (ar, xr) = (u * half, u * (F::one() - third));
        let (ap, xp) = (v - u, (u + v) * half);
        let (af, xf) = ((w - v) * half, v + (w - v) * third);
        let t = (ar * xr + ap * xp + af * xf) / (ar + ap + af);
        a + s * t
    }

    /// Centroid of the membership over `[lo, hi]` only, `∫ xμ / ∫ μ` on that interval: the
    /// term's [`Term::centroid`] when it lies inside, else the centroid of its part inside
    /// (exact: the part is linear between `lo`, the vertices inside and `hi`, and each piece
    /// is integrated in closed form about the middle of the interval, so a foot at −1e100
    /// costs no precision); NaN if that part has no area.
    ///
    /// ```
    /// use twinworm_fuzzy::Term;
    /// let far = Term::<f64>::trapezoid(-1e100, 0.5, 0.9, 1.0)?;
    /// assert!(far.centroid() < -1e99);
    /// // Over [0, 1]: 1 up to 0.9, then falling to 0 at 1.
    /// let c = far.centroid_within(0.0, 1.0);
    /// assert!((c - (0.405 + 0.7 / 15.0) / 0.95).abs() < 1e-12);
    /// # Ok::<(), twinworm_fuzzy::membership::Error>(())
    /// ```
    pub fn centroid_within(&self, lo: F, hi: F) -> F {
        if self.a >= lo && self.d <= hi {
            return self.centroid();
        }
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let half = F::of(0.5);
        let mid = lo + (hi - lo) * half;
        // The straight line of the piece that contains `m`, at `x`.
        let line = |m: F, x: F| {
            if m < a || m > d {
                F::zero()
            } else if m >= b && m <= c {
                F::one()
            } else if m < b {
                (x - a) / (b - a)
            } else {
                (d - x) / (d - c)
            }
        };
        let at = |x: F| max(lo, min(hi, x));
        let xs = [lo, at(a), at(b), at(c), at(d), hi];
        let (mut area, mut moment) = (F::zero(), F::zero());
        for w in xs.windows(2) {
            let (x1, x2) = (w[0], w[1]);
            let h = x2 - x1;
            if h.partial_cmp(&F::zero()) != Some(core::cmp::Ordering::Greater) {
                continue;
            }
            let m = x1 + h * half;
            let (f1, f2) = (line(m, x1), line(m, x2));
            area = area + h * (f1 + f2) * half;
            moment = moment
                + h * ((x1 - mid) * (F::of(2.0) * f1 + f2) + (x2 - mid) * (f1 + F::of(2.0) * f2))
                    / F::of(6.0);
        }
        if area.partial_cmp(&F::zero()) == Some(core::cmp::Ordering::Greater) {
            mid + moment / area
        } else {
            F::nan()
        }
    }

    /// The membership of `x`, in `[0, 1]`: exactly `1` on `[b, c]`, `0` for NaN and outside
    /// `(a, d)` (but `1` at a shoulder's edge).
    ///
    /// ```
    /// use twinworm_fuzzy::Term;
    /// let large = Term::triangle(0.5, 1.0, 1.0)?; // right shoulder
    /// assert_eq!(large.membership(1.0), 1.0);
    /// assert_eq!(large.membership(0.75), 0.5);
    /// assert_eq!(large.membership(1.5), 0.0);
    /// assert_eq!(large.membership(f64::NAN), 0.0);
    /// # Ok::<(), twinworm_fuzzy::membership::Error>(())
    /// ```
    #[inline(always)]
    pub fn membership(&self, x: F) -> F {
        // Slopes are positive and finite, so ±∞ gives ±∞ edges (never ∞ · 0), and a NaN x
        // makes both edges NaN, which the clamp maps to 0.
        clamp01(min(self.rise(x), self.fall(x)))
    }

    /// [`Term::membership`] of a term whose rising edge is a step (`a == b`: slope the largest
    /// float, offset 1), at an `x >= a` or NaN. The rising edge is then at least 1 (or NaN
    /// with the falling one), so the `min` always yields what the clamp turns into the same
    /// value as the falling edge alone: the same bits, one `min` and one edge fewer.
    #[inline(always)]
    pub(crate) fn membership_after_step_rise(&self, x: F) -> F {
        clamp01(self.fall(x))
    }

    /// [`Term::membership`] of a term whose falling edge is a step (`c == d`), at an `x <= d`
    /// or NaN: the mirror image of [`Term::membership_after_step_rise`].
    #[inline(always)]
    pub(crate) fn membership_before_step_fall(&self, x: F) -> F {
        clamp01(self.rise(x))
    }

    /// The rising edge at `x` (`>= 1` from `b` on).
    #[inline(always)]
    fn rise(&self, x: F) -> F {
        (x - self.a) * self.rise_slope + self.rise_offset
    }

    /// The falling edge at `x` (`>= 1` up to `c`).
    #[inline(always)]
    fn fall(&self, x: F) -> F {
        (self.d - x) * self.fall_slope + self.fall_offset
    }

    /// The membership on the open interval `(x0, x1)`, which contains none of the vertices, as
    /// the line through its one-sided limits `(μ(x0+), μ(x1−))`. At a shoulder the membership
    /// jumps, so these limits can differ from `μ(x0)`, `μ(x1)`.
    pub(crate) fn line_on(&self, x0: F, x1: F) -> (F, F) {
        let mid = (x0 + x1) * F::of(0.5);
        if !(mid > self.a && mid < self.d) {
            (F::zero(), F::zero())
        } else if mid < self.b {
            (clamp01(self.rise(x0)), clamp01(self.rise(x1)))
        } else if mid <= self.c {
            (F::one(), F::one())
        } else {
            (clamp01(self.fall(x0)), clamp01(self.fall(x1)))
        }
    }
}

impl<F: Real> From<Triangle<F>> for Term<F> {
    fn from(t: Triangle<F>) -> Self {
        Self::from_valid(t.a, t.b, t.b, t.c)
    }
}

impl<F: Real> From<Trapezoid<F>> for Term<F> {
    fn from(t: Trapezoid<F>) -> Self {
        Self::from_valid(t.a, t.b, t.c, t.d)
    }
}

/// The parameters `[a, b, c]`.
impl<F: Real> From<Triangle<F>> for [F; 3] {
    fn from(t: Triangle<F>) -> Self {
        [t.a, t.b, t.c]
    }
}

/// The parameters `[a, b, c, d]`.
impl<F: Real> From<Trapezoid<F>> for [F; 4] {
    fn from(t: Trapezoid<F>) -> Self {
        [t.a, t.b, t.c, t.d]
    }
}

/// The vertices `[a, b, c, d]`.
impl<F: Real> From<Term<F>> for [F; 4] {
    fn from(t: Term<F>) -> Self {
        t.vertices()
    }
}

/// [`Triangle::new`] of `[a, b, c]`.
impl<F: Real> TryFrom<[F; 3]> for Triangle<F> {
    type Error = Error;
    fn try_from([a, b, c]: [F; 3]) -> Result<Self, Error> {
        Self::new(a, b, c)
    }
}

/// [`Trapezoid::new`] of `[a, b, c, d]`.
impl<F: Real> TryFrom<[F; 4]> for Trapezoid<F> {
    type Error = Error;
    fn try_from([a, b, c, d]: [F; 4]) -> Result<Self, Error> {
        Self::new(a, b, c, d)
    }
}

/// [`Term::trapezoid`] of `[a, b, c, d]` (a triangle is `[a, b, b, c]`).
impl<F: Real> TryFrom<[F; 4]> for Term<F> {
    type Error = Error;
    fn try_from([a, b, c, d]: [F; 4]) -> Result<Self, Error> {
        Self::trapezoid(a, b, c, d)
    }
}

impl<F: Real> Membership<F> for Term<F> {
    fn membership(&self, x: F) -> F {
        Term::membership(self, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Table of (a, b, c, x, expected) for triangles, shoulders and singletons.
    const TRIANGLE_VECTORS: &[(f64, f64, f64, f64, f64)] = &[
        // Ordinary triangle: exactly 0, 1, 0 at a, b, c.
        (0.0, 0.5, 1.0, 0.0, 0.0),
        (0.0, 0.5, 1.0, 0.5, 1.0),
        (0.0, 0.5, 1.0, 1.0, 0.0),
        (0.0, 0.5, 1.0, 0.25, 0.5),
        (0.0, 0.5, 1.0, 0.75, 0.5),
        (0.0, 0.5, 1.0, -0.1, 0.0),
        (0.0, 0.5, 1.0, 1.1, 0.0),
        // Left shoulder a == b: 1 at the peak, 0 just left of it, 0 at c.
        (0.0, 0.0, 0.5, 0.0, 1.0),
        (0.0, 0.0, 0.5, 0.5, 0.0),
        (0.0, 0.0, 0.5, 0.25, 0.5),
        (0.0, 0.0, 0.5, -1e-12, 0.0),
        // Right shoulder b == c: 1 at the peak, 0 at a, 0 just right of it.
        (0.5, 1.0, 1.0, 1.0, 1.0),
        (0.5, 1.0, 1.0, 0.5, 0.0),
        (0.5, 1.0, 1.0, 0.75, 0.5),
        (0.5, 1.0, 1.0, 1.0 + 1e-12, 0.0),
        // Degenerate singleton a == b == c.
        (0.3, 0.3, 0.3, 0.3, 1.0),
        (0.3, 0.3, 0.3, 0.3 + 1e-12, 0.0),
        (0.3, 0.3, 0.3, 0.3 - 1e-12, 0.0),
    ];

    #[test]
    fn triangle_vectors_exact() {
        for &(a, b, c, x, want) in TRIANGLE_VECTORS {
            let t = Triangle::new(a, b, c).unwrap();
            assert_eq!(t.membership(x), want, "({a}, {b}, {c}) at {x}");
            // The vectors 1e-12 off a vertex are not representable in f32.
            if f64::from(x as f32) != x {
                continue;
            }
            let t32 = Triangle::new(a as f32, b as f32, c as f32).unwrap();
            assert_eq!(
                t32.membership(x as f32),
                want as f32,
                "f32 ({a}, {b}, {c}) at {x}"
            );
        }
    }

    #[test]
    fn trapezoid_exact_at_vertices() {
        let t = Trapezoid::new(0.0, 1.0, 2.0, 4.0).unwrap();
        assert_eq!(t.membership(0.0), 0.0);
        assert_eq!(t.membership(1.0), 1.0);
        assert_eq!(t.membership(2.0), 1.0);
        assert_eq!(t.membership(4.0), 0.0);
        assert_eq!(t.membership(0.5), 0.5);
        // Both shoulders: a rectangle, 1 on the closed plateau.
        let r = Trapezoid::new(1.0, 1.0, 2.0, 2.0).unwrap();
        assert_eq!(r.membership(1.0), 1.0);
        assert_eq!(r.membership(2.0), 1.0);
        assert_eq!(r.membership(0.999), 0.0);
        assert_eq!(r.membership(2.001), 0.0);
    }

    #[test]
    fn non_finite_inputs_have_no_membership() {
        let shoulders = [
            Term::triangle(0.0, 0.0, 0.5).unwrap(),
            Term::triangle(0.5, 1.0, 1.0).unwrap(),
            Term::triangle(0.3, 0.3, 0.3).unwrap(),
            Term::trapezoid(0.0, 0.0, 1.0, 1.0).unwrap(),
        ];
        for t in shoulders {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert_eq!(t.membership(x), 0.0, "{t:?} at {x}");
            }
        }
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        assert_eq!(
            Triangle::new(0.0, -1.0, 1.0),
            Err(Error::OutOfOrder {
                param: "b",
                previous: "a"
            })
        );
        assert_eq!(
            Trapezoid::new(0.0, 1.0, 2.0, 1.5),
            Err(Error::OutOfOrder {
                param: "d",
                previous: "c"
            })
        );
        assert_eq!(
            Triangle::new(0.0, f64::NAN, 1.0),
            Err(Error::NonFinite("b"))
        );
        assert_eq!(
            Trapezoid::new(0.0, 1.0, f64::INFINITY, 2.0),
            Err(Error::NonFinite("c"))
        );
        assert_eq!(
            Triangle::new(-f64::MAX, 0.0, f64::MAX),
            Err(Error::SupportOverflow)
        );
    }

    #[test]
    fn error_messages_name_the_parameter() {
        let e = Error::OutOfOrder {
            param: "c",
            previous: "b",
        };
        assert_eq!(e.to_string(), "membership parameter `c` is less than `b`");
        assert_eq!(
            Error::NonFinite("a").to_string(),
            "membership parameter `a` is not finite"
        );
    }

    #[test]
    fn centroid_and_area_of_shapes() {
        let sym = Term::<f64>::triangle(0.0, 0.5, 1.0).unwrap();
        assert_eq!(sym.centroid(), 0.5);
        assert_eq!(sym.area(), 0.5);
        let right = Term::<f64>::triangle(0.5, 1.0, 1.0).unwrap();
        assert!((right.centroid() - 5.0 / 6.0).abs() < 1e-15);
        let trap = Term::<f64>::trapezoid(0.0, 1.0, 2.0, 4.0).unwrap();
        // Pieces: 0.5 at 2/3, 1 at 1.5, 1 at 2 + 2/3.
        let want: f64 = (0.5 * (2.0 / 3.0) + 1.5 + (2.0 + 2.0 / 3.0)) / 2.5;
        assert!((trap.centroid() - want).abs() < 1e-15);
        assert_eq!(Term::triangle(0.3, 0.3, 0.3).unwrap().centroid(), 0.3);
    }

    /// A far foot overflows `area · x` of the direct sums; the centroid stays finite: for
    /// the triangle (-1e200, 0, 1) it is (a + b + c)/3 = -1e200/3 to rounding.
    #[test]
    fn centroid_of_a_far_foot_is_finite() {
        let t = Term::<f64>::triangle(-1e200, 0.0, 1.0).unwrap();
        let c = t.centroid();
        assert!(c.is_finite(), "{c}");
        assert!((c / (-1e200 / 3.0) - 1.0).abs() < 1e-12, "{c}");
        let far = Term::<f64>::trapezoid(-1e200, 0.5, 0.9, 1.0).unwrap();
        assert!(far.centroid().is_finite());
    }

    fn ordered(n: usize) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(-10.0f64..10.0, n).prop_map(|mut v| {
            v.sort_by(f64::total_cmp);
            v
        })
    }

    proptest! {
        #[test]
        fn membership_is_within_unit_interval(v in ordered(4), x in proptest::num::f64::ANY) {
            let t = Term::trapezoid(v[0], v[1], v[2], v[3]).unwrap();
            let m = t.membership(x);
            prop_assert!((0.0..=1.0).contains(&m), "{m}");
            let tri = Triangle::new(v[0], v[1], v[3]).unwrap();
            let m = tri.membership(x);
            prop_assert!((0.0..=1.0).contains(&m), "{m}");
        }

        #[test]
        fn membership_is_one_on_the_plateau(v in ordered(4), s in 0.0f64..=1.0) {
            let t = Term::trapezoid(v[0], v[1], v[2], v[3]).unwrap();
            let x = v[1] + s * (v[2] - v[1]);
            if x >= v[1] && x <= v[2] {
                prop_assert_eq!(t.membership(x), 1.0);
            }
        }

        #[test]
        fn f32_agrees_with_f64(v in ordered(3), x in -12.0f64..12.0) {
            let v32: Vec<f32> = v.iter().map(|&a| a as f32).collect();
            let t = Triangle::new(v32[0], v32[1], v32[2]).unwrap();
            let t64 = Triangle::new(v32[0] as f64, v32[1] as f64, v32[2] as f64).unwrap();
            let x32 = x as f32;
            let m32 = t.membership(x32) as f64;
            let m64 = t64.membership(x32 as f64);
            // Both start from the same f32 parameters: the f32 path rounds x − a, the cached
            // reciprocal and the product, each by at most half an f32 ulp of a value <= 1.
            let tol = 4.0 * f32::EPSILON as f64;
            prop_assert!((m32 - m64).abs() <= tol, "{m32} vs {m64}");
        }

        #[test]
        fn edges_reach_exactly_one_at_the_peak(a in -10.0f64..10.0, w in 1e-300f64..10.0) {
            let t = Term::triangle(a, a + w, a + 2.0 * w).unwrap();
            prop_assert_eq!(t.membership(a + w), 1.0);
            let t32 = Term::triangle(a as f32, (a + w) as f32, (a + 2.0 * w) as f32).unwrap();
            prop_assert_eq!(t32.membership((a + w) as f32), 1.0);
        }
    }
}
