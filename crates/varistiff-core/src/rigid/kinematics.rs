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
/// bit (the results are then identical by construction). Keeps the joint sines and
/// cosines as the base of [`update_world_near`] once the workspace has been used with it.
#[inline]
pub(crate) fn update_world(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    if world_is_current(m, d, q) {
        return;
    }
    // Only workspaces that have been used with `update_world_near` keep the base (the
    // stores would cost the physics' ABA calls ~0.3 % for nothing).
    let keep = d.keep_trig;
    if keep {
        d.trig_key = Some(m.instance.0);
    }
    for (i, &qi) in q.iter().enumerate() {
        let (s, c) = qi.sin_cos();
        if keep {
            d.trig_q[i] = qi;
            d.sin_q[i] = s;
            d.cos_q[i] = c;
        }
        pose_body(m, d, i, s, c);
    }
}

/// Largest |q_i - q_base,i| (rad) for which [`update_world_near`] takes sin q_i, cos q_i
/// from the base's by angle addition; below it the series of sin and cos of the
/// difference are exact to rounding (the first omitted terms are below 1e-23).
pub(crate) const NEAR_ANGLE: f64 = 1e-2;

/// [`update_world`] at a q close to the last q it evaluated in full (the base): joint i's
/// sine and cosine are sin(b + e) = sin b cos e + cos b sin e and cos(b + e) =
/// cos b cos e - sin b sin e with e = q_i - b and short series for sin e, cos e, when
/// |e| <= [`NEAR_ANGLE`], else `sin_cos` as usual, which then becomes joint i's base.
/// Within a few units of rounding of `update_world`; a base is always an exact `sin_cos`
/// (never moved by angle addition), so errors do not accumulate over chained calls.
/// Like `update_world`, it leaves its pose as the cache for the algorithms at this q.
#[inline]
pub(crate) fn update_world_near(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) {
    d.keep_trig = true;
    if d.trig_key != Some(m.instance.0) {
        update_world(m, d, q);
        return;
    }
    if world_is_current(m, d, q) {
        return;
    }
    for (i, &qi) in q.iter().enumerate() {
        let e = qi - d.trig_q[i];
        let (s, c) = if e.abs() <= NEAR_ANGLE {
            let (se, ce) = small_sin_cos(e);
            let (sb, cb) = (d.sin_q[i], d.cos_q[i]);
            (sb * ce + cb * se, cb * ce - sb * se)
        } else {
            // also a NaN q_i (the test above is false for it); joint i is rebased here, so
            // that later evaluations near q_i start from its exact sine and cosine
            let (s, c) = qi.sin_cos();
            (d.trig_q[i], d.sin_q[i], d.cos_q[i]) = (qi, s, c);
            (s, c)
        };
        pose_body(m, d, i, s, c);
    }
}

/// Makes sure `d` holds a base for the near evaluations of this model: if it has none but
/// holds a pose (computed before any near evaluation asked full ones to keep their sines
/// and cosines), that pose's q becomes the base, its sines and cosines computed here. The
/// pose itself is not touched. From now on full evaluations keep their base.
#[inline]
pub(crate) fn ensure_trig_base(m: &RigidBodyModel, d: &mut RigidBodyData) {
    d.keep_trig = true;
    let key = Some(m.instance.0);
    if d.trig_key == key || d.world_key != key {
        return;
    }
    d.trig_q.copy_from_slice(&d.world_q);
    for i in 0..d.trig_q.len() {
        (d.sin_q[i], d.cos_q[i]) = d.trig_q[i].sin_cos();
    }
    d.trig_key = key;
}

/// sin e and cos e for |e| <= [`NEAR_ANGLE`]: Taylor series to e^7 and e^8 (the first
/// omitted terms, e^9/9! and e^10/10!, are below 3e-24 there).
#[inline]
pub(crate) fn small_sin_cos(e: f64) -> (f64, f64) {
    let e2 = e * e;
    let s = e * (1.0 - e2 / 6.0 * (1.0 - e2 / 20.0 * (1.0 - e2 / 42.0)));
    let c = 1.0 - e2 / 2.0 * (1.0 - e2 / 12.0 * (1.0 - e2 / 30.0 * (1.0 - e2 / 56.0)));
    (s, c)
}

/// Whether `d` holds the world kinematics of this model instance at q (bit for bit); if
/// not, marks them as those of q (the caller computes them) and the moments as stale.
#[inline]
fn world_is_current(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) -> bool {
    let same_q = d
        .world_q
        .iter()
        .zip(q)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    if d.world_key == Some(m.instance.0) && same_q {
        return true;
    }
    d.world_key = Some(m.instance.0);
    d.world_q.copy_from_slice(q);
    d.moments_fresh = false;
    false
}

/// Body i's world pose from sin q_i, cos q_i (its parent's done before it).
#[inline(always)]
fn pose_body(m: &RigidBodyModel, d: &mut RigidBodyData, i: usize, s: f64, c: f64) {
    let b = &m.bodies[i];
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

/// The world kinematics at `q` for the algorithms called next at this same q (bit for
/// bit), with the joint sines and cosines taken by angle addition from the last q whose
/// kinematics were computed in full, joint by joint where q is within 1e-2 rad of it
/// (`update_world_near`): for inverse dynamics at the points of a central difference, or
/// at a measured q close to the reference. The results of those algorithms then differ
/// from a full evaluation by rounding only. Fails only on a length mismatch.
pub fn world_kinematics_near(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) -> Result<()> {
    check_data(m, d)?;
    check_len("len(q)", q.len(), m.nv())?;
    update_world_near(m, d, q);
    Ok(())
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

    /// The series sin e, cos e and the angle addition built on them are within a unit
    /// of rounding of libm over the whole near range (and exact at e = 0).
    #[test]
    fn small_sin_cos_and_angle_addition_match_libm() {
        assert_eq!(small_sin_cos(0.0), (0.0, 1.0));
        for k in -1000..=1000 {
            let e = NEAR_ANGLE * k as f64 / 1000.0;
            let (s, c) = small_sin_cos(e);
            assert!((s - e.sin()).abs() <= f64::EPSILON * e.abs(), "{e}");
            assert!((c - e.cos()).abs() <= f64::EPSILON, "{e}");
            for b in [-2.9, -1.0, 0.0, 1e-9, 0.4, 1.3, 3.1] {
                let (sb, cb) = f64::sin_cos(b);
                let (sn, cn) = (sb * c + cb * s, cb * c - sb * s);
                let (sw, cw) = (b + e).sin_cos();
                assert!((sn - sw).abs() <= 2.0 * f64::EPSILON, "{b} {e}");
                assert!((cn - cw).abs() <= 2.0 * f64::EPSILON, "{b} {e}");
            }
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
