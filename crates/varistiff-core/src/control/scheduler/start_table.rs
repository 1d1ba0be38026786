//! The start table of the bounded scheduler: the unbounded optimiser's gains, computed once
//! at create time (allocation allowed there) on a grid of the operating points a controller
//! meets, so that a *cold* step (the first after create or reset, no warm start) starts
//! from the optimum at the nearest grid points instead of scanning the zero-cost family's
//! sub-grid, and costs what a warm step costs (`docs/embedding.md`, "Worst case").
//!
//! For one joint the scheduling variables are the stiffness `k_phi` (with phi and sigma) and
//! the gravity stiffness `dg/dq` (with q): the grid is geometric in `k_phi` and uniform in
//! `dg/dq`; J_theta, J_q and the damping are fixed. The gains are stored in the optimiser's
//! natural scales (`scales`), so a node's optimum carries over to a nearby stiffness. The
//! table is part of the model, not of the state: `reset` keeps it.

use super::{scales, Budget, GainScheduler};
use crate::control::design::PoleTargets;
use crate::control::linear_plant::LinearPlant;
use crate::controller::Gains;
use crate::error::{finite, in_range, positive, Result, VsaError};

/// Most nodes in `k_phi` and in `dg/dq`.
pub const MAX_K_NODES: usize = 64;
/// Most nodes in `dg/dq`.
pub const MAX_G_NODES: usize = 16;

/// The operating points of a start table (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartGrid {
    /// J_theta (kg m^2, > 0).
    pub j_theta: f64,
    /// J_q (kg m^2, > 0).
    pub j_q: f64,
    /// Intrinsic spring damping d of the linearisation (N m s/rad, >= 0).
    pub damping: f64,
    /// Smallest and largest `k_phi` (N m/rad, 0 < lo <= hi, finite).
    pub k_phi: (f64, f64),
    /// Smallest and largest `dg/dq` (N m/rad, finite, lo <= hi).
    pub dg_dq: (f64, f64),
    /// Nodes in `k_phi` (1 to [`MAX_K_NODES`], geometric; 1 only when lo = hi).
    pub n_k: usize,
    /// Nodes in `dg/dq` (1 to [`MAX_G_NODES`], uniform; 1 only when lo = hi).
    pub n_g: usize,
}

impl StartGrid {
    fn check(&self) -> Result<()> {
        positive("J_theta", self.j_theta)?;
        positive("J_q", self.j_q)?;
        in_range("damping", self.damping, 0.0, f64::MAX)?;
        positive("k_phi_min", self.k_phi.0)?;
        in_range("k_phi_max", self.k_phi.1, self.k_phi.0, f64::MAX)?;
        finite("dg_dq_min", self.dg_dq.0)?;
        in_range("dg_dq_max", self.dg_dq.1, self.dg_dq.0, f64::MAX)?;
        let (k1, g1) = (self.k_phi.0 == self.k_phi.1, self.dg_dq.0 == self.dg_dq.1);
        in_range("n_k", self.n_k as f64, 1.0, MAX_K_NODES as f64)?;
        in_range("n_g", self.n_g as f64, 1.0, MAX_G_NODES as f64)?;
        for (name, n, single) in [("n_k", self.n_k, k1), ("n_g", self.n_g, g1)] {
            if (n == 1) != single {
                return Err(VsaError::Invalid {
                    name,
                    value: n as f64,
                    valid: "1 exactly when the range is a single value",
                });
            }
        }
        Ok(())
    }

    /// The node plant `(i, j)`: `k_phi` node i, `dg/dq` node j.
    fn plant(&self, i: usize, j: usize) -> Result<LinearPlant> {
        let (klo, khi) = self.k_phi;
        let k = if self.n_k == 1 {
            klo
        } else {
            // the last node exactly at hi (no rounding past the range)
            let t = i as f64 / (self.n_k - 1) as f64;
            if i + 1 == self.n_k {
                khi
            } else {
                klo * (khi / klo).powf(t)
            }
        };
        let (glo, ghi) = self.dg_dq;
        let g = if self.n_g == 1 {
            glo
        } else if j + 1 == self.n_g {
            ghi
        } else {
            glo + (ghi - glo) * j as f64 / (self.n_g - 1) as f64
        };
        LinearPlant::with_damping(self.j_theta, self.j_q, k, g, self.damping)
    }
}

/// The table: per node its gains (inside the scheduler's bounds) and the same gains in the
/// node's natural scales.
#[derive(Clone, Debug, PartialEq)]
pub struct StartTable {
    grid: StartGrid,
    /// `ln k_lo` and the node spacing in `ln k_phi` (0 with one node).
    ln_k_lo: f64,
    ln_k_step: f64,
    /// the node spacing in `dg/dq` (0 with one node).
    g_step: f64,
    /// node (i, j) at `i * n_g + j`
    gains: Vec<Gains>,
    scaled: Vec<[f64; 4]>,
    /// the cost (14) of the node's gains at the node
    cost: Vec<f64>,
}

