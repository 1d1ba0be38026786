//! The robust design of controller (12) (docs/control.md, Sec. 9; issue 14): the paper's
//! damping design (14) with two additions that the robustness study showed to matter.
//!
//! 0. **Faster targets.** Ratios [`ROBUST_RATIOS`] instead of the paper's (0.7, 1.2).
//! 1. **Bandwidth floor.** The paper's targets scale with the link frequency
//!    `w_ref = sqrt((k_phi + gamma)/J_q)`, so at a soft preset every gain falls with the
//!    stiffness and Coulomb friction dominates (docs/robustness.md, per-source table). The
//!    pole frequencies are kept at or above `ratio_i * w_floor`, `w_floor` the link
//!    frequency at the stiffest preset: the targets' ratios are scaled by
//!    `max(1, w_floor / w_ref)`. At the stiffest preset this is the paper's design.
//! 2. **Integral action on the link error with anti-windup** (optional, off by default:
//!    with Coulomb friction it hunts, a stick-slip limit cycle, docs/control.md Sec. 9).
//!    Position and torque feedback
//!    alone leave a static link error `f / k_tot` under a friction torque `f` (15); with
//!    smoothed (creeping) Coulomb friction it decays only as slowly as
//!    `k_tot / (f_c / v_s)`. `tau_i = integral of k_i (q_d - q) dt` removes it, with
//!    `k_i = INTEGRAL_RATIO * w_1 * kp_static` (`w_1` the slower target frequency,
//!    `kp_static` the static stiffness from motor torque to link angle, so the integral
//!    pole sits at about `INTEGRAL_RATIO * w_1`). Anti-windup: no integration while the
//!    command saturates in the direction of the error, and `|tau_i|` is clamped to
//!    `INTEGRAL_LIMIT` of the motor torque limit.

use super::bounds::GainBounds;
use super::design::PoleTargets;
use super::linear_plant::LinearPlant;
use super::scheduler::{GainScheduler, ScheduleOutput};
use crate::controller::Gains;
use crate::error::Result;

/// Default pole-frequency ratios of the robust design: faster than the paper's
/// [`super::design::DEFAULT_RATIOS`] (0.7, 1.2). `r1 r2 = 1.35 > 1` makes ks negative (link
/// velocity feedback through the torque rate, docs/control.md Sec. 9); (0.9, 1.5) had the
/// lowest residual of the ratios tried that still settled in every case of the study.
pub const ROBUST_RATIOS: [f64; 2] = [0.9, 1.5];

/// A moderate integral pole over the slower target frequency (dimensionless): what the
/// tests and docs/control.md use for the optional integral action (off by default).
pub const INTEGRAL_RATIO: f64 = 0.25;
/// Largest integral torque as a fraction of the motor torque limit.
pub const INTEGRAL_LIMIT: f64 = 0.25;

/// Which design of the scheduled state feedback (12): the runtime choice behind the
/// front ends' `design = "robust" | "paper"` (docs/control.md, Sec. 9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Design {
    /// The paper's targets (14) at ratios of the link frequency, its gain bounds.
    #[default]
    Paper,
    /// [`ROBUST_RATIOS`], the bandwidth floor at the stiffest preset, ks free in sign.
    Robust,
}

/// The default gain bounds of the robust design: the single joint's defaults with ks free
/// in sign. The floor needs ks < 0 at soft presets (ks > 0 iff w1 w2 < w_ref^2,
/// docs/control.md Sec. 2).
pub fn robust_bounds() -> Result<GainBounds> {
    let d = GainBounds::default();
    let mut min = d.min();
    min.ks = f64::NEG_INFINITY;
    GainBounds::new(min, d.max())
}

/// The stiffness `k_phi` (N m/rad) of `el` at zero deflection at its stiffest preset: the
/// stiffness of the bandwidth floor.
pub fn stiffest_k_phi(el: &crate::elastic::ElasticElement) -> f64 {
    el.eval(0.0, el.sigma_stiffest()).k_phi
}

/// The bandwidth floor `w_floor = sqrt(k_stiff / j_q)` (rad/s) of a link of inertia `j_q`
/// (kg m^2) on a spring of stiffest stiffness `k_stiff` (N m/rad); 0 (no floor) when that
/// is not a finite number.
pub fn floor_frequency(k_stiff: f64, j_q: f64) -> f64 {
    let w = (k_stiff / j_q).sqrt();
    if w.is_finite() {
        w
    } else {
        0.0
    }
}

/// Settings of the robust design (see the module doc). `Default` is the paper's design:
/// no floor, no integral action.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobustDesign {
    /// Bandwidth floor `w_floor` (rad/s, >= 0; 0: none).
    pub w_floor: f64,
    /// Integral pole over the slower target frequency (dimensionless, >= 0; 0: none).
    pub integral_ratio: f64,
}

