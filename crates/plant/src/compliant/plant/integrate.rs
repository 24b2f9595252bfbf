//! Integration of one sub-step: friction levels per segment, the exact step in the current
//! mode, the event screen, event location on the Taylor series, and the mode transitions.
//! The method is described in the [module docs](super::super).

use super::Plant;
use crate::compliant::chain::{self, Coeffs, Mode, ROTOR, TERMS, U, WORMS, X};
use crate::compliant::events;
use crate::twin::Kind;
use crate::worm::Worm;

/// Most events handled inside one sub-step; the rest of it then runs without event checks.
const MAX_EVENTS: usize = 32;

/// Half-width of the band around a dead-band edge, relative to the half band `b`, within which
/// the deflection counts as on the edge (4.7e-14 rad with the defaults; a located edge lands
/// within rounding of it, about 1e-20 rad, on either side).
const EDGE: f64 = 1e-9;

/// An event that ends a linear phase.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    /// A sliding body's velocity reaches 0.
    Stop(usize),
    /// A stuck body's net torque reaches `±T_s` (the sign).
    Break(usize, f64),
    /// The clutch leaves its engaged side: `|Δ|` falls to `b`.
    Release,
    /// The clutch engages on the side given: `±Δ` rises to `b`.
    Engage(f64),
}

/// Friction levels of one segment, N·m.
#[derive(Clone, Copy)]
struct Levels {
    /// Breakaway levels of stuck bodies; for sliding ones only whether it is nonzero counts.
    stat: [f64; 3],
    /// Coulomb levels of sliding bodies.
    dynamic: [f64; 3],
}

/// What the event functions of one segment need.
struct Ctx {
    c: Coeffs,
    mode: Mode,
    ext: U,
    lv: Levels,
    dir: [f64; 3],
    side: f64,
    band: f64,
}

impl Ctx {
    /// The event function `g` of `e` at `x` (positive before the event); `affine = false`
    /// gives its linear part, for derivatives and Taylor terms.
    #[inline]
    fn g(&self, e: Event, x: &X, affine: bool) -> f64 {
        let k = if affine { 1.0 } else { 0.0 };
        match e {
            Event::Stop(i) => self.dir[i] * x[3 + i],
            Event::Break(i, s) => {
                let ext = if affine { self.ext } else { [0.0; 3] };
                let t = self.c.torques(self.mode.engaged, x, &ext)[i];
                k * self.lv.stat[i] - s * t
            }
            Event::Release => self.side * (x[0] - x[1]) - k * self.band,
            Event::Engage(s) => k * self.band - s * (x[0] - x[1]),
        }
    }
}

impl Plant {
    /// Whether the whole chain is stuck and stays so for the period (nothing then moves, so
    /// the test at the start holds throughout).
    pub(super) fn held(&mut self, torque: f64) -> bool {
        if self.dir != [0.0; 3] {
            return false;
        }
        let ext = self.external(torque, &self.x);
        let n = self.coeffs.torques(self.side != 0.0, &self.x, &ext);
        self.update_worm();
        (0..3).all(|i| libm::fabs(n[i]) <= self.static_level(i))
    }

    /// The control worm is the one whose clutch the shaft deflection `Δ = θ_r − θ_k` has
    /// engaged: A once `Δ ≥ b`, B once `Δ ≤ −b`, kept in the gap. With a dead band it changes
    /// only where the clutch engages, an event, so no segment runs with a stale worm; with
    /// none it follows the sign of `Δ` at the start of each segment.
    pub(super) fn update_worm(&mut self) {
        // With a dead band `side` is that engagement, switched by the clutch events; without
        // one the coupling never opens and only the deflection's sign tells the sides apart.
        let side = if self.half_band > 0.0 {
            self.side
        } else {
            self.x[ROTOR] - self.x[WORMS]
        };
        if side > 0.0 {
            self.worm = Worm::A;
        } else if side < 0.0 {
            self.worm = Worm::B;
        }
    }

