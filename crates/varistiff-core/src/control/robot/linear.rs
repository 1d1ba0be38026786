//! The linearised coupled closed loop of a robot under the matrix form of (12), and the
//! damping it obtains: the test of any multi-joint gain design.
//!
//! About an equilibrium with gravity compensated, with phi = theta - q, tau = K phi,
//! G = dg/dq and the errors e = desired - actual (so that Delta tau_m = -Kp Delta theta - ...):
//!
//!   B ddtheta = tau_m - K (theta - q),        M ddq = K (theta - q) - G q,
//!   tau_m = -Kp theta - Kd dtheta - Kt K (theta - q) - Ks K (dtheta - dq)
//!           [+ (I + Kt + Kp K^-1) G q with online gravity compensation].
//!
//! With x = (theta, q, dtheta, dq):
//!
//!   A = [[0, 0, I, 0],
//!        [0, 0, 0, I],
//!        [-B^-1 (Kp + (Kt + I) K),  B^-1 ((Kt + I) K [+ (I + Kt + Kp K^-1) G]),
//!                                   -B^-1 (Kd + Ks K),  B^-1 Ks K],
//!        [M^-1 K,                   -M^-1 (K + G),    0,                  0]].
//!
//! For n = 1 its characteristic polynomial is the single joint's
//! `control::closed_loop_polynomial` (tested).

use nalgebra::{Complex, DMatrix};

use crate::control::damping_ratio;
use crate::error::{Result, VsaError};

/// The matrices of the linearised robot and of the gains, n x n each, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct CoupledLoop {
    /// Link inertia M(q) (kg m^2).
    pub mass: DMatrix<f64>,
    /// Motor inertias B = diag(J_theta) (kg m^2).
    pub motor: DMatrix<f64>,
    /// Joint stiffness K = diag(k_phi) (N m/rad).
    pub stiffness: DMatrix<f64>,
    /// Gravity stiffness G = dg/dq (N m/rad).
    pub dg_dq: DMatrix<f64>,
    /// Gain matrices of tau_m = tau_ff + Kp e_theta + Kd de_theta + Kt e_tau + Ks de_tau.
    pub kp: DMatrix<f64>,
    /// See `kp` (N m s/rad).
    pub kd: DMatrix<f64>,
    /// See `kp` (dimensionless).
    pub kt: DMatrix<f64>,
    /// See `kp` (s).
    pub ks: DMatrix<f64>,
    /// Online gravity compensation: g(q) measured in tau_d, theta_d = q_d + K^-1 tau_d and
    /// tau_ff add (I + Kt + Kp K^-1) G Delta q to the motor torque.
    pub online_gravity: bool,
}

impl CoupledLoop {
    /// The 4n x 4n state matrix A above. Errors: singular M or B (`VsaError::Invalid`).
    pub fn state_matrix(&self) -> Result<DMatrix<f64>> {
        let n = self.mass.nrows();
        let inv = |m: &DMatrix<f64>, name: &'static str| {
            m.clone().try_inverse().ok_or(VsaError::Invalid {
                name,
                value: m.determinant(),
                valid: "must be invertible (positive definite)",
            })
        };
        let m_inv = inv(&self.mass, "mass matrix")?;
        let b_inv = inv(&self.motor, "motor inertia")?;
        let id = DMatrix::<f64>::identity(n, n);
        let k = &self.stiffness;
        let kt1 = &self.kt + &id;
        let mut a = DMatrix::<f64>::zeros(4 * n, 4 * n);
        a.view_mut((0, 2 * n), (n, n)).copy_from(&id);
        a.view_mut((n, 3 * n), (n, n)).copy_from(&id);
        a.view_mut((2 * n, 0), (n, n))
            .copy_from(&(-(&b_inv * (&self.kp + &kt1 * k))));
        let mut motor_q = &kt1 * k;
        if self.online_gravity {
            let k_inv = inv(k, "stiffness")?;
            motor_q += (&kt1 + &self.kp * k_inv) * &self.dg_dq;
        }
        a.view_mut((2 * n, n), (n, n))
            .copy_from(&(&b_inv * motor_q));
        a.view_mut((2 * n, 2 * n), (n, n))
            .copy_from(&(-(&b_inv * (&self.kd + &self.ks * k))));
        a.view_mut((2 * n, 3 * n), (n, n))
            .copy_from(&(&b_inv * &self.ks * k));
        a.view_mut((3 * n, 0), (n, n)).copy_from(&(&m_inv * k));
        a.view_mut((3 * n, n), (n, n))
            .copy_from(&(-(&m_inv * (k + &self.dg_dq))));
        Ok(a)
    }

    /// The closed-loop eigenvalues (4n).
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>> {
        Ok(self
            .state_matrix()?
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect())
    }

    /// The damping ratio -Re(lambda)/|lambda| of every eigenvalue, sorted ascending.
    pub fn damping(&self) -> Result<Vec<f64>> {
        let mut xi: Vec<f64> = self.eigenvalues()?.into_iter().map(damping_ratio).collect();
        xi.sort_by(|a, b| a.total_cmp(b));
        Ok(xi)
    }
}
