//! Gain scheduling of controller (12): in every control step the gains are re-designed for
//! the current linearisation (8)-(10) so that the closed-loop damping ratios meet (14)
//! inside the practical box `k_min <= k_i <= k_max`.
//!
//! Strategy (deterministic, allocation-free, fixed budget):
//! 1. the closed-form design ([`super::design::design_gains`]) with the configured pole
//!    targets; if it lies in the box it is returned (zero cost);
//! 2. otherwise a grid over the zero-cost family (both pairs at the target damping, free
//!    frequencies `w1 <= w2`) is searched for the member inside the box closest (in log
//!    frequency) to the configured ratios;
//! 3. otherwise (14) is minimised by a projected Levenberg-Marquardt iteration, started from
//!    the best of the clipped closed-form design and the clipped previous gains (warm
//!    start). The result is never worse than those starting points.
//!
//! **Budget.** [`Budget::Unbounded`] (the default, what the Python API uses) runs step 3
//! from three starts with `max_iter` iterations each: up to about 1,600 evaluations of the
//! damping ratios (a Schur iteration each), 0.8 ms per step. [`Budget::Evaluations`]
//! bounds the whole step by a number of damping evaluations instead, computed in closed
//! form (`scheduler/fast_roots.rs`), with a warm start from the previous gains and the best
//! feasible gains kept: see `scheduler/bounded.rs` and `docs/embedding.md`.
//!
//! With a total-stiffness specification (15)-(16) the gains are tied by `kp = c (1 + kt)`,
//! `c = k_phi k_tot / (k_phi - k_tot)`: the zero-cost family is then one-dimensional (for
//! each `w1` the `w2` solving the remaining coefficient equation, a quadratic) and the
//! optimiser works on `(kt, kd, ks)`.

use super::bounds::{from_array, to_array, GainBounds};
use super::design::{gains_for_polynomial, stiffness_link, target_polynomial, PoleTargets};
use super::linear_plant::LinearPlant;
use super::optimize::minimise;
use super::poles::{pair_roots, quartic_roots, sort4, sorted_damping};
use super::sampled_design::{target_poles, SampledPlant};
use crate::controller::Gains;
use crate::error::{finite, in_range, Result, VsaError};
use nalgebra::Complex;

/// Which stage of the strategy produced the gains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignMode {
    /// The closed-form pole placement (unconstrained design inside the box; with a control
    /// period, the sampling-aware one).
    ClosedForm,
    /// A member of the zero-cost family found inside the box.
    Family,
    /// The bounded least-squares optimisation of (14).
    Optimised,
}

/// Output of one scheduling step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScheduleOutput {
    /// Gains, always finite and inside the bounds.
    pub gains: Gains,
    /// Damping ratios of the four closed-loop poles, ascending (xi = 1 for a real stable
    /// pole, -1 for a real unstable one; all -1 when the poles could not be computed).
    pub damping: [f64; 4],
    /// The closed-loop poles (rad/s), zeros when `poles_valid` is false.
    pub poles: [Complex<f64>; 4],
    /// False when the eigenvalue iteration failed (extreme plant data).
    pub poles_valid: bool,
    /// Cost (14): sum of squared deviations of the damping ratios from their targets.
    pub cost: f64,
    /// True when the bounds changed the design: the preferred zero-cost design was outside
    /// the box, or the returned gains sit on a bound.
    pub bounds_active: bool,
    /// With a stiffness specification: true when `kp = c (1 + kt)`, i.e. (15) holds. Always
    /// true without one.
    pub stiffness_met: bool,
    /// Stage that produced the gains.
    pub mode: DesignMode,
}

/// How much work one scheduling step may do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// The multi-start optimiser: three starts of `max_iter` iterations each (bounded in
    /// iterations, but up to ~1,600 Schur eigenvalue problems, ~0.8 ms, per step).
    Unbounded,
    /// At most this many evaluations of the damping ratios (closed-form quartic roots) per
    /// step, in all (8 to 100,000): warm start from the previous gains, best feasible gains
    /// kept. The real-time mode.
    Evaluations(u32),
}

/// The evaluation budget of the C ABI's default configuration: measured worst case in
/// `docs/embedding.md`.
pub const DEFAULT_EVAL_BUDGET: u32 = 48;

