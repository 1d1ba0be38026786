//! Closed-loop characteristic polynomial of (8)-(9) under controller (12) and its exact,
//! closed-form pole placement.
//!
//! Linearising (12) with `tau = k_phi (theta - q)` and `taudot = k_phi (thetadot - qdot)`
//! gives the state feedback `u = -(kp + kt K) th - (kd + ks K) thd + kt K q + ks K qd`
//! (K = k_phi, gamma = dg/dq, d = spring damping). Eliminating the states:
//!
//! ```text
//! det(s) = J_theta J_q s^4
//!        + [J_theta d + J_q (kd + K ks + d)] s^3
//!        + [J_theta (K + gamma) + d kd + J_q (kp + K (1 + kt))] s^2
//!        + [(K + gamma) kd + K gamma ks + d gamma + d kp] s
//!        + [(K + gamma) kp + K gamma (1 + kt)]
//! ```
//!
//! (for d = 0 the lead's cross-check form). It is affine in the gains; the pairs (kp, kt)
//! and (kd, ks) decouple into two 2x2 solves (coupled through d only, solved exactly).

use super::linear_plant::LinearPlant;
use crate::controller::Gains;
use crate::error::{in_range, positive, Result, VsaError};

/// Target closed-loop dynamics: two second-order pole pairs with damping `xi[i]` at
/// frequency `ratio[i] * w_ref`, `w_ref` = [`LinearPlant::reference_frequency`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoleTargets {
    xi: [f64; 2],
    ratio: [f64; 2],
}

/// Default damping of both pairs, 1/sqrt(2) as in (14).
pub const DEFAULT_XI: f64 = core::f64::consts::FRAC_1_SQRT_2;
/// Default frequency ratios of the two pairs relative to the link frequency. Their product
/// 0.84 < 1 keeps ks > 0 and kd > 0 for every plant without gravity (see docs/control.md).
pub const DEFAULT_RATIOS: [f64; 2] = [0.7, 1.2];

impl Default for PoleTargets {
    fn default() -> Self {
        Self {
            xi: [DEFAULT_XI; 2],
            ratio: DEFAULT_RATIOS,
        }
    }
}

impl PoleTargets {
    /// `xi`: damping of each pair (dimensionless, in (0, 10]); `ratio`: frequency of each
    /// pair over the reference frequency (dimensionless, in [1e-3, 1e3]).
    pub fn new(xi: [f64; 2], ratio: [f64; 2]) -> Result<Self> {
        for (name, x) in [("xi_1", xi[0]), ("xi_2", xi[1])] {
            positive(name, x)?;
            in_range(name, x, 0.0, 10.0)?;
        }
        for (name, r) in [("ratio_1", ratio[0]), ("ratio_2", ratio[1])] {
            in_range(name, r, 1e-3, 1e3)?;
        }
        Ok(Self { xi, ratio })
    }
    /// Damping ratios of the two pairs.
    pub fn xi(&self) -> [f64; 2] {
        self.xi
    }
    /// Frequency ratios of the two pairs.
    pub fn ratio(&self) -> [f64; 2] {
        self.ratio
    }
    /// The four target damping ratios, sorted ascending (one per pole).
    pub fn sorted_xi(&self) -> [f64; 4] {
        let mut v = [self.xi[0], self.xi[0], self.xi[1], self.xi[1]];
        super::poles::sort4(&mut v);
        v
    }
}

/// Monic target polynomial `[c0, c1, c2, c3]` of `(s^2 + 2 xi1 w1 s + w1^2)(s^2 + 2 xi2 w2 s + w2^2)`.
pub fn target_polynomial(xi: [f64; 2], w: [f64; 2]) -> [f64; 4] {
    let (a1, a0) = (2.0 * xi[0] * w[0], w[0] * w[0]);
    let (b1, b0) = (2.0 * xi[1] * w[1], w[1] * w[1]);
    [a0 * b0, a1 * b0 + a0 * b1, a0 + b0 + a1 * b1, a1 + b1]
}

