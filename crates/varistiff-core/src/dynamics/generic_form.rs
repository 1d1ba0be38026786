//! The plant in the generic form (5): M(x) xddot + c(x, xdot) + dV/dx = u, with
//! x = (theta, q, sigma). These are the terms [`Plant::derivative`] uses, exposed as
//! nalgebra objects for analysis and tests (not for the hot path).

use super::plant::{Plant, SpringState};
use super::state::State;
use crate::error::{Result, VsaError};
use nalgebra::{Matrix2, Matrix3, Vector3};

impl Plant {
    /// Inertia matrix M(x) of (4)-(5) (kg m^2). Reduced model: diag(J_theta, J_q, 0).
    /// `M[2][2]` = J_sigma only when sigma is dynamic (PD servo), else 0 (kinematic sigma).
    pub fn mass_matrix(&self, state: &State) -> Matrix3<f64> {
        let inr = self.joint.inertias();
        let (jphi, _) = self.j_phi(&self.spring(state));
        let js = if self.sigma_is_dynamic() {
            inr.j_sigma
        } else {
            0.0
        };
        Matrix3::new(
            inr.j_theta + jphi,
            -jphi,
            0.0,
            -jphi,
            inr.j_q + jphi,
            0.0,
            0.0,
            0.0,
            js,
        )
    }

    /// Coriolis/centrifugal vector c(x, xdot) of (4)-(5) (N m):
    /// 1/2 J_phi'(phi) phidot^2 [1, -1, 0] = J_r j_r j_r' phidot^2 [1, -1, 0].
    pub fn coriolis(&self, state: &State) -> Vector3<f64> {
        let (_, djphi) = self.j_phi(&self.spring(state));
        let dphi = state.dphi();
        let c = 0.5 * djphi * dphi * dphi;
        Vector3::new(c, -c, 0.0)
    }

    /// Potential gradient dV/dx of (5) (N m; per sigma unit in the third entry):
    /// [tau, -tau + g(q), dV/dsigma], tau including the end stop's spring part.
    pub fn potential_gradient(&self, state: &State) -> Vector3<f64> {
        self.potential_gradient_with(state, &self.spring(state))
    }

    /// [`Self::potential_gradient`] from `sp = self.spring(state)` already at hand.
    pub(crate) fn potential_gradient_with(&self, state: &State, sp: &SpringState) -> Vector3<f64> {
        let k_stop = self.end_stop.stiffness;
        let pen = state.phi().abs() - sp.phi_max;
        let stop_spring = if pen > 0.0 {
            state.phi().signum() * k_stop * pen
        } else {
            0.0
        };
        let tau = sp.element.tau + stop_spring;
        Vector3::new(
            tau,
            -tau + self.params.gravity.torque(state.q),
            sp.element.dv_dsigma,
        )
    }

    /// Checks that the active block of M is symmetric positive definite at zero and at the
    /// extreme deflections (Cholesky). Error: `Invalid` naming "mass matrix".
    ///
    /// For validated inertias M is positive definite in exact arithmetic (diag(J_theta,
    /// J_q) with J_theta, J_q > 0 plus J_phi [[1, -1], [-1, 1]] with J_phi >= 0), so what
    /// this catches is M failing in floating point: an entry overflowing to infinity, or
    /// J_theta, J_q lost in the rounding of J_theta + J_phi (a singular rounded M).
    pub(super) fn check_mass_matrix(&self) -> Result<()> {
        let el = self.joint.element();
        let (lo, hi) = el.sigma_range();
        for sigma in [lo, hi] {
            let m = el.phi_max(sigma);
            for phi in [0.0, m, -m] {
                let mm = self.mass_matrix(&State::at_rest(phi, 0.0, sigma));
                let block = Matrix2::new(mm[(0, 0)], mm[(0, 1)], mm[(1, 0)], mm[(1, 1)]);
                let ok = block.cholesky().is_some()
                    && (!self.sigma_is_dynamic() || mm[(2, 2)] > 0.0)
                    && mm.iter().all(|v| v.is_finite());
                if !ok {
                    return Err(VsaError::Invalid {
                        name: "mass matrix",
                        value: mm[(0, 0)] * mm[(1, 1)] - mm[(0, 1)] * mm[(1, 0)],
                        valid: "M(x) must be symmetric positive definite",
                    });
                }
            }
        }
        Ok(())
    }
}
