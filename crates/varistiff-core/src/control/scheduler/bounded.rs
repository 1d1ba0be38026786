//! The bounded scheduler ([`Budget::Evaluations`]): the same three stages as the
//! unbounded one, with every evaluation of the damping cost (14) counted against a hard
//! budget and computed by the closed-form quartic roots of [`super::fast_roots`].
//!
//! Work per step, worst case (no allocation, no data-dependent loop without a cap):
//! * the closed-form design (a few dozen flops);
//! * the zero-cost family scan: 91 designs from a tabulated affine form (free) or 49 x 5
//!   linked designs (stiffness specification), no cost evaluation;
//! * at most `n` cost evaluations in all: the starts (clipped closed form, clipped warm
//!   start, the family members that the box clips least), then projected LM from the best
//!   start (and from the next ones while budget is left), and the final poles (of the
//!   best start too, where the optimum's are worse). A warm step
//!   (the scheduler has the last step's gains) skips the sub-grid starts and refines only
//!   the best start, and every LM run stops when it stalls (`optimize::minimise_budget_jac`),
//!   so a loop whose bounds keep binding spends a fraction of the budget per step.
//!
//! Every point evaluated is projected into the box, and the best one found is returned, so
//! the gains are always inside the bounds and never worse than any start, in particular
//! the warm start: in a control loop whose bounds bind for many steps the optimiser
//! continues where the last step stopped.

// index loops over the four gains and coefficients read like the formulas
#![allow(clippy::needless_range_loop)]

use super::fast_roots::{
    damping_from_roots, damping_gradient_from_roots, quartic_roots_fast, scaled_roots,
    sorted_damping_fast,
};
use super::*;
use crate::control::optimize::minimise_budget_jac;
use nalgebra::Matrix4;

/// Family members outside the box kept as starts (those the box clips least).
const CLIP_CANDIDATES: usize = 2;
/// Step of the sub-grid of family members whose clipped cost is evaluated as starts
/// (every `SUB`-th grid frequency: 5 x 5, 15 members with `r1 <= r2`).
const SUB: usize = 3;
/// Frequencies of the family scan: the unbounded scheduler's range with about half its
/// resolution (13 x 13 instead of 25 x 25 ratios, 91 members with `r1 <= r2`); the scan
/// is what bounds the worst case when no member fits the box.
const BGRID_N: usize = 13;
/// Share of the remaining budget the first LM run may use (the rest goes to the next
/// starts when the first converges early).
const FIRST_RUN_SHARE: (u32, u32) = (3, 4);
/// A cold step starts from the start table when its best table start costs at most
/// `TRANSFER.0` times the nodes' (largest) cost plus `TRANSFER.1`.
const TRANSFER: (f64, f64) = (1.5, 0.05);

impl GainScheduler {
    /// Residuals of (14) with the closed-form roots.
    fn residual_fast(&self, plant: &LinearPlant, g: &Gains) -> [f64; 4] {
        let c = super::super::design::closed_loop_polynomial(plant, g);
        match sorted_damping_fast(c, plant.reference_frequency()) {
            Some(xi) => self.damping_residual(&xi),
            None => [FAIL_RESIDUAL; 4],
        }
    }

    /// Residuals of (14) at `x` for gains `to_g(x)` (one root solve, counted), and the
    /// scaled roots and coefficients for [`Self::residual_jac`] (`None`: no roots).
    fn residual_roots<G: Fn(&[f64; 4]) -> Gains>(
        &self,
        plant: &LinearPlant,
        to_g: &G,
        x: &[f64; 4],
    ) -> ([f64; 4], Roots) {
        count_evaluation();
        let c = super::super::design::closed_loop_polynomial(plant, &to_g(x));
        match scaled_roots(c, plant.reference_frequency()) {
            Some((z, b)) => (self.damping_residual(&damping_from_roots(&z)), Some((z, b))),
            None => ([FAIL_RESIDUAL; 4], None),
        }
    }

    /// The Jacobian of the residuals of (14) at the point whose roots are `roots`, for
    /// gains affine in `x` with `dc_dx[k][j]` = d c_k / d x_j of the closed-loop
    /// polynomial: no root solve, only the root sensitivities (zero without roots).
    fn residual_jac(
        &self,
        plant: &LinearPlant,
        dc_dx: &[[f64; 4]; 4],
        roots: &Roots,
    ) -> Matrix4<f64> {
        let mut jac = Matrix4::zeros();
        if let Some((z, b)) = roots {
            let (_, gr) = damping_gradient_from_roots(z, b, plant.reference_frequency());
            for i in 0..4 {
                for j in 0..4 {
                    jac[(i, j)] = (0..4).map(|k| gr[i][k] * dc_dx[k][j]).sum::<f64>();
                }
            }
        }
        jac
    }

