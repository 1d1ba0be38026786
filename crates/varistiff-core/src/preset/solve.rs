//! Stiffness and position preset (paper Sec. IV-A, Figs. 8, 9, 11 and Appendix): the
//! adjuster position sigma_d and deflection phi_d that realise a desired torque tau_d and a
//! desired instantaneous stiffness k_d.
//!
//! QA-Joint, closed form derived from (19)-(20): with E = e^{-b sigma},
//! tau = 2aE sinh(b phi) and k = 2abE cosh(b phi), so k^2 - b^2 tau^2 = (2abE)^2 and
//!
//!   sigma = -(1/b) ln( sqrt(k^2 - b^2 tau^2) / (2ab) ),   tanh(b phi) = b tau / k.
//!
//! The printed (22), phi = atanh(k/(b tau))/b, has the argument inverted (|k/(b tau)| > 1,
//! so it has no real value), and the printed (23), sigma = -(1/b) ln(tau / (a(e^{b phi} -
//! e^{-b phi}))), is 0/0 at tau = 0; the form above is regular at tau = 0. phi is then
//! computed as asinh(tau e^{b sigma}/(2a))/b, which reproduces tau to rounding.
//!
//! Other elements: bracketed root finding (Brent) on sigma of k_phi(phi(tau_d, sigma), sigma)
//! - k_d, bracketed by the scan of [`super::range`] (which handles a non-monotone k(sigma)).

use super::deflection::{deflection_unchecked, EDGE_TOL};
use super::range::{qa_sigma_limit, scan, stiffness_at, stiffness_range_at_torque, Scan};
use super::roots::brent;
use crate::elastic::ElasticElement;
use crate::error::{finite, positive, Result, VsaError};

/// A preset: adjuster position `sigma` (element's sigma unit) and deflection `phi` (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Stiffness adjuster position sigma_d.
    pub sigma: f64,
    /// Spring deflection phi_d = theta_d - q_d (rad), to be used in (18).
    pub phi: f64,
}

/// Relative tolerance on the stiffness of a linear spring (its only feasible value).
pub const LINEAR_STIFFNESS_TOL: f64 = 1e-9;

/// sigma_d, phi_d with tau(phi_d, sigma_d) = `tau_d` (N m) and k_phi(phi_d, sigma_d) = `k_d`
/// (N m/rad, > 0), sigma_d in the adjuster range, |phi_d| <= phi_max(sigma_d).
///
/// Errors: non-finite `tau_d` ("tau_d"); `k_d` not finite or not > 0 ("k_d"); a torque no
/// preset can carry ([`VsaError::InfeasibleTorque`]); a stiffness outside the feasible
/// interval at `tau_d` ([`VsaError::InfeasibleStiffness`] with that interval). For a linear
/// spring the feasible interval is `[k, k]`, accepted to a relative [`LINEAR_STIFFNESS_TOL`].
pub fn solve_preset(element: &ElasticElement, tau_d: f64, k_d: f64) -> Result<Preset> {
    finite("tau_d", tau_d)?;
    positive("k_d", k_d)?;
    let infeasible = |k_min, k_max| infeasible_stiffness(tau_d, k_d, k_min, k_max);
    let (lo, hi) = element.sigma_range();
    match element {
        ElasticElement::Linear(e) => {
            let k = e.k();
            let phi = deflection_unchecked(element, tau_d, 0.0)?;
            if (k_d - k).abs() > LINEAR_STIFFNESS_TOL * k {
                return Err(infeasible(k, k));
            }
            Ok(Preset { sigma: 0.0, phi })
        }
        ElasticElement::QuasiAntagonistic(e) => {
            let (a, b) = (e.a(), e.b());
            let s_top = qa_sigma_limit(element, tau_d, lo, hi)?;
            let bt = b * tau_d;
            let d2 = (k_d - bt) * (k_d + bt);
            let sigma = if d2 > 0.0 {
                -(d2.sqrt() / (2.0 * a * b)).ln() / b
            } else {
                f64::INFINITY
            };
            let tol = EDGE_TOL * (hi - lo);
            if sigma.is_nan() || sigma < lo - tol || sigma > s_top + tol {
                let (k_min, k_max) = stiffness_range_at_torque(element, tau_d)?;
                return Err(infeasible(k_min, k_max));
            }
            let sigma = sigma.clamp(lo, s_top);
            let phi = deflection_unchecked(element, tau_d, sigma)?;
            Ok(Preset { sigma, phi })
        }
        _ => from_scan(element, &scan(element, tau_d)?, tau_d, k_d),
    }
}

