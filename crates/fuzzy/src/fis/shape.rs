//! Membership shapes of a general system: every piecewise-linear one evaluated in closed form,
//! and the smooth ones.
//!
//! | shape | parameters | `μ(x)` (before the height `h`) |
//! |---|---|---|
//! | triangle | `a ≤ b ≤ c` | `(x − a)/(b − a)` on `[a, b)`, `1` at `b`, `(c − x)/(c − b)` on `(b, c]` |
//! | trapezoid | `a ≤ b ≤ c ≤ d` | rises on `[a, b)`, `1` on `[b, c]`, falls on `(c, d]` |
//! | rectangle | `s ≤ e` | `1` on `[s, e]` |
//! | ramp | `s ≠ e` | `0` before `s`, linear to `1` at `e`, `1` beyond (falling if `e < s`) |
//! | points | `(xᵢ, yᵢ)`, `xᵢ` ascending | linear between points, `y₀`/`yₙ` outside |
//! | singleton | `x₀` | `1` at `x₀` only (a Mamdani output of singletons is a weighted average) |
//! | Gaussian | `m, σ > 0` | `exp(−(x − m)²/(2σ²))` |
//! | two-sided Gaussian | `m₁, σ₁, m₂, σ₂` | left half of one Gaussian below `m₁`, `1` between, right half of the other above `m₂` |
//! | bell | `c, w ≠ 0, s` | `1/(1 + |(x − c)/w|^{2s})` |
//! | sigmoid | `i, s` | `1/(1 + exp(−s(x − i)))` |
//! | sigmoid difference | `l, r₁, r₂, r` | `|sig(l, r₁) − sig(r, r₂)|` |
//! | sigmoid product | `l, r₁, r₂, r` | `sig(l, r₁)·sig(r, r₂)` |
//! | S | `s < e` | `0`, `2((x − s)/(e − s))²` up to the middle, `1 − 2((x − e)/(e − s))²`, `1` |
//! | Z | `s < e` | `1 − S(x)` |
//! | Pi | `a ≤ b ≤ c ≤ d` | `S_{a,b}(x)·Z_{c,d}(x)` |
//! | cosine | `c, w > 0` | `(1 + cos(2π(x − c)/w))/2` on `[c − w/2, c + w/2]` |
//! | spike | `c, w > 0` | `exp(−|10(x − c)/w|)` |
//! | concave | `i, e` | `(e − i)/(2e − i − x)` below `e` if `i ≤ e`, mirrored if `i > e`, `1` elsewhere |
//! | binary | `s`, direction | `1` on `x ≥ s` (or `x ≤ s`) |
//! | semi-ellipse | `s < e` | `√(r² − (x − c)²)/r` on `[s, e]`, `r = (e − s)/2`, `c = s + r` |
//! | arc | `s ≠ e` | a quarter circle from `0` at `s` to `1` at `e`, `1` beyond |
//! | constant, linear | `k`; `cᵢ…, k` | Takagi–Sugeno outputs: `k`, `Σ cᵢ xᵢ + k` |
//!
//! Every shape is `0` for a NaN input. The *kinks* of a shape are where it (or a derivative)
//! jumps, or where it peaks: between two consecutive kinks a piecewise-linear shape is one
//! straight line and a smooth one is smooth (and, except for the sigmoid difference and
//! product, monotone), which is what the integration of an output set relies on.

use super::Float;
use crate::real::{Real, clamp01, max};

