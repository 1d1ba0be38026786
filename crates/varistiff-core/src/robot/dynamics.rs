//! The robot's state derivative and energy.
//!
//! Per joint i the transmission (`Plant::transmission`, crate-private) gives the
//! motor-side force f_theta,i = tau_m,i - F_theta,i - tau_i and the link-side force
//! f_q,i = tau_ext,i - F_q,i + tau_i. The reduced model is then
//!
//!   B_i ddtheta_i = f_theta,i,      M(q) ddq + h(q, dq) = f_q.
//!
//! The full model (4) adds per joint the deflection inertia J_phi,i and its centrifugal
//! term c_i (both couple theta_i and q_i only):
//!
//!   (B_i + J_phi,i) ddtheta_i - J_phi,i ddq_i = f_theta,i - c_i
//!   -J_phi,i ddtheta_i + [M ddq]_i + J_phi,i ddq_i + h_i = f_q,i + c_i.
//!
//! The first line gives ddtheta_i = (f_theta,i - c_i + J_phi,i ddq_i) / (B_i + J_phi,i);
//! substituted into the second,
//!
//!   (M + diag(a)) ddq + h = f_q + c + J_phi (f_theta - c) / (B + J_phi),
//!   a_i = J_phi,i B_i / (B_i + J_phi,i),
//!
//! one articulated-body pass with armature a (O(n)), then ddtheta joint by joint.

use super::data::RobotData;
use super::model::Robot;
use crate::dynamics::{Inputs, ModelKind, State};
use crate::error::{finite, Result, VsaError};
use crate::rigid::{aba, kinetic_energy, potential_energy};

/// What an ideal joint-torque sensor between each spring and its link reads at the stacked
/// state `y` (N m, into `out`, one per joint): each transmission's
/// [`crate::dynamics::Plant::joint_torque`].
pub(super) fn joint_torques(robot: &Robot, y: &[f64], out: &mut [f64]) {
    let n = robot.n();
    for (i, (plant, v)) in robot.transmissions().iter().zip(out).enumerate() {
        *v = plant.joint_torque(&joint_state(y, n, i));
    }
}

/// Joint `i`'s state out of the stacked state `y` (blocks of n).
#[inline(always)]
pub(super) fn joint_state(y: &[f64], n: usize, i: usize) -> State {
    State {
        theta: y[i],
        q: y[n + i],
        sigma: y[2 * n + i],
        dtheta: y[3 * n + i],
        dq: y[4 * n + i],
        dsigma: y[5 * n + i],
    }
}

fn check_len(name: &'static str, got: usize, want: usize) -> Result<()> {
    if got != want {
        return Err(VsaError::Invalid {
            name,
            value: got as f64,
            valid: "length must match the robot (n per joint input, 6 n + 2 for a state)",
        });
    }
    Ok(())
}