impl RobustDesign {
    /// True when this is the paper's design (nothing added).
    pub fn is_paper(&self) -> bool {
        !(self.w_floor > 0.0) && !(self.integral_ratio > 0.0)
    }

    /// The scale `max(1, w_floor / w_ref)` of the targets' frequency ratios on `plant`.
    pub fn ratio_scale(&self, plant: &LinearPlant) -> f64 {
        let w = plant.reference_frequency();
        if self.w_floor > w && w > 0.0 {
            self.w_floor / w
        } else {
            1.0
        }
    }

    /// `targets` with the bandwidth floor applied on `plant` (unchanged above the floor).
    pub fn floored(&self, targets: &PoleTargets, plant: &LinearPlant) -> PoleTargets {
        let s = self.ratio_scale(plant);
        if s == 1.0 {
            return *targets;
        }
        let r = targets.ratio();
        PoleTargets::new(targets.xi(), [r[0] * s, r[1] * s]).unwrap_or(*targets)
    }

    /// One scheduling step of `scheduler` on `plant` (with the total stiffness `k_tot` when
    /// given, (15)-(16)) on its targets floored for this step, which are restored after it;
    /// returns the output and the floored targets (the integral gain's). The paper's design
    /// ([`RobustDesign::default`]) leaves the targets untouched.
    #[inline]
    pub fn schedule(
        &self,
        scheduler: &mut GainScheduler,
        plant: &LinearPlant,
        k_tot: Option<f64>,
    ) -> Result<(ScheduleOutput, PoleTargets)> {
        let base = *scheduler.targets();
        let targets = self.floored(&base, plant);
        scheduler.set_targets(targets);
        let out = match k_tot {
            Some(k) => scheduler.schedule_with_stiffness(plant, k),
            None => scheduler.schedule(plant),
        };
        scheduler.set_targets(base);
        Ok((out?, targets))
    }

    /// The integral gain `k_i` (N m/(rad s)) for gains `g` on `plant` with the floored
    /// targets `targets`: 0 when integral action is off or the static stiffness is not
    /// positive.
    pub fn integral_gain(&self, g: &Gains, plant: &LinearPlant, targets: &PoleTargets) -> f64 {
        if !(self.integral_ratio > 0.0) {
            return 0.0;
        }
        let (k, gm) = (plant.k_phi(), plant.dg_dq());
        // Static gain from a motor torque to the link angle under (12), linearised (8)-(9):
        // kp (dtheta) + (1 + kt) dtau = d with dtau = gamma dq, dtheta = dq + dtau / k.
        let kp_static = g.kp * (1.0 + gm / k) + (1.0 + g.kt) * gm;
        let w1 = targets.ratio()[0].min(targets.ratio()[1]) * plant.reference_frequency();
        let ki = self.integral_ratio * w1 * kp_static;
        if ki.is_finite() && ki > 0.0 {
            ki
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::design::{closed_loop_polynomial, design_gains};
    use crate::control::poles::{quartic_roots, sorted_damping};

    #[test]
    fn the_floor_keeps_the_target_damping_and_raises_the_poles() {
        let plant = LinearPlant::new(0.5, 0.5, 28.0, 0.0).unwrap();
        let w_floor = (240.0f64 / 0.5).sqrt();
        let d = RobustDesign {
            w_floor,
            integral_ratio: 0.0,
        };
        let t = d.floored(&PoleTargets::default(), &plant);
        let g = design_gains(&plant, &t).unwrap();
        let c = closed_loop_polynomial(&plant, &g);
        let p = quartic_roots(c, plant.reference_frequency()).unwrap();
        for xi in sorted_damping(&p) {
            assert!((xi - core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{xi}");
        }
        let slowest = p.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
        assert!(
            (slowest - 0.7 * w_floor).abs() < 1e-6 * w_floor,
            "{slowest}"
        );
        // above the floor: the paper's targets unchanged
        let stiff = LinearPlant::new(0.5, 0.5, 400.0, 0.0).unwrap();
        assert_eq!(
            d.floored(&PoleTargets::default(), &stiff),
            PoleTargets::default()
        );
        assert!(RobustDesign::default().is_paper() && !d.is_paper());
    }

    #[test]
    fn integral_gain_scales_with_the_static_stiffness() {
        let plant = LinearPlant::new(0.5, 0.5, 100.0, 0.0).unwrap();
        let g = Gains {
            kp: 50.0,
            kd: 1.0,
            kt: 0.5,
            ks: 0.0,
        };
        let d = RobustDesign {
            w_floor: 0.0,
            integral_ratio: 0.25,
        };
        let t = PoleTargets::default();
        let w1 = 0.7 * plant.reference_frequency();
        assert!((d.integral_gain(&g, &plant, &t) - 0.25 * w1 * 50.0).abs() < 1e-9);
        assert_eq!(RobustDesign::default().integral_gain(&g, &plant, &t), 0.0);
    }
}