/// The gain scheduler: bounds, pole targets, iteration budget and warm-start state.
#[derive(Clone, Debug, PartialEq)]
pub struct GainScheduler {
    bounds: GainBounds,
    targets: PoleTargets,
    max_iter: u32,
    budget: Budget,
    warm: Option<Gains>,
    /// The cold steps' starts (`scheduler/start_table.rs`), built at create time; kept by
    /// `reset`.
    table: Option<Box<StartTable>>,
    /// The control period (s) of the sampling-aware closed form
    /// ([`super::sampled_design`]); None: the paper's continuous design.
    control_period: Option<f64>,
}

mod bounded;
mod fast_roots;
mod start_table;

pub use start_table::{StartGrid, StartTable, MAX_G_NODES, MAX_K_NODES};

const GRID_N: usize = 25;
const GRID_LO: f64 = 0.05;
const GRID_HI: f64 = 20.0;
const LINK_GRID_N: usize = 49;
const LINK_GRID_LO: f64 = 0.02;
const LINK_GRID_HI: f64 = 50.0;
const FAIL_RESIDUAL: f64 = 100.0;
/// How far outside the box (relative to each gain's scale) a design may lie and still count
/// as inside, clipped: rounding, not design ([`GainScheduler::within_rounding_of_box`]).
const NEAR_BOX_TOL: f64 = 1e-9;
/// Smallest `1 + kt` accepted under a stiffness specification.
const MIN_ONE_PLUS_KT: f64 = 1e-3;

/// Largest deviation of the closed-loop polynomial from the target one that still counts
/// as rounding, relative, on the coefficients of the scaled variable `s / w_ref`.
const POLY_AGREE_TOL: f64 = 1e-12;

/// Sum of squares, in index order (the cost (14) of a residual vector).
#[inline]
fn sum_sq(r: &[f64; 4]) -> f64 {
    r.iter().map(|r| r * r).sum()
}

/// True when the monic quartics `c` and `t` agree up to rounding: every coefficient of
/// the scaled variable `z = s / w` within [`POLY_AGREE_TOL`] of the target's size.
fn polynomials_agree(c: &[f64; 4], t: &[f64; 4], w: f64) -> bool {
    let mut wk = 1.0;
    let mut scaled = [(0.0, 0.0); 4];
    for k in (0..4).rev() {
        wk *= w;
        scaled[k] = (c[k] / wk, t[k] / wk);
    }
    let size = scaled.iter().fold(1.0f64, |m, &(_, b)| m.max(b.abs()));
    scaled
        .iter()
        .all(|&(a, b)| (a - b).abs() <= POLY_AGREE_TOL * size)
}

#[inline]
fn grid(i: usize, n: usize, lo: f64, hi: f64) -> f64 {
    lo * (hi / lo).powf(i as f64 / (n - 1) as f64)
}

/// Natural scales of (kp, kd, kt, ks) for the optimiser's variables.
fn scales(plant: &LinearPlant) -> [f64; 4] {
    let w = plant.reference_frequency();
    let jt = plant.j_theta();
    let s = [jt * w * w, jt * w, 1.0, jt * w / plant.k_phi()];
    let mut out = [1.0; 4];
    for i in 0..4 {
        if s[i].is_finite() && s[i] > 0.0 {
            out[i] = s[i];
        }
    }
    out
}

impl Default for GainScheduler {
    fn default() -> Self {
        Self {
            bounds: GainBounds::default(),
            targets: PoleTargets::default(),
            max_iter: 40,
            budget: Budget::Unbounded,
            warm: None,
            table: None,
            control_period: None,
        }
    }
}

