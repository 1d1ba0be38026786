//! Composite-rigid-body algorithm (Featherstone 2008, Table 6.2): the joint-space inertia
//! matrix M(q) of M ddq + C dq + g = tau.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, update_world, world_inertia};
use super::model::RigidBodyModel;
use crate::error::Result;

/// The full symmetric mass matrix M(q) (kg m^2), row-major nv x nv into `mass`.
/// Fails only on a length mismatch; allocation-free.
pub fn crba(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64], mass: &mut [f64]) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(mass)", mass.len(), n * n)?;
    update_world(m, d, q);
    // Composite inertias in the world frame: a child's adds to its parent's as it is.
    for (i, b) in m.bodies.iter().enumerate() {
        d.inertia[i] = world_inertia(b, &d.rot_w[i], &d.pos_w[i]).to_inertia6();
    }
    for i in (0..n).rev() {
        if let Some(p) = m.bodies[i].parent {
            let ic = d.inertia[i];
            d.inertia[p] = d.inertia[p].add(&ic);
        }
    }
    mass.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        // F = I^c_i S_i; M_ij = S_j' F for j = i and every ancestor j of i.
        let f = d.inertia[i].mul(&d.s_w[i]);
        mass[i * n + i] = d.s_w[i].dot(&f);
        let mut j = i;
        while let Some(p) = m.bodies[j].parent {
            j = p;
            let mij = d.s_w[j].dot(&f);
            mass[i * n + j] = mij;
            mass[j * n + i] = mij;
        }
    }
    Ok(())
}

/// The diagonal of M(q) alone (kg m^2), M_ii = S_i' I^c_i S_i, into `diag` (length nv):
/// what the decentralised design needs (J_q,i = M_ii). The composite inertias of rigid
/// bodies about the world origin are rigid-body inertias again (masses, first moments and
/// rotational inertias add), so they stay in the compact form (m, h, A); with
/// S_i = (z, v), v = p_i x z, S' I S = z' A z + 2 h . (v x z) + m |v|^2. No off-diagonal force propagation. Equal to [`crba`]'s diagonal to
/// rounding. Fails only on a length mismatch; allocation-free.
pub fn crba_diagonal(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    diag: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(diag)", diag.len(), n)?;
    update_world(m, d, q);
    // The compact composites live in the rigid_c workspace (a child adds to its parent).
    for (i, b) in m.bodies.iter().enumerate() {
        d.rigid_c[i] = world_inertia(b, &d.rot_w[i], &d.pos_w[i]);
    }
    for i in (0..n).rev() {
        let ic = d.rigid_c[i];
        if let Some(p) = m.bodies[i].parent {
            let acc = &mut d.rigid_c[p];
            acc.m += ic.m;
            acc.h += ic.h;
            acc.a += ic.a;
        }
        let s = &d.s_w[i];
        diag[i] =
            s.w.dot(&(ic.a * s.w)) + 2.0 * ic.h.dot(&s.v.cross(&s.w)) + ic.m * s.v.norm_squared();
    }
    Ok(())
}
