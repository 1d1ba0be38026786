//! The start table of the bounded scheduler for this controller's joint
//! ([`crate::control::StartTable`]): the grid of the operating points the controller can
//! meet, and its build at create time.

use super::{GainPolicy, StateFeedbackController};
use crate::control::scheduler::{Budget, StartGrid, MAX_G_NODES, MAX_K_NODES};
use crate::error::Result;

/// Ratio of neighbouring `k_phi` nodes (the cost tests: worst single case within 10 % of the
/// unbounded optimiser up to this spacing, `tests/bounded_scheduler.rs`).
pub const START_TABLE_K_RATIO: f64 = 1.2;
/// Spacing of the `dg/dq` nodes over the smallest `k_phi` (dimensionless).
pub const START_TABLE_DG_STEP: f64 = 0.02;
/// Most nodes in all (create time: one unbounded step, up to ~1 ms, per node); the
/// `dg/dq` spacing is widened to stay within it.
pub const START_TABLE_MAX_NODES: usize = 100;
/// Samples per axis of the element's `(phi, sigma)` range for the `k_phi` range.
const RANGE_SAMPLES: usize = 17;

impl StateFeedbackController {
    /// The grid of the start table: `k_phi` over the element's whole `(phi, sigma)` range
    /// (the measured preset may be anywhere in it; sampled), `dg/dq = m g l cos q` over
    /// `[-m g l, m g l]`. `None` without a positive stiffness in the range.
    pub fn start_grid(&self) -> Option<StartGrid> {
        let el = self.joint.element();
        let (lo, hi) = el.sigma_range();
        let (mut kmin, mut kmax) = (f64::INFINITY, 0.0f64);
        for a in 0..RANGE_SAMPLES {
            let sigma = lo + (hi - lo) * a as f64 / (RANGE_SAMPLES - 1) as f64;
            let pm = el.phi_max(sigma);
            for b in 0..RANGE_SAMPLES {
                let phi = pm * (2.0 * b as f64 / (RANGE_SAMPLES - 1) as f64 - 1.0);
                let k = el.eval(phi, sigma).k_phi;
                if k.is_finite() && k > 0.0 {
                    kmin = kmin.min(k);
                    kmax = kmax.max(k);
                }
            }
        }
        if !(kmin <= kmax) {
            return None;
        }
        let n_k = if kmin == kmax {
            1
        } else {
            let n = ((kmax / kmin).ln() / START_TABLE_K_RATIO.ln()).ceil() as usize + 1;
            n.clamp(2, MAX_K_NODES)
        };
        let mgl = self.gravity.mgl().abs();
        let (dg, n_g) = if mgl > 0.0 && mgl.is_finite() {
            let n = (2.0 * mgl / (START_TABLE_DG_STEP * kmin)).ceil() as usize + 1;
            let cap = (START_TABLE_MAX_NODES / n_k).max(2);
            ((-mgl, mgl), n.clamp(2, MAX_G_NODES.min(cap)))
        } else {
            ((0.0, 0.0), 1)
        };
        let inert = self.joint.inertias();
        Some(StartGrid {
            j_theta: inert.j_theta,
            j_q: inert.j_q,
            damping: self.config.damping,
            k_phi: (kmin, kmax),
            dg_dq: dg,
            n_k,
            n_g,
        })
    }

    /// The same controller with the bounded scheduler's start table built for its joint
    /// ([`Self::start_grid`]; the pole targets of each node as a step would set them,
    /// with the robust design's floor): its cold steps (the first after create or reset)
    /// then cost what a warm step costs. Nothing for fixed gains or the unbounded budget.
    /// Allocates; one unbounded scheduling step per node (see `docs/embedding.md`).
    pub fn with_start_table(mut self) -> Result<Self> {
        if matches!(self.config.gains, GainPolicy::Fixed(_))
            || self.scheduler.budget() == Budget::Unbounded
        {
            return Ok(self);
        }
        let Some(grid) = self.start_grid() else {
            return Ok(self);
        };
        let (robust, base) = (self.config.robust, *self.scheduler.targets());
        self.scheduler = self
            .scheduler
            .clone()
            .with_start_table(grid, &|p| robust.floored(&base, p))?;
        Ok(self)
    }

    /// The scheduler (its start table, budget, bounds).
    pub fn scheduler(&self) -> &crate::control::GainScheduler {
        &self.scheduler
    }
}
