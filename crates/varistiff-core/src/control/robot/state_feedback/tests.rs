//! The step's rigid-body inputs (`RobotStateFeedback::rigid_inputs`) against the full
//! computations on fresh workspaces that they replace (the step before the partial and
//! nearby evaluations): M(q) or its diagonal, dg/dq(q_d) or its diagonal, g at q_d and
//! q, the three RNEA passes of tau_d and their central differences, on planar_2r, arm7 and
//! random kinematic trees at random states, both designs, with gravity at q_d or online.

use super::*;
use crate::catalog;
use crate::control::GravityCompensation;
use crate::dynamics::{ModelKind, PlantParams};
use crate::rigid::{JointSpec, MassProperties, RigidBodyModel, DEFAULT_GRAVITY};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn urdf_model(name: &str) -> RigidBodyModel {
    let path = format!(
        "{}/../../python/varistiff/data/robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    RigidBodyModel::from_urdf_file(path).unwrap()
}

/// A random tree of `n` revolute joints with random frames, axes and mass properties.
fn random_tree(rng: &mut Pcg64, n: usize) -> RigidBodyModel {
    let mut u = |w: f64| rng.gen_range(-w..w);
    let joints: Vec<JointSpec> = (0..n)
        .map(|i| {
            let parent = if i == 0 {
                None
            } else {
                Some(((u(1.0) * 0.5 + 0.5) * i as f64) as usize % i)
            };
            let (a, b) = (0.01 + u(0.03).abs(), 0.01 + u(0.03).abs());
            let c = (a - b).abs() + (0.2 + u(0.6).abs()) * 2.0 * a.min(b);
            let off = u(0.1 * a.min(b));
            JointSpec {
                name: format!("j{i}"),
                parent,
                origin_xyz: [u(0.3), u(0.3), u(0.3)],
                origin_rpy: [u(3.0), u(3.0), u(3.0)],
                axis: [u(1.0), u(1.0), 1.0 + u(0.5)],
                body: MassProperties {
                    mass: 0.3 + u(2.0).abs(),
                    com: [u(0.2), u(0.2), u(0.2)],
                    inertia_com: [[a, off, 0.0], [off, b, 0.0], [0.0, 0.0, c]],
                },
            }
        })
        .collect();
    RigidBodyModel::from_joints("random", &joints, DEFAULT_GRAVITY).unwrap()
}

/// max |a - b| / max(1, max |b|).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// tau_d at virtual time s along the reference's Taylor curve on a fresh workspace.
fn fresh_tau(model: &RigidBodyModel, refs: &[ReferenceSample], s: f64) -> Vec<f64> {
    let n = refs.len();
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (i, r) in refs.iter().enumerate() {
        let (s2, s3, s4) = (s * s / 2.0, s * s * s / 6.0, s * s * s * s / 24.0);
        q[i] = r.q + s * r.dq + s2 * r.ddq + s3 * r.d3q + s4 * r.d4q;
        v[i] = r.dq + s * r.ddq + s2 * r.d3q + s3 * r.d4q;
        a[i] = r.ddq + s * r.d3q + s2 * r.d4q;
    }
    let mut tau = vec![0.0; n];
    rnea(model, &mut RigidBodyData::new(model), &q, &v, &a, &mut tau).unwrap();
    tau
}

#[test]
fn step_inputs_equal_the_full_computations_to_rounding() {
    let mut rng = Pcg64::seed_from_u64(11);
    let joint = catalog::vs_joint().unwrap();
    let sigma0 = joint.element().sigma_from_fraction(0.5).unwrap();
    let mut models = vec![urdf_model("planar_2r"), urdf_model("arm7")];
    for n in [1, 3, 5, 8] {
        models.push(random_tree(&mut rng, n));
    }
    for model in &models {
        let n = model.nv();
        let robot = Robot::new(
            model.clone(),
            vec![joint.clone(); n],
            PlantParams::new(ModelKind::Reduced),
        )
        .unwrap();
        for (structure, gravity) in [
            (GainStructure::Decentralised, GravityCompensation::Desired),
            (GainStructure::Decentralised, GravityCompensation::Online),
            (GainStructure::Modal, GravityCompensation::Desired),
        ] {
            let config = RobotFeedbackConfig {
                structure,
                gravity,
                ..RobotFeedbackConfig::default()
            };
            let scheduler = scheduler_for(structure, Design::Paper).unwrap();
            let sigma = vec![sigma0; n];
            let mut ctrl = RobotStateFeedback::new(
                &robot,
                scheduler,
                RobotGainPolicy::Scheduled,
                config,
                &sigma,
            )
            .unwrap();
            // several steps on one controller: the workspace's caches carry over
            for draw in 0..40 {
                // tracking errors inside and beyond the angle-addition range
                let err = [1e-6, 3e-3, 0.3][draw % 3];
                let q: Vec<f64> = (0..n).map(|_| rng.gen_range(-2.5..2.5)).collect();
                let refs: Vec<ReferenceSample> = q
                    .iter()
                    .map(|&qi| ReferenceSample {
                        q: qi + rng.gen_range(-err..err),
                        dq: rng.gen_range(-3.0..3.0),
                        ddq: rng.gen_range(-20.0..20.0),
                        d3q: rng.gen_range(-200.0..200.0),
                        d4q: rng.gen_range(-2000.0..2000.0),
                    })
                    .collect();
                let zeros = vec![0.0; n];
                let meas = RobotMeasurement {
                    t: 0.0,
                    theta: &q,
                    dtheta: &zeros,
                    q: &q,
                    dq: &zeros,
                    sigma: &sigma,
                };
                for (i, r) in refs.iter().enumerate() {
                    ctrl.q[i] = r.q;
                }
                ctrl.rigid_inputs(&meas, &refs).unwrap();

                let q_d: Vec<f64> = refs.iter().map(|r| r.q).collect();
                let (mut mass, mut dg) = (vec![0.0; n * n], vec![0.0; n * n]);
                crba(model, &mut RigidBodyData::new(model), &q, &mut mass).unwrap();
                gravity_jacobian(model, &mut RigidBodyData::new(model), &q_d, &mut dg).unwrap();
                let (mut g_d, mut g_q) = (vec![0.0; n], vec![0.0; n]);
                gravity_torque(model, &mut RigidBodyData::new(model), &q_d, &mut g_d).unwrap();
                gravity_torque(model, &mut RigidBodyData::new(model), &q, &mut g_q).unwrap();
                let tag = format!("{} {structure:?} {gravity:?} draw {draw}", model.name());
                let diag = |m: &[f64]| (0..n).map(|i| m[i * n + i]).collect::<Vec<_>>();
                match structure {
                    GainStructure::Decentralised => {
                        assert!(rel(&diag(&ctrl.mass), &diag(&mass)) < 1e-12, "{tag} M_ii");
                        assert!(rel(&diag(&ctrl.dg_dq), &diag(&dg)) < 1e-12, "{tag} G_ii");
                        // the analysis matrices are the full ones, as before
                        let cl = ctrl.coupled_loop();
                        assert_eq!(cl.mass.as_slice().len(), n * n);
                        for i in 0..n {
                            for j in 0..n {
                                assert_eq!(cl.mass[(i, j)].to_bits(), mass[i * n + j].to_bits());
                                assert_eq!(cl.dg_dq[(i, j)].to_bits(), dg[i * n + j].to_bits());
                            }
                        }
                    }
                    GainStructure::Modal => {
                        assert!(rel(&ctrl.mass, &mass) < 1e-12, "{tag} M");
                        assert!(rel(&ctrl.dg_dq, &dg) < 1e-12, "{tag} dg/dq");
                    }
                }
                assert!(rel(&ctrl.g_d, &g_d) < 1e-12, "{tag} g(q_d)");
                let g_now = if gravity == GravityCompensation::Online {
                    &g_q
                } else {
                    &g_d
                };
                assert!(rel(&ctrl.g_now, g_now) < 1e-12, "{tag} g_now");
                let passes = [-EPS, 0.0, EPS].map(|s| fresh_tau(model, &refs, s));
                let scale = passes.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
                for (k, want) in passes.iter().enumerate() {
                    let err =
                        rel(&ctrl.tau[k], want) * want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                    assert!(err < 1e-13 * scale, "{tag} pass {k}: {err:e}");
                }
                // the central differences, with that rounding amplified by 1/EPS, 4/EPS^2
                for i in 0..n {
                    let d1 = |t: &[Vec<f64>]| (t[2][i] - t[0][i]) / (2.0 * EPS);
                    let d2 = |t: &[Vec<f64>]| (t[2][i] - 2.0 * t[1][i] + t[0][i]) / (EPS * EPS);
                    let ours = [
                        ctrl.tau[0].clone(),
                        ctrl.tau[1].clone(),
                        ctrl.tau[2].clone(),
                    ];
                    assert!(
                        (d1(&ours) - d1(&passes)).abs() < 1e-13 * scale / EPS,
                        "{tag}"
                    );
                    assert!(
                        (d2(&ours) - d2(&passes)).abs() < 4e-13 * scale / (EPS * EPS),
                        "{tag}"
                    );
                }
            }
        }
    }
}