    /// Forces on the bodies other than friction: actuator, cogging, dead-band offset.
    fn external(&self, torque: f64, x: &X) -> U {
        let cog = if self.cogging > 0.0 {
            self.cogging * libm::sin(self.cogging_order * (self.reference + x[ROTOR]))
        } else {
            0.0
        };
        let offset = self.side * self.coeffs.k1 * self.half_band;
        [torque + cog + offset, -offset, 0.0]
    }

    pub(super) fn scale(&self) -> f64 {
        self.variation * self.jump
    }

    /// The contact friction of the control worm at the wheel angle `theta`, from the cached
    /// expansion (remade when the wheel leaves its window).
    pub(super) fn contact_friction(&mut self, kind: Kind, theta: f64) -> f64 {
        let slot = &mut self.locals[self.worm.index()][kind as usize];
        let local = match slot {
            Some(l) if l.covers(theta) => *l,
            _ => {
                let l = self.worms.local(self.worm, kind, theta);
                *slot = Some(l);
                l
            }
        };
        local.eval(theta - local.base)
    }

    /// Breakaway level `T_s` of body `i` now, N·m.
    pub(super) fn static_level(&mut self, i: usize) -> f64 {
        if i == WORMS {
            let theta = self.wheel_angle();
            self.contact_friction(Kind::Static, theta)
        } else {
            self.scale() * self.levels[i][0]
        }
    }

    /// Friction levels for a segment of `dt`: breakaway levels now, Coulomb levels at the
    /// wheel angle predicted for the middle of the segment (midpoint rule).
    fn levels(&mut self, dt: f64) -> Levels {
        let s = self.scale();
        let mid = self.wheel_angle() + 0.5 * dt * self.x[5];
        let mut stat = [s * self.levels[0][0], 0.0, s * self.levels[2][0]];
        let mut dynamic = [s * self.levels[0][1], 0.0, s * self.levels[2][1]];
        if self.dir[WORMS] == 0.0 {
            stat[WORMS] = self.static_level(WORMS);
        } else {
            // Sliding: only whether any friction can hold it matters (the stop test evaluates
            // the breakaway level afresh), and an upper bound says that without a profile.
            stat[WORMS] = self.worms.force_bound(self.worm);
            dynamic[WORMS] = self.contact_friction(Kind::Dynamic, mid);
        }
        Levels { stat, dynamic }
    }

    fn mode(&self) -> Mode {
        Mode {
            stuck: self.dir.map(|d| d == 0.0),
            engaged: self.side != 0.0,
        }
    }

    /// One sub-step.
    pub(super) fn advance(&mut self, torque: f64) {
        let mut rem = self.substep;
        let mut full = true;
        for _ in 0..MAX_EVENTS {
            match self.segment(torque, rem, full, true) {
                None => return,
                Some(tau) => {
                    // A transition due at the very start keeps the table usable.
                    if tau > 0.0 {
                        rem -= tau;
                        full = false;
                    }
                    if rem <= 0.0 {
                        return;
                    }
                }
            }
        }
        // Rounding kept producing events: finish the sub-step in the current mode.
        self.segment(torque, rem, false, false);
    }