    fn cost_fast(&self, plant: &LinearPlant, g: &Gains) -> f64 {
        count_evaluation();
        sum_sq(&self.residual_fast(plant, g))
    }

    /// [`Self::finish`] with the closed-form roots (one cost evaluation).
    fn finish_fast(
        &self,
        plant: &LinearPlant,
        g: Gains,
        mode: DesignMode,
        preferred_inside: bool,
        stiffness_met: bool,
    ) -> ScheduleOutput {
        count_evaluation();
        let g = self.bounds.clip(&g);
        let c = super::super::design::closed_loop_polynomial(plant, &g);
        let poles = quartic_roots_fast(c, plant.reference_frequency());
        self.output(g, poles, mode, preferred_inside, stiffness_met)
    }

    pub(super) fn schedule_free_bounded(
        &self,
        plant: &LinearPlant,
        stiffness_met: bool,
        budget: u32,
    ) -> ScheduleOutput {
        let xi = self.targets.xi();
        let closed = super::super::design::design_gains(plant, &self.targets).ok();
        if let Some(g) = closed {
            if self.bounds.contains(&g) {
                return self.finish_closed_form(plant, g, stiffness_met);
            }
            if let Some(g) = self.closed_form_near_box(plant) {
                return self.finish_closed_form(plant, g, stiffness_met);
            }
        }
        let sc = scales(plant);
        let w = plant.reference_frequency();
        let r = self.targets.ratio();
        let Some(aff) = Affine::new(plant) else {
            return self.finish_fast(
                plant,
                self.bounds.clip(&closed.unwrap_or_default()),
                DesignMode::Optimised,
                false,
                stiffness_met,
            );
        };
        let mut best: Option<(f64, (f64, f64))> = None;
        let lo = to_array(&self.bounds.min());
        let hi = to_array(&self.bounds.max());
        let inv_sc = [1.0 / sc[0], 1.0 / sc[1], 1.0 / sc[2], 1.0 / sc[3]];
        // the outside members the box clips least (scaled squared distance), ascending
        let mut clipped: [Option<(f64, Gains)>; CLIP_CANDIDATES] = [None; CLIP_CANDIDATES];
        // the sub-grid member of least clipped cost, and the evaluations it took
        let mut sub_best: Option<(f64, Gains)> = None;
        let mut sub_evals = 0u32;
        // A cold step with a start table starts from its nodes (evaluated here, counted)
        // instead of exploring the sub-grid, unless the nodes' optimum did not carry over
        // to this plant (their cost here far above theirs at the nodes: the optimum sits at
        // a switch of the poles between real and complex that moved between the nodes).
        let mut table_starts: [Option<(f64, Gains)>; 3] = [None; 3];
        let mut table_evals = 0u32;
        let mut from_table = false;
        if let (None, Some(t)) = (&self.warm, &self.table) {
            if let Some((st, node_cost)) = t.starts(plant, &sc) {
                let mut best_cost = f64::INFINITY;
                for (k, g) in st.iter().enumerate() {
                    let g = self.bounds.clip(g);
                    if table_starts.iter().flatten().any(|(_, s)| *s == g) {
                        continue;
                    }
                    table_evals += 1;
                    let c = self.cost_fast(plant, &g);
                    best_cost = best_cost.min(c);
                    table_starts[k] = Some((c, g));
                }
                from_table = best_cost <= TRANSFER.0 * node_cost + TRANSFER.1;
            }
        }
        let cold = self.warm.is_none() && !from_table;
        // the grid frequencies once (geometric: one pow, not one per member) and their
        // log distances to the target ratios (three logs, not one per frequency)
        let q = (GRID_HI / GRID_LO).powf(1.0 / (BGRID_N - 1) as f64);
        let (ln_lo, ln_q) = (GRID_LO.ln(), q.ln());
        let (ln_r0, ln_r1) = (r[0].ln(), r[1].ln());
        let mut rs = [GRID_LO; BGRID_N];
        for i in 1..BGRID_N {
            rs[i] = rs[i - 1] * q;
        }
        let l0: [f64; BGRID_N] = core::array::from_fn(|i| sq(ln_lo + i as f64 * ln_q - ln_r0));
        let l1: [f64; BGRID_N] = core::array::from_fn(|i| sq(ln_lo + i as f64 * ln_q - ln_r1));
        for i in 0..BGRID_N {
            let r1 = rs[i];
            for j in i..BGRID_N {
                let r2 = rs[j];
                let g = aff.gains(target_polynomial(xi, [r1 * w, r2 * w]));
                // inside up to rounding (the chosen member is recomputed exactly below and
                // clipped); `contains` first keeps the members inside at their old cost
                if self.bounds.contains(&g) || self.within_rounding_of_box(&g, &sc).is_some() {
                    let dist = l0[i] + l1[j];
                    if !matches!(best, Some((d, _)) if d <= dist) {
                        best = Some((dist, (r1, r2)));
                    }
                } else if best.is_none() {
                    // scaled squared distance to the box, without clipping
                    let a = to_array(&g);
                    let mut d = 0.0;
                    for k in 0..4 {
                        let out = (lo[k] - a[k]).max(0.0) + (a[k] - hi[k]).max(0.0);
                        d += sq(out * inv_sc[k]);
                    }
                    // (NaN d fails the comparison: non-finite members are skipped)
                    if d < clipped[CLIP_CANDIDATES - 1].map_or(f64::INFINITY, |(w, _)| w) {
                        insert_smallest(&mut clipped, d, g);
                    }
                    // cold steps only: a warm start (the last step's optimum) is the
                    // better start in a loop whose bounds keep binding
                    if cold && i % SUB == 0 && j % SUB == 0 && sub_evals + table_evals + 8 < budget
                    {
                        let gc = self.bounds.clip(&g);
                        sub_evals += 1;
                        let c = self.cost_fast(plant, &gc);
                        if !matches!(sub_best, Some((b, _)) if b <= c) {
                            sub_best = Some((c, gc));
                        }
                    }
                }
            }
        }
        if let Some((_, (r1, r2))) = best {
            // the chosen member from the exact design (the scan used the affine form)
            let poly = target_polynomial(xi, [r1 * w, r2 * w]);
            if let Ok(g) = gains_for_polynomial(plant, poly) {
                return self.finish_fast(plant, g, DesignMode::Family, false, stiffness_met);
            }
        }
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
        let cands = [
            self.warm.map(|g| self.bounds.clip(&g)),
            Some(self.bounds.clip(&closed.unwrap_or_default())),
            clipped[0].map(|(_, g)| self.bounds.clip(&g)),
            clipped[1].map(|(_, g)| self.bounds.clip(&g)),
        ];
        // two evaluations reserved: the final poles, and those of the best start where the
        // optimum's are worse (LM can end on a pole at s = 0, kp = 0 and kt = -1 both at
        // their bounds, whose damping the two root solvers see differently)
        let mut left = budget - 2 - sub_evals - table_evals;
        let mut starts: [Option<(f64, Gains)>; 8] = [None; 8];
        starts[4..7].copy_from_slice(&table_starts);
        starts[7] = sub_best;
        for (k, g) in cands.iter().enumerate() {
            let Some(g) = *g else { continue };
            if left == 0 || starts.iter().flatten().any(|(_, s)| *s == g) {
                continue;
            }
            left -= 1;
            starts[k] = Some((self.cost_fast(plant, &g), g));
        }
        sort_by_cost(&mut starts);
        let mut result = starts[0].unwrap_or((f64::MAX, self.bounds.clip(&Gains::default())));
        let dc_dx = poly_jacobian(plant, &to_g);
        let mut first = true;
        for (c0, g0) in starts.iter().flatten() {
            // warm steps refine the best start only: the other starts explore for a cold
            // step, the warm start is already near the optimum (a table start near the
            // nodes' optimum)
            if *c0 == 0.0 || left < 2 || (!cold && !first) {
                break;
            }
            let share = if first {
                left * FIRST_RUN_SHARE.0 / FIRST_RUN_SHARE.1
            } else {
                left
            };
            first = false;
            let res = minimise_budget_jac(
                |x| self.residual_roots(plant, &to_g, x),
                |_, roots| self.residual_jac(plant, &dc_dx, roots),
                to_x(g0),
                xlo,
                xhi,
                4,
                self.max_iter,
                share,
            );
            left -= res.evals;
            if res.cost < result.0 {
                result = (res.cost, self.bounds.clip(&to_g(&res.x)));
            }
        }
        let best_start = starts[0];
        let out = self.finish_fast(plant, result.1, DesignMode::Optimised, false, stiffness_met);
        match best_start {
            Some((c, g)) if out.cost > c + 1e-9 && g != result.1 => {
                self.finish_fast(plant, g, DesignMode::Optimised, false, stiffness_met)
            }
            _ => out,
        }
    }