impl GainScheduler {
    /// `bounds`: the gain box; `targets`: the closed-form pole targets (their damping
    /// ratios are also the targets of (14)); `max_iter`: optimiser iterations per step
    /// (1 to 1000).
    pub fn new(bounds: GainBounds, targets: PoleTargets, max_iter: u32) -> Result<Self> {
        in_range("max_iter", max_iter as f64, 1.0, 1000.0)?;
        Ok(Self {
            bounds,
            targets,
            max_iter,
            budget: Budget::Unbounded,
            warm: None,
            table: None,
            control_period: None,
        })
    }
    /// The same scheduler with the work budget `budget` (`Evaluations(n)`: n in 8 to
    /// 100,000).
    pub fn with_budget(mut self, budget: Budget) -> Result<Self> {
        if let Budget::Evaluations(n) = budget {
            in_range("eval_budget", n as f64, 8.0, 100_000.0)?;
        }
        self.budget = budget;
        Ok(self)
    }
    /// The same scheduler with a start table on `grid` for its cold steps (the first after
    /// create or [`Self::reset`]): the unbounded optimiser's gains at every node, with the
    /// pole targets `targets_at(node plant)` (`|_| *self.targets()` for fixed targets).
    /// Allocates; costs one unbounded scheduling step per node (up to ~1 ms each where the
    /// bounds bind). Only the bounded budget uses it; replaces any earlier table.
    pub fn with_start_table(
        mut self,
        grid: StartGrid,
        targets_at: &dyn Fn(&LinearPlant) -> PoleTargets,
    ) -> Result<Self> {
        self.table = Some(Box::new(StartTable::build(&self, grid, targets_at)?));
        Ok(self)
    }
    /// The same scheduler designing for the loop sampled at `control_dt` (s, > 0) with its
    /// torque held: where the sampling-aware closed form
    /// ([`super::sampled_design::sampled_design_gains`]) lies inside the box it replaces
    /// the continuous closed form, so that the *sampled* poles meet the targets; elsewhere
    /// (bounds active, total-stiffness specification) the design is the continuous one.
    pub fn with_control_period(mut self, control_dt: f64) -> Result<Self> {
        crate::error::positive("control_dt", control_dt)?;
        self.control_period = Some(control_dt);
        Ok(self)
    }
    /// The control period of the sampling-aware design, if any (s).
    pub fn control_period(&self) -> Option<f64> {
        self.control_period
    }
    /// The start table, if any.
    pub fn start_table(&self) -> Option<&StartTable> {
        self.table.as_deref()
    }
    /// The work budget.
    pub fn budget(&self) -> Budget {
        self.budget
    }
    /// The bounds.
    pub fn bounds(&self) -> &GainBounds {
        &self.bounds
    }
    /// The pole targets.
    pub fn targets(&self) -> &PoleTargets {
        &self.targets
    }
    /// Replaces the pole targets (the robust design's bandwidth floor sets them per step).
    pub fn set_targets(&mut self, targets: PoleTargets) {
        self.targets = targets;
    }
    /// The warm-start gains (the last step's output), if any.
    pub fn warm_start(&self) -> Option<Gains> {
        self.warm
    }
    /// Sets the warm start (clipped into the bounds; ignored unless finite), e.g. to
    /// compare against another solver from the same starting point.
    pub fn set_warm_start(&mut self, g: Gains) {
        if g.kp.is_finite() && g.kd.is_finite() && g.kt.is_finite() && g.ks.is_finite() {
            self.warm = Some(self.bounds.clip(&g));
        }
    }
    /// Forgets the warm start (the start table stays: it is part of the model).
    pub fn reset(&mut self) {
        self.warm = None;
    }

    /// Residuals of (14): sorted closed-loop damping ratios minus sorted targets.
    fn residual(&self, plant: &LinearPlant, g: &Gains) -> [f64; 4] {
        let c = super::design::closed_loop_polynomial(plant, g);
        match quartic_roots(c, plant.reference_frequency()) {
            Some(p) => self.damping_residual(&sorted_damping(&p)),
            None => [FAIL_RESIDUAL; 4],
        }
    }

    /// Residuals of (14) from the sorted damping ratios `xi` of the four poles.
    #[inline]
    fn damping_residual(&self, xi: &[f64; 4]) -> [f64; 4] {
        let t = self.targets.sorted_xi();
        [xi[0] - t[0], xi[1] - t[1], xi[2] - t[2], xi[3] - t[3]]
    }

    /// Cost (14) of gains `g` on `plant`.
    pub fn cost(&self, plant: &LinearPlant, g: &Gains) -> f64 {
        sum_sq(&self.residual(plant, g))
    }

    /// Designs the gains for `plant` (no stiffness specification).
    pub fn schedule(&mut self, plant: &LinearPlant) -> Result<ScheduleOutput> {
        let out = self.schedule_free(plant, true);
        self.warm = Some(out.gains);
        Ok(out)
    }

