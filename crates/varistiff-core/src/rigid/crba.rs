//! Composite-rigid-body algorithm (Featherstone 2008, Table 6.2): the joint-space inertia
//! matrix M(q) of M ddq + C dq + g = tau.

use super::data::RigidBodyData;
use super::kinematics::{check_data, check_len, update_transforms};
use super::model::RigidBodyModel;
use super::spatial::Force;
use crate::error::Result;

/// The full symmetric mass matrix M(q) (kg m^2), row-major nv x nv into `mass`.
/// Fails only on a length mismatch; allocation-free.
pub fn crba(m: &RigidBodyModel, d: &mut RigidBodyData, q: &[f64], mass: &mut [f64]) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    check_len("len(q)", q.len(), n)?;
    check_len("len(mass)", mass.len(), n * n)?;
    update_transforms(m, d, q);
    for (i, b) in m.bodies.iter().enumerate() {
        d.inertia[i] = b.inertia;
    }
    for i in (0..n).rev() {
        if let Some(p) = m.bodies[i].parent {
            let ic = d.x[i].inertia_to_parent(&d.inertia[i]);
            d.inertia[p] = d.inertia[p].add(&ic);
        }
    }
    mass.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        let ax = m.bodies[i].axis;
        let ic = &d.inertia[i];
        // F = I^c_i S_i, with S_i = (axis, 0).
        let mut f = Force {
            n: ic.a * ax,
            f: ic.b.tr_mul(&ax),
        };
        mass[i * n + i] = ax.dot(&f.n);
        let mut j = i;
        while let Some(p) = m.bodies[j].parent {
            f = d.x[j].force_to_parent(&f);
            j = p;
            let mij = m.bodies[j].axis.dot(&f.n);
            mass[i * n + j] = mij;
            mass[j * n + i] = mij;
        }
    }
    Ok(())
}
