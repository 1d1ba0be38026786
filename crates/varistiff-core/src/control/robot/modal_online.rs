//! Online gravity compensation for the modal design (docs/control.md, Sec. 8).
//!
//! With g(q) measured in tau_d, theta_d = q_d + K^-1 tau_d and tau_ff, the motor torque of
//! the linearised loop gets + A K^-1 G dq, A = Kp + (Kt + I) K (full G, any gain matrices).
//! The gains (Kp', Kt') = (Kp + A K^-1 G, Kt - A K^-1 G K^-1), Kd and Ks unchanged, keep
//! the motor row's theta coefficient A and cancel that term in its q coefficient: the
//! online loop under (Kp', Kt') *is* the loop designed with gravity at q_d under (Kp, Kt),
//! exactly (without spring damping). It is the decentralised `online_gravity_gains` in
//! matrix form; in modal coordinates its diagonal is that map per mode (gamma_i =
//! lambda_i - d_i) and its off-diagonal the coupling -[T' K T]_ij the per-mode map misses.
//!
//! The step realises the change of law, (Kp' - Kp) e_theta + (Kt' - Kt) e_tau =
//! A K^-1 G (e_theta - K^-1 e_tau), with A = B S b^-1 diag(A_i) P and P K^-1 = D^-1 T':
//! mode i's modal force gets (A_i / d_i) [T' y]_i, y = G (e_theta - K^-1 e_tau) (= -G dq to
//! first order), two O(n^2) products per step.

use nalgebra::DMatrix;

/// y = G (e_theta - K^-1 e_tau), G row-major n x n, K = diag(`k`).
#[inline]
pub(super) fn gravity_error(
    dg_dq: &[f64],
    e_theta: &[f64],
    e_tau: &[f64],
    k: &[f64],
    y: &mut [f64],
) {
    let n = y.len();
    for (i, yi) in y.iter_mut().enumerate() {
        let mut s = 0.0;
        for j in 0..n {
            s += dg_dq[i * n + j] * (e_theta[j] - e_tau[j] / k[j]);
        }
        *yi = s;
    }
}

/// [T' y]_i, T row-major n x n (columns: mode shapes).
#[inline]
pub(super) fn modal_component(t: &[f64], y: &[f64], i: usize) -> f64 {
    let n = y.len();
    (0..n).map(|j| t[j * n + i] * y[j]).sum()
}

/// The online-gravity gain matrices (Kp', Kt') whose online loop equals the loop of
/// (Kp, Kt) with gravity at q_d; K = `k` (diagonal), G = `dg_dq`.
pub fn online_gravity_matrices(
    kp: &DMatrix<f64>,
    kt: &DMatrix<f64>,
    k: &DMatrix<f64>,
    dg_dq: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = kp.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let k_inv = DMatrix::from_diagonal(&k.diagonal().map(|v| 1.0 / v));
    let a = kp + (kt + &id) * k;
    let akg = &a * &k_inv * dg_dq;
    (kp + &akg, kt - &akg * &k_inv)
}