    /// [`Self::schedule`] for a caller that needs only the gains and whether a bound is
    /// active (the robot's decentralised step): the same two, bit for bit, and the same
    /// warm start, but when the closed-form design lies inside the box (the common case)
    /// without the poles, damping ratios and cost of its [`ScheduleOutput`].
    pub fn schedule_gains(&mut self, plant: &LinearPlant) -> Result<(Gains, bool)> {
        if self.control_period.is_some() {
            // the sampling-aware closed form, without its poles; outside the box the
            // continuous strategy, without a second exponential
            if let Some((g, _)) = self.sampled_gains(plant) {
                self.warm = Some(g);
                return Ok((g, self.bounds.on_bound(&g)));
            }
            let out = self.schedule_free_continuous(plant, true);
            self.warm = Some(out.gains);
            return Ok((out.gains, out.bounds_active));
        } else if self.budget == Budget::Unbounded {
            if let Ok(g) = super::design::design_gains(plant, &self.targets) {
                let inside = if self.bounds.contains(&g) {
                    Some(g)
                } else {
                    self.closed_form_near_box(plant)
                };
                if let Some(g) = inside {
                    self.warm = Some(g);
                    return Ok((g, self.bounds.on_bound(&g)));
                }
            }
        }
        let out = self.schedule(plant)?;
        Ok((out.gains, out.bounds_active))
    }

    /// Designs the gains for `plant` under the total-stiffness specification (15)-(16),
    /// `k_tot` (N m/rad, finite, >= 0). When `k_tot >= k_phi`, when `k_tot + dg/dq <= 0`
    /// (no tied design is stable) or when the bounds exclude every `kp = c (1 + kt)`, the
    /// free design is returned with `stiffness_met = false`.
    pub fn schedule_with_stiffness(
        &mut self,
        plant: &LinearPlant,
        k_tot: f64,
    ) -> Result<ScheduleOutput> {
        finite("k_tot", k_tot)?;
        if k_tot < 0.0 {
            return Err(VsaError::OutOfRange {
                name: "k_tot",
                value: k_tot,
                min: 0.0,
                max: plant.k_phi(),
            });
        }
        // Tied, the constant coefficient of the closed-loop quartic is
        // (1 + kt) k_phi^2 (k_tot + dg/dq) / (k_phi - k_tot): with k_tot + dg/dq <= 0 (gravity
        // softer than the stiffness asked) every tied design has an unstable real pole.
        let out = if k_tot < plant.k_phi() && k_tot + plant.dg_dq() > 0.0 {
            let c = stiffness_link(plant.k_phi(), k_tot);
            match self.schedule_linked(plant, c) {
                Some(o) => o,
                None => self.schedule_free(plant, false),
            }
        } else {
            self.schedule_free(plant, false)
        };
        self.warm = Some(out.gains);
        Ok(out)
    }

    /// The output for gains `g` (clipped into the box): poles from the eigenvalues of the
    /// closed-loop quartic, computed once and used for the damping ratios and the cost.
    fn finish(
        &self,
        plant: &LinearPlant,
        g: Gains,
        mode: DesignMode,
        preferred_inside: bool,
        stiffness_met: bool,
    ) -> ScheduleOutput {
        let g = self.bounds.clip(&g);
        let c = super::design::closed_loop_polynomial(plant, &g);
        let poles = quartic_roots(c, plant.reference_frequency());
        self.output(g, poles, mode, preferred_inside, stiffness_met)
    }

