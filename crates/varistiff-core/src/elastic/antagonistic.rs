//! Shared validation and mapping of the two-motor antagonistic elements (qbmove's sinh
//! springs and the bidirectional antagonistic springs).
//!
//! Two motors theta_1, theta_2 (rad, link side) act through one spring each on the link q.
//! The generic structure of the paper, eq. (5), is reached by the change of coordinates
//!
//!   theta = (theta_1 + theta_2) / 2   (positioning),   sigma = (theta_1 - theta_2) / 2   (co-contraction),
//!
//! so that the spring deflections are phi_1 = theta_1 - q = phi + sigma and
//! phi_2 = theta_2 - q = phi - sigma with phi = theta - q. Each spring can deflect by at most
//! `limit` (rad): |phi +- sigma| <= limit, i.e. |phi| <= phi_max(sigma) = limit - |sigma|.
//! By virtual work the generalised forces are tau_theta = tau_1 + tau_2 and
//! tau_sigma = tau_1 - tau_2, and with motor inertias J_m each, 2T = 2 J_m (theta'^2 + sigma'^2).

use crate::error::{positive, Result, VsaError};

/// Validates a spring deflection limit (rad, > 0) and the co-contraction range
/// [0, sigma_max] with 0 < sigma_max < limit (so that phi_max(sigma) > 0 everywhere).
pub(crate) fn validate_range(limit: f64, sigma_max: f64) -> Result<()> {
    positive("deflection_limit", limit)?;
    positive("sigma_max", sigma_max)?;
    if sigma_max >= limit {
        return Err(VsaError::OutOfRange {
            name: "sigma_max",
            value: sigma_max,
            min: 0.0,
            max: limit,
        });
    }
    Ok(())
}

/// Motor angles (theta_1, theta_2) of a generic (theta, sigma) (rad).
pub fn motors_from_generic(theta: f64, sigma: f64) -> (f64, f64) {
    (theta + sigma, theta - sigma)
}

/// Generic (theta, sigma) of motor angles (theta_1, theta_2) (rad).
pub fn generic_from_motors(theta_1: f64, theta_2: f64) -> (f64, f64) {
    (0.5 * (theta_1 + theta_2), 0.5 * (theta_1 - theta_2))
}
