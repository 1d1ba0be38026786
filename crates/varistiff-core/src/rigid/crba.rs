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
    composite_inertias(m, d, q);
    mass.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        // F = I^c_i S_i; M_ij = S_j' F for j = i and every ancestor j of i.
        let f = d.rigid_c[i].mul(&d.s_w[i]);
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

/// The composite inertias I^c_i of every subtree into `d.rigid_c`, in the world frame
/// about its origin, where a child's adds to its parent's as it is. Composites of rigid
/// bodies are rigid-body inertias again (masses, first moments and rotational inertias
/// add), so they stay in the compact form (m, h, A) of `RigidInertia`: 10 additions per
/// body instead of a 6x6 block sum, and products that skip the zeros of [h]x and m 1.
fn composite_inertias(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    update_world(m, d, q);
    for (i, b) in m.bodies.iter().enumerate() {
        d.rigid_c[i] = world_inertia(b, &d.rot_w[i], &d.pos_w[i]);
    }
    for i in (0..m.nv()).rev() {
        if let Some(p) = m.bodies[i].parent {
            let ic = d.rigid_c[i];
            let acc = &mut d.rigid_c[p];
            acc.m += ic.m;
            acc.h += ic.h;
            acc.a += ic.a;
        }
    }
}

/// The diagonal of M(q) alone (kg m^2), M_ii = S_i' I^c_i S_i, into `diag` (length nv):
/// what the decentralised design needs (J_q,i = M_ii). With the compact composites
/// (m, h, A) and S_i = (z, v), v = p_i x z, S' I S = z' A z + 2 h . (v x z) + m |v|^2. No off-diagonal force propagation. Equal to [`crba`]'s diagonal to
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
    composite_inertias(m, d, q);
    for (mii, (ic, s)) in diag.iter_mut().zip(d.rigid_c.iter().zip(&d.s_w)) {
        *mii =
            s.w.dot(&(ic.a * s.w)) + 2.0 * ic.h.dot(&s.v.cross(&s.w)) + ic.m * s.v.norm_squared();
    }
    Ok(())
}