    pub(super) fn schedule_linked_bounded(
        &self,
        plant: &LinearPlant,
        c: f64,
        budget: u32,
    ) -> Option<ScheduleOutput> {
        let ((kt_lo, kt_hi), best_in, best_any) = self.linked_family(plant, c)?;
        if let Some((dist, g)) = best_in {
            let preferred = !matches!(best_any, Some((d, _)) if d < dist);
            return Some(self.finish_fast(plant, g, DesignMode::Family, preferred, true));
        }
        let (lo, hi) = (self.bounds.min(), self.bounds.max());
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
        let free = super::super::design::design_gains(plant, &self.targets).ok();
        let cands: [Option<Gains>; 3] = [self.warm, best_any.map(|(_, g)| g), free];
        let mut left = budget - 1;
        let mut start = clip_x(to_x(&Gains::default()));
        let mut start_cost = self.cost_fast(plant, &to_g(&start));
        left -= 1;
        for cand in cands.iter().flatten() {
            if left < 2 {
                break;
            }
            let x = clip_x(to_x(cand));
            let cost = self.cost_fast(plant, &to_g(&x));
            left -= 1;
            if cost < start_cost {
                start = x;
                start_cost = cost;
            }
        }
        let dc_dx = poly_jacobian(plant, &to_g);
        let x = if left >= 2 && start_cost > 0.0 {
            minimise_budget_jac(
                |x| self.residual_roots(plant, &to_g, x),
                |_, roots| self.residual_jac(plant, &dc_dx, roots),
                start,
                xlo,
                xhi,
                3,
                self.max_iter,
                left,
            )
            .x
        } else {
            start
        };
        // Rounding in kp = c (1 + kt) near a kp bound: the final clip keeps the box.
        Some(self.finish_fast(plant, to_g(&x), DesignMode::Optimised, false, true))
    }
}

