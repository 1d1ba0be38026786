//! p = M dq and C' dq from `momentum_and_coriolis_transpose` against independent routes:
//! p against CRBA times dq; C' dq against the central difference of the kinetic energy
//! (C' dq = dT/dq) and against dM/dt dq - C dq (the definition through dM/dt = C + C',
//! dM/dt along dq by a central difference of CRBA, C dq = h(q, dq) - g(q)).

use crate::rigid_common;

use rigid_common::*;
use varistiff_core::rigid::{
    crba, gravity_torque, kinetic_energy, momentum_and_coriolis_transpose, nonlinear_effects,
    RigidBodyData, RigidBodyModel,
};

fn terms(m: &RigidBodyModel, q: &[f64], dq: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = m.nv();
    let (mut p, mut c) = (vec![0.0; n], vec![0.0; n]);
    let mut d = RigidBodyData::new(m);
    momentum_and_coriolis_transpose(m, &mut d, q, dq, &mut p, &mut c).unwrap();
    (p, c)
}

fn m_times(m: &RigidBodyModel, q: &[f64], v: &[f64]) -> Vec<f64> {
    let n = m.nv();
    let mut mm = vec![0.0; n * n];
    crba(m, &mut RigidBodyData::new(m), q, &mut mm).unwrap();
    (0..n)
        .map(|i| (0..n).map(|j| mm[i * n + j] * v[j]).sum())
        .collect()
}

#[test]
fn momentum_is_the_mass_matrix_times_the_velocity() {
    for m in all_models() {
        let mut r = rng(11);
        for _ in 0..20 {
            let q = uniform(&mut r, m.nv(), 3.0);
            let dq = uniform(&mut r, m.nv(), 4.0);
            let (p, _) = terms(&m, &q, &dq);
            let want = m_times(&m, &q, &dq);
            assert!(
                rel_err(&p, &want) < 1e-12,
                "{}: {p:?} vs {want:?}",
                m.name()
            );
        }
    }
}

#[test]
fn coriolis_transpose_term_is_the_kinetic_energy_gradient() {
    for m in all_models() {
        let n = m.nv();
        let mut r = rng(12);
        let mut d = RigidBodyData::new(&m);
        let mut biggest = 0.0f64;
        for _ in 0..20 {
            let q = uniform(&mut r, n, 3.0);
            let dq = uniform(&mut r, n, 4.0);
            let (_, c) = terms(&m, &q, &dq);
            let e = 1e-5;
            let fd: Vec<f64> = (0..n)
                .map(|i| {
                    let (mut a, mut b) = (q.clone(), q.clone());
                    a[i] += e;
                    b[i] -= e;
                    (kinetic_energy(&m, &mut d, &a, &dq).unwrap()
                        - kinetic_energy(&m, &mut d, &b, &dq).unwrap())
                        / (2.0 * e)
                })
                .collect();
            // central difference: truncation ~e^2 T''' and rounding ~1e-16 T / e
            assert!(rel_err(&c, &fd) < 1e-8, "{}: {c:?} vs {fd:?}", m.name());
            biggest = biggest.max(c.iter().fold(0.0f64, |a, v| a.max(v.abs())));
        }
        // the serial arms' kinetic energy depends on q: the check is not 0 = 0
        if ["planar_2r", "arm7"].contains(&m.name()) {
            assert!(biggest > 0.1, "{}: {biggest}", m.name());
        }
    }
}

#[test]
fn coriolis_transpose_term_is_dm_dt_dq_minus_c_dq() {
    for m in all_models() {
        let n = m.nv();
        let mut r = rng(13);
        let mut d = RigidBodyData::new(&m);
        for _ in 0..10 {
            let q = uniform(&mut r, n, 3.0);
            let dq = uniform(&mut r, n, 4.0);
            let (_, c) = terms(&m, &q, &dq);
            let e = 1e-5;
            let ahead: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + e * b).collect();
            let behind: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a - e * b).collect();
            let (ma, mb) = (m_times(&m, &ahead, &dq), m_times(&m, &behind, &dq));
            let (mut h, mut g) = (vec![0.0; n], vec![0.0; n]);
            nonlinear_effects(&m, &mut d, &q, &dq, &mut h).unwrap();
            gravity_torque(&m, &mut d, &q, &mut g).unwrap();
            let want: Vec<f64> = (0..n)
                .map(|i| (ma[i] - mb[i]) / (2.0 * e) - (h[i] - g[i]))
                .collect();
            assert!(rel_err(&c, &want) < 1e-7, "{}: {c:?} vs {want:?}", m.name());
        }
    }
}