impl StartTable {
    /// Runs the unbounded optimiser of `sched` (its bounds, `max_iter`, no warm start) at
    /// every node of `grid`, with the pole targets `targets_at(node plant)` (the robust
    /// design's floor depends on the plant).
    pub(super) fn build(
        sched: &GainScheduler,
        grid: StartGrid,
        targets_at: &dyn Fn(&LinearPlant) -> PoleTargets,
    ) -> Result<Self> {
        grid.check()?;
        let mut node = GainScheduler {
            budget: Budget::Unbounded,
            warm: None,
            table: None,
            ..sched.clone()
        };
        let n = grid.n_k * grid.n_g;
        let (mut gains, mut scaled) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut cost = Vec::with_capacity(n);
        for i in 0..grid.n_k {
            for j in 0..grid.n_g {
                let plant = grid.plant(i, j)?;
                node.targets = targets_at(&plant);
                let out = node.schedule_free_unbounded(&plant, true);
                let (g, s) = (out.gains, scales(&plant));
                gains.push(g);
                cost.push(out.cost);
                scaled.push([g.kp / s[0], g.kd / s[1], g.kt / s[2], g.ks / s[3]]);
            }
        }
        let (klo, khi) = grid.k_phi;
        let ln_k_step = if grid.n_k > 1 {
            (khi / klo).ln() / (grid.n_k - 1) as f64
        } else {
            0.0
        };
        let g_step = if grid.n_g > 1 {
            (grid.dg_dq.1 - grid.dg_dq.0) / (grid.n_g - 1) as f64
        } else {
            0.0
        };
        Ok(Self {
            grid,
            ln_k_lo: klo.ln(),
            ln_k_step,
            g_step,
            gains,
            scaled,
            cost,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &StartGrid {
        &self.grid
    }

    /// The node plant and its gains, node `(i, j)` (`k_phi` node i, `dg/dq` node j).
    pub fn node(&self, i: usize, j: usize) -> Option<(LinearPlant, Gains)> {
        if i >= self.grid.n_k || j >= self.grid.n_g {
            return None;
        }
        Some((
            self.grid.plant(i, j).ok()?,
            self.gains[i * self.grid.n_g + j],
        ))
    }

    /// The starts for `plant`, in its own natural scales: the bilinear interpolation (in
    /// `ln k_phi` and `dg/dq`) of the four nodes around it, and the two nodes just below and
    /// above its `k_phi` at the `dg/dq` node nearest to it (clamped into the grid); and the
    /// largest cost (14) of the four nodes at their own plants. `None` when the plant's
    /// inertias or damping are not the grid's (a table for another joint).
    #[inline]
    pub(super) fn starts(&self, plant: &LinearPlant, sc: &[f64; 4]) -> Option<([Gains; 3], f64)> {
        let gr = &self.grid;
        if plant.j_theta().to_bits() != gr.j_theta.to_bits()
            || plant.j_q().to_bits() != gr.j_q.to_bits()
            || plant.damping().to_bits() != gr.damping.to_bits()
        {
            return None;
        }
        let (i0, t) = if gr.n_k > 1 {
            let u = (plant.k_phi().ln() - self.ln_k_lo) / self.ln_k_step;
            // (NaN, not possible for a valid plant, takes the first node)
            let i0 = (u.max(0.0) as usize).min(gr.n_k - 2);
            (i0, (u - i0 as f64).clamp(0.0, 1.0))
        } else {
            (0, 0.0)
        };
        let i1 = (i0 + 1).min(gr.n_k - 1);
        let (j0, tg) = if gr.n_g > 1 {
            let v = (plant.dg_dq() - gr.dg_dq.0) / self.g_step;
            let j0 = (v.max(0.0) as usize).min(gr.n_g - 2);
            (j0, (v - j0 as f64).clamp(0.0, 1.0))
        } else {
            (0, 0.0)
        };
        let j1 = (j0 + 1).min(gr.n_g - 1);
        let j = if tg < 0.5 { j0 } else { j1 };
        let x = |i: usize, j: usize| &self.scaled[i * gr.n_g + j];
        let (a, b) = (x(i0, j), x(i1, j));
        let g = |x: [f64; 4]| Gains {
            kp: x[0] * sc[0],
            kd: x[1] * sc[1],
            kt: x[2] * sc[2],
            ks: x[3] * sc[3],
        };
        // bilinear in (ln k_phi, dg/dq)
        let (w00, w10) = ((1.0 - t) * (1.0 - tg), t * (1.0 - tg));
        let (w01, w11) = ((1.0 - t) * tg, t * tg);
        let (x00, x10, x01, x11) = (x(i0, j0), x(i1, j0), x(i0, j1), x(i1, j1));
        let lerp =
            core::array::from_fn(|k| w00 * x00[k] + w10 * x10[k] + w01 * x01[k] + w11 * x11[k]);
        let c = |i: usize, j: usize| self.cost[i * gr.n_g + j];
        let node_cost = c(i0, j0).max(c(i1, j0)).max(c(i0, j1)).max(c(i1, j1));
        Some(([g(lerp), g(*a), g(*b)], node_cost))
    }
}