/// Writes the derivative of the stacked state `y = [theta, q, sigma, dtheta, dq, dsigma,
/// E_diss, W_in]` into `out` under the inputs held in `data` (`tau_theta`, `sigma_d`,
/// `tau_ext`, set with [`set_inputs`]). Allocation-free. Errors: a length mismatch, a
/// non-finite input or result (`VsaError::NonFinite`).
pub fn derivative(robot: &Robot, data: &mut RobotData, y: &[f64], out: &mut [f64]) -> Result<()> {
    let n = robot.n();
    check_len("state", y.len(), robot.state_len())?;
    check_len("derivative", out.len(), robot.state_len())?;
    let full = robot.model == ModelKind::Full;
    let (mut p_diss, mut p_in) = (0.0, 0.0);
    for (i, plant) in robot.transmissions.iter().enumerate() {
        let st = joint_state(y, n, i);
        let inputs = Inputs {
            tau_theta: data.tau_theta[i],
            sigma_d: data.sigma_d[i],
            tau_ext: data.tau_ext[i],
        };
        let tr = plant.transmission(&st, &inputs)?;
        let b = plant.joint().inertias().j_theta;
        if full {
            let f_theta = tr.f_theta - tr.c;
            let a = b + tr.j_phi;
            data.motor_force[i] = f_theta / a;
            data.motor_coupling[i] = tr.j_phi / a;
            data.armature[i] = tr.j_phi * b / a;
            data.tau_link[i] = tr.f_q + tr.c + tr.j_phi * f_theta / a;
        } else {
            data.motor_force[i] = tr.f_theta / b;
            data.motor_coupling[i] = 0.0;
            data.armature[i] = 0.0;
            data.tau_link[i] = tr.f_q;
        }
        data.tau_m[i] = tr.tau_m;
        out[i] = st.dtheta;
        out[n + i] = st.dq;
        out[2 * n + i] = tr.dsigma;
        out[5 * n + i] = tr.ddsigma;
        p_diss += tr.power_diss;
        p_in += tr.power_in;
    }
    aba(
        &robot.rigid,
        &mut data.rigid,
        &y[n..2 * n],
        &y[4 * n..5 * n],
        &data.tau_link,
        &data.armature,
        &mut data.ddq,
    )?;
    for i in 0..n {
        let ddq = data.ddq[i];
        out[4 * n + i] = finite("ddq", ddq)?;
        out[3 * n + i] = finite(
            "ddtheta",
            data.motor_force[i] + data.motor_coupling[i] * ddq,
        )?;
        finite("ddsigma", out[5 * n + i])?;
    }
    out[6 * n] = finite("power_diss", p_diss)?;
    out[6 * n + 1] = finite("power_in", p_in)?;
    Ok(())
}

/// Sets the inputs held over the next control period: motor torques, adjuster set-points
/// and external torques, each n long.
pub fn set_inputs(
    data: &mut RobotData,
    tau_theta: &[f64],
    sigma_d: &[f64],
    tau_ext: &[f64],
) -> Result<()> {
    let n = data.tau_theta.len();
    check_len("tau_theta", tau_theta.len(), n)?;
    check_len("sigma_d", sigma_d.len(), n)?;
    check_len("tau_ext", tau_ext.len(), n)?;
    data.tau_theta.copy_from_slice(tau_theta);
    data.sigma_d.copy_from_slice(sigma_d);
    data.tau_ext.copy_from_slice(tau_ext);
    Ok(())
}

/// Kinetic and potential energy of the stacked state `y` (J):
/// E_kin = 1/2 dq' M dq + 1/2 sum_i (J_theta,i dtheta_i^2 + J_phi,i dphi_i^2 [+ J_sigma,i
/// dsigma_i^2 when sigma is dynamic]), E_pot = sum_i V_i(phi_i, sigma_i) (+ end stops) +
/// V_grav(q) - V_grav(0).
pub fn energy(robot: &Robot, data: &mut RobotData, y: &[f64]) -> Result<(f64, f64)> {
    let n = robot.n();
    check_len("state", y.len(), robot.state_len())?;
    let mut kin = kinetic_energy(
        &robot.rigid,
        &mut data.rigid,
        &y[n..2 * n],
        &y[4 * n..5 * n],
    )?;
    let mut pot =
        potential_energy(&robot.rigid, &mut data.rigid, &y[n..2 * n])? - robot.v_grav_zero;
    for (i, plant) in robot.transmissions.iter().enumerate() {
        let st = joint_state(y, n, i);
        let sp = plant.spring(&st);
        let (j_phi, _) = plant.j_phi(&sp);
        let inr = plant.joint().inertias();
        let dphi = st.dphi();
        let mut k = inr.j_theta * st.dtheta * st.dtheta + j_phi * dphi * dphi;
        if plant.sigma_is_dynamic() {
            k += inr.j_sigma * st.dsigma * st.dsigma;
        }
        kin += 0.5 * k;
        pot += sp.element.potential + sp.stop.potential;
    }
    Ok((kin, pot))
}