/// A membership shape; see the [module documentation](self) for the formulas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape<F> {
    /// Triangle `(a, b, c)`.
    Triangle(F, F, F),
    /// Trapezoid `(a, b, c, d)`.
    Trapezoid(F, F, F, F),
    /// Rectangle `(start, end)`.
    Rectangle(F, F),
    /// Ramp `(start, end)`.
    Ramp(F, F),
    /// Points `(x, y)`: `len` pairs from pair index `first` of [`super::Fis::points`].
    Points {
        /// Index of the first pair.
        first: u32,
        /// Number of pairs (at least 1).
        len: u32,
    },
    /// Singleton at `x₀`.
    Singleton(F),
    /// Gaussian `(mean, σ)`.
    Gaussian(F, F),
    /// Two-sided Gaussian `(m₁, σ₁, m₂, σ₂)`.
    Gaussian2(F, F, F, F),
    /// Generalised bell `(center, width, slope)`.
    Bell(F, F, F),
    /// Sigmoid `(inflection, slope)`.
    Sigmoid(F, F),
    /// Difference of sigmoids `(left, rising, falling, right)`.
    SigmoidDifference(F, F, F, F),
    /// Product of sigmoids `(left, rising, falling, right)`.
    SigmoidProduct(F, F, F, F),
    /// S shape `(start, end)`.
    SShape(F, F),
    /// Z shape `(start, end)`.
    ZShape(F, F),
    /// Pi shape `(a, b, c, d)`.
    PiShape(F, F, F, F),
    /// Cosine `(center, width)`.
    Cosine(F, F),
    /// Spike `(center, width)`.
    Spike(F, F),
    /// Concave `(inflection, end)`.
    Concave(F, F),
    /// Binary step at `start`, `1` on the side `x ≥ start` if `rising`, else `x ≤ start`.
    Binary {
        /// Where the step is.
        start: F,
        /// Which side is `1`.
        rising: bool,
    },
    /// Semi-ellipse `(start, end)`.
    SemiEllipse(F, F),
    /// Arc `(start, end)`.
    Arc(F, F),
    /// Takagi–Sugeno constant output `k`.
    Constant(F),
    /// Takagi–Sugeno linear output: `len` coefficients from index `first` of
    /// [`super::Fis::params`], one per input and then the constant.
    Linear {
        /// Index of the first coefficient.
        first: u32,
        /// Number of coefficients (inputs + 1).
        len: u32,
    },
}

impl<F: Copy> Shape<F> {
    /// The same shape with every parameter converted by `f` (for example `|x| x as f32`, to
    /// put a system read in `f64` on a board in `f32`); the indices are kept.
    pub fn map<G>(self, f: impl Fn(F) -> G) -> Shape<G> {
        use Shape::*;
        match self {
            Triangle(a, b, c) => Triangle(f(a), f(b), f(c)),
            Trapezoid(a, b, c, d) => Trapezoid(f(a), f(b), f(c), f(d)),
            Rectangle(a, b) => Rectangle(f(a), f(b)),
            Ramp(a, b) => Ramp(f(a), f(b)),
            Points { first, len } => Points { first, len },
            Singleton(a) => Singleton(f(a)),
            Gaussian(a, b) => Gaussian(f(a), f(b)),
            Gaussian2(a, b, c, d) => Gaussian2(f(a), f(b), f(c), f(d)),
            Bell(a, b, c) => Bell(f(a), f(b), f(c)),
            Sigmoid(a, b) => Sigmoid(f(a), f(b)),
            SigmoidDifference(a, b, c, d) => SigmoidDifference(f(a), f(b), f(c), f(d)),
            SigmoidProduct(a, b, c, d) => SigmoidProduct(f(a), f(b), f(c), f(d)),
            SShape(a, b) => SShape(f(a), f(b)),
            ZShape(a, b) => ZShape(f(a), f(b)),
            PiShape(a, b, c, d) => PiShape(f(a), f(b), f(c), f(d)),
            Cosine(a, b) => Cosine(f(a), f(b)),
            Spike(a, b) => Spike(f(a), f(b)),
            Concave(a, b) => Concave(f(a), f(b)),
            Binary { start, rising } => Binary {
                start: f(start),
                rising,
            },
            SemiEllipse(a, b) => SemiEllipse(f(a), f(b)),
            Arc(a, b) => Arc(f(a), f(b)),
            Constant(a) => Constant(f(a)),
            Linear { first, len } => Linear { first, len },
        }
    }
}

/// A term of a general system: a shape scaled by a height (`1` unless the file says
/// otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FisTerm<F> {
    /// The shape.
    pub shape: Shape<F>,
    /// Its height, in `[0, 1]`.
    pub height: F,
}

impl<F: Copy> FisTerm<F> {
    /// The same term with its numbers converted by `f` ([`Shape::map`]).
    pub fn map<G>(self, f: impl Fn(F) -> G) -> FisTerm<G> {
        FisTerm {
            height: f(self.height),
            shape: self.shape.map(f),
        }
    }
}

