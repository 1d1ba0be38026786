//! Generalised momentum p = M(q) dq and the momentum observer's velocity term C(q, dq)' dq,
//! exactly and in one O(n) pass, from world-frame body momenta.
//!
//! With T = 1/2 dq' M dq, the Christoffel form of C (the one for which dM/dt = C + C')
//! gives (C' dq)_i = 1/2 dq' (dM/dq_i) dq = dT/dq_i (at fixed dq). In the world frame
//! (`kinematics::update_world`) body b moves with v_b = sum over its path of S_j dq_j and
//! carries the momentum h_b = I_b v_b; let H_i = sum of h_b over the subtree of joint i.
//! Then
//!
//!   p_i        = dT/ddq_i = S_i . H_i,
//!   (C' dq)_i  = dT/dq_i  = -(S_i x v_i) . H_i.
//!
//! The second line: turning q_i by e turns the whole subtree of i about S_i, so every S_j
//! below i becomes S_j + e S_i x S_j (v_b gains e S_i x (v_b - v_lambda(i))) and every
//! I_b becomes I_b + e (S_i x* I_b - I_b S_i x). Summed over b in the subtree, with
//! v . (s x* f) = -(s x v) . f, the terms leave -(S_i x v_lambda(i)) . H_i, and
//! S_i x v_lambda(i) = S_i x v_i since S_i x S_i = 0.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, update_world, world_inertia};
use super::model::RigidBodyModel;
use super::spatial::Motion;
use crate::error::Result;

/// Writes p = M(q) dq (N m s) and C(q, dq)' dq (N m) into `p` and `ct_dq` (nv each).
/// Fails only on a length mismatch; allocation-free.
pub fn momentum_and_coriolis_transpose(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
    p: &mut [f64],
    ct_dq: &mut [f64],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(dq)", dq.len(), n)?;
    check_len("len(p)", p.len(), n)?;
    check_len("len(ct_dq)", ct_dq.len(), n)?;
    update_world(m, d, q);
    for (i, b) in m.bodies.iter().enumerate() {
        let vp = b.parent.map_or(Motion::ZERO, |j| d.v[j]);
        let v = vp.add(&d.s_w[i].scale(dq[i]));
        d.v[i] = v;
        // d.f holds the subtree momentum H_i once the backward pass has reached i.
        d.f[i] = world_inertia(b, &d.rot_w[i], &d.pos_w[i]).mul(&v);
    }
    for i in (0..n).rev() {
        let s = d.s_w[i];
        let h = d.f[i];
        p[i] = s.dot(&h);
        ct_dq[i] = -s.cross_motion(&d.v[i]).dot(&h);
        if let Some(j) = m.bodies[i].parent {
            d.f[j] = d.f[j].add(&h);
        }
    }
    Ok(())
}
