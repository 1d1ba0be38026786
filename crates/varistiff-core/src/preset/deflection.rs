//! Deflection for a torque at a fixed preset: the inverse of tau(phi, sigma) in phi
//! (used with (17)-(18) of the paper to compute the desired motor position).

use super::roots::bracketed_newton;
use crate::elastic::ElasticElement;
use crate::error::{finite, in_range, Result, VsaError};

/// Relative tolerance accepted on the torque limits (rounding of the limit itself).
pub(crate) const EDGE_TOL: f64 = 1e-12;

/// The torque interval `[tau(-phi_max), tau(phi_max)]` (N m) the element produces at
/// preset `sigma` within its deflection limit. `sigma` must be in the element's range.
pub fn torque_range_at_sigma(element: &ElasticElement, sigma: f64) -> Result<(f64, f64)> {
    let (lo, hi) = element.sigma_range();
    in_range("sigma", sigma, lo, hi)?;
    Ok(torque_limits_unchecked(element, sigma))
}

#[inline]
pub(crate) fn torque_limits_unchecked(element: &ElasticElement, sigma: f64) -> (f64, f64) {
    let m = element.phi_max(sigma);
    (element.eval(-m, sigma).tau, element.eval(m, sigma).tau)
}

/// Whether `tau` (N m) is producible at `sigma` (inside the limits up to [`EDGE_TOL`]).
#[inline]
pub(crate) fn torque_feasible(element: &ElasticElement, tau: f64, sigma: f64) -> bool {
    let (t_lo, t_hi) = torque_limits_unchecked(element, sigma);
    tau <= t_hi + EDGE_TOL * t_hi.abs() && tau >= t_lo - EDGE_TOL * t_lo.abs()
}

/// The deflection phi (rad) with tau(phi, sigma) = `tau` (N m), |phi| <= phi_max(sigma).
///
/// tau is strictly increasing in phi where k_phi > 0 (validated at construction of every
/// element), so the solution is unique. QA-Joint: closed form from (19),
/// phi = asinh(tau e^{b sigma} / (2a)) / b; linear: tau / k; other elements: Newton's method
/// safeguarded by bisection on the bracket [-phi_max, phi_max].
///
/// Errors: non-finite `tau` or `sigma`, `sigma` outside [`ElasticElement::sigma_range`]
/// (`OutOfRange` naming "sigma"), a torque beyond what the element gives at the deflection
/// limit ([`VsaError::InfeasibleTorque`] with the interval at this sigma).
pub fn deflection_for_torque(element: &ElasticElement, tau: f64, sigma: f64) -> Result<f64> {
    finite("tau", tau)?;
    let (lo, hi) = element.sigma_range();
    in_range("sigma", sigma, lo, hi)?;
    deflection_unchecked(element, tau, sigma)
}

/// [`deflection_for_torque`] without the input checks (inputs validated by the caller).
pub(crate) fn deflection_unchecked(element: &ElasticElement, tau: f64, sigma: f64) -> Result<f64> {
    // k0 only where Newton runs (not at the limits, not for the closed forms)
    solve_deflection(element, tau, &DeflectionBracket::limits(element, sigma))
}

/// What the inverse [`deflection_for_torque`] needs of an element at one preset: the
/// deflection limit, the torque interval and the Newton start's stiffness at zero
/// deflection. They depend on `sigma` only, so a caller whose preset stays put keeps one
/// and saves three element evaluations per inverse, with bit-identical results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeflectionBracket {
    sigma: f64,
    phi_max: f64,
    tau_lo: f64,
    tau_hi: f64,
    /// k_phi(0, sigma) for the elements solved by Newton's method (None: evaluated when
    /// needed).
    k0: Option<f64>,
}

impl DeflectionBracket {
    /// The bracket of `element` at `sigma` (in [`ElasticElement::sigma_range`], finite).
    pub fn new(element: &ElasticElement, sigma: f64) -> Result<Self> {
        let (lo, hi) = element.sigma_range();
        in_range("sigma", sigma, lo, hi)?;
        let mut b = Self::limits(element, sigma);
        b.k0 = Some(element.eval(0.0, sigma).k_phi);
        Ok(b)
    }

    #[inline]
    fn limits(element: &ElasticElement, sigma: f64) -> Self {
        let phi_max = element.phi_max(sigma);
        let (tau_lo, tau_hi) = torque_limits_unchecked(element, sigma);
        Self {
            sigma,
            phi_max,
            tau_lo,
            tau_hi,
            k0: None,
        }
    }