/// `1/(1 + exp(−s(x − i)))`.
fn sigmoid<F: Float>(x: F, i: F, s: F) -> F {
    F::one() / (F::one() + (-(s * (x - i))).exp())
}

fn s_shape<F: Float>(x: F, s: F, e: F) -> F {
    let two = F::of(2.0);
    if x <= s {
        F::zero()
    } else if x <= (s + e) * F::of(0.5) {
        let t = (x - s) / (e - s);
        two * t * t
    } else if x < e {
        let t = (x - e) / (e - s);
        F::one() - two * t * t
    } else {
        F::one()
    }
}

/// `u^e` for `u ≥ 0` or NaN: by squaring when `e` is a whole number from 1 to 16, else
/// `powf`. A bell's exponent `2s` is whole for every whole or half slope `s` up to 8 (MATLAB's
/// default is `s = 2`), and `powf` was the slowest step of its membership. By squaring takes
/// at most 7 products, each rounded once; a chain of products for `uⁿ` has a relative error
/// within `(n − 1)·2⁻⁵³` in `f64` (`2⁻²⁴` in `f32`), so at most 15 units of rounding, where
/// `powf` is within one unit in the last place. The bell's `1/(1 + uⁿ)` has at most that
/// relative error too. `0`, `1`, `∞` and NaN give what `powf` gives.
fn power<F: Float>(u: F, e: F) -> F {
    match e.truncated_i32() {
        Some(n @ 1..=16) if F::of(f64::from(n)) == e => {
            let (mut base, mut n, mut acc) = (u, n, F::one());
            loop {
                if n & 1 == 1 {
                    acc = acc * base;
                }
                n >>= 1;
                if n == 0 {
                    break acc;
                }
                base = base * base;
            }
        }
        _ => u.powf(e),
    }
}

fn gaussian<F: Float>(x: F, m: F, sd: F) -> F {
    let d = x - m;
    (-(d * d) / (F::of(2.0) * sd * sd)).exp()
}

impl<F: Float> FisTerm<F> {
    /// Whether the shape is piecewise linear (exactly integrable in closed form).
    pub fn is_linear(&self) -> bool {
        matches!(
            self.shape,
            Shape::Triangle(..)
                | Shape::Trapezoid(..)
                | Shape::Rectangle(..)
                | Shape::Ramp(..)
                | Shape::Points { .. }
                | Shape::Singleton(_)
                | Shape::Binary { .. }
        )
    }

    /// The membership of `x` (`0` for NaN), `inputs` being the system's inputs (only
    /// [`Shape::Linear`] reads them) and `points`/`params` the system's tables.
    pub fn membership(&self, x: F, points: &[[F; 2]], params: &[F], inputs: &[F]) -> F {
        if x.is_nan() {
            return F::zero();
        }
        let mu = self.base(x, x, points, params, inputs);
        if mu.is_nan() {
            F::zero()
        } else {
            self.height * mu
        }
    }

    /// The formula of the piece of the shape that contains `at`, evaluated at `x` (for a
    /// piecewise-linear shape the straight line of that piece, for a smooth one `μ(x)`),
    /// height included. Used to take one-sided limits at the kinks.
    pub(crate) fn branch(&self, x: F, at: F, points: &[[F; 2]], params: &[F]) -> F {
        let mu = self.base(x, at, points, params, &[]);
        if mu.is_nan() {
            F::zero()
        } else {
            self.height * mu
        }
    }

    /// [`FisTerm::branch`] for a piecewise-linear shape, from its [`Line`]; the same numbers,
    /// as it is the same formula (smooth shapes go through [`FisTerm::branch`]).
    #[inline]
    pub(crate) fn branch_linear(&self, x: F, at: F, points: &[[F; 2]]) -> F {
        match self.line_at(at, points) {
            Some(line) => self.height_of(line.at(x)),
            None => self.branch(x, at, points, &[]),
        }
    }

    /// `height · μ`, `0` for a NaN `μ`.
    #[inline(always)]
    pub(crate) fn height_of(&self, mu: F) -> F {
        if mu.is_nan() {
            F::zero()
        } else {
            self.height * mu
        }
    }

