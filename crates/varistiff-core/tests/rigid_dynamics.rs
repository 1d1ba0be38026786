//! Physics tests of the rigid-body algorithms: closed form of the planar 2R arm, ABA
//! against CRBA + solve, RNEA against M ddq + h, dg/dq and g = dV/dq against finite
//! differences, kinetic energy against 1/2 dq' M dq, the one-link pendulum.

use crate::rigid_common;

use nalgebra::{DMatrix, DVector};
use rigid_common::*;
use varistiff_core::rigid::{
    aba, crba, gravity_jacobian, gravity_torque, kinetic_energy, nonlinear_effects,
    potential_energy, rnea, RigidBodyData, RigidBodyModel,
};
use varistiff_core::VsaError;

const G: f64 = 9.81;

fn mass_matrix(m: &RigidBodyModel, q: &[f64]) -> DMatrix<f64> {
    let n = m.nv();
    let mut d = RigidBodyData::new(m);
    let mut mm = vec![0.0; n * n];
    crba(m, &mut d, q, &mut mm).unwrap();
    DMatrix::from_row_slice(n, n, &mm)
}

fn bias(m: &RigidBodyModel, q: &[f64], dq: &[f64]) -> Vec<f64> {
    let mut d = RigidBodyData::new(m);
    let mut h = vec![0.0; m.nv()];
    nonlinear_effects(m, &mut d, q, dq, &mut h).unwrap();
    h
}

fn grav(m: &RigidBodyModel, q: &[f64]) -> Vec<f64> {
    let mut d = RigidBodyData::new(m);
    let mut g = vec![0.0; m.nv()];
    gravity_torque(m, &mut d, q, &mut g).unwrap();
    g
}

/// Closed form of the planar 2R arm hanging down at q = 0 (joints about y, uniform rods).
struct Planar2r {
    m1: f64,
    m2: f64,
    l1: f64,
    lc1: f64,
    lc2: f64,
    i1: f64,
    i2: f64,
}

impl Planar2r {
    fn builtin() -> Self {
        // The numbers of python/varistiff/data/robots/planar_2r.urdf: uniform cylinders of
        // radius r, I = m (3 r^2 + l^2) / 12 about y, as written there (10 digits).
        let (m1, m2, l1, l2, r) = (2.0, 1.0, 0.5, 0.5, 0.03);
        let rod = |m: f64, l: f64| m * (3.0 * r * r + l * l) / 12.0;
        let (i1, i2) = (0.04211666667, 0.02105833333);
        assert!((i1 - rod(m1, l1)).abs() < 1e-11 && (i2 - rod(m2, l2)).abs() < 1e-11);
        Planar2r {
            m1,
            m2,
            l1,
            lc1: l1 / 2.0,
            lc2: l2 / 2.0,
            i1,
            i2,
        }
    }

    fn mass(&self, q: &[f64]) -> [[f64; 2]; 2] {
        let c2 = q[1].cos();
        let m22 = self.m2 * self.lc2 * self.lc2 + self.i2;
        let m12 = m22 + self.m2 * self.l1 * self.lc2 * c2;
        let m11 = self.m1 * self.lc1 * self.lc1
            + self.i1
            + self.m2 * (self.l1 * self.l1 + 2.0 * self.l1 * self.lc2 * c2)
            + m22;
        [[m11, m12], [m12, m22]]
    }

    /// C(q, dq) dq with h = -m2 l1 lc2 sin q2 (Spong, Hutchinson, Vidyasagar, 7.4).
    fn coriolis(&self, q: &[f64], dq: &[f64]) -> [f64; 2] {
        let h = -self.m2 * self.l1 * self.lc2 * q[1].sin();
        [
            h * dq[1] * dq[0] + h * (dq[0] + dq[1]) * dq[1],
            -h * dq[0] * dq[0],
        ]
    }

    fn gravity(&self, q: &[f64]) -> [f64; 2] {
        let s12 = (q[0] + q[1]).sin();
        [
            (self.m1 * self.lc1 + self.m2 * self.l1) * G * q[0].sin()
                + self.m2 * self.lc2 * G * s12,
            self.m2 * self.lc2 * G * s12,
        ]
    }
}