/// [`solve_preset`] with the stiffness chosen from the interval feasible at `tau_d`:
/// k_d = `pick(k_min, k_max)`. The same result as [`stiffness_range_at_torque`] then
/// [`solve_preset`], with one scan of the sigma range instead of two: the total-stiffness
/// preset (15)-(17) runs this every control step, per joint.
pub(crate) fn solve_preset_in_range(
    element: &ElasticElement,
    tau_d: f64,
    pick: impl FnOnce(f64, f64) -> Result<f64>,
) -> Result<Preset> {
    if matches!(
        element,
        ElasticElement::Linear(_) | ElasticElement::QuasiAntagonistic(_)
    ) {
        // closed forms: no scan to share
        let (k_min, k_max) = stiffness_range_at_torque(element, tau_d)?;
        return solve_preset(element, tau_d, pick(k_min, k_max)?);
    }
    finite("tau", tau_d)?;
    let sc = scan(element, tau_d)?;
    if sc.nodes().is_empty() {
        return Err(infeasible_torque(element, tau_d));
    }
    let (k_min, k_max) = sc.k_range();
    let k_d = pick(k_min, k_max)?;
    positive("k_d", k_d)?;
    from_scan(element, &sc, tau_d, k_d)
}

fn infeasible_stiffness(tau_d: f64, k_d: f64, k_min: f64, k_max: f64) -> VsaError {
    VsaError::InfeasibleStiffness {
        torque: tau_d,
        stiffness: k_d,
        k_min,
        k_max,
    }
}

fn infeasible_torque(element: &ElasticElement, tau_d: f64) -> VsaError {
    let (t_lo, t_hi) = super::range::torque_limits(element);
    VsaError::InfeasibleTorque {
        torque: tau_d,
        tau_min: t_lo,
        tau_max: t_hi,
    }
}

/// The generic solve on a scan of the sigma range at `tau_d`.
fn from_scan(element: &ElasticElement, sc: &Scan, tau_d: f64, k_d: f64) -> Result<Preset> {
    let nodes = sc.nodes();
    if nodes.is_empty() {
        return Err(infeasible_torque(element, tau_d));
    }
    let (k_min, k_max) = sc.k_range();
    let tol = EDGE_TOL * k_max.abs();
    if k_d < k_min - tol || k_d > k_max + tol {
        return Err(infeasible_stiffness(tau_d, k_d, k_min, k_max));
    }
    let (lo, hi) = element.sigma_range();
    let xtol = 1e-15 * (hi - lo).max(lo.abs()).max(hi.abs());
    let mut nearest = nodes[0];
    for (i, n) in nodes.iter().enumerate() {
        if (n.k - k_d).abs() < (nearest.k - k_d).abs() {
            nearest = *n;
        }
        if n.k == k_d {
            return finish(element, tau_d, n.sigma);
        }
        let Some(next) = nodes.get(i + 1) else { break };
        if next.seg != n.seg {
            continue;
        }
        let (ga, gb) = (n.k - k_d, next.k - k_d);
        if ga.signum() != gb.signum() {
            let sigma = brent(
                |s| Ok(stiffness_at(element, tau_d, s)? - k_d),
                n.sigma,
                next.sigma,
                ga,
                gb,
                xtol,
                "solve_preset",
            )?;
            return finish(element, tau_d, sigma);
        }
    }
    // k_d within rounding of an extreme node: take that node.
    finish(element, tau_d, nearest.sigma)
}

fn finish(element: &ElasticElement, tau_d: f64, sigma: f64) -> Result<Preset> {
    // sigma comes from the scan's feasible set: clamp to the deflection limit at the edge.
    let m = element.phi_max(sigma);
    let phi = match deflection_unchecked(element, tau_d, sigma) {
        Ok(phi) => phi,
        Err(VsaError::InfeasibleTorque { .. }) => m.copysign(tau_d),
        Err(e) => return Err(e),
    };
    Ok(Preset { sigma, phi })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;
    use crate::preset::range::torque_limits;

    /// One scan serves both steps: the result, or the error, is the two-step one, bit for bit,
    /// for every catalog element over its whole torque range and beyond, at stiffness picks
    /// inside, at the ends of and outside the feasible interval.
    #[test]
    fn in_range_solve_is_range_then_solve_bit_for_bit() {
        let (mut solved, mut refused) = (0, 0);
        for name in catalog::JOINT_NAMES {
            let joint = catalog::by_name(name).unwrap().unwrap();
            let el = joint.element();
            let (t_lo, t_hi) = torque_limits(el);
            for i in 0..=40 {
                let tau = 1.1 * (t_lo + (t_hi - t_lo) * i as f64 / 40.0);
                for w in [-0.1, 0.0, 0.3, 1.0, 1.2] {
                    let pick = |a: f64, b: f64| a + w * (b - a);
                    let two_step = stiffness_range_at_torque(el, tau)
                        .and_then(|(a, b)| solve_preset(el, tau, pick(a, b)));
                    let one_scan = solve_preset_in_range(el, tau, |a, b| Ok(pick(a, b)));
                    let bits = |r: &Result<Preset>| match r {
                        Ok(p) => Ok((p.sigma.to_bits(), p.phi.to_bits())),
                        Err(e) => Err(format!("{e:?}")),
                    };
                    assert_eq!(bits(&one_scan), bits(&two_step), "{name} tau {tau} w {w}");
                    if one_scan.is_ok() {
                        solved += 1;
                    } else {
                        refused += 1;
                    }
                }
            }
        }
        // both paths are exercised: solutions and each kind of refusal
        assert!(
            solved > 500 && refused > 100,
            "{solved} solved, {refused} refused"
        );
    }
}
