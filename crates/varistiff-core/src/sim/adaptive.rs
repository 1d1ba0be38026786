//! Error-controlled integration: the Dormand-Prince 5(4) embedded pair (FSAL) with
//! Hairer's PI step-size controller, steps that land exactly on given times (control
//! ticks, disturbance edges) and state events (end-stop contacts, walls) located by an
//! Illinois iteration on the step length. Allocation-free: the workspace is built once per
//! run, the storage `S` is an array (single joint) or a `Vec` (robot).

// index loops: each walks several stage buffers of one length in step
#![allow(clippy::needless_range_loop)]

use crate::error::{finite, Result, VsaError};

/// Relative and absolute tolerance of the adaptive integrator, targets for the global
/// error: the local error estimate of each accepted step satisfies, in the root mean
/// square over the state's components, |err_i| <= f (atol + rtol max(|y_i|, |y_new_i|))
/// with f = `LOCAL_FRACTION`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance (-, in [1e-13, 0.1]; default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance (state unit: rad, rad/s, J; in [1e-15, 1]; default 1e-8).
    pub atol: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-8,
        }
    }
}

/// Valid range of `rtol`: below 1e-13 the error estimate is rounding noise (f64), above
/// 0.1 the result is not an approximation of anything.
pub const RTOL_RANGE: (f64, f64) = (1e-13, 0.1);
/// Valid range of `atol`.
pub const ATOL_RANGE: (f64, f64) = (1e-15, 1.0);

impl Tolerance {
    /// Checks both tolerances are finite and within [`RTOL_RANGE`], [`ATOL_RANGE`].
    pub fn validate(&self) -> Result<()> {
        for (name, v, (lo, hi)) in [
            ("rtol", self.rtol, RTOL_RANGE),
            ("atol", self.atol, ATOL_RANGE),
        ] {
            finite(name, v)?;
            if !(lo..=hi).contains(&v) {
                return Err(VsaError::OutOfRange {
                    name,
                    value: v,
                    min: lo,
                    max: hi,
                });
            }
        }
        Ok(())
    }
}

/// Work done by an integration: right-hand-side evaluations, accepted and rejected steps
/// (a fixed-step run rejects none; event location counts its trial steps as rejected),
/// and the largest accepted step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorkCounters {
    /// Right-hand-side (plant derivative) evaluations, including one per control tick.
    pub evaluations: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (error too large, a failed evaluation, event-location trials).
    pub rejected: u64,
    /// Largest accepted step (s; 0 before the first; a fixed-step run: its step).
    pub h_max: f64,
}

/// Largest number of attempted steps between two landing times: a step size that keeps
/// shrinking is a typed error, never a hang.
pub const MAX_ATTEMPTS_PER_SEGMENT: u64 = 100_000;