#[test]
fn planar_2r_matches_the_closed_form() {
    let m = builtin("planar_2r");
    assert_eq!(m.nv(), 2);
    assert_eq!(m.joint_names(), ["joint1", "joint2"]);
    let m0 = m.with_gravity([0.0; 3]);
    let cf = Planar2r::builtin();
    let mut r = rng(1);
    for _ in 0..50 {
        let q = uniform(&mut r, 2, 3.0);
        let dq = uniform(&mut r, 2, 4.0);
        let mm = mass_matrix(&m, &q);
        let want = cf.mass(&q);
        for i in 0..2 {
            for j in 0..2 {
                assert!((mm[(i, j)] - want[i][j]).abs() < 1e-13, "M[{i}{j}]");
            }
        }
        let c = bias(&m0, &q, &dq);
        assert!(rel_err(&c, &cf.coriolis(&q, &dq)) < 1e-13, "C dq");
        let g = grav(&m, &q);
        assert!(rel_err(&g, &cf.gravity(&q)) < 1e-13, "g");
        let h = bias(&m, &q, &dq);
        let want_h: Vec<f64> = (0..2).map(|i| c[i] + g[i]).collect();
        assert!(rel_err(&h, &want_h) < 1e-13, "h = C dq + g");
    }
}

#[test]
fn aba_equals_crba_followed_by_a_solve() {
    let mut r = rng(2);
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        for trial in 0..20 {
            let q = uniform(&mut r, n, 3.0);
            let dq = uniform(&mut r, n, 3.0);
            let tau = uniform(&mut r, n, 20.0);
            let arm: Vec<f64> = if trial % 2 == 0 {
                vec![0.0; n]
            } else {
                uniform(&mut r, n, 1.0).iter().map(|a| a.abs()).collect()
            };
            let mut mm = mass_matrix(&m, &q);
            for i in 0..n {
                mm[(i, i)] += arm[i];
            }
            let h = bias(&m, &q, &dq);
            let rhs = DVector::from_iterator(n, (0..n).map(|i| tau[i] - h[i]));
            let want = mm
                .clone()
                .cholesky()
                .expect("M + armature is SPD")
                .solve(&rhs);
            let mut ddq = vec![0.0; n];
            aba(&m, &mut d, &q, &dq, &tau, &arm, &mut ddq).unwrap();
            let err = rel_err(&ddq, want.as_slice());
            assert!(err < 1e-10, "{}: ABA vs CRBA solve {err:e}", m.name());
        }
    }
}

#[test]
fn aba_with_zero_armature_is_the_plain_aba() {
    let m = builtin("arm7");
    let mut d = RigidBodyData::new(&m);
    let mut r = rng(3);
    let (q, dq, tau) = (
        uniform(&mut r, 7, 2.0),
        uniform(&mut r, 7, 2.0),
        uniform(&mut r, 7, 9.0),
    );
    let (mut a, mut b) = (vec![0.0; 7], vec![0.0; 7]);
    aba(&m, &mut d, &q, &dq, &tau, &[0.0; 7], &mut a).unwrap();
    aba(&m, &mut d, &q, &dq, &tau, &[], &mut b).unwrap();
    assert_eq!(a, b);
}

#[test]
fn rnea_equals_mass_matrix_times_ddq_plus_bias() {
    let mut r = rng(4);
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        for _ in 0..20 {
            let q = uniform(&mut r, n, 3.0);
            let dq = uniform(&mut r, n, 3.0);
            let ddq = uniform(&mut r, n, 5.0);
            let mut tau = vec![0.0; n];
            rnea(&m, &mut d, &q, &dq, &ddq, &mut tau).unwrap();
            let mm = mass_matrix(&m, &q);
            let h = bias(&m, &q, &dq);
            let want: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| mm[(i, j)] * ddq[j]).sum::<f64>() + h[i])
                .collect();
            assert!(rel_err(&tau, &want) < 1e-12, "{}", m.name());
            // and the round trip through the forward dynamics
            let mut back = vec![0.0; n];
            aba(&m, &mut d, &q, &dq, &tau, &[], &mut back).unwrap();
            assert!(rel_err(&back, &ddq) < 1e-9, "{}: aba(rnea(ddq))", m.name());
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut r = rng(5);
    for m in all_models() {
        let q = uniform(&mut r, m.nv(), 3.0);
        let mm = mass_matrix(&m, &q);
        assert!((&mm - mm.transpose()).abs().max() == 0.0);
        assert!(mm.cholesky().is_some(), "{}", m.name());
    }
}

#[test]
fn gravity_torque_equals_rnea_at_rest() {
    let mut r = rng(6);
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let q = uniform(&mut r, n, 3.0);
        let mut tau = vec![0.0; n];
        rnea(&m, &mut d, &q, &vec![0.0; n], &vec![0.0; n], &mut tau).unwrap();
        assert!(rel_err(&grav(&m, &q), &tau) < 1e-12, "{}", m.name());
    }
}

