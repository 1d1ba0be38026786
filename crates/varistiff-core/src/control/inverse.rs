//! Local inverses of an elastic element used by the controller until the shared
//! `preset` module is merged (swap these three functions for `crate::preset`'s):
//! deflection for a torque at a preset, the feasible stiffness range at a torque, and the
//! preset giving a stiffness at a torque. All allocation-free with fixed iteration budgets.

use crate::elastic::ElasticElement;
use crate::error::{finite, Result, VsaError};

const NEWTON_ITERS: u32 = 60;
const BISECT_ITERS: u32 = 80;

/// Deflection `phi` (rad) with `tau(phi, sigma) = tau` (N m): safeguarded Newton (bisection
/// fallback) on `[-phi_max, phi_max]`, where tau is increasing (k_phi > 0).
pub fn deflection_for_torque(element: &ElasticElement, tau: f64, sigma: f64) -> Result<f64> {
    finite("tau", tau)?;
    let (lo_s, hi_s) = element.sigma_range();
    crate::error::in_range("sigma", sigma, lo_s, hi_s)?;
    let pm = element.phi_max(sigma);
    let (mut a, mut b) = (-pm, pm);
    let (ta, tb) = (element.eval(a, sigma).tau, element.eval(b, sigma).tau);
    if !(tau >= ta && tau <= tb) {
        return Err(VsaError::InfeasibleTorque {
            torque: tau,
            tau_min: ta,
            tau_max: tb,
        });
    }
    let mut phi = 0.0;
    for _ in 0..NEWTON_ITERS {
        let e = element.eval(phi, sigma);
        let r = e.tau - tau;
        if r.abs() <= 1e-13 * (1.0 + tau.abs()) {
            return Ok(phi);
        }
        if r > 0.0 {
            b = phi;
        } else {
            a = phi;
        }
        let mut next = phi - r / e.k_phi;
        if !(next > a && next < b) {
            next = 0.5 * (a + b);
        }
        phi = next;
        if b - a < 1e-15 {
            return Ok(phi);
        }
    }
    let r = element.eval(phi, sigma).tau - tau;
    if r.abs() <= 1e-9 * (1.0 + tau.abs()) {
        Ok(phi)
    } else {
        Err(VsaError::NoConvergence {
            what: "deflection_for_torque",
            iterations: NEWTON_ITERS,
            residual: r,
        })
    }
}

/// Stiffness at torque `tau` and preset `sigma` (N m/rad), `None` when `tau` is not
/// reachable at `sigma`.
fn stiffness_at(element: &ElasticElement, tau: f64, sigma: f64) -> Option<f64> {
    let phi = deflection_for_torque(element, tau, sigma).ok()?;
    Some(element.eval(phi, sigma).k_phi)
}

/// Feasible stiffness interval `[k_min, k_max]` (N m/rad) at torque `tau`: the stiffness at
/// the two ends of the sigma range (k_phi at fixed torque is monotone in sigma for the
/// built-in elements). A preset end where `tau` is unreachable is replaced by the sigma
/// bisected towards the reachable limit.
pub fn stiffness_range_at_torque(element: &ElasticElement, tau: f64) -> Result<(f64, f64)> {
    finite("tau", tau)?;
    let (lo, hi) = element.sigma_range();
    let (kl, kh) = (
        stiffness_at(element, tau, lo),
        stiffness_at(element, tau, hi),
    );
    match (kl, kh) {
        (Some(a), Some(b)) => Ok((a.min(b), a.max(b))),
        (None, None) => Err(VsaError::InfeasibleTorque {
            torque: tau,
            tau_min: f64::NAN,
            tau_max: f64::NAN,
        }),
        (Some(a), None) | (None, Some(a)) => {
            // Find the reachable limit by bisection on sigma.
            let (mut good, mut bad) = if kl.is_some() { (lo, hi) } else { (hi, lo) };
            for _ in 0..BISECT_ITERS {
                let m = 0.5 * (good + bad);
                if stiffness_at(element, tau, m).is_some() {
                    good = m;
                } else {
                    bad = m;
                }
            }
            let b = stiffness_at(element, tau, good).unwrap_or(a);
            Ok((a.min(b), a.max(b)))
        }
    }
}

/// Preset `(sigma, phi)` realising stiffness `k_d` (N m/rad) at torque `tau` (N m):
/// bisection on sigma over the reachable part of the range.
pub fn preset_for_stiffness(element: &ElasticElement, tau: f64, k_d: f64) -> Result<(f64, f64)> {
    finite("k_d", k_d)?;
    let (kmin, kmax) = stiffness_range_at_torque(element, tau)?;
    let tol = 1e-9 * kmax.abs().max(1.0);
    if !(k_d >= kmin - tol && k_d <= kmax + tol) {
        return Err(VsaError::InfeasibleStiffness {
            torque: tau,
            stiffness: k_d,
            k_min: kmin,
            k_max: kmax,
        });
    }
    let (lo, hi) = element.sigma_range();
    if lo == hi {
        let phi = deflection_for_torque(element, tau, lo)?;
        return Ok((lo, phi));
    }
    let stiff = element.sigma_stiffest();
    let (mut soft_s, mut stiff_s) = if stiff == hi { (lo, hi) } else { (hi, lo) };
    // Move the soft end inside the reachable part if needed.
    if stiffness_at(element, tau, soft_s).is_none() {
        let mut bad = soft_s;
        let mut good = stiff_s;
        for _ in 0..BISECT_ITERS {
            let m = 0.5 * (good + bad);
            if stiffness_at(element, tau, m).is_some() {
                good = m;
            } else {
                bad = m;
            }
        }
        soft_s = good;
    }
    for _ in 0..BISECT_ITERS {
        let m = 0.5 * (soft_s + stiff_s);
        match stiffness_at(element, tau, m) {
            Some(k) if k < k_d => soft_s = m,
            Some(_) => stiff_s = m,
            None => soft_s = m,
        }
    }
    let sigma = 0.5 * (soft_s + stiff_s);
    let phi = deflection_for_torque(element, tau, sigma)?;
    Ok((sigma, phi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;

    #[test]
    fn round_trips_on_builtin_elements() {
        for joint in [catalog::vs_joint().unwrap(), catalog::qa_joint().unwrap()] {
            let el = joint.element();
            let sigma = el.sigma_from_fraction(0.6).unwrap();
            for &tau in &[-3.0, -0.5, 0.0, 0.7, 4.0] {
                let phi = deflection_for_torque(el, tau, sigma).unwrap();
                assert!((el.eval(phi, sigma).tau - tau).abs() < 1e-9);
                let (kmin, kmax) = stiffness_range_at_torque(el, tau).unwrap();
                assert!(kmin < kmax);
                let kd = kmin + 0.3 * (kmax - kmin);
                let (s, p) = preset_for_stiffness(el, tau, kd).unwrap();
                let e = el.eval(p, s);
                assert!((e.tau - tau).abs() < 1e-8);
                assert!((e.k_phi - kd).abs() < 1e-6 * kd, "{} vs {kd}", e.k_phi);
                assert!(matches!(
                    preset_for_stiffness(el, tau, 2.0 * kmax),
                    Err(VsaError::InfeasibleStiffness { .. })
                ));
            }
            assert!(matches!(
                deflection_for_torque(el, 1e6, sigma),
                Err(VsaError::InfeasibleTorque { .. })
            ));
            assert!(deflection_for_torque(el, f64::NAN, sigma).is_err());
        }
    }
}