    /// The output of the closed-form design `g` (inside the box): its closed-loop
    /// polynomial is the target polynomial, so the poles are the targets themselves
    /// ([`pair_roots`]), without an eigenvalue problem. Guard: should the rounding of the
    /// design have moved the polynomial away from the targets (extreme plant data), the
    /// poles are computed as in [`Self::finish`] instead.
    fn finish_closed_form(
        &self,
        plant: &LinearPlant,
        g: Gains,
        stiffness_met: bool,
    ) -> ScheduleOutput {
        let g = self.bounds.clip(&g);
        let w = plant.reference_frequency();
        let (xi, r) = (self.targets.xi(), self.targets.ratio());
        let wp = [r[0] * w, r[1] * w];
        let c = super::design::closed_loop_polynomial(plant, &g);
        if !polynomials_agree(&c, &target_polynomial(xi, wp), w) {
            return self.output(
                g,
                quartic_roots(c, w),
                DesignMode::ClosedForm,
                true,
                stiffness_met,
            );
        }
        let (a, b) = (pair_roots(xi[0], wp[0]), pair_roots(xi[1], wp[1]));
        // damping of the target poles: xi of a complex pair, 1 for each real pole (the value
        // `damping_ratio` gives, without the two hypot of |lambda| per pair)
        let (d0, d1) = (xi[0].min(1.0), xi[1].min(1.0));
        let mut damping = [d0, d0, d1, d1];
        sort4(&mut damping);
        ScheduleOutput {
            gains: g,
            damping,
            poles: [a[0], a[1], b[0], b[1]],
            poles_valid: true,
            cost: sum_sq(&self.damping_residual(&damping)),
            bounds_active: self.bounds.on_bound(&g),
            stiffness_met,
            mode: DesignMode::ClosedForm,
        }
    }

    fn output(
        &self,
        g: Gains,
        poles: Option<[Complex<f64>; 4]>,
        mode: DesignMode,
        preferred_inside: bool,
        stiffness_met: bool,
    ) -> ScheduleOutput {
        let (poles, poles_valid, damping, cost) = match poles {
            Some(p) => {
                let xi = sorted_damping(&p);
                (p, true, xi, sum_sq(&self.damping_residual(&xi)))
            }
            None => (
                [Complex::new(0.0, 0.0); 4],
                false,
                [-1.0; 4],
                sum_sq(&[FAIL_RESIDUAL; 4]),
            ),
        };
        ScheduleOutput {
            gains: g,
            damping,
            poles,
            poles_valid,
            cost,
            bounds_active: !preferred_inside || self.bounds.on_bound(&g),
            stiffness_met,
            mode,
        }
    }

    fn schedule_free(&self, plant: &LinearPlant, stiffness_met: bool) -> ScheduleOutput {
        if self.control_period.is_some() {
            if let Some(out) = self.sampled_closed_form(plant, stiffness_met) {
                return out;
            }
        }
        match self.budget {
            Budget::Unbounded => self.schedule_free_unbounded(plant, stiffness_met),
            Budget::Evaluations(n) => self.schedule_free_bounded(plant, stiffness_met, n),
        }
    }

    /// [`Self::schedule_free`] without the sampled closed form, for a caller that has
    /// already found it outside the box (no second exponential). Out of line, with its own
    /// copy of the two-line dispatch, so that `schedule_free` compiles as before.
    #[inline(never)]
    fn schedule_free_continuous(&self, plant: &LinearPlant, stiffness_met: bool) -> ScheduleOutput {
        match self.budget {
            Budget::Unbounded => self.schedule_free_unbounded(plant, stiffness_met),
            Budget::Evaluations(n) => self.schedule_free_bounded(plant, stiffness_met, n),
        }
    }

    /// With a control period: the sampling-aware closed form when it lies inside the box,
    /// its poles and damping those of the sampled loop (`ln(z) / T`). Out of line: the
    /// continuous design's step stays as it was.
    #[inline(never)]
    fn sampled_closed_form(
        &self,
        plant: &LinearPlant,
        stiffness_met: bool,
    ) -> Option<ScheduleOutput> {
        let (g, sampled) = self.sampled_gains(plant)?;
        Some(self.output(
            g,
            sampled.poles(&g),
            DesignMode::ClosedForm,
            true,
            stiffness_met,
        ))
    }

    /// With a control period: the sampling-aware closed-form gains (clipped) and the
    /// sampled plant, when they lie inside the box. Out of line, as
    /// [`Self::sampled_closed_form`].
    #[inline(never)]
    fn sampled_gains(&self, plant: &LinearPlant) -> Option<(Gains, SampledPlant)> {
        let sampled = SampledPlant::new(plant, self.control_period?).ok()?;
        let g = sampled
            .gains_for_poles(target_poles(plant, &self.targets))
            .ok()?;
        // inside the box up to rounding, the rule of every design check
        let g = self.within_rounding_of_box(&g, &scales(plant))?;
        Some((g, sampled))
    }