    /// Advances one linear phase by `dt` (the table's sub-step if `full`); returns the time of
    /// the event that ended it early (the transition applied), or `None`.
    #[inline]
    fn segment(&mut self, torque: f64, dt: f64, full: bool, check: bool) -> Option<f64> {
        self.update_worm();
        let lv = self.levels(dt);
        let mode = self.mode();
        let x0 = self.x;
        let ext = self.external(torque, &x0);
        let mut u = ext;
        for ((ui, d), f) in u.iter_mut().zip(self.dir).zip(lv.dynamic) {
            *ui -= d * f;
        }
        let c = self.coeffs;
        if !check {
            self.x = if full {
                self.table.get(mode).apply(&x0, &u)
            } else {
                let flow = self.table.flow(mode);
                let n = flow.terms_over(dt);
                flow.taylor(&x0, &u, &mut self.terms[..n]);
                chain::eval(&self.terms[..n], dt * self.inv_substep)
            };
            self.carried = None;
            return None;
        }
        // Rates in the table's time unit h (σ = τ/h), so the screen works on [0, dt/h].
        let flow = self.table.flow(mode);
        // The start rate is the last segment's end rate when nothing changed but the input.
        let f0 = match self.carried.take() {
            Some((m, u_prev, f)) if m == mode.index() => flow.reinput(&f, &u_prev, &u),
            _ => flow.apply_input(&x0, &u),
        };
        let stuck_any = mode.stuck.iter().any(|&s| s);
        let zero = [0.0; 3];
        let (tn0, tm0) = if stuck_any {
            (
                c.torques(mode.engaged, &x0, &ext),
                c.torques(mode.engaged, &f0, &zero),
            )
        } else {
            ([0.0; 3], [0.0; 3])
        };
        // An event due at the start (rounding at a mode change, or a new torque) switches at
        // once, before the segment's end state is computed: the first in the screen's order.
        {
            let mut due = None;
            macro_rules! due {
                ($e:expr, $g0:expr, $s0:expr) => {{
                    let (g0, s0) = ($g0, $s0);
                    if due.is_none() && (g0 < 0.0 || (g0 == 0.0 && s0 < 0.0)) {
                        due = Some($e);
                    }
                }};
            }
            for i in 0..3 {
                let d = self.dir[i];
                if d != 0.0 {
                    if lv.stat[i] > 0.0 || lv.dynamic[i] > 0.0 {
                        let j = 3 + i;
                        due!(Event::Stop(i), d * x0[j], d * f0[j]);
                    }
                } else {
                    let ts = lv.stat[i];
                    let (n0, m0) = (tn0[i], tm0[i]);
                    due!(Event::Break(i, 1.0), ts - n0, -m0);
                    due!(Event::Break(i, -1.0), ts + n0, m0);
                }
            }
            if self.half_band > 0.0 {
                let (b, sd) = (self.half_band, self.side);
                let (d0, e0) = (x0[0] - x0[1], f0[0] - f0[1]);
                // An edge is due when the deflection is past it, or on it and moving on. The
                // state at a located edge is on it, within rounding on either side; there the
                // edge just applied must not be undone by the reverse edge (a release as the
                // clutch engages deeper, an engagement as it opens), which would repeat at
                // the same instant until the sub-step gave up on events.
                let tol = EDGE * b;
                macro_rules! edge {
                    ($e:expr, $g0:expr, $s0:expr) => {{
                        let (g0, s0) = ($g0, $s0);
                        if g0 < -tol || (g0 <= tol && s0 < 0.0) {
                            due!($e, -1.0, 0.0);
                        }
                    }};
                }
                if sd != 0.0 {
                    edge!(Event::Release, sd * d0 - b, sd * e0);
                } else {
                    edge!(Event::Engage(1.0), b - d0, -e0);
                    edge!(Event::Engage(-1.0), b + d0, e0);
                }
            }
            if let Some(e) = due {
                self.transition(e, torque);
                return Some(0.0);
            }
        }
        let n_terms = if full {
            0
        } else {
            let n = flow.terms_over(dt);
            flow.taylor(&x0, &u, &mut self.terms[..n]);
            n
        };
        let x1 = if full {
            self.table.get(mode).apply(&x0, &u)
        } else {
            chain::eval(&self.terms[..n_terms], dt * self.inv_substep)
        };
        let f1 = flow.apply_input(&x1, &u);
        let span = dt * self.inv_substep;
        let ctx = Ctx {
            c,
            mode,
            ext,
            lv,
            dir: self.dir,
            side: self.side,
            band: self.half_band,
        };
        let mut suspects = [(Event::Release, 0.0); 8];
        let mut n = 0;
        // Screens event `e` (not due at the start) from g(0), g'(0), g(end), g'(end) (a
        // macro, not a closure, so that it inlines into this hot path).
        macro_rules! screen {
            ($e:expr, $g0:expr, $s0:expr, $g1:expr, $s1:expr) => {{
                let g0 = $g0;
                if events::dips(g0, $s0, $g1, $s1, span) {
                    suspects[n] = ($e, g0);
                    n += 1;
                }
            }};
        }
        let (tn1, tm1) = if stuck_any {
            (
                c.torques(mode.engaged, &x1, &ext),
                c.torques(mode.engaged, &f1, &zero),
            )
        } else {
            ([0.0; 3], [0.0; 3])
        };
        for i in 0..3 {
            let d = self.dir[i];
            if d != 0.0 {
                if lv.stat[i] > 0.0 || lv.dynamic[i] > 0.0 {
                    let j = 3 + i;
                    screen!(Event::Stop(i), d * x0[j], d * f0[j], d * x1[j], d * f1[j]);
                }
            } else {
                let ts = lv.stat[i];
                let (n0, m0, n1, m1) = (tn0[i], tm0[i], tn1[i], tm1[i]);
                screen!(Event::Break(i, 1.0), ts - n0, -m0, ts - n1, -m1);
                screen!(Event::Break(i, -1.0), ts + n0, m0, ts + n1, m1);
            }
        }
        if self.half_band > 0.0 {
            let (b, sd) = (self.half_band, self.side);
            let (d0, e0) = (x0[0] - x0[1], f0[0] - f0[1]);
            let (d1, e1) = (x1[0] - x1[1], f1[0] - f1[1]);
            if sd != 0.0 {
                screen!(Event::Release, sd * d0 - b, sd * e0, sd * d1 - b, sd * e1);
            } else {
                screen!(Event::Engage(1.0), b - d0, -e0, b - d1, -e1);
                screen!(Event::Engage(-1.0), b + d0, e0, b + d1, e1);
            }
        }
        if n == 0 {
            self.x = x1;
            self.carried = Some((mode.index(), u, f1));
            return None;
        }
        self.locate(&ctx, &suspects[..n], torque, dt, full, n_terms, x1)
    }