#[test]
fn gravity_jacobian_matches_central_differences() {
    let mut r = rng(7);
    let eps = 1e-6;
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        for _ in 0..5 {
            let q = uniform(&mut r, n, 3.0);
            let mut jac = vec![0.0; n * n];
            gravity_jacobian(&m, &mut d, &q, &mut jac).unwrap();
            let mut fd = vec![0.0; n * n];
            for j in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += eps;
                qm[j] -= eps;
                let (gp, gm) = (grav(&m, &qp), grav(&m, &qm));
                for i in 0..n {
                    fd[i * n + j] = (gp[i] - gm[i]) / (2.0 * eps);
                }
            }
            let err = rel_err(&jac, &fd);
            assert!(err < 1e-7, "{}: dg/dq vs FD {err:e}", m.name());
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(jac[i * n + j], jac[j * n + i], "symmetric");
                }
            }
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    let mut r = rng(8);
    let eps = 1e-6;
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let q = uniform(&mut r, n, 3.0);
        let fd: Vec<f64> = (0..n)
            .map(|j| {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += eps;
                qm[j] -= eps;
                let vp = potential_energy(&m, &mut d, &qp).unwrap();
                let vm = potential_energy(&m, &mut d, &qm).unwrap();
                (vp - vm) / (2.0 * eps)
            })
            .collect();
        let err = rel_err(&grav(&m, &q), &fd);
        assert!(err < 1e-7, "{}: g vs dV/dq {err:e}", m.name());
    }
}

#[test]
fn kinetic_energy_is_half_dq_m_dq() {
    let mut r = rng(9);
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let q = uniform(&mut r, n, 3.0);
        let dq = uniform(&mut r, n, 3.0);
        let mm = mass_matrix(&m, &q);
        let v = DVector::from_column_slice(&dq);
        let want = 0.5 * v.dot(&(&mm * &v));
        let e = kinetic_energy(&m, &mut d, &q, &dq).unwrap();
        assert!((e - want).abs() < 1e-12 * want.max(1.0), "{}", m.name());
    }
}

#[test]
fn power_balance_de_dt_equals_dq_tau() {
    // d/dt (T + V) = dq' tau along the forward dynamics: checks ABA against the energies.
    let mut r = rng(10);
    for m in all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let q = uniform(&mut r, n, 3.0);
        let dq = uniform(&mut r, n, 3.0);
        let tau = uniform(&mut r, n, 10.0);
        let mut ddq = vec![0.0; n];
        aba(&m, &mut d, &q, &dq, &tau, &[], &mut ddq).unwrap();
        let dt = 1e-6;
        let mut energy = |s: f64| {
            let qs: Vec<f64> = (0..n)
                .map(|i| q[i] + s * dq[i] + 0.5 * s * s * ddq[i])
                .collect();
            let dqs: Vec<f64> = (0..n).map(|i| dq[i] + s * ddq[i]).collect();
            kinetic_energy(&m, &mut d, &qs, &dqs).unwrap()
                + potential_energy(&m, &mut d, &qs).unwrap()
        };
        let de = (energy(dt) - energy(-dt)) / (2.0 * dt);
        let power: f64 = (0..n).map(|i| dq[i] * tau[i]).sum();
        assert!(
            (de - power).abs() < 1e-6 * power.abs().max(1.0),
            "{}: {de} vs {power}",
            m.name()
        );
    }
}

#[test]
fn one_link_is_the_paper_pendulum() {
    let m = test_model("one_link");
    let prog = RigidBodyModel::single_link("one_link", 1.0, 0.3, 0.5).unwrap();
    let (mgl, j_q) = (1.0 * G * 0.3, 0.5);
    for model in [&m, &prog] {
        let mut d = RigidBodyData::new(model);
        for q in [-2.0, -0.3, 0.0, 0.7, 3.0] {
            let mut out = [0.0];
            gravity_torque(model, &mut d, &[q], &mut out).unwrap();
            assert!((out[0] - mgl * q.sin()).abs() < 1e-14);
            gravity_jacobian(model, &mut d, &[q], &mut out).unwrap();
            assert!((out[0] - mgl * q.cos()).abs() < 1e-14);
            crba(model, &mut d, &[q], &mut out).unwrap();
            assert!((out[0] - j_q).abs() < 1e-15);
            let v = potential_energy(model, &mut d, &[q]).unwrap();
            assert!((v + mgl * q.cos()).abs() < 1e-14, "V = -m g l cos q");
            aba(model, &mut d, &[q], &[1.3], &[0.4], &[0.1], &mut out).unwrap();
            assert!((out[0] - (0.4 - mgl * q.sin()) / (j_q + 0.1)).abs() < 1e-14);
        }
    }
}

