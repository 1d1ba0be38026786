//! Total-stiffness mode of the modal design (docs/control.md, Sec. 8).
//!
//! With the modes decoupled (q = T eta, T' M T = I), mode i at rest under a modal force f_i
//! is the single joint's (15) with gravity gamma_i = lambda_i - d_i in parallel: the
//! coupled loop's static stiffness is T^-T diag(gamma_i + kappa_i) T^-1, kappa_i =
//! kp_i d_i / (kp_i + (1 + kt_i) d_i). It equals a joint-space K_tot only where T' K_tot T
//! is diagonal, which the per-mode gains cannot make it: per mode they can only tie its
//! diagonal, gamma_i + kappa_i = [T' K_tot T]_ii (the stiffness along every mode shape is
//! K_tot's). The loop's static stiffness is then T^-T diag([T' K_tot T]_ii) T^-1; the
//! rest, T^-T offdiag(T' K_tot T) T^-1, is the error (measured in the tests).
//!
//! Gravity as in the decentralised mode: at q_d it adds in parallel (kappa_i =
//! [T' K_tot T]_ii); online, the loop is the one designed at q_d (`modal_online`), so the
//! tie absorbs gamma_i (kappa_i = [T' K_tot T]_ii - gamma_i, 0 if negative: the mode is then
//! stiffer than asked).
//!
//! At q_d a mode whose gravity is more destabilising than the stiffness asked along it
//! (kappa_i + gamma_i <= 0) has no stable tie: under kp = c (1 + kt) the constant
//! coefficient of its closed-loop quartic is (1 + kt) d_i^2 (kappa_i + gamma_i) /
//! (d_i - kappa_i), so every tied design has a real unstable pole (the tied family has no
//! member, and the optimiser behind it ended on 1 + kt = 1e-3 with the pole slowed, not
//! stable: +0.24 rad/s on arm7, docs/control.md Sec. 8). Such a mode keeps the free design
//! instead (`stiffness_met = false`): stable and stiffer than asked. The rule is the
//! scheduler's own, for every caller: `GainScheduler::schedule_with_stiffness` designs free
//! where k_tot + dg/dq <= 0, here (kappa_i + gamma_i) m_i.

use super::modal::ModalWorkspace;

/// kappa_i, the stiffness (N m/rad per unit modal coordinate) mode `i` is tied to by (16):
/// [T' K_tot T]_ii, minus gamma_i = lambda_i - d_i under online gravity, floored at 0.
/// (With gravity at q_d and kappa_i + gamma_i <= 0, no tie is stable: the scheduler keeps
/// the free design.)
#[inline]
pub(super) fn mode_total_stiffness(
    modal: &ModalWorkspace,
    k_tot: &[f64],
    i: usize,
    d: f64,
    online: bool,
) -> f64 {
    let along = modal.modal_diagonal(k_tot, i);
    let gamma = modal.lambda[i] - d;
    if online {
        (along - gamma).max(0.0)
    } else {
        along
    }
}
