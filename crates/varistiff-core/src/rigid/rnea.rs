//! Recursive Newton-Euler inverse dynamics (Featherstone 2008, Table 5.1), in the world
//! frame, with gravity as a fictitious base acceleration -g:
//!
//!   tau = M(q) ddq + C(q, dq) dq + g(q)
//!
//! the left-hand side of the link equation M ddq + C dq + g = tau(phi, sigma) + tau_ext
//! (the paper's reduced model (6), per joint).

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_world, world_inertia};
use super::model::RigidBodyModel;
use super::spatial::Motion;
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
        let inertia = world_inertia(b, &d.rot_w[i], &d.pos_w[i]);
        d.f[i] = inertia.mul(&a).add(&v.cross_force(&inertia.mul(&v)));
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
