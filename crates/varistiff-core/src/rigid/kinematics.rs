//! Forward kinematics shared by the algorithms: joint transforms X_i(q_i) and, for gravity
//! and energy, world poses. Allocation-free.

use super::data::RigidBodyData;
use super::model::RigidBodyModel;
use super::spatial::{axis_angle, Transform, V3};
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

/// World rotation, origin and joint axis of every body (after [`update_transforms`]).
#[inline]
pub(crate) fn update_world(m: &RigidBodyModel, d: &mut RigidBodyData) {
    for (i, b) in m.bodies.iter().enumerate() {
        let x = &d.x[i];
        let (rot, pos) = match b.parent {
            Some(p) => (d.rot_w[p] * x.e.transpose(), d.pos_w[p] + d.rot_w[p] * x.r),
            None => (x.e.transpose(), x.r),
        };
        d.rot_w[i] = rot;
        d.pos_w[i] = pos;
        d.axis_w[i] = rot * b.axis;
    }
}

/// Gravity vector of the model as a 3-vector.
#[inline]
pub(crate) fn gravity_vec(m: &RigidBodyModel) -> V3 {
    V3::from(m.gravity)
}