#[test]
fn with_gravity_scales_g_and_keeps_m() {
    let m = builtin("arm7");
    let q = [0.3, -0.5, 0.2, 1.1, -0.4, 0.6, 0.1];
    let g1 = grav(&m, &q);
    let g2 = grav(&m.with_gravity([0.0, 0.0, -2.0 * G]), &q);
    assert!(g1.iter().any(|v| v.abs() > 1.0));
    for i in 0..7 {
        assert!((g2[i] - 2.0 * g1[i]).abs() < 1e-12);
    }
    assert_eq!(m.gravity(), [0.0, 0.0, -G]);
    let off = m.with_gravity([0.0; 3]);
    assert!(grav(&off, &q).iter().all(|v| *v == 0.0));
}

#[test]
fn length_mismatch_is_a_typed_error() {
    let m = builtin("planar_2r");
    let mut d = RigidBodyData::new(&m);
    let mut out2 = [0.0; 2];
    let err = gravity_torque(&m, &mut d, &[0.0; 3], &mut out2).unwrap_err();
    assert!(
        matches!(err, VsaError::OutOfRange { name: "len(q)", .. }),
        "{err}"
    );
    let err = crba(&m, &mut d, &[0.0; 2], &mut out2).unwrap_err();
    assert!(matches!(
        err,
        VsaError::OutOfRange {
            name: "len(mass)",
            ..
        }
    ));
    let err = aba(
        &m, &mut d, &[0.0; 2], &[0.0; 2], &[0.0; 2], &[0.0; 1], &mut out2,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        VsaError::OutOfRange {
            name: "len(armature)",
            ..
        }
    ));
    let other = builtin("arm7");
    let err = rnea(
        &other,
        &mut d,
        &[0.0; 7],
        &[0.0; 7],
        &[0.0; 7],
        &mut [0.0; 7],
    )
    .unwrap_err();
    assert!(matches!(
        err,
        VsaError::OutOfRange {
            name: "RigidBodyData.nv",
            ..
        }
    ));
}

#[test]
fn urdf_and_programmatic_one_link_agree() {
    let a = test_model("one_link");
    let b = RigidBodyModel::single_link("one_link", 1.0, 0.3, 0.5).unwrap();
    assert_eq!(a.name(), b.name());
    assert_eq!(a.joint_names(), b.joint_names());
    let q = [0.4];
    let (mut da, mut db) = (RigidBodyData::new(&a), RigidBodyData::new(&b));
    let (mut ta, mut tb) = ([0.0], [0.0]);
    rnea(&a, &mut da, &q, &[0.7], &[-1.2], &mut ta).unwrap();
    rnea(&b, &mut db, &q, &[0.7], &[-1.2], &mut tb).unwrap();
    assert!((ta[0] - tb[0]).abs() < 1e-14);
}

#[test]
fn programmatic_planar_2r_equals_the_urdf() {
    use varistiff_core::rigid::{JointSpec, MassProperties, DEFAULT_GRAVITY};
    let rod = |m: f64, i: f64| MassProperties {
        mass: m,
        com: [0.0, 0.0, -0.25],
        inertia_com: [
            [i, 0.0, 0.0],
            [0.0, i, 0.0],
            [0.0, 0.0, m * 0.03 * 0.03 / 2.0],
        ],
    };
    let joint = |name: &str, parent, z: f64, body| JointSpec {
        name: name.into(),
        parent,
        origin_xyz: [0.0, 0.0, z],
        origin_rpy: [0.0; 3],
        axis: [0.0, 1.0, 0.0],
        body,
    };
    let spec = [
        joint("joint1", None, 0.0, rod(2.0, 0.04211666667)),
        joint("joint2", Some(0), -0.5, rod(1.0, 0.02105833333)),
    ];
    let prog = RigidBodyModel::from_joints("planar_2r", &spec, DEFAULT_GRAVITY).unwrap();
    let urdf = builtin("planar_2r");
    let mut r = rng(11);
    for _ in 0..10 {
        let q = uniform(&mut r, 2, 3.0);
        let dq = uniform(&mut r, 2, 3.0);
        assert!(
            (mass_matrix(&prog, &q) - mass_matrix(&urdf, &q))
                .abs()
                .max()
                < 1e-14
        );
        assert!(rel_err(&bias(&prog, &q, &dq), &bias(&urdf, &q, &dq)) < 1e-14);
    }
    // and the builder validates like the loader
    let mut bad = spec.clone();
    bad[1].body.mass = -1.0;
    assert!(RigidBodyModel::from_joints("x", &bad, DEFAULT_GRAVITY).is_err());
    let mut bad = spec.clone();
    bad[0].parent = Some(1);
    assert!(RigidBodyModel::from_joints("x", &bad, DEFAULT_GRAVITY).is_err());
}

