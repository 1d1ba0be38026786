//! The linearised reduced model (8)-(9) of a VSA joint around a nominal point.
//!
//! Deviation state `x = (d_theta, d_thetadot, d_q, d_qdot)` (rad, rad/s, rad, rad/s), inputs
//! `u = (d_tau_theta, tau_ext)` (N m), outputs `y = (d_q, d_tau, d_taudot)` with the spring
//! torque `d_tau = k_phi (d_theta - d_q)` (N m) and its rate `d_taudot = k_phi (d_thetadot -
//! d_qdot)` (N m/s). With an optional intrinsic spring damping `d` (N m s/rad, acting on the
//! deflection rate; the paper omits it, footnote 5) the model is
//!
//! ```text
//! J_theta d_thetaddot + k_phi d_phi + d d_phidot              = d_tau_theta     (8)
//! J_q d_qddot - k_phi d_phi - d d_phidot + (dg/dq) d_q         = tau_ext         (9)
//! ```
//!
//! derived from (6) with the gravity convention `J_q qddot + g(q) = tau + tau_ext`.

use crate::error::{finite, positive, Result, VsaError};
use nalgebra::{Matrix3x2, Matrix3x4, Matrix4, Matrix4x2, Vector4};

/// Names of the state components, in order.
pub const STATE_NAMES: [&str; 4] = ["theta", "thetadot", "q", "qdot"];
/// Names of the input components, in order.
pub const INPUT_NAMES: [&str; 2] = ["tau_theta", "tau_ext"];
/// Names of the output components, in order.
pub const OUTPUT_NAMES: [&str; 3] = ["q", "tau", "taudot"];

/// Plant data of the linearisation (8)-(10) at one operating point. Immutable, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearPlant {
    j_theta: f64,
    j_q: f64,
    k_phi: f64,
    dg_dq: f64,
    damping: f64,
}

impl LinearPlant {
    /// `j_theta`: motor inertia J_theta (kg m^2, > 0); `j_q`: link inertia J_q (kg m^2,
    /// \> 0); `k_phi`: instantaneous stiffness (10) (N m/rad, > 0); `dg_dq`: gravity
    /// stiffness dg/dq at the operating point (N m/rad, finite, any sign); no damping.
    pub fn new(j_theta: f64, j_q: f64, k_phi: f64, dg_dq: f64) -> Result<Self> {
        Self::with_damping(j_theta, j_q, k_phi, dg_dq, 0.0)
    }

    /// As [`Self::new`] plus the intrinsic spring damping `damping` (N m s/rad, >= 0).
    pub fn with_damping(
        j_theta: f64,
        j_q: f64,
        k_phi: f64,
        dg_dq: f64,
        damping: f64,
    ) -> Result<Self> {
        positive("J_theta", j_theta)?;
        positive("J_q", j_q)?;
        positive("k_phi", k_phi)?;
        finite("dg_dq", dg_dq)?;
        finite("damping", damping)?;
        if damping < 0.0 {
            return Err(VsaError::Invalid {
                name: "damping",
                value: damping,
                valid: "must be >= 0",
            });
        }
        Ok(Self {
            j_theta,
            j_q,
            k_phi,
            dg_dq,
            damping,
        })
    }

    /// J_theta (kg m^2).
    pub fn j_theta(&self) -> f64 {
        self.j_theta
    }
    /// J_q (kg m^2).
    pub fn j_q(&self) -> f64 {
        self.j_q
    }
    /// k_phi (N m/rad).
    pub fn k_phi(&self) -> f64 {
        self.k_phi
    }
    /// dg/dq (N m/rad).
    pub fn dg_dq(&self) -> f64 {
        self.dg_dq
    }
    /// Intrinsic spring damping d (N m s/rad).
    pub fn damping(&self) -> f64 {
        self.damping
    }
    /// `(J_theta, J_q, k_phi, dg/dq, d)`, the order of the formulas of (8)-(9).
    #[inline]
    pub fn parts(&self) -> (f64, f64, f64, f64, f64) {
        (self.j_theta, self.j_q, self.k_phi, self.dg_dq, self.damping)
    }

    /// Reference frequency of the pole design (rad/s): the link's natural frequency on the
    /// spring with the motor held, `sqrt((k_phi + dg/dq) / J_q)`; when gravity destabilises
    /// (`k_phi + dg/dq < k_phi / 4`) the floor `sqrt(k_phi / (4 J_q))` is used.
    pub fn reference_frequency(&self) -> f64 {
        let k_link = (self.k_phi + self.dg_dq).max(0.25 * self.k_phi);
        (k_link / self.j_q).sqrt()
    }

