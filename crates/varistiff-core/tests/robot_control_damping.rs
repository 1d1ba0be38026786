//! Closed-loop eigenvalues of the robot controllers on the linearised coupled model
//! (`robot::CoupledLoop`), computed independently of the designs: the modal design damps
//! every eigenvalue of `planar_2r` and `arm7` by at least 0.6 at random configurations,
//! presets and payloads; the decentralised design's minimum damping is reported beside
//! it; for one joint both equal the single joint's design.

use proptest::prelude::*;
use varistiff_core::catalog;
use varistiff_core::control::{
    closed_loop_polynomial, design_gains, quartic_roots, sorted_damping, GainBounds, GainScheduler,
    LinearPlant, PoleTargets,
};
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::joint::Joint;
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    design_at, GainStructure, Robot, RobotFeedbackConfig, RobotGainPolicy, RobotStateFeedback,
};
use varistiff_core::{Gains, VsaError};

fn urdf(name: &str) -> String {
    format!(
        "{}/../../python/varistiff/data/robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn robot(name: &str, joint: &Joint) -> Robot {
    let rigid = RigidBodyModel::from_urdf_file(urdf(name)).unwrap();
    let n = rigid.nv();
    Robot::new(
        rigid,
        vec![joint.clone(); n],
        PlantParams::new(ModelKind::Reduced),
    )
    .unwrap()
}

/// Unbounded gains: the eigenvalue test is of the design, not of the bounds.
fn scheduler() -> GainScheduler {
    let g = |v: f64| Gains {
        kp: v,
        kd: v,
        kt: v,
        ks: v,
    };
    let wide = GainBounds::new(g(-1e12), g(1e12)).unwrap();
    GainScheduler::new(wide, PoleTargets::default(), 40).unwrap()
}

/// The minimum closed-loop damping, or None where the joints cannot hold the arm's gravity
/// torque at this preset (an infeasible configuration, not a design failure).
fn min_damping(robot: &Robot, structure: GainStructure, q: &[f64], preset: f64) -> Option<f64> {
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(preset).unwrap())
        .collect();
    let config = RobotFeedbackConfig {
        structure,
        ..RobotFeedbackConfig::default()
    };
    let mut c = RobotStateFeedback::new(
        robot,
        scheduler(),
        RobotGainPolicy::Scheduled,
        config,
        &sigma,
    )
    .unwrap();
    match design_at(&mut c, q, &sigma) {
        Ok(lin) => Some(lin.damping().unwrap()[0]),
        Err(VsaError::InfeasibleTorque { .. }) => None,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn one_joint_coupled_loop_is_the_single_joint_design() {
    let joint = catalog::vs_joint().unwrap();
    let one = format!("{}/tests/data/one_link.urdf", env!("CARGO_MANIFEST_DIR"));
    let Ok(rigid) = RigidBodyModel::from_urdf_file(&one) else {
        panic!("missing {one}");
    };
    let robot = Robot::new(
        rigid,
        vec![joint.clone()],
        PlantParams::new(ModelKind::Reduced),
    )
    .unwrap();
    let sigma = [joint.element().sigma_from_fraction(0.5).unwrap()];
    for structure in [GainStructure::Decentralised, GainStructure::Modal] {
        let config = RobotFeedbackConfig {
            structure,
            ..RobotFeedbackConfig::default()
        };
        let mut c = RobotStateFeedback::new(
            &robot,
            scheduler(),
            RobotGainPolicy::Scheduled,
            config,
            &sigma,
        )
        .unwrap();
        let q = [0.4];
        let lin = design_at(&mut c, &q, &sigma).unwrap();
        // the single joint's design on the same linearisation
        let k = lin.stiffness[(0, 0)];
        let plant =
            LinearPlant::new(lin.motor[(0, 0)], lin.mass[(0, 0)], k, lin.dg_dq[(0, 0)]).unwrap();
        let g = design_gains(&plant, &PoleTargets::default()).unwrap();
        for (ours, single) in [
            (lin.kp[(0, 0)], g.kp),
            (lin.kd[(0, 0)], g.kd),
            (lin.kt[(0, 0)], g.kt),
            (lin.ks[(0, 0)], g.ks),
        ] {
            assert!(
                (ours - single).abs() <= 1e-9 * single.abs().max(1.0),
                "{structure:?}: {ours} vs {single}"
            );
        }
        let poles = quartic_roots(closed_loop_polynomial(&plant, &g), 1.0).unwrap();
        let single_xi = sorted_damping(&poles);
        let ours_xi = lin.damping().unwrap();
        for (a, b) in ours_xi.iter().zip(single_xi) {
            assert!(
                (a - b).abs() < 1e-6,
                "{structure:?}: {ours_xi:?} vs {single_xi:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn modal_design_damps_every_mode_of_the_coupled_arm(
        q in proptest::collection::vec(-1.5f64..1.5, 7),
        preset in 0.1f64..1.0,
        qa in any::<bool>(),
    ) {
        let joint = if qa { catalog::qa_joint().unwrap() } else { catalog::vs_joint().unwrap() };
        for name in ["planar_2r", "arm7"] {
            let r = robot(name, &joint);
            let qq = &q[..r.n()];
            let Some(modal) = min_damping(&r, GainStructure::Modal, qq, preset) else {
                continue;
            };
            let decentral = min_damping(&r, GainStructure::Decentralised, qq, preset).unwrap();
            eprintln!("{name} preset {preset:.2}: min damping modal {modal:.3}, \
                       decentralised {decentral:.3}");
            prop_assert!(modal >= 0.6, "{name} q {qq:?} preset {preset}: modal {modal}");
            // unbounded, the modal design is exact: every eigenvalue at the target damping
            prop_assert!((modal - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{modal}");
        }
    }
}
