//! The partial and nearby rigid-body computations the controller step uses, against the
//! full ones: `crba_diagonal` is the diagonal of `crba`, `gravity_jacobian_diagonal` that
//! of `gravity_jacobian` (bit for bit), and the algorithms after `world_kinematics_near`
//! at a q close to the last full evaluation equal fresh evaluations to rounding, on the
//! built-in robots, the test URDFs and random kinematic trees.

use crate::rigid_common;

use proptest::prelude::*;
use varistiff_core::rigid::*;

/// A random tree of `n` revolute joints: random parents (a chain when `chain`), origins,
/// orientations, axes and mass properties (positive definite inertias about the centre of
/// mass, from a random rotation of random principal moments satisfying the triangle
/// inequality).
fn random_tree(vals: &[f64], n: usize, chain: bool) -> RigidBodyModel {
    let mut k = 0;
    let mut next = || {
        let v = vals[k % vals.len()];
        k += 1;
        v
    };
    let joints: Vec<JointSpec> = (0..n)
        .map(|i| {
            let parent = match (i, chain) {
                (0, _) => None,
                (_, true) => Some(i - 1),
                (_, false) => Some(
                    ((next() * 0.5 + 0.5) * i as f64)
                        .floor()
                        .min(i as f64 - 1.0) as usize,
                ),
            };
            let origin_xyz = [0.3 * next(), 0.3 * next(), 0.3 * next()];
            let origin_rpy = [3.0 * next(), 3.0 * next(), 3.0 * next()];
            let mut axis = [next(), next(), next()];
            if axis.iter().all(|a| a.abs() < 1e-3) {
                axis = [0.0, 0.0, 1.0];
            }
            let (a, b) = (0.01 + 0.05 * next().abs(), 0.01 + 0.05 * next().abs());
            // |a - b| < c < a + b
            let c = (a - b).abs() + (0.1 + 0.8 * next().abs()) * 2.0 * a.min(b);
            let r = spatial::rpy(3.0 * next(), 3.0 * next(), 3.0 * next());
            let i_com = r * spatial::M3::from_diagonal(&spatial::V3::new(a, b, c)) * r.transpose();
            let mut inertia_com = [[0.0; 3]; 3];
            for (row, out) in inertia_com.iter_mut().enumerate() {
                for (col, v) in out.iter_mut().enumerate() {
                    *v = 0.5 * (i_com[(row, col)] + i_com[(col, row)]);
                }
            }
            JointSpec {
                name: format!("j{i}"),
                parent,
                origin_xyz,
                origin_rpy,
                axis,
                body: MassProperties {
                    mass: 0.2 + 3.0 * next().abs(),
                    com: [0.2 * next(), 0.2 * next(), 0.2 * next()],
                    inertia_com,
                },
            }
        })
        .collect();
    RigidBodyModel::from_joints("random", &joints, DEFAULT_GRAVITY).unwrap()
}

/// The models of a case: the built-in and test ones, then random trees and chains.
fn model_of(which: usize, vals: &[f64]) -> RigidBodyModel {
    let fixed = rigid_common::all_models();
    if which < fixed.len() {
        fixed[which].clone()
    } else {
        let n = 1 + (which * 7 + (vals[0].abs() * 100.0) as usize) % 8;
        random_tree(&vals[1..], n, which.is_multiple_of(2))
    }
}