    fn schedule_linked(&self, plant: &LinearPlant, c: f64) -> Option<ScheduleOutput> {
        match self.budget {
            Budget::Unbounded => self.schedule_linked_unbounded(plant, c),
            Budget::Evaluations(n) => self.schedule_linked_bounded(plant, c, n),
        }
    }

    // always: with two callers LLVM outlines it, which costs the single joint's step a
    // ScheduleOutput copy (+0.34 % instructions per `closed_loop` run, measured)
    #[inline(always)]
    fn schedule_free_unbounded(&self, plant: &LinearPlant, stiffness_met: bool) -> ScheduleOutput {
        let xi = self.targets.xi();
        let closed = super::design::design_gains(plant, &self.targets).ok();
        if let Some(g) = closed {
            if self.bounds.contains(&g) {
                return self.finish_closed_form(plant, g, stiffness_met);
            }
            if let Some(g) = self.closed_form_near_box(plant) {
                return self.finish_closed_form(plant, g, stiffness_met);
            }
        }
        // Zero-cost family over (w1, w2); remember also the clipped member of least cost
        // (14) as a start for the optimiser below.
        let sc = scales(plant);
        let w = plant.reference_frequency();
        let r = self.targets.ratio();
        let mut best: Option<(f64, Gains)> = None;
        let mut best_clipped: Option<(f64, Gains)> = None;
        for i in 0..GRID_N {
            let r1 = grid(i, GRID_N, GRID_LO, GRID_HI);
            for j in i..GRID_N {
                let r2 = grid(j, GRID_N, GRID_LO, GRID_HI);
                let poly = target_polynomial(xi, [r1 * w, r2 * w]);
                if let Ok(g) = gains_for_polynomial(plant, poly) {
                    if let Some(g) = self.within_rounding_of_box(&g, &sc) {
                        let dist = (r1 / r[0]).ln().powi(2) + (r2 / r[1]).ln().powi(2);
                        if !matches!(best, Some((d, _)) if d <= dist) {
                            best = Some((dist, g));
                        }
                    } else if best.is_none() && (i % 3 == 0) && (j % 3 == 0) {
                        let gc = self.bounds.clip(&g);
                        let c = self.cost(plant, &gc);
                        if !matches!(best_clipped, Some((b, _)) if b <= c) {
                            best_clipped = Some((c, gc));
                        }
                    }
                }
            }
        }
        if let Some((_, g)) = best {
            return self.finish(plant, g, DesignMode::Family, false, stiffness_met);
        }
        // Bounded optimisation of (14).
        let lo = to_array(&self.bounds.min());
        let hi = to_array(&self.bounds.max());
        let mut xlo = [0.0; 4];
        let mut xhi = [0.0; 4];
        for i in 0..4 {
            xlo[i] = lo[i] / sc[i];
            xhi[i] = hi[i] / sc[i];
        }
        let to_x = |g: &Gains| {
            let a = to_array(g);
            [a[0] / sc[0], a[1] / sc[1], a[2] / sc[2], a[3] / sc[3]]
        };
        let to_g =
            |x: &[f64; 4]| from_array([x[0] * sc[0], x[1] * sc[1], x[2] * sc[2], x[3] * sc[3]]);
        // Multi-start: the clipped closed-form design, the warm start and the best clipped
        // family member each seed one LM run with the full budget; the cost is not convex
        // (poles switch between real and complex), so one start alone often stalls.
        let starts = [
            Some(self.bounds.clip(&closed.unwrap_or_default())),
            self.warm.map(|wg| self.bounds.clip(&wg)),
            best_clipped.map(|(_, g)| g),
        ];
        let mut result: Option<(f64, Gains)> = None;
        for start in starts.iter().flatten() {
            let res = minimise(
                |x| self.residual(plant, &to_g(x)),
                to_x(start),
                xlo,
                xhi,
                4,
                self.max_iter,
            );
            let g = self.bounds.clip(&to_g(&res.x));
            let c = self.cost(plant, &g);
            if !matches!(result, Some((b, _)) if b <= c) {
                result = Some((c, g));
            }
        }
        let g = result.map(|(_, g)| g).unwrap_or_default();
        self.finish(plant, g, DesignMode::Optimised, false, stiffness_met)
    }