#[test]
fn free_motion_conserves_energy_over_two_seconds() {
    // RK4 of the ABA with tau = 0: E_kin + E_pot stays constant (drift from the
    // integrator only, O(h^4)). Checks ABA against the independently computed energies.
    for m in [builtin("arm7"), test_model("branched")] {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let mut r = rng(12);
        let mut q = uniform(&mut r, n, 1.5);
        let mut dq = uniform(&mut r, n, 1.0);
        let zero = vec![0.0; n];
        let energy = |d: &mut RigidBodyData, q: &[f64], dq: &[f64]| {
            kinetic_energy(&m, d, q, dq).unwrap() + potential_energy(&m, d, q).unwrap()
        };
        let e0 = energy(&mut d, &q, &dq);
        let h = 1e-4;
        let acc = |d: &mut RigidBodyData, q: &[f64], dq: &[f64]| {
            let mut a = vec![0.0; n];
            aba(&m, d, q, dq, &zero, &[], &mut a).unwrap();
            a
        };
        let mut scale = 0.0f64;
        for _ in 0..20_000 {
            let k1v = acc(&mut d, &q, &dq);
            let k1q = dq.clone();
            let q2: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * k1q[i]).collect();
            let v2: Vec<f64> = (0..n).map(|i| dq[i] + 0.5 * h * k1v[i]).collect();
            let k2v = acc(&mut d, &q2, &v2);
            let q3: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * v2[i]).collect();
            let v3: Vec<f64> = (0..n).map(|i| dq[i] + 0.5 * h * k2v[i]).collect();
            let k3v = acc(&mut d, &q3, &v3);
            let q4: Vec<f64> = (0..n).map(|i| q[i] + h * v3[i]).collect();
            let v4: Vec<f64> = (0..n).map(|i| dq[i] + h * k3v[i]).collect();
            let k4v = acc(&mut d, &q4, &v4);
            for i in 0..n {
                q[i] += h / 6.0 * (k1q[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                dq[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
            scale = scale.max(kinetic_energy(&m, &mut d, &q, &dq).unwrap());
        }
        let drift = (energy(&mut d, &q, &dq) - e0).abs();
        // relative to the largest kinetic energy reached (the potential's zero is arbitrary)
        assert!(scale > 1.0, "{}: the arm moved", m.name());
        assert!(
            drift < 1e-6 * scale,
            "{}: drift {drift:e} of {scale}",
            m.name()
        );
    }
}

/// A workspace keeps the world kinematics of its last q (a cache keyed on the model
/// instance and q bit for bit): reusing one workspace across configurations, algorithms
/// and two models of the same size gives exactly what fresh workspaces give.
#[test]
fn a_reused_workspace_gives_the_results_of_fresh_ones() {
    let a = RigidBodyModel::single_link("a", 1.5, 0.3, 0.4).unwrap();
    let b = RigidBodyModel::single_link("b", 0.7, 0.1, 0.2).unwrap();
    let a2 = a.with_gravity([0.0, 0.0, -3.0]); // a clone: same bodies, other gravity
    let mut d = RigidBodyData::new(&a);
    let q = [0.7];
    let (dq, ddq) = ([0.3], [-1.2]);
    let mut out = [0.0];
    let mut once = |m: &RigidBodyModel, d: &mut RigidBodyData, which: u8| -> f64 {
        match which {
            0 => gravity_torque(m, d, &q, &mut out).unwrap(),
            1 => rnea(m, d, &q, &dq, &ddq, &mut out).unwrap(),
            2 => crba(m, d, &q, &mut out).unwrap(),
            _ => gravity_jacobian(m, d, &q, &mut out).unwrap(),
        }
        out[0]
    };
    for m in [&a, &b, &a2, &a, &b] {
        for which in [0u8, 3, 1, 2, 0, 3] {
            let reused = once(m, &mut d, which);
            let fresh = once(m, &mut RigidBodyData::new(m), which);
            assert_eq!(
                reused.to_bits(),
                fresh.to_bits(),
                "{} algorithm {which}",
                m.name()
            );
        }
    }
    // and the cached kinematics follow q: another q after a cached one
    let two = builtin("planar_2r");
    let mut d = RigidBodyData::new(&two);
    let mut g = [0.0; 2];
    for q in [[0.1, 0.2], [0.1, 0.2], [0.1, -0.2], [0.1, 0.2]] {
        gravity_torque(&two, &mut d, &q, &mut g).unwrap();
        assert_eq!(g.to_vec(), grav(&two, &q));
    }
}