/// Monic closed-loop characteristic polynomial `[c0, c1, c2, c3]` (leading 1 implied) of
/// (8)-(9) under (12) with gains `g` (formula in the module doc).
pub fn closed_loop_polynomial(plant: &LinearPlant, g: &Gains) -> [f64; 4] {
    let (jt, jq, k, gm, d) = plant.parts();
    let p = jt * jq;
    let p3 = jt * d + jq * (g.kd + k * g.ks + d);
    let p2 = jt * (k + gm) + d * g.kd + jq * (g.kp + k * (1.0 + g.kt));
    let p1 = (k + gm) * g.kd + k * gm * g.ks + d * gm + d * g.kp;
    let p0 = (k + gm) * g.kp + k * gm * (1.0 + g.kt);
    [p0 / p, p1 / p, p2 / p, p3 / p]
}

/// Gains that give the monic closed-loop polynomial `c = [c0, c1, c2, c3]` exactly.
/// Errors only in the degenerate case `1 + gamma d^2 / (J_q K^2) ~ 0`.
pub fn gains_for_polynomial(plant: &LinearPlant, c: [f64; 4]) -> Result<Gains> {
    let (jt, jq, k, gm, d) = plant.parts();
    let p = jt * jq;
    let r0 = p * c[0] - k * gm;
    let r1 = p * c[1] - d * gm;
    let r2 = p * c[2] - jt * (k + gm) - jq * k;
    let s3 = (p * c[3] - jt * d) / jq - d;
    // (kp, kt) pair: kp = a0 + a1 kd; (kd, ks) pair: kd = b0 + b1 kp.
    let a0 = (jq * r0 - gm * r2) / (jq * k);
    let a1 = gm * d / (jq * k);
    let b0 = (r1 - gm * s3) / k;
    let b1 = -d / k;
    let den = 1.0 - a1 * b1;
    if !(den.abs() > 1e-12) {
        return Err(VsaError::Invalid {
            name: "damping",
            value: d,
            valid: "the design is singular: 1 + gamma d^2 / (J_q k_phi^2) must not vanish",
        });
    }
    let kd = (b0 + b1 * a0) / den;
    let kp = a0 + a1 * kd;
    let ks = (s3 - kd) / k;
    let kt = ((r2 - d * kd) / jq - kp) / k;
    let g = Gains { kp, kd, kt, ks };
    if [kp, kd, kt, ks].iter().all(|v| v.is_finite()) {
        Ok(g)
    } else {
        Err(VsaError::NonFinite {
            name: "gains",
            value: kp + kd + kt + ks,
        })
    }
}

/// The closed-form design: both pairs of `targets` placed exactly, frequencies
/// `ratio * w_ref`.
pub fn design_gains(plant: &LinearPlant, targets: &PoleTargets) -> Result<Gains> {
    let w = plant.reference_frequency();
    let r = targets.ratio();
    gains_for_polynomial(plant, target_polynomial(targets.xi(), [r[0] * w, r[1] * w]))
}

/// Total static stiffness (15) of the joint under (12): `kp k_phi / (kp + (kt + 1) k_phi)`
/// (N m/rad), without gravity. Returns 0 for kp = 0.
pub fn total_stiffness(k_phi: f64, g: &Gains) -> f64 {
    let den = g.kp + (g.kt + 1.0) * k_phi;
    if den == 0.0 {
        0.0
    } else {
        g.kp * k_phi / den
    }
}

/// The motor position gain (16) realising the total stiffness `k_tot` for given `kt`:
/// `kp = k_phi k_tot (kt + 1) / (k_phi - k_tot)` (N m/rad); needs `0 <= k_tot < k_phi`.
pub fn kp_for_total_stiffness(k_phi: f64, k_tot: f64, kt: f64) -> Result<f64> {
    positive("k_phi", k_phi)?;
    in_range("k_tot", k_tot, 0.0, k_phi)?;
    if k_tot >= k_phi {
        return Err(VsaError::OutOfRange {
            name: "k_tot",
            value: k_tot,
            min: 0.0,
            max: k_phi,
        });
    }
    Ok(stiffness_link(k_phi, k_tot) * (kt + 1.0))
}