/// What the adaptive integrator integrates: the right-hand side, optional state events
/// (each a function whose sign change is an event; up to 64) and a check of each
/// accepted state.
pub(crate) trait System {
    /// Writes dy/dt at `(t, y)` into `out`.
    fn rhs(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<()>;
    /// Number of event functions (<= 64).
    fn n_events(&self) -> usize {
        0
    }
    /// Event function `i` at `y` (an event where it changes sign).
    fn event(&mut self, _i: usize, _y: &[f64]) -> f64 {
        0.0
    }
    /// Called with every accepted step's end before it is taken; an error stops the
    /// integration with the state and time still at the step's start (the last good step).
    fn accepted(&mut self, _t: f64, _y: &[f64]) -> Result<()> {
        Ok(())
    }
    /// [`Self::accepted`] given `events`, the event mask at `y` (bit i set when event
    /// function i is positive or NaN), for a system whose check reads its own events.
    fn accepted_at(&mut self, t: f64, y: &[f64], _events: u64) -> Result<()> {
        self.accepted(t, y)
    }
}

// Dormand-Prince 5(4) (Hairer, Norsett, Wanner, Solving ODE I, Table 5.2).
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [0.2];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// The 5th-order weights (= the 7th stage's row: FSAL).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// b - b_hat: the difference of the 5th- and 4th-order weights (error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The local error each step is held to, as a fraction of the requested tolerance: the
/// tolerance is a target for the global error of a run (measured on a 10 s SEA pendulum
/// swing against SciPy DOP853 at 1e-13: 16x to 25x the local tolerance without it).
pub const LOCAL_FRACTION: f64 = 0.1;

// PI controller (Hairer's DOPRI5 constants).
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2; // h_new >= 0.2 h
const FAC_MAX: f64 = 10.0; // h_new <= 10 h

/// The largest float below `t` (t > 0): the time at which the stages with c = 1 see the
/// inputs, so that a step ending on a disturbance edge sees the value before the edge.
#[inline]
fn just_before(t: f64) -> f64 {
    if t > 0.0 && t.is_finite() {
        f64::from_bits(t.to_bits() - 1)
    } else {
        t
    }
}

/// The DOPRI5 workspace and controller state; `S` is the state's storage.
#[derive(Clone, Debug)]
pub(crate) struct Dopri5<S> {
    k: [S; 7],
    y_new: S,
    stage: S,
    /// Proposed next step (s; 0 = not yet chosen).
    h: f64,
    /// Previous accepted error (PI controller's memory).
    err_old: f64,
    /// `err_old^BETA`, kept with it (recomputed only when `err_old` changes: an error below
    /// 1e-4, the floor, costs no second `powf`).
    err_old_beta: f64,
    /// `k[0]` holds f at the current (t, y).
    fsal: bool,
    /// Work done so far.
    pub(crate) work: WorkCounters,
    /// Time of the last accepted step (s): where `advance` leaves the state on an error.
    pub(crate) t_good: f64,
    /// The local tolerance (the requested one times `LOCAL_FRACTION`).
    tol: Tolerance,
}

impl<S: AsRef<[f64]> + AsMut<[f64]> + Clone> Dopri5<S> {
    /// A workspace whose buffers are clones of `zero` (the state's length).
    pub(crate) fn new(zero: S, tol: Tolerance) -> Self {
        Self {
            k: core::array::from_fn(|_| zero.clone()),
            y_new: zero.clone(),
            stage: zero,
            h: 0.0,
            err_old: 1e-4,
            err_old_beta: 1e-4f64.powf(BETA),
            fsal: false,
            work: WorkCounters::default(),
            t_good: 0.0,
            tol: Tolerance {
                rtol: tol.rtol * LOCAL_FRACTION,
                atol: tol.atol * LOCAL_FRACTION,
            },
        }
    }
}

impl<S: AsRef<[f64]> + AsMut<[f64]>> Dopri5<S> {
    /// Forgets f at the current point: the inputs (command, disturbance branch) changed.
    pub(crate) fn invalidate(&mut self) {
        self.fsal = false;
    }

    /// Sets f at the current point from a derivative the caller already evaluated under
    /// the same inputs (the control tick's, for the log).
    pub(crate) fn set_derivative(&mut self, d: &[f64]) {
        self.k[0].as_mut().copy_from_slice(d);
        self.fsal = true;
    }

    /// Stage `s` (1..=5) of a step of size `h` from `y`: `k[s]` = f(ts, y + h sum_j
    /// row_j k_j).
    #[inline(always)]
    fn eval_stage<Sys: System + ?Sized, const M: usize>(
        &mut self,
        sys: &mut Sys,
        s: usize,
        row: &[f64; M],
        ts: f64,
        h: f64,
        y: &[f64],
    ) -> Result<()> {
        let (done, rest) = self.k.split_at_mut(s);
        combine(self.stage.as_mut(), y, h, done, row);
        self.work.evaluations += 1;
        match rest.first_mut() {
            Some(ks) => sys.rhs(ts, self.stage.as_ref(), ks.as_mut()),
            None => Ok(()),
        }
    }