    /// The piece of a piecewise-linear shape that contains `at`, as a [`Line`]; `None` for the
    /// other shapes. Which piece depends only on how `at` compares with the shape's kinks.
    #[inline]
    pub(crate) fn line_at(&self, at: F, points: &[[F; 2]]) -> Option<Line<F>> {
        let (zero, one) = (Line::Constant(F::zero()), Line::Constant(F::one()));
        Some(match self.shape {
            Shape::Triangle(a, b, c) => {
                if at < a || at > c {
                    zero
                } else if at == b {
                    one
                } else if at < b {
                    Line::Rise {
                        from: a,
                        width: b - a,
                    }
                } else {
                    Line::Fall {
                        to: c,
                        width: c - b,
                    }
                }
            }
            Shape::Trapezoid(a, b, c, d) => {
                if at < a || at > d {
                    zero
                } else if at >= b && at <= c {
                    one
                } else if at < b {
                    Line::Rise {
                        from: a,
                        width: b - a,
                    }
                } else {
                    Line::Fall {
                        to: d,
                        width: d - c,
                    }
                }
            }
            Shape::Rectangle(s, e) => {
                if at >= s && at <= e {
                    one
                } else {
                    zero
                }
            }
            Shape::Ramp(s, e) => {
                if s < e {
                    if at <= s {
                        zero
                    } else if at >= e {
                        one
                    } else {
                        Line::Rise {
                            from: s,
                            width: e - s,
                        }
                    }
                } else if e < s {
                    if at >= s {
                        zero
                    } else if at <= e {
                        one
                    } else {
                        Line::Fall {
                            to: s,
                            width: s - e,
                        }
                    }
                } else {
                    zero
                }
            }
            Shape::Points { first, len } => {
                let start = first as usize;
                let pts = points
                    .get(start..start.saturating_add(len as usize))
                    .unwrap_or(&[]);
                points_line(pts, at)
            }
            Shape::Singleton(x0) => {
                if at == x0 {
                    one
                } else {
                    zero
                }
            }
            Shape::Binary { start, rising } => {
                if (rising && at >= start) || (!rising && at <= start) {
                    one
                } else {
                    zero
                }
            }
            _ => return None,
        })
    }

    fn base(&self, x: F, at: F, points: &[[F; 2]], params: &[F], inputs: &[F]) -> F {
        let (zero, one, half) = (F::zero(), F::one(), F::of(0.5));
        if let Some(line) = self.line_at(at, points) {
            return line.at(x);
        }
        match self.shape {
            // Handled by `line_at` above.
            Shape::Triangle(..)
            | Shape::Trapezoid(..)
            | Shape::Rectangle(..)
            | Shape::Ramp(..)
            | Shape::Points { .. }
            | Shape::Singleton(_)
            | Shape::Binary { .. } => zero,
            Shape::Gaussian(m, sd) => gaussian(x, m, sd),
            Shape::Gaussian2(m1, s1, m2, s2) => {
                let a = if x < m1 { gaussian(x, m1, s1) } else { one };
                let b = if x > m2 { gaussian(x, m2, s2) } else { one };
                a * b
            }
            Shape::Bell(c, w, s) => one / (one + power(((x - c) / w).abs(), F::of(2.0) * s)),
            Shape::Sigmoid(i, s) => sigmoid(x, i, s),
            Shape::SigmoidDifference(l, r1, r2, r) => (sigmoid(x, l, r1) - sigmoid(x, r, r2)).abs(),
            Shape::SigmoidProduct(l, r1, r2, r) => sigmoid(x, l, r1) * sigmoid(x, r, r2),
            Shape::SShape(s, e) => s_shape(x, s, e),
            Shape::ZShape(s, e) => one - s_shape(x, s, e),
            Shape::PiShape(a, b, c, d) => s_shape(x, a, b) * (one - s_shape(x, c, d)),
            Shape::Cosine(c, w) => {
                if x >= c - half * w && x <= c + half * w {
                    let pi = F::of(core::f64::consts::PI);
                    half * (one + (F::of(2.0) / w * pi * (x - c)).cos())
                } else {
                    zero
                }
            }
            Shape::Spike(c, w) => (-(F::of(10.0) / w * (x - c)).abs()).exp(),
            Shape::Concave(i, e) => {
                if i <= e && x < e {
                    (e - i) / (F::of(2.0) * e - i - x)
                } else if i >= e && x > e {
                    (i - e) / (i - F::of(2.0) * e + x)
                } else {
                    one
                }
            }
            Shape::SemiEllipse(s, e) => {
                let r = (e - s) * half;
                let c = s + r;
                if x >= s && x <= e {
                    let d = x - c;
                    max(zero, r * r - d * d).sqrt() / r
                } else {
                    zero
                }
            }
            Shape::Arc(s, e) => {
                let r = e - s;
                let c = s + r;
                let inside = if s < e {
                    x >= s && x <= c
                } else {
                    x >= c && x <= s
                };
                if inside {
                    let d = x - c;
                    max(zero, r * r - d * d).sqrt() / r.abs()
                } else if (s > e && x < e) || (s < e && x > e) {
                    one
                } else {
                    zero
                }
            }
            Shape::Constant(k) => k,
            Shape::Linear { first, len } => {
                let start = first as usize;
                let c = params
                    .get(start..start.saturating_add(len as usize))
                    .unwrap_or(&[]);
                let (coefs, constant) = match c.split_last() {
                    Some((k, rest)) if rest.len() == inputs.len() => (rest, *k),
                    _ => (c, zero),
                };
                coefs
                    .iter()
                    .zip(inputs)
                    .fold(zero, |s, (&ci, &xi)| s + ci * xi)
                    + constant
            }
        }
    }