/// max |a - b| / max(1e-300, max |b|).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn diagonal(mat: &[f64], n: usize) -> Vec<f64> {
    (0..n).map(|i| mat[i * n + i]).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn crba_diagonal_is_the_diagonal_of_crba(
        which in 0usize..8,
        vals in proptest::collection::vec(-1.0..1.0f64, 160),
        scale in prop_oneof![Just(1.0), Just(4.0)],
    ) {
        let m = model_of(which, &vals);
        let n = m.nv();
        let q: Vec<f64> = vals[100..100 + n].iter().map(|v| scale * v).collect();
        let mut full = vec![0.0; n * n];
        crba(&m, &mut RigidBodyData::new(&m), &q, &mut full).unwrap();
        let mut diag = vec![0.0; n];
        // reused workspace (cached pose) and a fresh one
        let mut d = RigidBodyData::new(&m);
        crba_diagonal(&m, &mut d, &q, &mut diag).unwrap();
        prop_assert!(rel(&diag, &diagonal(&full, n)) < 1e-13, "{diag:?} vs {full:?}");
        crba(&m, &mut d, &q, &mut full).unwrap();
        crba_diagonal(&m, &mut d, &q, &mut diag).unwrap();
        prop_assert!(rel(&diag, &diagonal(&full, n)) < 1e-13);
        prop_assert!(diag.iter().all(|v| *v > 0.0));
    }

    #[test]
    fn gravity_jacobian_diagonal_is_the_diagonal_bit_for_bit(
        which in 0usize..8,
        vals in proptest::collection::vec(-1.0..1.0f64, 160),
    ) {
        let m = model_of(which, &vals);
        let n = m.nv();
        let q: Vec<f64> = vals[100..100 + n].iter().map(|v| 3.0 * v).collect();
        let mut full = vec![0.0; n * n];
        gravity_jacobian(&m, &mut RigidBodyData::new(&m), &q, &mut full).unwrap();
        let mut diag = vec![0.0; n];
        gravity_jacobian_diagonal(&m, &mut RigidBodyData::new(&m), &q, &mut diag).unwrap();
        let want = diagonal(&full, n);
        for (a, b) in diag.iter().zip(&want) {
            prop_assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    /// After a full evaluation at q0, the kinematics at q0 + dq (|dq_i| <= 2e-2: within
    /// and beyond the angle-addition range) give rnea, crba, g and dg/dq equal to a fresh
    /// evaluation to rounding, and a central second difference of tau along a curve
    /// through q0 equals the one of fresh evaluations to the rounding it amplifies.
    #[test]
    fn kinematics_near_a_full_evaluation_equal_fresh_ones_to_rounding(
        which in 0usize..8,
        vals in proptest::collection::vec(-1.0..1.0f64, 200),
        step in prop_oneof![Just(1e-5), Just(1e-3), Just(2e-2)],
    ) {
        let m = model_of(which, &vals);
        let n = m.nv();
        let q0: Vec<f64> = vals[100..100 + n].iter().map(|v| 3.0 * v).collect();
        let dq: Vec<f64> = vals[120..120 + n].iter().map(|v| 2.0 * v).collect();
        let ddq: Vec<f64> = vals[140..140 + n].to_vec();
        let q: Vec<f64> = q0.iter().zip(&vals[160..160 + n]).map(|(a, e)| a + step * e).collect();
        let mut d = RigidBodyData::new(&m);
        let mut tau0 = vec![0.0; n];
        rnea(&m, &mut d, &q0, &dq, &ddq, &mut tau0).unwrap(); // the full evaluation
        world_kinematics_near(&m, &mut d, &q).unwrap();
        let (mut near, mut fresh) = (vec![0.0; n], vec![0.0; n]);
        rnea(&m, &mut d, &q, &dq, &ddq, &mut near).unwrap();
        rnea(&m, &mut RigidBodyData::new(&m), &q, &dq, &ddq, &mut fresh).unwrap();
        let scale = fresh.iter().chain(&tau0).fold(1.0f64, |a, v| a.max(v.abs()));
        let err = near.iter().zip(&fresh).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        prop_assert!(err < 1e-12 * scale, "rnea {near:?} vs {fresh:?}");
        let (mut mn, mut mf) = (vec![0.0; n * n], vec![0.0; n * n]);
        crba(&m, &mut d, &q, &mut mn).unwrap();
        crba(&m, &mut RigidBodyData::new(&m), &q, &mut mf).unwrap();
        prop_assert!(rel(&mn, &mf) < 1e-12);
        gravity_jacobian(&m, &mut d, &q, &mut mn).unwrap();
        gravity_jacobian(&m, &mut RigidBodyData::new(&m), &q, &mut mf).unwrap();
        prop_assert!(rel(&mn, &mf) < 1e-12 || mf.iter().all(|v| v.abs() < 1e-12));
        // central second difference along q0 +- h dq: near and fresh points agree to the
        // rounding of tau amplified by 1/h^2
        let h = 1e-4;
        let mut second = [0.0f64; 2];
        for (k, fresh_points) in [false, true].into_iter().enumerate() {
            let mut dd = RigidBodyData::new(&m);
            let mut t0 = vec![0.0; n];
            rnea(&m, &mut dd, &q0, &dq, &ddq, &mut t0).unwrap();
            let mut sum = t0.iter().map(|v| -2.0 * v).collect::<Vec<_>>();
            for sgn in [-1.0, 1.0] {
                let qs: Vec<f64> = q0.iter().zip(&dq).map(|(a, v)| a + sgn * h * v).collect();
                let mut t = vec![0.0; n];
                if fresh_points {
                    rnea(&m, &mut RigidBodyData::new(&m), &qs, &dq, &ddq, &mut t).unwrap();
                } else {
                    world_kinematics_near(&m, &mut dd, &qs).unwrap();
                    rnea(&m, &mut dd, &qs, &dq, &ddq, &mut t).unwrap();
                }
                sum.iter_mut().zip(&t).for_each(|(s, v)| *s += v);
            }
            second[k] = sum[n - 1] / (h * h);
        }
        prop_assert!((second[0] - second[1]).abs() < 1e-12 * scale / (h * h));
    }
}

/// Near a full evaluation the cache still follows q: a near pose, then the full pose at
/// another q, then back near it; and a NaN joint angle propagates through the near path.
#[test]
fn near_kinematics_follow_q_and_propagate_nan() {
    let m = rigid_common::builtin("arm7");
    let n = m.nv();
    let mut d = RigidBodyData::new(&m);
    let q0: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.8).collect();
    let q1: Vec<f64> = q0.iter().map(|v| v + 3e-3).collect();
    let mut g = vec![0.0; n];
    let mut want = vec![0.0; n];
    for q in [&q0, &q1, &q0, &q1] {
        world_kinematics_near(&m, &mut d, q).unwrap();
        gravity_torque(&m, &mut d, q, &mut g).unwrap();
        gravity_torque(&m, &mut RigidBodyData::new(&m), q, &mut want).unwrap();
        assert!(rel(&g, &want) < 1e-12, "{g:?} vs {want:?}");
    }
    let mut bad = q1.clone();
    bad[3] = f64::NAN;
    world_kinematics_near(&m, &mut d, &bad).unwrap();
    gravity_torque(&m, &mut d, &bad, &mut g).unwrap();
    assert!(g.iter().any(|v| v.is_nan()));
    assert!(world_kinematics_near(&m, &mut d, &q0[..3]).is_err());
    let mut short = vec![0.0; n - 1];
    assert!(crba_diagonal(&m, &mut d, &q0, &mut short).is_err());
    assert!(gravity_jacobian_diagonal(&m, &mut d, &q0, &mut short).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// `rnea_near_pair` at two configurations near a full evaluation (within, at the edge
    /// of and beyond the near range) equals `rnea` on fresh workspaces at each to rounding,
    /// with or without a base held by the workspace, and leaves the workspace's pose as it
    /// was (`rnea` at q0 after it is bit for bit the one before); a central second
    /// difference from its two points equals the fresh one to the rounding it amplifies.
    #[test]
    fn rnea_near_pair_equals_two_fresh_rnea_to_rounding(
        which in 0usize..8,
        vals in proptest::collection::vec(-1.0..1.0f64, 240),
        step in prop_oneof![Just(1e-5), Just(1e-3), Just(2e-2)],
        first_use in proptest::bool::ANY,
    ) {
        let m = model_of(which, &vals);
        let n = m.nv();
        let q0: Vec<f64> = vals[100..100 + n].iter().map(|v| 3.0 * v).collect();
        let pick = |at: usize, w: f64| -> Vec<f64> { vals[at..at + n].iter().map(|v| w * v).collect() };
        let (dq, ddq) = ([pick(120, 2.0), pick(200, 1.5)], [pick(140, 1.0), pick(220, 3.0)]);
        let q = [
            q0.iter().zip(&vals[160..160 + n]).map(|(a, e)| a + step * e).collect::<Vec<_>>(),
            q0.iter().zip(&vals[180..180 + n]).map(|(a, e)| a - step * e).collect::<Vec<_>>(),
        ];
        let mut d = RigidBodyData::new(&m);
        let mut tau0 = vec![0.0; n];
        if !first_use {
            // a near evaluation first: full evaluations then keep their sines and cosines
            world_kinematics_near(&m, &mut d, &q[0]).unwrap();
        }
        rnea(&m, &mut d, &q0, &dq[0], &ddq[0], &mut tau0).unwrap(); // the full evaluation
        let (mut t0, mut t1) = (vec![0.0; n], vec![0.0; n]);
        rnea_near_pair(
            &m,
            &mut d,
            [&q[0], &q[1]],
            [&dq[0], &dq[1]],
            [&ddq[0], &ddq[1]],
            [&mut t0, &mut t1],
        )
        .unwrap();
        for (k, got) in [&t0, &t1].into_iter().enumerate() {
            let mut fresh = vec![0.0; n];
            rnea(&m, &mut RigidBodyData::new(&m), &q[k], &dq[k], &ddq[k], &mut fresh).unwrap();
            let scale = fresh.iter().chain(&tau0).fold(1.0f64, |a, v| a.max(v.abs()));
            let err = got.iter().zip(&fresh).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            prop_assert!(err < 1e-12 * scale, "lane {k}: {got:?} vs {fresh:?}");
        }
        let mut again = vec![0.0; n];
        rnea(&m, &mut d, &q0, &dq[0], &ddq[0], &mut again).unwrap();
        prop_assert_eq!(again.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            tau0.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        // the controller's use: tau at q0 -+ h dq (velocities and accelerations alike)
        let h = 1e-4;
        let qs = |sgn: f64| q0.iter().zip(&dq[0]).map(|(a, v)| a + sgn * h * v).collect::<Vec<_>>();
        let (qm, qp) = (qs(-1.0), qs(1.0));
        rnea_near_pair(
            &m,
            &mut d,
            [&qm, &qp],
            [&dq[0], &dq[0]],
            [&ddq[0], &ddq[0]],
            [&mut t0, &mut t1],
        )
        .unwrap();
        let (mut fm, mut fp) = (vec![0.0; n], vec![0.0; n]);
        rnea(&m, &mut RigidBodyData::new(&m), &qm, &dq[0], &ddq[0], &mut fm).unwrap();
        rnea(&m, &mut RigidBodyData::new(&m), &qp, &dq[0], &ddq[0], &mut fp).unwrap();
        let scale = tau0.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        for i in 0..n {
            let pair = (t1[i] - 2.0 * tau0[i] + t0[i]) / (h * h);
            let fresh = (fp[i] - 2.0 * tau0[i] + fm[i]) / (h * h);
            prop_assert!((pair - fresh).abs() < 1e-12 * scale / (h * h), "joint {i}: {pair} vs {fresh}");
        }
    }
}

/// Length mismatches are typed errors, and a NaN joint angle propagates to its lane only.
#[test]
fn rnea_near_pair_rejects_bad_lengths_and_propagates_nan() {
    let m = rigid_common::builtin("arm7");
    let n = m.nv();
    let mut d = RigidBodyData::new(&m);
    let q0: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.8).collect();
    let z = vec![0.0; n];
    let mut tau = [vec![0.0; n], vec![0.0; n]];
    let [a, b] = &mut tau;
    assert!(rnea_near_pair(&m, &mut d, [&q0, &q0[..3]], [&z, &z], [&z, &z], [a, b]).is_err());
    let mut short = vec![0.0; n - 1];
    assert!(rnea_near_pair(&m, &mut d, [&q0, &q0], [&z, &z], [&z, &z], [a, &mut short]).is_err());
    let mut bad = q0.clone();
    bad[3] = f64::NAN;
    rnea_near_pair(&m, &mut d, [&q0, &bad], [&z, &z], [&z, &z], [a, b]).unwrap();
    assert!(a.iter().all(|v: &f64| v.is_finite()));
    assert!(b.iter().any(|v: &f64| v.is_nan()));
}