    /// One DOPRI5 step of size `h` from `(t, y)` with `k[0]` = f(t, y): writes `y_new`,
    /// `k[6]` = f(t + h, y_new) and returns the scaled RMS error estimate.
    ///
    /// Each linear combination runs stage by stage over whole vectors (zipped slices: no
    /// index checks, vectorised), in the same floating-point order per component as the
    /// textbook loop `acc = 0; acc += a_j k_j[i]` (the results are those of that loop, bit
    /// for bit).
    fn trial<Sys: System + ?Sized>(
        &mut self,
        sys: &mut Sys,
        t: f64,
        h: f64,
        y: &[f64],
    ) -> Result<f64> {
        let n = y.len();
        let t_end = just_before(t + h);
        self.eval_stage(sys, 1, &A2, t + C[1] * h, h, y)?;
        self.eval_stage(sys, 2, &A3, t + C[2] * h, h, y)?;
        self.eval_stage(sys, 3, &A4, t + C[3] * h, h, y)?;
        self.eval_stage(sys, 4, &A5, t + C[4] * h, h, y)?;
        // c = 1: the inputs just before the step's end
        self.eval_stage(sys, 5, &A6, t_end, h, y)?;
        {
            let (done, _) = self.k.split_at_mut(6);
            combine(self.y_new.as_mut(), y, h, done, &B);
        }
        self.work.evaluations += 1;
        sys.rhs(t_end, self.y_new.as_ref(), self.k[6].as_mut())?;
        // e = sum_j E_j k_j, in the stage buffer (free after the last stage)
        let e = self.stage.as_mut();
        e.fill(0.0);
        for (kj, c) in self.k.iter().zip(E.iter()) {
            for (ei, kji) in e.iter_mut().zip(kj.as_ref()) {
                *ei += c * kji;
            }
        }
        let (atol, rtol) = (self.tol.atol, self.tol.rtol);
        let mut sum = 0.0;
        for ((y0, y1), ei) in y.iter().zip(self.y_new.as_ref()).zip(self.stage.as_ref()) {
            let sk = atol + rtol * y0.abs().max(y1.abs());
            let r = h * ei / sk;
            sum += r * r;
        }
        let err = (sum / n.max(1) as f64).sqrt();
        // a NaN error (a stage outside the model's domain) is a rejection
        Ok(if err.is_nan() { f64::INFINITY } else { err })
    }

