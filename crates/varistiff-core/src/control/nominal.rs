//! The nominal (desired) joint state along a link trajectory: desired torque (13), preset,
//! deflection and motor reference theta_d = q_d + phi_d(tau_d, sigma_d) with its time
//! derivatives by the chain rule (dphi/dtau = 1/k_phi, d2phi/dtau2 = -k_phi' / k_phi^3),
//! and the feed-forward (11).

use crate::controller::ReferenceSample;
use crate::dynamics::Gravity;
use crate::error::Result;
use crate::joint::Joint;
use crate::preset::deflection_for_torque;

/// Nominal values at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Nominal {
    /// Desired torque tau_d = J_q qddot_d + g (13) (N m).
    pub tau_d: f64,
    /// d tau_d / dt (N m/s).
    pub dtau_d: f64,
    /// d2 tau_d / dt2 (N m/s^2).
    pub ddtau_d: f64,
    /// Nominal deflection phi_d (rad).
    pub phi_d: f64,
    /// Nominal stiffness k_phi(phi_d, sigma_d) (N m/rad).
    pub k_phi_d: f64,
    /// theta_d = q_d + phi_d (rad).
    pub theta_d: f64,
    /// dtheta_d/dt (rad/s).
    pub dtheta_d: f64,
    /// d2theta_d/dt2 (rad/s^2).
    pub ddtheta_d: f64,
    /// Feed-forward (11): J_theta thetaddot_d + J_q qddot_d + g (N m).
    pub tau_ff: f64,
}

/// Nominal values for reference `r` at preset `sigma_d`. `g_now` is the gravity torque used
/// in (11) and (13): `g(q_d)` normally, `g(q)` for online gravity compensation. The preset
/// is treated as constant (its rate is not fed forward).
pub fn nominal(
    joint: &Joint,
    gravity: &Gravity,
    r: &ReferenceSample,
    sigma_d: f64,
    g_now: f64,
) -> Result<Nominal> {
    let tau_d = desired_torque(joint, r, g_now);
    let phi_d = deflection_for_torque(joint.element(), tau_d, sigma_d)?;
    Ok(nominal_at(joint, gravity, r, sigma_d, g_now, phi_d))
}

/// Desired torque (13), `tau_d = J_q qddot_d + g` (N m), as [`nominal`] computes it.
#[inline]
pub(crate) fn desired_torque(joint: &Joint, r: &ReferenceSample, g_now: f64) -> f64 {
    joint.inertias().j_q * r.ddq + g_now
}

/// [`nominal`] with the deflection `phi_d = phi(tau_d, sigma_d)` already solved (e.g.
/// remembered from the previous control step with the same `tau_d` and `sigma_d`).
pub(crate) fn nominal_at(
    joint: &Joint,
    gravity: &Gravity,
    r: &ReferenceSample,
    sigma_d: f64,
    g_now: f64,
    phi_d: f64,
) -> Nominal {
    let jq = joint.inertias().j_q;
    let jt = joint.inertias().j_theta;
    let tau_d = desired_torque(joint, r, g_now);
    let dtau_d = jq * r.d3q + gravity.dtorque_dq(r.q) * r.dq;
    let ddtau_d =
        jq * r.d4q + gravity.d2torque_dq2(r.q) * r.dq * r.dq + gravity.dtorque_dq(r.q) * r.ddq;
    let (k, theta_d, dtheta_d, ddtheta_d) =
        motor_reference(joint, r, sigma_d, phi_d, dtau_d, ddtau_d);
    let tau_ff = jt * ddtheta_d + jq * r.ddq + g_now;
    Nominal {
        tau_d,
        dtau_d,
        ddtau_d,
        phi_d,
        k_phi_d: k,
        theta_d,
        dtheta_d,
        ddtheta_d,
        tau_ff,
    }
}

/// The motor reference theta_d = q_d + phi_d(tau_d, sigma_d) and its first two time
/// derivatives by the chain rule (dphi/dtau = 1/k_phi, d2phi/dtau2 = -k_phi' / k_phi^3),
/// from the deflection `phi_d` and the derivatives of tau_d. Returns
/// `(k_phi(phi_d), theta_d, dtheta_d, ddtheta_d)`. Shared by the single joint and the
/// robot's decentralised controller.
#[inline(always)]
pub(crate) fn motor_reference(
    joint: &Joint,
    r: &ReferenceSample,
    sigma_d: f64,
    phi_d: f64,
    dtau_d: f64,
    ddtau_d: f64,
) -> (f64, f64, f64, f64) {
    let e = joint.element().eval(phi_d, sigma_d);
    let k = e.k_phi;
    let theta_d = r.q + phi_d;
    let dtheta_d = r.dq + dtau_d / k;
    let ddtheta_d = r.ddq + ddtau_d / k - e.dk_dphi * dtau_d * dtau_d / (k * k * k);
    (k, theta_d, dtheta_d, ddtheta_d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;

    /// theta_d(t) along q_d(t) = a sin(w t) must have the derivatives the chain rule gives:
    /// compare with central differences of theta_d computed pointwise.
    #[test]
    fn theta_d_derivatives_match_finite_differences() {
        let joint = catalog::vs_joint().unwrap();
        let grav = Gravity::new(2.0).unwrap();
        let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
        let (a, w) = (0.6, 2.0);
        let refr = |t: f64| ReferenceSample {
            q: a * (w * t).sin(),
            dq: a * w * (w * t).cos(),
            ddq: -a * w * w * (w * t).sin(),
            d3q: -a * w * w * w * (w * t).cos(),
            d4q: a * w.powi(4) * (w * t).sin(),
        };
        let at = |t: f64| {
            let r = refr(t);
            nominal(&joint, &grav, &r, sigma, grav.torque(r.q)).unwrap()
        };
        let h = 1e-4;
        for &t in &[0.1, 0.4, 1.3] {
            let (m, z, p) = (at(t - h), at(t), at(t + h));
            let d1 = (p.theta_d - m.theta_d) / (2.0 * h);
            let d2 = (p.theta_d - 2.0 * z.theta_d + m.theta_d) / (h * h);
            assert!(
                (d1 - z.dtheta_d).abs() < 1e-6 * (1.0 + d1.abs()),
                "{d1} {}",
                z.dtheta_d
            );
            assert!(
                (d2 - z.ddtheta_d).abs() < 1e-4 * (1.0 + d2.abs()),
                "{d2} {}",
                z.ddtheta_d
            );
            let dt = (p.tau_d - m.tau_d) / (2.0 * h);
            assert!((dt - z.dtau_d).abs() < 1e-6 * (1.0 + dt.abs()));
        }
    }
}
