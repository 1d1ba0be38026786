//! Articulated-body algorithm (Featherstone 2008, Table 7.1): forward dynamics in O(n),
//!
//!   (M(q) + diag(armature)) ddq + C(q, dq) dq + g(q) = tau.
//!
//! Written in the world (base) frame, as Pinocchio's default: the articulated inertias of
//! children are added to their parent's without a coordinate transform.
//! The armature adds to each joint's articulated inertia about its own axis,
//! D_i = S_i' I^A_i S_i + armature_i: a rotor spinning with the joint that couples to
//! nothing else, which is how the motor-side inertia is folded into the link dynamics.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_world, world_inertia};
use super::model::RigidBodyModel;
use super::spatial::Motion;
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
    update_world(m, d, q);
    // Pass 1: velocities, velocity-product accelerations, rigid inertias and bias forces.
    for (i, b) in m.bodies.iter().enumerate() {
        let vj = d.s_w[i].scale(dq[i]);
        let v = match b.parent {
            Some(p) => d.v[p].add(&vj),
            None => vj,
        };
        let inertia = world_inertia(b, &d.rot_w[i], &d.pos_w[i]);
        d.v[i] = v;
        d.c[i] = v.cross_motion(&vj);
        d.bias[i] = v.cross_force(&inertia.mul(&v));
        d.inertia[i] = inertia.to_inertia6();
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let s = d.s_w[i];
        let u_col = d.inertia[i].mul(&s);
        let arm = if armature.is_empty() {
            0.0
        } else {
            armature[i]
        };
        let d_inv = 1.0 / (s.dot(&u_col) + arm);
        let u = tau[i] - s.dot(&d.bias[i]);
        d.u_col[i] = u_col;
        d.d_inv[i] = d_inv;
        d.u[i] = u;
        if let Some(p) = m.bodies[i].parent {
            // p < i: split to borrow the child and its parent at once.
            let (lo, hi) = d.inertia.split_at_mut(i);
            lo[p].add_articulated(&hi[0], &u_col, d_inv);
            // pa = p^A + I^a c + U u / D, with I^a c = I^A c - U (U' c) / D.
            let c = d.c[i];
            let ic = hi[0].mul(&c);
            let k = (u - (u_col.n.dot(&c.w) + u_col.f.dot(&c.v))) * d_inv;
            let pa = d.bias[i].add(&ic).add(&u_col.scale(k));
            d.bias[p] = d.bias[p].add(&pa);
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
        let a = ap.add(&d.c[i]);
        let uc = &d.u_col[i];
        let qdd = (d.u[i] - (uc.n.dot(&a.w) + uc.f.dot(&a.v))) * d.d_inv[i];
        d.a[i] = a.add(&d.s_w[i].scale(qdd));
        ddq[i] = qdd;
    }
    Ok(())
}