    /// Hairer's starting step for a 5th-order method (two evaluations, one already in k[0]).
    fn initial_step<Sys: System + ?Sized>(
        &mut self,
        sys: &mut Sys,
        t: f64,
        y: &[f64],
        h_max: f64,
    ) -> Result<f64> {
        let n = y.len();
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..n {
            let sk = self.tol.atol + self.tol.rtol * y[i].abs();
            dnf += (self.k[0].as_ref()[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        {
            let st = self.stage.as_mut();
            for i in 0..n {
                st[i] = y[i] + h * self.k[0].as_ref()[i];
            }
        }
        self.work.evaluations += 1;
        let (k0, rest) = self.k.split_at_mut(1);
        sys.rhs(t + h, self.stage.as_ref(), rest[0].as_mut())?;
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = self.tol.atol + self.tol.rtol * y[i].abs();
            der2 += ((rest[0].as_ref()[i] - k0[0].as_ref()[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        Ok((100.0 * h).min(h1).min(h_max))
    }

    /// Integrates `y` from `*t` to exactly `t_end` (> *t) with the inputs held, locating
    /// the sign changes of the system's event functions (a step then ends just past the
    /// crossing, within 1e-12 s of it). On return `*t == t_end`, or an error names the
    /// time: the step size collapsed, the attempt budget ran out, or the last failure of
    /// the right-hand side.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN step size is a collapse
    pub(crate) fn advance<Sys: System + ?Sized>(
        &mut self,
        sys: &mut Sys,
        t: &mut f64,
        t_end: f64,
        y: &mut S,
    ) -> Result<()> {
        let n_ev = sys.n_events().min(64);
        let mut mask = event_mask(sys, n_ev, y.as_ref());
        let mut attempts = 0u64;
        let mut last_rejected = false;
        self.t_good = *t;
        while *t < t_end {
            if !self.fsal {
                self.work.evaluations += 1;
                sys.rhs(*t, y.as_ref(), self.k[0].as_mut())
                    .map_err(|e| super::runner::diverged(*t, e))?;
                self.fsal = true;
            }
            let remaining = t_end - *t;
            if self.h <= 0.0 {
                self.h = self
                    .initial_step(sys, *t, y.as_ref(), remaining)
                    .map_err(|e| super::runner::diverged(*t, e))?;
            }
            // land on t_end: take the rest when the step would reach (or nearly reach) it
            let landing = *t + 1.01 * self.h >= t_end;
            let h = if landing { remaining } else { self.h };
            if !(h > 1e-13 * t_end.abs().max(1.0)) && !landing {
                return Err(VsaError::Diverged {
                    time: *t,
                    reason: "adaptive step size collapsed below 1e-13 s (tolerance not met)",
                    value: h,
                });
            }
            attempts += 1;
            if attempts > MAX_ATTEMPTS_PER_SEGMENT {
                return Err(VsaError::Diverged {
                    time: *t,
                    reason: "adaptive integrator exceeded its step budget in one segment",
                    value: attempts as f64,
                });
            }
            let err = match self.trial(sys, *t, h, y.as_ref()) {
                Ok(e) => e,
                Err(e) => {
                    // a stage outside the model's domain: retry smaller, until collapse
                    self.work.rejected += 1;
                    self.h = h * FAC_MIN;
                    last_rejected = true;
                    if self.h < 1e-13 * t_end.abs().max(1.0) {
                        return Err(super::runner::diverged(*t, e));
                    }
                    continue;
                }
            };
            // (0^EXPO1 = 0: an exact step, e.g. at rest, costs no powf)
            let fac11 = if err == 0.0 { 0.0 } else { err.powf(EXPO1) };
            if err <= 1.0 {
                let mut fac = fac11 / self.err_old_beta;
                fac = (fac / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = h / fac;
                if last_rejected {
                    h_new = h_new.min(h);
                }
                let err_old = err.max(1e-4);
                if err_old != self.err_old {
                    self.err_old = err_old;
                    self.err_old_beta = err_old.powf(BETA);
                }
                let mut h_step = h;
                let mut t_next = if landing { t_end } else { *t + h };
                let mut new_mask = event_mask(sys, n_ev, self.y_new.as_ref());
                if new_mask != mask {
                    let s = self.locate(sys, *t, h, y.as_ref(), mask, n_ev)?;
                    // `y_new` is now the located step's end
                    new_mask = event_mask(sys, n_ev, self.y_new.as_ref());
                    if s < h {
                        h_step = s;
                        t_next = *t + s;
                        // inputs change branch at the event: f is evaluated afresh there
                        self.fsal = false;
                    }
                }
                // checked before the step is taken: a step that crosses a divergence
                // bound leaves `y` and `t` at the last good step (as RK4's loop does)
                sys.accepted_at(t_next, self.y_new.as_ref(), new_mask)?;
                core::mem::swap(y, &mut self.y_new);
                if self.fsal {
                    let (k0, rest) = self.k.split_at_mut(1);
                    k0[0].as_mut().copy_from_slice(rest[5].as_ref());
                }
                self.work.accepted += 1;
                self.work.h_max = self.work.h_max.max(h_step);
                *t = t_next;
                self.t_good = t_next;
                // the events at the new `y` (= the `y_new` just masked)
                mask = new_mask;
                // a step shortened to land or at an event keeps the natural step size
                self.h = if h_step < self.h && h_new >= h_step {
                    h_new.max(self.h)
                } else {
                    h_new
                };
                last_rejected = false;
            } else {
                self.work.rejected += 1;
                self.h = h / (1.0 / FAC_MIN).min(fac11 / SAFE);
                last_rejected = true;
            }
        }
        Ok(())
    }

    /// The step length s in (0, h] just past the first sign change of an event function
    /// along the step from `(t, y)`: Illinois on s, each trial a full step of length s
    /// (the stages then stay on the smooth side of the event up to its crossing). Leaves
    /// the step of length s in `y_new` and f at its end in `k[6]`.
    fn locate<Sys: System + ?Sized>(
        &mut self,
        sys: &mut Sys,
        t: f64,
        h: f64,
        y: &[f64],
        mask: u64,
        n_ev: usize,
    ) -> Result<f64> {
        // the earliest crossing by linear interpolation picks the event to iterate on
        let new_mask = event_mask(sys, n_ev, self.y_new.as_ref());
        let changed = new_mask ^ mask;
        let mut best = (f64::INFINITY, 0usize);
        for i in 0..n_ev {
            if changed & (1 << i) != 0 {
                let g0 = sys.event(i, y);
                let g1 = sys.event(i, self.y_new.as_ref());
                let frac = if g0 != g1 { g0 / (g0 - g1) } else { 1.0 };
                if frac < best.0 {
                    best = (frac, i);
                }
            }
        }
        let ev = best.1;
        let side0 = mask & (1 << ev) != 0;
        let (mut lo, mut hi) = (0.0f64, h);
        let mut g_lo = sys.event(ev, y);
        let mut g_hi = sys.event(ev, self.y_new.as_ref());
        let mut stuck = 0i32; // Illinois: halve the end that stayed twice
        let tol_s = 1e-12f64.max(4.0 * f64::EPSILON * t.abs());
        let mut iterations = 0;
        while hi - lo > tol_s && iterations < 200 {
            iterations += 1;
            let mut s = if g_hi != g_lo {
                lo + (hi - lo) * g_lo / (g_lo - g_hi)
            } else {
                0.5 * (lo + hi)
            };
            if !(s > lo && s < hi) {
                s = 0.5 * (lo + hi);
            }
            // keep the bracket shrinking geometrically when the secant stalls
            if iterations % 8 == 0 {
                s = 0.5 * (lo + hi);
            }
            self.work.rejected += 1;
            self.trial(sys, t, s, y)?;
            let g = sys.event(ev, self.y_new.as_ref());
            let crossed = (event_mask(sys, n_ev, self.y_new.as_ref()) & (1 << ev) != 0) != side0;
            if crossed {
                hi = s;
                g_hi = g;
                if stuck == 1 {
                    g_lo *= 0.5;
                }
                stuck = 1;
            } else {
                lo = s;
                g_lo = g;
                if stuck == -1 {
                    g_hi *= 0.5;
                }
                stuck = -1;
            }
        }
        // the step just past the crossing (redone when the last trial was before it); a
        // second event within the same 1e-12 s is taken with it
        self.trial(sys, t, hi, y)?;
        Ok(hi)
    }
}

/// `out = y + h sum_j row_j k_j`, the sum accumulated from 0 in j order per component.
#[inline(always)]
fn combine<S: AsRef<[f64]>, const M: usize>(
    out: &mut [f64],
    y: &[f64],
    h: f64,
    k: &[S],
    row: &[f64; M],
) {
    out.fill(0.0);
    for (kj, a) in k.iter().zip(row) {
        for (o, kji) in out.iter_mut().zip(kj.as_ref()) {
            *o += a * kji;
        }
    }
    for (o, yi) in out.iter_mut().zip(y) {
        *o = yi + h * *o;
    }
}

/// Bit i set when event function i is positive (NaN counts as positive, as
/// `Plant::end_stop_engaged` does).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn event_mask<Sys: System + ?Sized>(sys: &mut Sys, n_ev: usize, y: &[f64]) -> u64 {
    let mut m = 0u64;
    for i in 0..n_ev {
        if !(sys.event(i, y) <= 0.0) {
            m |= 1 << i;
        }
    }
    m
}
