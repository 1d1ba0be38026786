//! Plot data of the preset diagrams (paper Figs. 8, 9 and 11). Allocates (off the hot path).

use super::range::{stiffness_range_at_torque, torque_limits};
use crate::elastic::ElasticElement;
use crate::error::{in_range, Result, VsaError};

/// One point of a curve at fixed preset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Deflection phi (rad).
    pub phi: f64,
    /// Torque tau (N m).
    pub tau: f64,
    /// Stiffness k_phi (N m/rad).
    pub k_phi: f64,
}

/// The curves of one preset over the deflection range [-phi_max(sigma), phi_max(sigma)]:
/// (tau, k_phi) is Fig. 8 / Fig. 11, (phi, tau) is Fig. 9.
#[derive(Clone, Debug, PartialEq)]
pub struct PresetCurve {
    /// Adjuster position sigma.
    pub sigma: f64,
    /// Preset fraction in [0, 1] (1 = stiffest), see [`ElasticElement::sigma_from_fraction`].
    pub fraction: f64,
    /// Points ordered by phi.
    pub points: Vec<CurvePoint>,
}

/// One point of the stiffness envelope at a torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopePoint {
    /// Torque tau (N m).
    pub tau: f64,
    /// Smallest feasible stiffness at tau (N m/rad).
    pub k_min: f64,
    /// Largest feasible stiffness at tau (N m/rad).
    pub k_max: f64,
}

fn check_count(name: &'static str, n: usize, min: usize) -> Result<()> {
    if n < min {
        return Err(VsaError::Invalid {
            name,
            value: n as f64,
            valid: "too few points (need at least 2)",
        });
    }
    Ok(())
}

/// Curves for `n_sigma` presets evenly spaced in preset fraction from softest (0) to
/// stiffest (1) (one curve when the sigma range is a single point), each with `n_phi`
/// points (>= 2).
pub fn preset_curves(
    element: &ElasticElement,
    n_sigma: usize,
    n_phi: usize,
) -> Result<Vec<PresetCurve>> {
    check_count("n_sigma", n_sigma, 2)?;
    check_count("n_phi", n_phi, 2)?;
    let (lo, hi) = element.sigma_range();
    let n = if lo == hi { 1 } else { n_sigma };
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let p = if n == 1 {
            1.0
        } else {
            i as f64 / (n - 1) as f64
        };
        let sigma = element.sigma_from_fraction(p)?;
        out.push(curve(element, sigma, p, n_phi));
    }
    Ok(out)
}

/// Curves at given presets `sigmas` (each in the sigma range), `n_phi` points each.
pub fn preset_curves_at(
    element: &ElasticElement,
    sigmas: &[f64],
    n_phi: usize,
) -> Result<Vec<PresetCurve>> {
    check_count("n_phi", n_phi, 2)?;
    let (lo, hi) = element.sigma_range();
    let stiff = element.sigma_stiffest();
    let soft = if stiff == hi { lo } else { hi };
    sigmas
        .iter()
        .map(|&s| {
            in_range("sigma", s, lo, hi)?;
            let p = if hi > lo {
                (s - soft) / (stiff - soft)
            } else {
                1.0
            };
            Ok(curve(element, s, p, n_phi))
        })
        .collect()
}

fn curve(element: &ElasticElement, sigma: f64, fraction: f64, n_phi: usize) -> PresetCurve {
    let m = element.phi_max(sigma);
    let points = (0..n_phi)
        .map(|j| {
            let phi = -m + 2.0 * m * (j as f64 / (n_phi - 1) as f64);
            let ev = element.eval(phi, sigma);
            CurvePoint {
                phi,
                tau: ev.tau,
                k_phi: ev.k_phi,
            }
        })
        .collect();
    PresetCurve {
        sigma,
        fraction,
        points,
    }
}

/// The feasible stiffness envelope over `n_tau` (>= 2) torques evenly spaced over the
/// element's whole torque interval [`torque_limits`] (Figs. 8 and 11: the band between the
/// softest and the stiffest curve, cut by the deflection limit).
pub fn stiffness_envelope(element: &ElasticElement, n_tau: usize) -> Result<Vec<EnvelopePoint>> {
    check_count("n_tau", n_tau, 2)?;
    let (t_lo, t_hi) = torque_limits(element);
    (0..n_tau)
        .map(|i| {
            let tau = if i + 1 == n_tau {
                t_hi
            } else {
                t_lo + (t_hi - t_lo) * (i as f64 / (n_tau - 1) as f64)
            };
            let (k_min, k_max) = stiffness_range_at_torque(element, tau)?;
            Ok(EnvelopePoint { tau, k_min, k_max })
        })
        .collect()
}
