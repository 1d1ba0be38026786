//! Recursive Newton-Euler inverse dynamics (Featherstone 2008, Table 5.1), in the world
//! frame, with gravity as a fictitious base acceleration -g:
//!
//!   tau = M(q) ddq + C(q, dq) dq + g(q)
//!
//! the left-hand side of the link equation M ddq + C dq + g = tau(phi, sigma) + tau_ext
//! (the paper's reduced model (6), per joint).

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_world};
use super::model::{Body, RigidBodyModel};
use super::spatial::{Force, Motion, M3, V3};
use crate::error::Result;

/// Inverse dynamics: `tau = M(q) ddq + C(q, dq) dq + g(q)` (N m). Slices of length nv
/// (rad, rad/s, rad/s^2); fails only on a length mismatch; allocation-free.
pub fn rnea(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    check_len("len(ddq)", ddq.len(), m.nv())?;
    rnea_impl(m, d, q, dq, Some(ddq), tau)
}

/// Bias forces `h = C(q, dq) dq + g(q)` (N m): RNEA with ddq = 0.
pub fn nonlinear_effects(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
    h: &mut [f64],
) -> Result<()> {
    rnea_impl(m, d, q, dq, None, h)
}

fn rnea_impl(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
    ddq: Option<&[f64]>,
    tau: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(dq)", dq.len(), n)?;
    check_len("len(tau)", tau.len(), n)?;
    update_world(m, d, q);
    let a0 = Motion {
        w: Default::default(),
        v: -gravity_vec(m),
    };
    // World frame: no transforms between bodies (see kinematics::update_world).
    for (i, b) in m.bodies.iter().enumerate() {
        let (vp, ap) = match b.parent {
            Some(p) => (d.v[p], d.a[p]),
            None => (Motion::ZERO, a0),
        };
        let s = d.s_w[i];
        let vj = s.scale(dq[i]);
        let v = vp.add(&vj);
        let mut a = ap.add(&v.cross_motion(&vj));
        if let Some(ddq) = ddq {
            a = a.add(&s.scale(ddq[i]));
        }
        d.f[i] = body_force(b, &d.rot_w[i], &d.pos_w[i], &v, &a);
        d.v[i] = v;
        d.a[i] = a;
    }
    for i in (0..n).rev() {
        tau[i] = d.s_w[i].dot(&d.f[i]);
        if let Some(p) = m.bodies[i].parent {
            let f = d.f[i];
            d.f[p] = d.f[p].add(&f);
        }
    }
    Ok(())
}

/// The net spatial force I a + v x* (I v) on body `b` (world frame, at the world origin)
/// for its spatial velocity v = (w, v_O) and acceleration a = (alpha, a_O), from
/// Newton-Euler about the centre of mass c instead of the 6x6 products: the centre's
/// velocity v_c = v_O + w x c and classical acceleration a_c = a_O + alpha x c + w x v_c
/// give f = m a_c and n = I_c alpha + w x (I_c w) + c x f, with the world inertia about
/// the centre I_c = R I_com R' applied as i_min x + (R u_1)(R u_1 . x) + (R u_2)(R u_2 . x)
/// (`Body::i_aniso`). It skips the inertia about the origin (`world_inertia`) and two
/// products with it: equal to the spatial form to rounding, ~40 % fewer operations.
#[inline]
fn body_force(b: &Body, rot: &M3, pos: &V3, v: &Motion, a: &Motion) -> Force {
    let c = pos + rot * b.com;
    let (w1, w2) = (rot * b.i_aniso[0], rot * b.i_aniso[1]);
    let i_c = |x: &V3| x * b.i_min + w1 * w1.dot(x) + w2 * w2.dot(x);
    let v_c = v.v + v.w.cross(&c);
    let a_c = a.v + a.w.cross(&c) + v.w.cross(&v_c);
    let f = a_c * b.mass;
    Force {
        n: i_c(&a.w) + v.w.cross(&i_c(&v.w)) + c.cross(&f),
        f,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::kinematics::world_inertia;
    use crate::rigid::spatial::{rpy, Transform};

    /// The centre-of-mass form equals the spatial one, I a + v x* (I v) with the world
    /// inertia about the origin, for general, symmetric and point-mass bodies.
    #[test]
    fn body_force_equals_the_spatial_form() {
        let base = rpy(0.4, -0.9, 2.1);
        let general = base * M3::from_diagonal(&V3::new(0.02, 0.05, 0.06)) * base.transpose();
        let top = M3::from_diagonal(&V3::new(0.011, 0.011, 0.004));
        let (rot, pos) = (rpy(-1.3, 0.6, 0.8), V3::new(0.2, 0.5, -0.4));
        let v = Motion {
            w: V3::new(0.7, -1.1, 0.3),
            v: V3::new(-0.4, 0.9, 1.6),
        };
        let a = Motion {
            w: V3::new(-2.0, 0.5, 1.2),
            v: V3::new(0.3, -9.0, 4.0),
        };
        for i_com in [general, top, M3::zeros()] {
            let com = V3::new(0.03, -0.12, 0.25);
            let b = Body::new(None, Transform::IDENTITY, V3::z(), 2.7, com, i_com);
            let inertia = world_inertia(&b, &rot, &pos);
            let want = inertia.mul(&a).add(&v.cross_force(&inertia.mul(&v)));
            let got = body_force(&b, &rot, &pos, &v, &a);
            assert!(
                (got.n - want.n).norm() < 1e-13 * want.n.norm(),
                "{got:?} vs {want:?}"
            );
            assert!(
                (got.f - want.f).norm() < 1e-13 * want.f.norm(),
                "{got:?} vs {want:?}"
            );
        }
    }
}
