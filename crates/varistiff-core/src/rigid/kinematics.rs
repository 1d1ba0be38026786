//! Forward kinematics shared by the algorithms: joint transforms X_i(q_i) and, for gravity
//! and energy, world poses. Allocation-free.

use super::data::RigidBodyData;
use super::model::{Body, RigidBodyModel};
use super::spatial::{axis_angle, skew, Inertia6, Motion, Transform, M3, V3};
use crate::error::{Result, VsaError};

/// `Ok` when a slice has the model's length nv, else a typed error naming it.
#[inline]
pub(crate) fn check_len(name: &'static str, len: usize, nv: usize) -> Result<()> {
    if len == nv {
        Ok(())
    } else {
        Err(VsaError::OutOfRange {
            name,
            value: len as f64,
            min: nv as f64,
            max: nv as f64,
        })
    }
}

/// Checks that the workspace was sized for the model.
#[inline]
pub(crate) fn check_data(m: &RigidBodyModel, d: &RigidBodyData) -> Result<()> {
    check_len("RigidBodyData.nv", d.nv(), m.nv())
}

/// X_i = X_J(q_i) X_T: parent body frame -> joint frame -> body frame rotated by q_i.
#[inline]
pub(crate) fn update_transforms(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    for (i, b) in m.bodies.iter().enumerate() {
        d.x[i] = Transform {
            e: axis_angle(&b.axis, -q[i]) * b.x_tree.e,
            r: b.x_tree.r,
        };
    }
}

/// World (base-frame) kinematics of every body: rotation, origin, joint axis z_i and the
/// joint's motion subspace at the base origin, S_i = (z_i, p_i x z_i). The dynamics
/// algorithms work in this frame (as Pinocchio's default does): spatial vectors and
/// inertias of different bodies then add without transforms.
/// Skipped when `d` already holds them for this model instance and the same q bit for
/// bit (the results are then identical by construction).
#[inline]
pub(crate) fn update_world(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    let same_q = d
        .world_q
        .iter()
        .zip(q)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    if d.world_key == Some(m.instance.0) && same_q {
        return;
    }
    d.world_key = Some(m.instance.0);
    d.world_q.copy_from_slice(q);
    d.moments_fresh = false;
    for (i, b) in m.bodies.iter().enumerate() {
        let (s, c) = q[i].sin_cos();
        // Joint rotation in the parent frame, from precomputed products (no matmul).
        let local = b.rot_tree + b.tk * s + b.tk2 * (1.0 - c);
        let (rot, pos, z) = match b.parent {
            Some(p) => {
                let rp = d.rot_w[p];
                (rp * local, d.pos_w[p] + rp * b.x_tree.r, rp * b.t_axis)
            }
            None => (local, b.x_tree.r, b.t_axis),
        };
        d.rot_w[i] = rot;
        d.pos_w[i] = pos;
        d.axis_w[i] = z;
        d.s_w[i] = Motion {
            w: z,
            v: pos.cross(&z),
        };
    }
}

/// The rigid-body inertia of body `i` in the world frame, about the world origin, from
/// the pose left by [`update_world`].
#[inline]
pub(crate) fn world_inertia(b: &Body, rot: &M3, pos: &V3) -> Inertia6 {
    let c = pos + rot * b.com;
    let i_c = rot * b.i_com * rot.transpose();
    let mc = c * b.mass;
    Inertia6 {
        a: i_c + (M3::identity() * c.norm_squared() - c * c.transpose()) * b.mass,
        b: skew(&mc),
        c: M3::identity() * b.mass,
    }
}

/// Gravity vector of the model as a 3-vector.
#[inline]
pub(crate) fn gravity_vec(m: &RigidBodyModel) -> V3 {
    V3::from(m.gravity)
}