/// Scaled roots and coefficients of a closed-loop quartic (`fast_roots::scaled_roots`).
type Roots = Option<([nalgebra::Complex<f64>; 4], [f64; 4])>;

#[cfg(test)]
thread_local! {
    /// Damping evaluations of this thread (tests: the budget is a hard bound).
    pub(super) static EVALUATIONS: core::cell::Cell<u32> = const { core::cell::Cell::new(0) };
}

#[inline(always)]
fn count_evaluation() {
    #[cfg(test)]
    EVALUATIONS.with(|c| c.set(c.get() + 1));
}

/// `d c_k / d x_j` of the closed-loop polynomial for gains `to_g(x)`: both maps are affine,
/// so differences at unit steps are exact up to rounding.
fn poly_jacobian<G: Fn(&[f64; 4]) -> Gains>(plant: &LinearPlant, to_g: &G) -> [[f64; 4]; 4] {
    let c0 = super::super::design::closed_loop_polynomial(plant, &to_g(&[0.0; 4]));
    let mut d = [[0.0; 4]; 4];
    for j in 0..4 {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        let cj = super::super::design::closed_loop_polynomial(plant, &to_g(&e));
        for k in 0..4 {
            d[k][j] = cj[k] - c0[k];
        }
    }
    d
}

/// The closed-form design [`gains_for_polynomial`] is affine in the polynomial's
/// coefficients: `gains = g0 + m c`, here tabulated once per step (five designs) so that the
/// family scan costs a few multiply-adds per member instead of a full design.
struct Affine {
    g0: [f64; 4],
    m: [[f64; 4]; 4],
}

impl Affine {
    fn new(plant: &LinearPlant) -> Option<Self> {
        let w = plant.reference_frequency();
        let g0 = to_array(&gains_for_polynomial(plant, [0.0; 4]).ok()?);
        let mut m = [[0.0; 4]; 4];
        for k in 0..4 {
            // probe with a coefficient of its natural size w^(4 - k)
            let s = w.powi(4 - k as i32);
            let mut c = [0.0; 4];
            c[k] = s;
            let gk = to_array(&gains_for_polynomial(plant, c).ok()?);
            for i in 0..4 {
                m[i][k] = (gk[i] - g0[i]) / s;
            }
        }
        let all = g0.iter().chain(m.iter().flatten()).all(|v| v.is_finite());
        all.then_some(Self { g0, m })
    }