    /// The earliest of the suspected events inside the segment, on the exact solution's
    /// Taylor polynomial; applies it. Rare, so out of line.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        ctx: &Ctx,
        suspects: &[(Event, f64)],
        torque: f64,
        dt: f64,
        full: bool,
        n_terms: usize,
        x1: X,
    ) -> Option<f64> {
        let n = if n_terms == 0 {
            let n = self.table.flow(ctx.mode).terms_over(dt);
            let mut u = ctx.ext;
            for ((ui, d), f) in u.iter_mut().zip(ctx.dir).zip(ctx.lv.dynamic) {
                *ui -= d * f;
            }
            self.table
                .flow(ctx.mode)
                .taylor(&self.x, &u, &mut self.terms[..n]);
            n
        } else {
            n_terms
        };
        let terms = &self.terms[..n];
        let mut best: Option<(f64, f64, Event)> = None;
        for &(e, g0) in suspects {
            let mut p = [0.0; TERMS];
            p[0] = g0;
            for k in 1..n {
                p[k] = ctx.g(e, &terms[k], false);
            }
            // Roots in the scaled time σ = τ/h of the terms.
            if let Some(sigma) = events::first_root(&p[..n], dt * self.inv_substep)
                && best.is_none_or(|(s, _, _)| sigma < s)
            {
                best = Some((sigma, sigma * self.substep, e));
            }
        }
        match best {
            Some((sigma, tau, e)) if tau < dt || !full => {
                self.x = chain::eval(terms, sigma);
                self.transition(e, torque);
                Some(tau.min(dt))
            }
            Some((_, _, e)) => {
                // At the very end of a full sub-step: take the table's end state.
                self.x = x1;
                self.transition(e, torque);
                None
            }
            None => {
                self.x = x1;
                None
            }
        }
    }

    /// Applies the mode change of `e` at the current state.
    fn transition(&mut self, e: Event, torque: f64) {
        match e {
            Event::Stop(i) => {
                self.x[3 + i] = 0.0;
                self.update_worm();
                let ext = self.external(torque, &self.x);
                let net = self.coeffs.torques(self.side != 0.0, &self.x, &ext)[i];
                let ts = {
                    self.dir[i] = 0.0;
                    self.static_level(i)
                };
                if libm::fabs(net) > ts {
                    self.dir[i] = if net > 0.0 { 1.0 } else { -1.0 };
                }
            }
            Event::Break(i, s) => self.dir[i] = s,
            Event::Release => self.side = 0.0,
            Event::Engage(s) => self.side = s,
        }
    }
}