    /// The preset (rad or m) it was made for.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// [`deflection_for_torque`] at this bracket's preset (`element` must be the one it
    /// was made from): the same result, bit for bit, without re-evaluating the limits.
    pub fn deflection(&self, element: &ElasticElement, tau: f64) -> Result<f64> {
        finite("tau", tau)?;
        solve_deflection(element, tau, self)
    }
}

#[inline(always)]
fn solve_deflection(element: &ElasticElement, tau: f64, b: &DeflectionBracket) -> Result<f64> {
    let (m, sigma, t_lo, t_hi) = (b.phi_max, b.sigma, b.tau_lo, b.tau_hi);
    if tau > t_hi + EDGE_TOL * t_hi.abs() || tau < t_lo - EDGE_TOL * t_lo.abs() {
        return Err(VsaError::InfeasibleTorque {
            torque: tau,
            tau_min: t_lo,
            tau_max: t_hi,
        });
    }
    if tau >= t_hi {
        return Ok(m);
    }
    if tau <= t_lo {
        return Ok(-m);
    }
    match element {
        ElasticElement::QuasiAntagonistic(e) => {
            let (a, b) = (e.a(), e.b());
            let phi = (tau * (b * sigma).exp() / (2.0 * a)).asinh() / b;
            Ok(phi.clamp(-m, m))
        }
        ElasticElement::Linear(e) => Ok((tau / e.k()).clamp(-m, m)),
        _ => {
            // Rounding level of the torque over the deflection range (0 if not finite),
            // at least two units of the smallest subnormal (torques that tiny cannot be
            // resolved further).
            let r_tol = 4.0 * f64::EPSILON * t_lo.abs().max(t_hi.abs());
            let r_tol = if r_tol.is_finite() { r_tol } else { 0.0 };
            let r_tol = r_tol.max(2.0 * f64::from_bits(1));
            let k0 = b.k0.unwrap_or_else(|| element.eval(0.0, sigma).k_phi);
            let x0 = if k0 > 0.0 { tau / k0 } else { 0.0 };
            bracketed_newton(
                |phi| {
                    let ev = element.eval(phi, sigma);
                    (ev.tau, ev.k_phi)
                },
                tau,
                r_tol,
                -m,
                m,
                x0,
                "deflection_for_torque",
            )
        }
    }
}

#[cfg(test)]
mod subnormal_tests {
    use super::*;
    use crate::catalog;

    #[test]
    fn subnormal_torque_gives_a_tiny_deflection_for_every_element() {
        for name in catalog::JOINT_NAMES {
            let joint = catalog::by_name(name).unwrap().unwrap();
            let el = joint.element();
            let (lo, _) = el.sigma_range();
            let phi = deflection_for_torque(el, 2.2e-309, lo).unwrap();
            assert!(phi.abs() < 1e-300, "{name}: {phi}");
        }
    }

    #[test]
    fn a_kept_bracket_gives_the_inverse_bit_for_bit_and_its_errors() {
        for name in catalog::JOINT_NAMES {
            let joint = catalog::by_name(name).unwrap().unwrap();
            let el = joint.element();
            let (lo, hi) = el.sigma_range();
            for k in 0..=4 {
                let sigma = lo + (hi - lo) * k as f64 / 4.0;
                let b = DeflectionBracket::new(el, sigma).unwrap();
                assert_eq!(b.sigma(), sigma);
                let (t_lo, t_hi) = torque_range_at_sigma(el, sigma).unwrap();
                for j in -6..=6 {
                    // inside, at and beyond the torque limits
                    let tau = if j < 0 { -t_lo } else { t_hi } * j as f64 / 5.0;
                    let direct = deflection_for_torque(el, tau, sigma);
                    let kept = b.deflection(el, tau);
                    match (direct, kept) {
                        (Ok(x), Ok(y)) => assert_eq!(x.to_bits(), y.to_bits(), "{name}"),
                        (Err(x), Err(y)) => assert_eq!(x, y, "{name}"),
                        (x, y) => panic!("{name} sigma {sigma} tau {tau}: {x:?} vs {y:?}"),
                    }
                }
                assert!(b.deflection(el, f64::NAN).is_err());
            }
            assert!(DeflectionBracket::new(el, hi + 1.0).is_err());
            assert!(DeflectionBracket::new(el, f64::NAN).is_err());
        }
    }
}