    #[inline(always)]
    fn gains(&self, c: [f64; 4]) -> Gains {
        let mut g = self.g0;
        for i in 0..4 {
            for k in 0..4 {
                g[i] += self.m[i][k] * c[k];
            }
        }
        from_array(g)
    }
}

#[inline(always)]
fn sq(x: f64) -> f64 {
    x * x
}

/// Inserts `(d, g)` into the ascending list `best` if it is among the smallest.
fn insert_smallest<const K: usize>(best: &mut [Option<(f64, Gains)>; K], d: f64, g: Gains) {
    if !d.is_finite() {
        return;
    }
    let mut item = Some((d, g));
    for slot in best.iter_mut() {
        match (*slot, item) {
            (None, _) => {
                *slot = item;
                return;
            }
            (Some((ds, _)), Some((di, _))) if di < ds => {
                core::mem::swap(slot, &mut item);
            }
            _ => {}
        }
    }
}

/// Sorts the starts by cost, ascending, `None` last (insertion sort, no allocation).
fn sort_by_cost<const K: usize>(v: &mut [Option<(f64, Gains)>; K]) {
    let key = |o: &Option<(f64, Gains)>| o.map_or(f64::INFINITY, |(c, _)| c);
    for i in 1..K {
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > key(&v[j]) {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Budget, DEFAULT_EVAL_BUDGET};
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Every step, free or with a stiffness specification, cold or warm: at most the
        /// budget of damping evaluations, gains inside the bounds, never worse than the
        /// warm start.
        #[test]
        fn budget_is_a_hard_bound_and_gains_stay_in_the_box(
            j_theta in 0.01f64..5.0, j_q in 0.01f64..5.0, log_k in -3.0f64..6.0,
            gfrac in -0.8f64..0.8, hi in proptest::array::uniform4(0.0f64..3.0),
            kt_lo in -1.0f64..0.0, scale_exp in -4.0f64..4.0, budget in 8u32..80,
            frac in 0.0f64..1.2, warm in proptest::array::uniform4(-10.0f64..10.0),
        ) {
            let k = 10f64.powf(log_k);
            let plant = LinearPlant::new(j_theta, j_q, k, gfrac * k).unwrap();
            let sc = 10f64.powf(scale_exp);
            let bounds = GainBounds::new(
                Gains { kp: 0.0, kd: 0.0, kt: kt_lo, ks: 0.0 },
                Gains { kp: hi[0] * sc, kd: hi[1] * sc * 0.1, kt: hi[2], ks: hi[3] * sc * 1e-3 },
            ).unwrap();
            let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap()
                .with_budget(Budget::Evaluations(budget)).unwrap();
            s.set_warm_start(Gains { kp: warm[0] * sc, kd: warm[1] * sc, kt: warm[2], ks: warm[3] * sc });
            for step in 0..3 {
                let warm_cost = s.warm_start().map(|g| s.cost(&plant, &g));
                EVALUATIONS.with(|c| c.set(0));
                let out = if step == 1 {
                    s.schedule_with_stiffness(&plant, frac * k).unwrap()
                } else {
                    s.schedule(&plant).unwrap()
                };
                let used = EVALUATIONS.with(|c| c.get());
                prop_assert!(used <= budget, "{} evaluations > budget {}", used, budget);
                prop_assert!(bounds.contains(&out.gains), "{:?}", out.gains);
                prop_assert!(out.cost.is_finite() && out.damping.iter().all(|x| x.is_finite()));
                if let (Some(wc), 0 | 2) = (warm_cost, step) {
                    // both costs from one evaluator (Schur's): the reported cost uses the
                    // closed-form roots, which near a double root differ from Schur's by
                    // ~sqrt(eps) (a found case: 2.2e-8 at cost 2, gains boxed to kp = kd =
                    // kt = 0), so comparing the two measured the solvers, not the step
                    let got = s.cost(&plant, &out.gains);
                    prop_assert!(got <= wc + 1e-9, "cost {} > warm start {}", got, wc);
                }
            }
        }

        /// Cold steps (no warm start: the first after create or reset), the worst case of
        /// the budget: at most the budget of damping evaluations, gains in the box, never
        /// worse than the clipped closed-form design (one of the starts).
        #[test]
        fn cold_steps_keep_the_budget_and_beat_the_clipped_closed_form(
            j_theta in 0.01f64..5.0, j_q in 0.01f64..5.0, log_k in -3.0f64..6.0,
            gfrac in -0.8f64..0.8, frac in proptest::array::uniform4(0.05f64..1.0),
            budget in prop_oneof![Just(DEFAULT_EVAL_BUDGET), 8u32..80],
        ) {
            let k = 10f64.powf(log_k);
            let plant = LinearPlant::new(j_theta, j_q, k, gfrac * k).unwrap();
            let Ok(free) = super::super::super::design::design_gains(&plant, &PoleTargets::default())
            else { return Ok(()) };
            // upper bounds at fractions of the free design: the bounds bind
            let hi = Gains {
                kp: frac[0] * free.kp.abs().max(1e-6) * 2.0,
                kd: frac[1] * free.kd.abs().max(1e-6),
                kt: free.kt.max(0.0) + frac[2],
                ks: frac[3] * free.ks.abs().max(1e-9),
            };
            let lo = Gains { kp: 0.0, kd: 0.0, kt: -1.0, ks: 0.0 };
            let Ok(bounds) = GainBounds::new(lo, hi) else { return Ok(()) };
            let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap()
                .with_budget(Budget::Evaluations(budget)).unwrap();
            let clipped = s.cost(&plant, &bounds.clip(&free));
            for _ in 0..2 {
                s.reset();
                EVALUATIONS.with(|c| c.set(0));
                let out = s.schedule(&plant).unwrap();
                let used = EVALUATIONS.with(|c| c.get());
                prop_assert!(used <= budget, "{} evaluations > budget {}", used, budget);
                prop_assert!(bounds.contains(&out.gains), "{:?}", out.gains);
                prop_assert!(out.cost <= clipped + 1e-9, "cost {} > clipped closed form {}", out.cost, clipped);
            }
        }

        /// Cold steps from a start table (on a grid around the plant, or elsewhere: the
        /// plant outside the grid): at most the budget of evaluations, table included, gains
        /// in the box, never worse than the clipped closed form; reset keeps the table.
        #[test]
        fn cold_steps_from_a_start_table_keep_the_budget(
            j_theta in 0.01f64..5.0, j_q in 0.01f64..5.0, log_k in -3.0f64..6.0,
            gfrac in -0.8f64..0.8, frac in proptest::array::uniform4(0.05f64..1.0),
            budget in prop_oneof![Just(DEFAULT_EVAL_BUDGET), 8u32..80],
            lo_f in 0.1f64..2.0, span in 1.0f64..20.0, n_k in 2usize..6, n_g in 1usize..4,
        ) {
            let k = 10f64.powf(log_k);
            let plant = LinearPlant::new(j_theta, j_q, k, gfrac * k).unwrap();
            let Ok(free) = super::super::super::design::design_gains(&plant, &PoleTargets::default())
            else { return Ok(()) };
            let hi = Gains {
                kp: frac[0] * free.kp.abs().max(1e-6) * 2.0,
                kd: frac[1] * free.kd.abs().max(1e-6),
                kt: free.kt.max(0.0) + frac[2],
                ks: frac[3] * free.ks.abs().max(1e-9),
            };
            let lo = Gains { kp: 0.0, kd: 0.0, kt: -1.0, ks: 0.0 };
            let Ok(bounds) = GainBounds::new(lo, hi) else { return Ok(()) };
            let g0 = gfrac * k;
            let grid = super::super::StartGrid {
                j_theta, j_q, damping: 0.0,
                k_phi: (lo_f * k, lo_f * k * span),
                dg_dq: if n_g == 1 { (g0, g0) } else { (g0 - 0.1 * k, g0 + 0.2 * k) },
                n_k, n_g,
            };
            let t = PoleTargets::default();
            let mut s = GainScheduler::new(bounds, t, 40).unwrap()
                .with_budget(Budget::Evaluations(budget)).unwrap()
                .with_start_table(grid, &|_| t).unwrap();
            let table = s.start_table().cloned();
            let clipped = s.cost(&plant, &bounds.clip(&free));
            for _ in 0..2 {
                s.reset();
                EVALUATIONS.with(|c| c.set(0));
                let out = s.schedule(&plant).unwrap();
                let used = EVALUATIONS.with(|c| c.get());
                prop_assert!(used <= budget, "{} evaluations > budget {}", used, budget);
                prop_assert!(bounds.contains(&out.gains), "{:?}", out.gains);
                prop_assert!(out.cost <= clipped + 1e-9, "cost {} > clipped closed form {}", out.cost, clipped);
                prop_assert!(s.start_table().cloned() == table);
            }
        }
    }
}
