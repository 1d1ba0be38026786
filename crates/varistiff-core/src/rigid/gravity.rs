//! Generalised gravity g(q) = dV_grav/dq and its exact Jacobian dg/dq, from world-frame
//! kinematics. With z_i, p_i the axis and a point of joint i, and s_i, M_i the first
//! moment sum m_k c_k and the mass of the subtree of i (all in the base frame):
//!
//!   g_i        = -g . (z_i x u_i),          u_i = s_i - M_i p_i
//!   dg_i/dq_j  = -g . (z_j x (z_i x u_i))   for j an ancestor of i or j = i,
//!
//! symmetric (the Hessian of V_grav), zero for joints on different branches. Rotating
//! joint j turns every vector of the subtree of i about z_j, which gives the second line.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_world};
use super::model::RigidBodyModel;
use crate::error::Result;

/// Fills the subtree first moments, masses and levers u_i (world frame).
fn subtree_moments(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    update_world(m, d, q);
    if d.moments_fresh {
        return; // computed for this q already (g and dg/dq at the same q)
    }
    d.moments_fresh = true;
    for (i, b) in m.bodies.iter().enumerate() {
        d.first_w[i] = d.rot_w[i] * b.first_moment + d.pos_w[i] * b.mass;
        d.mass_sub[i] = b.mass;
    }
    for i in (0..m.nv()).rev() {
        if let Some(p) = m.bodies[i].parent {
            let (s, ms) = (d.first_w[i], d.mass_sub[i]);
            d.first_w[p] += s;
            d.mass_sub[p] += ms;
        }
    }
    for i in 0..m.nv() {
        d.lever[i] = d.first_w[i] - d.pos_w[i] * d.mass_sub[i];
    }
}

/// Generalised gravity torque g(q) = dV_grav/dq (N m), the g(q) of M ddq + C dq + g = tau.
/// Fails only on a length mismatch; allocation-free.
pub fn gravity_torque(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    g: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(g)", g.len(), n)?;
    subtree_moments(m, d, q);
    let grav = gravity_vec(m);
    for (gi, (z, u)) in g.iter_mut().zip(d.axis_w.iter().zip(&d.lever)) {
        *gi = -grav.dot(&z.cross(u));
    }
    Ok(())
}

/// The exact Jacobian dg/dq (N m/rad), row-major nv x nv (row i = dg_i/dq), symmetric.
/// It enters the linearisation (9) per joint and the coupled stiffness K_phi + dg/dq.
/// Fails only on a length mismatch; allocation-free.
pub fn gravity_jacobian(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dg_dq: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(dg_dq)", dg_dq.len(), n * n)?;
    subtree_moments(m, d, q);
    let grav = gravity_vec(m);
    dg_dq.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        let w = d.axis_w[i].cross(&d.lever[i]);
        let mut j = Some(i);
        while let Some(k) = j {
            let v = -grav.dot(&d.axis_w[k].cross(&w));
            dg_dq[i * n + k] = v;
            dg_dq[k * n + i] = v;
            j = m.bodies[k].parent;
        }
    }
    Ok(())
}

/// The diagonal of [`gravity_jacobian`], dg_i/dq_i = -g . (z_i x (z_i x u_i)) (N m/rad),
/// into `diag` (length nv): all the decentralised design (9) needs, with the same
/// operations as the full Jacobian's diagonal (equal bit for bit). Allocation-free.
pub fn gravity_jacobian_diagonal(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    diag: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(diag)", diag.len(), n)?;
    subtree_moments(m, d, q);
    let grav = gravity_vec(m);
    for (gi, (z, u)) in diag.iter_mut().zip(d.axis_w.iter().zip(&d.lever)) {
        let w = z.cross(u);
        *gi = -grav.dot(&z.cross(&w));
    }
    Ok(())
}
