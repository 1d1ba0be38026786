//! Forward kinematics shared by the algorithms: joint transforms X_i(q_i) and, for gravity
//! and energy, world poses. Allocation-free.

use super::data::RigidBodyData;
use super::model::{Body, RigidBodyModel};
use super::spatial::{axis_angle, Motion, RigidInertia, Transform, M3, V3};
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
/// the pose left by [`update_world`]: with c the world centre of mass,
/// A = R I_c R' + m (|c|^2 1 - c c'), R I_c R' from the split of `Body::i_aniso`.
#[inline]
pub(crate) fn world_inertia(b: &Body, rot: &M3, pos: &V3) -> RigidInertia {
    let c = pos + rot * b.com;
    let h = c * b.mass;
    let (w1, w2) = (rot * b.i_aniso[0], rot * b.i_aniso[1]);
    let diag = b.i_min + h.dot(&c);
    let sym = |j: usize, k: usize| w1[j] * w1[k] + w2[j] * w2[k] - h[j] * c[k];
    let (a01, a02, a12) = (sym(0, 1), sym(0, 2), sym(1, 2));
    RigidInertia {
        m: b.mass,
        h,
        a: M3::new(
            diag + sym(0, 0),
            a01,
            a02,
            a01,
            diag + sym(1, 1),
            a12,
            a02,
            a12,
            diag + sym(2, 2),
        ),
    }
}

/// Gravity vector of the model as a 3-vector.
#[inline]
pub(crate) fn gravity_vec(m: &RigidBodyModel) -> V3 {
    V3::from(m.gravity)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::spatial::{rpy, skew, Inertia6};

    /// The plain formula the split form replaces: R I_c R' + m (|c|^2 1 - c c'),
    /// B = [m c]x, C = m 1.
    fn direct(mass: f64, com: &V3, i_com: &M3, rot: &M3, pos: &V3) -> Inertia6 {
        let c = pos + rot * com;
        let steiner = (M3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        Inertia6 {
            a: rot * i_com * rot.transpose() + steiner,
            b: skew(&(c * mass)),
            c: M3::identity() * mass,
        }
    }

    #[test]
    fn world_inertia_equals_the_direct_formula() {
        // A general (non-diagonal) inertia, a symmetric top and a point mass.
        let base = rpy(0.4, -0.9, 2.1);
        let general = base * M3::from_diagonal(&V3::new(0.02, 0.05, 0.09)) * base.transpose();
        let top = M3::from_diagonal(&V3::new(0.011, 0.011, 0.004));
        let inertias = [general, top, M3::zeros()];
        let com = V3::new(0.03, -0.12, 0.25);
        let rot = rpy(-1.3, 0.6, 0.8);
        let pos = V3::new(0.2, 0.5, -0.4);
        let motion = Motion {
            w: V3::new(0.7, -1.1, 0.3),
            v: V3::new(-0.4, 0.9, 1.6),
        };
        for i_com in inertias {
            let mass = 2.7;
            let b = Body::new(None, Transform::IDENTITY, V3::z(), mass, com, i_com);
            let ours = world_inertia(&b, &rot, &pos);
            let want = direct(mass, &com, &i_com, &rot, &pos);
            let got = ours.to_inertia6();
            for (x, y) in [(got.a, want.a), (got.b, want.b), (got.c, want.c)] {
                assert!((x - y).abs().max() < 1e-14, "{x} vs {y}");
            }
            let (f1, f2) = (ours.mul(&motion), want.mul(&motion));
            assert!((f1.n - f2.n).abs().max() < 1e-14 && (f1.f - f2.f).abs().max() < 1e-14);
        }
    }
}
