//! Articulated-body algorithm (Featherstone 2008, Table 7.1): forward dynamics in O(n),
//!
//!   (M(q) + diag(armature)) ddq + C(q, dq) dq + g(q) = tau.
//!
//! The armature adds to each joint's articulated inertia about its own axis,
//! D_i = S_i' I^A_i S_i + armature_i: a rotor spinning with the joint that couples to
//! nothing else, which is how the motor-side inertia is folded into the link dynamics.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_transforms};
use super::model::RigidBodyModel;
use super::spatial::{Force, Motion};
use crate::error::Result;

/// Forward dynamics: solves `(M + diag(armature)) ddq + h = tau` for ddq (rad/s^2).
/// `q` (rad), `dq` (rad/s), `tau` (N m), `armature` (kg m^2, >= 0; an empty slice means
/// none) and `ddq` have length nv. armature = 0 is exactly the plain ABA. Fails only on a
/// length mismatch; allocation-free; non-finite inputs give NaN.
pub fn aba(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
    tau: &[f64],
    armature: &[f64],
    ddq: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(dq)", dq.len(), n)?;
    check_len("len(tau)", tau.len(), n)?;
    check_len("len(ddq)", ddq.len(), n)?;
    if !armature.is_empty() {
        check_len("len(armature)", armature.len(), n)?;
    }
    update_transforms(m, d, q);
    // Pass 1: velocities, velocity-product accelerations, rigid inertias and bias forces.
    for (i, b) in m.bodies.iter().enumerate() {
        let vj = Motion {
            w: b.axis * dq[i],
            v: Default::default(),
        };
        let v = match b.parent {
            Some(p) => d.x[i].motion(&d.v[p]).add(&vj),
            None => vj,
        };
        d.v[i] = v;
        d.c[i] = v.cross_motion(&vj);
        d.inertia[i] = b.inertia;
        d.bias[i] = v.cross_force(&b.inertia.mul(&v));
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let b = &m.bodies[i];
        let ia = d.inertia[i];
        let u_col = Force {
            n: ia.a * b.axis,
            f: ia.b.tr_mul(&b.axis),
        };
        let arm = if armature.is_empty() {
            0.0
        } else {
            armature[i]
        };
        let d_inv = 1.0 / (b.axis.dot(&u_col.n) + arm);
        let u = tau[i] - b.axis.dot(&d.bias[i].n);
        d.u_col[i] = u_col;
        d.d_inv[i] = d_inv;
        d.u[i] = u;
        if let Some(p) = b.parent {
            let ia_a = ia.sub_rank1(&u_col, d_inv);
            let pa = d.bias[i]
                .add(&ia_a.mul(&d.c[i]))
                .add(&u_col.scale(u * d_inv));
            let x = d.x[i];
            d.inertia[p] = d.inertia[p].add(&x.inertia_to_parent(&ia_a));
            d.bias[p] = d.bias[p].add(&x.force_to_parent(&pa));
        }
    }
    // Pass 3: accelerations, root to leaves (gravity as base acceleration -g).
    let a0 = Motion {
        w: Default::default(),
        v: -gravity_vec(m),
    };
    for (i, b) in m.bodies.iter().enumerate() {
        let ap = match b.parent {
            Some(p) => d.a[p],
            None => a0,
        };
        let mut a = d.x[i].motion(&ap).add(&d.c[i]);
        let uc = &d.u_col[i];
        let qdd = (d.u[i] - (uc.n.dot(&a.w) + uc.f.dot(&a.v))) * d.d_inv[i];
        a.w += b.axis * qdd;
        d.a[i] = a;
        ddq[i] = qdd;
    }
    Ok(())
}