    /// The rule every design of the zero-cost families (free and tied, the closed form
    /// among them) passes to count as inside the box: `g` itself when inside, `g` clipped
    /// into the box when no component moves by more than [`NEAR_BOX_TOL`] of its scale
    /// `sc` (`scales`), else None. A member nearest the targets can sit exactly on a bound
    /// (ks = 0 on the free family at `w1 w2 = w_ref^2`, on the tied one at dg/dq = 0,
    /// docs/control.md Sec. 3 and 8), and rounding of the plant data must not switch the design
    /// to another member every step.
    #[inline(never)]
    fn within_rounding_of_box(&self, g: &Gains, sc: &[f64; 4]) -> Option<Gains> {
        if self.bounds.contains(g) {
            return Some(*g);
        }
        let clipped = self.bounds.clip(g);
        let (a, b) = (to_array(g), to_array(&clipped));
        (0..4)
            .all(|i| a[i].is_finite() && (a[i] - b[i]).abs() <= NEAR_BOX_TOL * sc[i])
            .then_some(clipped)
    }

    /// [`Self::within_rounding_of_box`] for the closed-form design on `plant`, once
    /// `contains` has rejected it. The callers test `contains` first themselves and this
    /// redesigns (a few dozen flops, before a family scan of hundreds), so that the common
    /// case (every control step) compiles to what it did before the rule.
    #[cold]
    #[inline(never)]
    fn closed_form_near_box(&self, plant: &LinearPlant) -> Option<Gains> {
        let g = super::design::design_gains(plant, &self.targets).ok()?;
        self.within_rounding_of_box(&g, &scales(plant))
    }

    /// Gains tied by `kp = c u`, `u = 1 + kt`, meeting the s^0, s^1, s^3 coefficients of
    /// `poly`; returns the gains and the residual of the s^2 coefficient equation.
    fn linked_gains(plant: &LinearPlant, c: f64, poly: [f64; 4]) -> Option<(Gains, f64)> {
        let (jt, jq, k, gm, d) = plant.parts();
        let p = jt * jq;
        let m = c * (k + gm) + k * gm;
        if !(m.abs() > 1e-12 * k * k.max(c)) {
            return None;
        }
        let u = p * poly[0] / m;
        let kp = c * u;
        let s3 = (p * poly[3] - jt * d) / jq - d;
        let kd = (p * poly[1] - d * gm - d * kp - gm * s3) / k;
        let ks = (s3 - kd) / k;
        let f = jq * kp + jq * k * u + d * kd - (p * poly[2] - jt * (k + gm));
        let g = Gains {
            kp,
            kd,
            kt: u - 1.0,
            ks,
        };
        if [kp, kd, u, ks, f].iter().all(|v| v.is_finite()) {
            Some((g, f))
        } else {
            None
        }
    }