    /// The first kink of the shape after `y` (see [`FisTerm::kinks`]), if there is one: by
    /// bisection for a point list, so that walking a set of `n` points costs `O(n log n)`.
    pub fn next_kink(&self, y: F, points: &[[F; 2]]) -> Option<F> {
        if let Shape::Points { first, len } = self.shape {
            let start = first as usize;
            let pts = points
                .get(start..start.saturating_add(len as usize))
                .unwrap_or(&[]);
            return pts.get(pts.partition_point(|p| p[0] <= y)).map(|p| p[0]);
        }
        let mut next = None::<F>;
        self.kinks(points, |k| {
            if k > y && next.is_none_or(|n| k < n) {
                next = Some(k);
            }
        });
        next
    }

    /// How many kinks [`FisTerm::kinks`] reports (a bound on the pieces of an output set).
    pub fn kink_count(&self) -> usize {
        match self.shape {
            Shape::Points { len, .. } => len as usize,
            _ => {
                let mut n = 0;
                self.kinks(&[], |_| n += 1);
                n
            }
        }
    }

    /// Calls `f` with every kink of the shape (see the module documentation), in no
    /// particular order.
    pub fn kinks(&self, points: &[[F; 2]], mut f: impl FnMut(F)) {
        let half = F::of(0.5);
        match self.shape {
            Shape::Triangle(a, b, c) => [a, b, c].into_iter().for_each(f),
            Shape::Trapezoid(a, b, c, d) | Shape::PiShape(a, b, c, d) => {
                [a, b, c, d].into_iter().for_each(&mut f);
                if matches!(self.shape, Shape::PiShape(..)) {
                    f((a + b) * half);
                    f((c + d) * half);
                }
            }
            Shape::Rectangle(s, e)
            | Shape::Ramp(s, e)
            | Shape::SemiEllipse(s, e)
            | Shape::Arc(s, e)
            | Shape::Concave(s, e) => {
                f(s);
                f(e);
                if matches!(self.shape, Shape::SemiEllipse(..)) {
                    f((s + e) * half);
                }
            }
            Shape::SShape(s, e) | Shape::ZShape(s, e) => {
                f(s);
                f((s + e) * half);
                f(e);
            }
            Shape::Points { first, len } => {
                let start = first as usize;
                for p in points
                    .get(start..start.saturating_add(len as usize))
                    .unwrap_or(&[])
                {
                    f(p[0]);
                }
            }
            Shape::Singleton(x)
            | Shape::Gaussian(x, _)
            | Shape::Bell(x, _, _)
            | Shape::Sigmoid(x, _)
            | Shape::Spike(x, _) => f(x),
            Shape::Binary { start, .. } => f(start),
            Shape::Gaussian2(m1, _, m2, _) => {
                f(m1);
                f(m2);
            }
            Shape::SigmoidDifference(l, _, _, r) | Shape::SigmoidProduct(l, _, _, r) => {
                f(l);
                f((l + r) * half);
                f(r);
            }
            Shape::Cosine(c, w) => {
                f(c - half * w);
                f(c);
                f(c + half * w);
            }
            Shape::Constant(_) | Shape::Linear { .. } => {}
        }
    }

