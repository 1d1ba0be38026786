//! Recursive Newton-Euler inverse dynamics (Featherstone 2008, Table 5.1), with gravity as
//! a fictitious base acceleration -g:
//!
//!   tau = M(q) ddq + C(q, dq) dq + g(q)
//!
//! the left-hand side of the link equation M ddq + C dq + g = tau(phi, sigma) + tau_ext
//! (the paper's reduced model (6), per joint).

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_transforms};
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
    update_transforms(m, d, q);
    let a0 = Motion {
        w: Default::default(),
        v: -gravity_vec(m),
    };
    for (i, b) in m.bodies.iter().enumerate() {
        let x = d.x[i];
        let (vp, ap) = match b.parent {
            Some(p) => (d.v[p], d.a[p]),
            None => (Motion::ZERO, a0),
        };
        let vj = Motion {
            w: b.axis * dq[i],
            v: Default::default(),
        };
        let v = x.motion(&vp).add(&vj);
        let mut a = x.motion(&ap).add(&v.cross_motion(&vj));
        if let Some(ddq) = ddq {
            a.w += b.axis * ddq[i];
        }
        let iv = b.inertia.mul(&v);
        d.f[i] = b.inertia.mul(&a).add(&v.cross_force(&iv));
        d.v[i] = v;
        d.a[i] = a;
    }
    for i in (0..n).rev() {
        let b = &m.bodies[i];
        tau[i] = b.axis.dot(&d.f[i].n);
        if let Some(p) = b.parent {
            let fp = d.x[i].force_to_parent(&d.f[i]);
            d.f[p] = d.f[p].add(&fp);
        }
    }
    Ok(())
}