    /// The kt interval implied by the box and `kp = c (1 + kt)`, and the members of the
    /// one-dimensional zero-cost family closest to the default ratios: inside the box, and
    /// overall (`None`: no tied design fits the box).
    #[allow(clippy::type_complexity)]
    fn linked_family(
        &self,
        plant: &LinearPlant,
        c: f64,
    ) -> Option<((f64, f64), Option<(f64, Gains)>, Option<(f64, Gains)>)> {
        // Box of kt implied by kp = c (1 + kt).
        let (lo, hi) = (self.bounds.min(), self.bounds.max());
        // 1 + kt > 0 keeps (15) meaningful (kt = -1 cancels the spring torque entirely).
        let (mut kt_lo, mut kt_hi) = (lo.kt.max(MIN_ONE_PLUS_KT - 1.0), hi.kt);
        if c > 0.0 {
            kt_lo = kt_lo.max(lo.kp / c - 1.0);
            kt_hi = kt_hi.min(hi.kp / c - 1.0);
        } else if !(lo.kp <= 0.0 && hi.kp >= 0.0) {
            return None;
        }
        if !(kt_lo <= kt_hi) {
            return None;
        }
        let xi = self.targets.xi();
        let w = plant.reference_frequency();
        let r = self.targets.ratio();
        let sc = scales(plant);
        let mut best_in: Option<(f64, Gains)> = None;
        let mut best_any: Option<(f64, Gains)> = None;
        for i in 0..LINK_GRID_N {
            let r1 = grid(i, LINK_GRID_N, LINK_GRID_LO, LINK_GRID_HI);
            let w1 = r1 * w;
            // F(w2) is an exact quadratic: fit it from three samples.
            let fs = |w2: f64| Self::linked_gains(plant, c, target_polynomial(xi, [w1, w2]));
            let (Some((_, f0)), Some((_, f1)), Some((_, f2))) = (fs(0.0), fs(w), fs(2.0 * w))
            else {
                continue;
            };
            let a = (f2 - 2.0 * f1 + f0) / (2.0 * w * w);
            let b = (f1 - f0) / w - a * w;
            let disc = b * b - 4.0 * a * f0;
            if !(disc >= 0.0) || a == 0.0 {
                continue;
            }
            let sq = disc.sqrt();
            // Stable form of the two roots.
            let qq = -0.5 * (b + b.signum() * sq);
            for w2 in [qq / a, if qq != 0.0 { f0 / qq } else { f64::NAN }] {
                if !(w2 > 0.0 && w2.is_finite()) {
                    continue;
                }
                let Some((g, _)) = fs(w2) else { continue };
                let r2 = w2 / w;
                let (ra, rb) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
                let dist = (ra / r[0]).ln().powi(2) + (rb / r[1]).ln().powi(2);
                if !matches!(best_any, Some((d, _)) if d <= dist) {
                    best_any = Some((dist, g));
                }
                // A member within rounding of the box counts as inside, clipped: on the
                // tied family the member nearest the targets sits on ks = 0 exactly when
                // dg/dq = 0 at k_phi = mech_ratio k_tot (a joint without gravity stiffness
                // in total-stiffness mode).
                let near = self.within_rounding_of_box(&g, &sc);
                let inside = near.is_some_and(|g| g.kt >= kt_lo && g.kt <= kt_hi);
                if inside && !matches!(best_in, Some((d, _)) if d <= dist) {
                    best_in = near.map(|g| (dist, g));
                }
            }
        }
        Some(((kt_lo, kt_hi), best_in, best_any))
    }

    fn schedule_linked_unbounded(&self, plant: &LinearPlant, c: f64) -> Option<ScheduleOutput> {
        let ((kt_lo, kt_hi), best_in, best_any) = self.linked_family(plant, c)?;
        let (lo, hi) = (self.bounds.min(), self.bounds.max());
        if let Some((dist, g)) = best_in {
            let preferred = !matches!(best_any, Some((d, _)) if d < dist);
            return Some(self.finish(plant, g, DesignMode::Family, preferred, true));
        }
        // Optimise (kt, kd, ks) with kp = c (1 + kt).
        let sc = scales(plant);
        let xlo = [kt_lo / sc[2], lo.kd / sc[1], lo.ks / sc[3], 0.0];
        let xhi = [kt_hi / sc[2], hi.kd / sc[1], hi.ks / sc[3], 0.0];
        let to_g = |x: &[f64; 4]| {
            let kt = x[0] * sc[2];
            Gains {
                kp: c * (1.0 + kt),
                kd: x[1] * sc[1],
                kt,
                ks: x[2] * sc[3],
            }
        };
        let to_x = |g: &Gains| [g.kt / sc[2], g.kd / sc[1], g.ks / sc[3], 0.0];
        let clip_x = |mut x: [f64; 4]| {
            for i in 0..4 {
                if !x[i].is_finite() {
                    x[i] = 0.0;
                }
                x[i] = x[i].clamp(xlo[i], xhi[i]);
            }
            x
        };
        let free = super::design::design_gains(plant, &self.targets).ok();
        let cands: [Option<Gains>; 3] = [best_any.map(|(_, g)| g), free, self.warm];
        let mut start = clip_x(to_x(&Gains::default()));
        let mut start_cost = self.cost(plant, &to_g(&start));
        for cand in cands.iter().flatten() {
            let x = clip_x(to_x(cand));
            let cost = self.cost(plant, &to_g(&x));
            if cost < start_cost {
                start = x;
                start_cost = cost;
            }
        }
        let res = minimise(
            |x| self.residual(plant, &to_g(x)),
            start,
            xlo,
            xhi,
            3,
            self.max_iter,
        );
        let g = to_g(&res.x);
        // Rounding in kp = c (1 + kt) near a kp bound: the final clip keeps the box.
        Some(self.finish(plant, g, DesignMode::Optimised, false, true))
    }
}

#[cfg(test)]
mod tests;