    /// The value of a [`Shape::Constant`], or the linear output at `inputs`; `None` for
    /// other shapes.
    pub fn sugeno_value(&self, params: &[F], inputs: &[F]) -> Option<F> {
        match self.shape {
            Shape::Constant(_) | Shape::Linear { .. } => {
                Some(self.base(F::zero(), F::zero(), &[], params, inputs))
            }
            _ => None,
        }
    }

    /// The centroid of the whole shape as a number, only for a singleton (where it is its
    /// position); every other shape is integrated over the universe.
    pub(crate) fn singleton_at(&self) -> Option<F> {
        match self.shape {
            Shape::Singleton(x) => Some(x),
            _ => None,
        }
    }
}

/// The straight line of a piecewise-linear shape's piece (before the height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Line<F> {
    /// `k`.
    Constant(F),
    /// `(x − from)/width`.
    Rise { from: F, width: F },
    /// `(to − x)/width`.
    Fall { to: F, width: F },
    /// `clamp01(y0 + dy·((x − x0)/dx))`, the segment of a point list.
    Segment { x0: F, y0: F, dy: F, dx: F },
}

impl<F: Real> Line<F> {
    /// The line at `x`.
    #[inline(always)]
    pub(crate) fn at(self, x: F) -> F {
        match self {
            Self::Constant(k) => k,
            Self::Rise { from, width } => (x - from) / width,
            Self::Fall { to, width } => (to - x) / width,
            Self::Segment { x0, y0, dy, dx } => clamp01(y0 + dy * ((x - x0) / dx)),
        }
    }
}

