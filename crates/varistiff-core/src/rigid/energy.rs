//! Kinetic and gravitational potential energy of the rigid bodies, computed from the body
//! velocities and world positions (independently of the mass matrix, so that the tests
//! can compare the two).

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, gravity_vec, update_transforms, update_world};
use super::model::RigidBodyModel;
use super::spatial::Motion;
use crate::error::Result;

/// Kinetic energy 1/2 dq' M(q) dq (J), as the sum of 1/2 v_i' I_i v_i over the bodies.
pub fn kinetic_energy(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: &[f64],
    dq: &[f64],
) -> Result<f64> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(dq)", dq.len(), n)?;
    update_transforms(m, d, q);
    let mut e = 0.0;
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
        e += 0.5 * v.dot(&b.inertia.mul(&v));
    }
    Ok(e)
}

/// Gravitational potential energy V_grav(q) = sum_i m_i (-g . c_i) (J), c_i the centre of
/// mass of body i in the base frame. Its zero is at the base origin (every centre of mass
/// at the height of the base origin), so g(q) = dV_grav/dq; for the paper's pendulum
/// (zero hanging down) add m g l.
pub fn potential_energy(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64]) -> Result<f64> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    update_world(m, d, q);
    let grav = gravity_vec(m);
    let mut e = 0.0;
    for (i, b) in m.bodies.iter().enumerate() {
        let s = d.rot_w[i] * b.first_moment + d.pos_w[i] * b.mass;
        e -= grav.dot(&s);
    }
    Ok(e)
}
