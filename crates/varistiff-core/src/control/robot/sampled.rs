//! The linearised coupled loop as the controller runs it: sampled every control period,
//! the motor torque held in between (zero-order hold). The continuous `CoupledLoop` is its
//! limit for a short period; a joint whose designed poles are fast against the control
//! rate (a light wrist at a stiff preset) can lose its damping, or its stability, here only.

use nalgebra::{Complex, DMatrix};

use super::linear::CoupledLoop;
use crate::control::damping_ratio;
use crate::error::{positive, Result, VsaError};

/// Bound on the Schur iteration (nalgebra's own default has none).
const SCHUR_MAX_SWEEPS: usize = 10_000;

impl CoupledLoop {
    /// The one-period map `x_{k+1} = F x_k` of x = (theta, q, dtheta, dq) under the law
    /// sampled at `control_dt` (s, > 0) with its torque held: with A_p the loop without
    /// gains and A = `state_matrix()`, the motor torque is `B (A - A_p) x_k` over the
    /// period, so `F = Phi + Gamma (A - A_p)` with `Phi = exp(A_p T)` and
    /// `Gamma = int_0^T exp(A_p s) ds`, both from one exponential of `[[A_p, I], [0, 0]] T`.
    pub fn sampled_state_matrix(&self, control_dt: f64) -> Result<DMatrix<f64>> {
        positive("control_dt", control_dt)?;
        let a = self.state_matrix()?;
        let mut open = self.clone();
        let n = self.mass.nrows();
        for g in [&mut open.kp, &mut open.kd, &mut open.kt, &mut open.ks] {
            *g = DMatrix::zeros(n, n);
        }
        open.online_gravity = false;
        let a_p = open.state_matrix()?;
        let m = 4 * n;
        let mut aug = DMatrix::<f64>::zeros(2 * m, 2 * m);
        aug.view_mut((0, 0), (m, m)).copy_from(&(&a_p * control_dt));
        aug.view_mut((0, m), (m, m))
            .copy_from(&(DMatrix::<f64>::identity(m, m) * control_dt));
        let e = aug.exp();
        let phi = e.view((0, 0), (m, m)).into_owned();
        let gamma = e.view((0, m), (m, m)).into_owned();
        Ok(phi + gamma * (a - a_p))
    }

    /// The eigenvalues z of [`Self::sampled_state_matrix`] (4n). Errors: the Schur
    /// iteration not converged in a bounded number of sweeps (`VsaError::NoConvergence`).
    pub fn sampled_eigenvalues(&self, control_dt: f64) -> Result<Vec<Complex<f64>>> {
        let f = self.sampled_state_matrix(control_dt)?;
        let schur = nalgebra::linalg::Schur::try_new(f, f64::EPSILON, SCHUR_MAX_SWEEPS).ok_or(
            VsaError::NoConvergence {
                what: "sampled-loop eigenvalues",
                iterations: SCHUR_MAX_SWEEPS as u32,
                residual: f64::NAN,
            },
        )?;
        Ok(schur.complex_eigenvalues().iter().copied().collect())
    }

    /// The damping ratio of every sampled eigenvalue as the continuous pole
    /// `s = ln(z) / control_dt` it stands for (negative: unstable; 1 for z = 0), sorted
    /// ascending.
    pub fn sampled_damping(&self, control_dt: f64) -> Result<Vec<f64>> {
        let mut xi: Vec<f64> = self
            .sampled_eigenvalues(control_dt)?
            .into_iter()
            .map(|z| {
                if z.norm() == 0.0 {
                    1.0
                } else {
                    damping_ratio(z.ln() / control_dt)
                }
            })
            .collect();
        xi.sort_by(|a, b| a.total_cmp(b));
        Ok(xi)
    }
}