/// `c = k_phi k_tot / (k_phi - k_tot)`: (16) written as `kp = c (1 + kt)`.
#[inline]
pub(crate) fn stiffness_link(k_phi: f64, k_tot: f64) -> f64 {
    k_phi * k_tot / (k_phi - k_tot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_matches_lead_cross_check_without_damping() {
        let plant = LinearPlant::new(0.3, 0.6, 50.0, 3.0).unwrap();
        let g = Gains {
            kp: 20.0,
            kd: 1.5,
            kt: 0.4,
            ks: 0.02,
        };
        let c = closed_loop_polynomial(&plant, &g);
        let (jt, jq, k, gm) = (0.3, 0.6, 50.0, 3.0);
        let p = jt * jq;
        let lead = [
            ((k + gm) * g.kp + k * gm * (1.0 + g.kt)) / p,
            ((k + gm) * g.kd + k * gm * g.ks) / p,
            (jq * (g.kp + k * (1.0 + g.kt)) + jt * (k + gm)) / p,
            jq * (g.kd + k * g.ks) / p,
        ];
        for i in 0..4 {
            assert!((c[i] - lead[i]).abs() < 1e-12 * lead[i].abs().max(1.0));
        }
    }

    #[test]
    fn round_trip_polynomial_gains_with_damping() {
        let plant = LinearPlant::with_damping(0.3, 0.6, 80.0, -4.0, 0.7).unwrap();
        let want = target_polynomial([0.5, 0.8], [5.0, 13.0]);
        let g = gains_for_polynomial(&plant, want).unwrap();
        let got = closed_loop_polynomial(&plant, &g);
        for i in 0..4 {
            assert!((got[i] - want[i]).abs() < 1e-9 * want[i].abs().max(1.0));
        }
    }

    #[test]
    fn gamma_zero_equal_pairs_match_hand_formulas() {
        // gamma = 0, both pairs at w = r sqrt(K/J_q): ks > 0 iff r < 1, ks = 0 at r = 1.
        for &(r, sign) in &[(0.8, 1.0), (1.0, 0.0), (1.3, -1.0)] {
            let plant = LinearPlant::new(0.5, 0.5, 100.0, 0.0).unwrap();
            let t = PoleTargets::new([DEFAULT_XI; 2], [r, r]).unwrap();
            let g = design_gains(&plant, &t).unwrap();
            if sign == 0.0 {
                assert!(g.ks.abs() < 1e-12);
            } else {
                assert!(g.ks * sign > 0.0);
            }
            // kt = (J_theta/J_q)(4 r^2 - r^4 - 1) - 1 for xi^2 = 1/2 (J_theta = J_q here)
            let kt = 4.0 * r * r - r.powi(4) - 2.0;
            assert!((g.kt - kt).abs() < 1e-9);
        }
    }

    #[test]
    fn stiffness_formulas_are_inverse() {
        let kt = 0.3;
        let kp = kp_for_total_stiffness(200.0, 50.0, kt).unwrap();
        let g = Gains {
            kp,
            kd: 0.0,
            kt,
            ks: 0.0,
        };
        assert!((total_stiffness(200.0, &g) - 50.0).abs() < 1e-10);
        assert!(kp_for_total_stiffness(200.0, 200.0, kt).is_err());
        assert!(kp_for_total_stiffness(200.0, -1.0, kt).is_err());
        assert!(PoleTargets::new([0.0, 0.7], [1.0, 1.0]).is_err());
        assert!(PoleTargets::new([0.7, 0.7], [1.0, f64::NAN]).is_err());
    }
}