    /// State matrix A of (8)-(9), state order [`STATE_NAMES`].
    pub fn a(&self) -> Matrix4<f64> {
        let (jt, jq, k, gm, d) = (self.j_theta, self.j_q, self.k_phi, self.dg_dq, self.damping);
        Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0, //
            -k / jt,
            -d / jt,
            k / jt,
            d / jt, //
            0.0,
            0.0,
            0.0,
            1.0, //
            k / jq,
            d / jq,
            -(k + gm) / jq,
            -d / jq,
        )
    }

    /// Input matrix B, columns [`INPUT_NAMES`] (motor torque, external torque).
    pub fn b(&self) -> Matrix4x2<f64> {
        Matrix4x2::new(
            0.0,
            0.0,
            1.0 / self.j_theta,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0 / self.j_q,
        )
    }

    /// The motor-torque column of B.
    pub fn b_motor(&self) -> Vector4<f64> {
        Vector4::new(0.0, 1.0 / self.j_theta, 0.0, 0.0)
    }

    /// Output matrix C, rows [`OUTPUT_NAMES`] (link angle, spring torque, torque rate).
    pub fn c(&self) -> Matrix3x4<f64> {
        let k = self.k_phi;
        Matrix3x4::new(
            0.0, 0.0, 1.0, 0.0, //
            k, 0.0, -k, 0.0, //
            0.0, k, 0.0, -k,
        )
    }

    /// Feed-through D (zero: no input reaches an output directly).
    pub fn d(&self) -> Matrix3x2<f64> {
        Matrix3x2::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert_eq!(
            LinearPlant::new(0.0, 1.0, 1.0, 0.0)
                .unwrap_err()
                .parameter(),
            "J_theta"
        );
        assert_eq!(
            LinearPlant::new(1.0, -1.0, 1.0, 0.0)
                .unwrap_err()
                .parameter(),
            "J_q"
        );
        assert!(matches!(
            LinearPlant::new(1.0, 1.0, f64::NAN, 0.0),
            Err(VsaError::NonFinite { name: "k_phi", .. })
        ));
        assert!(matches!(
            LinearPlant::new(1.0, 1.0, 1.0, f64::INFINITY),
            Err(VsaError::NonFinite { name: "dg_dq", .. })
        ));
        assert!(matches!(
            LinearPlant::with_damping(1.0, 1.0, 1.0, 0.0, -0.1),
            Err(VsaError::Invalid {
                name: "damping",
                ..
            })
        ));
    }

    /// The linear model must equal the Jacobian of the nonlinear reduced model (6) with a
    /// linear spring and gravity g = m g l sin q, taken by central differences.
    #[test]
    fn a_matrix_is_the_jacobian_of_the_reduced_model() {
        let (jt, jq, k, mgl, d) = (0.3, 0.6, 40.0, 2.5, 0.2);
        let q0: f64 = 0.4;
        let f = |x: Vector4<f64>| -> Vector4<f64> {
            let phi = x[0] - x[2];
            let dphi = x[1] - x[3];
            let tau = k * phi + d * dphi;
            Vector4::new(x[1], -tau / jt, x[3], (tau - mgl * x[2].sin()) / jq)
        };
        let x0 = Vector4::new(q0 + mgl * q0.sin() / k, 0.0, q0, 0.0);
        let plant = LinearPlant::with_damping(jt, jq, k, mgl * q0.cos(), d).unwrap();
        let a = plant.a();
        let h = 1e-6;
        for j in 0..4 {
            let mut e = Vector4::zeros();
            e[j] = h;
            let col = (f(x0 + e) - f(x0 - e)) / (2.0 * h);
            for i in 0..4 {
                assert!((col[i] - a[(i, j)]).abs() < 1e-6, "A[{i},{j}]");
            }
        }
        // Torque output row equals k_phi (theta - q).
        let c = plant.c();
        let x = Vector4::new(0.3, 0.1, -0.2, 0.5);
        let y = c * x;
        assert!((y[1] - k * 0.5).abs() < 1e-12);
        assert!((y[2] - k * (0.1 - 0.5)).abs() < 1e-12);
        assert!((plant.b()[(1, 0)] - 1.0 / jt).abs() < 1e-15);
        assert!((plant.b()[(3, 1)] - 1.0 / jq).abs() < 1e-15);
    }
}