/// The segment of `pts` (ascending `x`) that contains `at`, as a line through its two points
/// (`y0` for a vertical pair), clamped into `[0, 1]`; the first/last `y` outside.
fn points_line<F: Real>(pts: &[[F; 2]], at: F) -> Line<F> {
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        return Line::Constant(F::zero());
    };
    if at <= first[0] {
        return Line::Constant(clamp01(first[1]));
    }
    if at >= last[0] {
        return Line::Constant(clamp01(last[1]));
    }
    // The segment whose x range contains `at` (the first one when `at` is a vertex), found by
    // bisection: `j` is the first point at or after `at`, so the segment is `j − 1 .. j`.
    let j = pts.partition_point(|p| p[0] < at);
    match (j.checked_sub(1).and_then(|i| pts.get(i)), pts.get(j)) {
        (Some(p), Some(q)) if q[0] > p[0] => Line::Segment {
            x0: p[0],
            y0: p[1],
            dy: q[1] - p[1],
            dx: q[0] - p[0],
        },
        (Some(p), Some(_)) => Line::Constant(clamp01(p[1])),
        _ => Line::Constant(F::zero()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(shape: Shape<f64>) -> FisTerm<f64> {
        FisTerm { shape, height: 1.0 }
    }

    #[test]
    fn piecewise_linear_values() {
        let tri = t(Shape::Triangle(0.0, 1.0, 3.0));
        assert_eq!(tri.membership(0.5, &[], &[], &[]), 0.5);
        assert_eq!(tri.membership(1.0, &[], &[], &[]), 1.0);
        assert_eq!(tri.membership(2.0, &[], &[], &[]), 0.5);
        assert_eq!(tri.membership(f64::NAN, &[], &[], &[]), 0.0);
        let ramp = t(Shape::Ramp(1.0, 0.0));
        assert_eq!(ramp.membership(0.25, &[], &[], &[]), 0.75);
        assert_eq!(ramp.membership(-1.0, &[], &[], &[]), 1.0);
        let pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.5]];
        let p = t(Shape::Points { first: 0, len: 3 });
        assert_eq!(p.membership(1.5, &pts, &[], &[]), 0.75);
        assert_eq!(p.membership(5.0, &pts, &[], &[]), 0.5);
        // One-sided limits at a rectangle's edge.
        let r = t(Shape::Rectangle(1.0, 2.0));
        assert_eq!(r.branch(1.0, 0.5, &[], &[]), 0.0);
        assert_eq!(r.branch(1.0, 1.5, &[], &[]), 1.0);
    }

    proptest::proptest! {
        /// By squaring is `powf` within its rounding bound (`(n − 1)` units, and one of
        /// `powf`'s own), for whole exponents from 1 to 16 over twelve decades of bases, in
        /// both precisions.
        #[test]
        fn whole_powers_are_powf_within_their_rounding(
            u in 1e-6f64..1e6, n in 1i32..=16,
        ) {
            let e = f64::from(n);
            let (want, have) = (libm::pow(u, e), power(u, e));
            if want.is_finite() && want > 1e-290 {
                proptest::prop_assert!(((have - want) / want).abs() <= e * f64::EPSILON, "{u}^{n}: {have} against {want}");
            } else {
                proptest::prop_assert_eq!(have.is_finite(), want.is_finite());
            }
            #[allow(clippy::cast_possible_truncation)]
            let u32_ = u as f32;
            let (want, have) = (libm::powf(u32_, e as f32), power(u32_, e as f32));
            if want.is_finite() && want > 1e-35 {
                proptest::prop_assert!(((have - want) / want).abs() <= e as f32 * f32::EPSILON, "{u32_}^{n}: {have} against {want}");
            }
        }
    }

    #[test]
    fn whole_powers_at_the_edges_are_those_of_powf() {
        for u in [0.0f64, 1.0, f64::INFINITY, f64::NAN, 2.0] {
            for e in [1.0, 2.0, 4.0, 16.0, 17.0, 0.5, 3.5, -2.0, 0.0] {
                let (want, have) = (libm::pow(u, e), power(u, e));
                assert!(
                    want == have || (want.is_nan() && have.is_nan()),
                    "{u}^{e}: {have} against {want}"
                );
            }
        }
        // Beyond 64, or not whole: powf itself.
        assert_eq!(
            power(1.1f64, 65.0).to_bits(),
            libm::pow(1.1, 65.0).to_bits()
        );
        assert_eq!(power(1.1f64, 2.5).to_bits(), libm::pow(1.1, 2.5).to_bits());
    }

    #[test]
    fn smooth_values_by_formula() {
        let g = t(Shape::Gaussian(1.0, 0.5));
        assert_eq!(g.membership(1.0, &[], &[], &[]), 1.0);
        assert!((g.membership(1.5, &[], &[], &[]) - (-0.5f64).exp()).abs() < 1e-16);
        let b = t(Shape::Bell(0.0, 2.0, 1.0));
        assert!((b.membership(2.0, &[], &[], &[]) - 0.5).abs() < 1e-16);
        // 1/(1 + (3/2)⁴) = 16/97, and a half slope (exponent 3): 1/(1 + (3/2)³) = 8/35.
        assert!((b.membership(3.0, &[], &[], &[]) - 1.0 / (1.0 + 2.25)).abs() < 1e-16);
        let b4 = t(Shape::Bell(0.0, 2.0, 2.0));
        assert!((b4.membership(3.0, &[], &[], &[]) - 16.0 / 97.0).abs() < 1e-16);
        let b3 = t(Shape::Bell(0.0, 2.0, 1.5));
        assert!((b3.membership(-3.0, &[], &[], &[]) - 8.0 / 35.0).abs() < 1e-16);
        let s = t(Shape::SShape(0.0, 1.0));
        assert_eq!(s.membership(0.25, &[], &[], &[]), 0.125);
        assert_eq!(s.membership(0.75, &[], &[], &[]), 0.875);
        let c = t(Shape::Cosine(0.0, 2.0));
        assert!((c.membership(0.5, &[], &[], &[]) - 0.5).abs() < 1e-15);
        let lin = t(Shape::Linear { first: 0, len: 3 });
        assert_eq!(lin.sugeno_value(&[2.0, 3.0, 1.0], &[1.0, 10.0]), Some(33.0));
        assert_eq!(g.sugeno_value(&[], &[]), None);
    }
}
