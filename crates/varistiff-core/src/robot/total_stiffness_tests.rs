//! Total-stiffness mode on a robot, (15)-(17) per joint with online gravity compensation:
//! the arm rests at q_d, a constant external torque deflects each joint by
//! tau_ext,i / k_tot,i (gravity compensated at the measured q), and sigma_d follows the load.

use super::tests::config;
use super::*;
use crate::catalog;
use crate::control::GravityCompensation;
use crate::dynamics::{ModelKind, PlantParams};
use crate::joint::Joint;
use crate::rigid::{gravity_torque, RigidBodyData, RigidBodyModel};
use crate::sim::ExternalTorque;

fn planar_2r(joint: &Joint) -> (RigidBodyModel, Robot) {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/varistiff/data/robots/planar_2r.urdf"
    );
    let rigid = RigidBodyModel::from_urdf_file(urdf).unwrap();
    let robot = Robot::new(
        rigid.clone(),
        vec![joint.clone(); 2],
        PlantParams::new(ModelKind::Reduced),
    )
    .unwrap();
    (rigid, robot)
}

/// The controller in total-stiffness mode and a scenario starting at the loaded rest.
fn setup(
    joint: &Joint,
    robot: &Robot,
    rigid: &RigidBodyModel,
    q_d: [f64; 2],
    k_tot: [f64; 2],
) -> (RobotStateFeedback, RobotScenario) {
    let sigma = vec![joint.element().sigma_from_fraction(0.5).unwrap(); 2];
    let config = RobotFeedbackConfig {
        gravity: GravityCompensation::Online,
        ..RobotFeedbackConfig::default()
    };
    let ctrl = RobotStateFeedback::new(
        robot,
        joint_scheduler().unwrap(),
        RobotGainPolicy::Scheduled,
        config,
        &sigma,
    )
    .unwrap()
    .with_total_stiffness(&k_tot, 3.0)
    .unwrap();
    let mut scen = RobotScenario::hold(&q_d, &sigma);
    let mut rd = RigidBodyData::new(rigid);
    let mut g = [0.0; 2];
    gravity_torque(rigid, &mut rd, &q_d, &mut g).unwrap();
    for i in 0..2 {
        let phi = crate::preset::deflection_for_torque(joint.element(), g[i], sigma[i]).unwrap();
        scen.initial[i] = q_d[i] + phi;
    }
    (ctrl, scen)
}

#[test]
fn total_stiffness_mode_rests_at_q_d_and_deflects_by_k_tot() {
    let joint = catalog::vs_joint().unwrap();
    let (rigid, robot) = planar_2r(&joint);
    let q_d = [0.4, -0.6];
    let k_tot = [60.0, 35.0];
    // at rest: the arm holds q_d under gravity
    let (mut ctrl, mut scen) = setup(&joint, &robot, &rigid, q_d, k_tot);
    scen.references[0] = crate::sim::Reference::SmoothStep {
        q0: q_d[0] - 0.2,
        q1: q_d[0],
        t0: 0.1,
        duration: 0.5,
    };
    scen.initial[0] -= 0.2;
    scen.initial[2] -= 0.2; // q_1 (theta_1 above): the move starts at rest, 0.2 rad back
    let mut data = RobotData::new(&robot);
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(6.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    for (i, &qd) in q_d.iter().enumerate() {
        let q = *r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
        assert!((q - qd).abs() < 1e-6, "joint {i}: rests at {q}, q_d = {qd}");
    }
    // sigma_d follows tau_d: the stiffness presets are not the fixed ones
    let fixed = joint.element().sigma_from_fraction(0.5).unwrap();
    assert!(ctrl.sigma_d().iter().all(|s| (s - fixed).abs() > 1e-6));

    // a constant torque on joint 2: Delta q_i = tau_ext,i / k_tot,i (gravity online)
    let tau_ext = 0.6;
    let (mut ctrl, mut scen) = setup(&joint, &robot, &rigid, q_d, k_tot);
    scen.disturbances[1] = ExternalTorque::Constant {
        tau: tau_ext,
        t0: 0.3,
    };
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(8.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    let dq: Vec<f64> = (0..2)
        .map(|i| r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap() - q_d[i])
        .collect();
    let predicted = tau_ext / k_tot[1];
    assert!(
        (dq[1] - predicted).abs() <= 0.02 * predicted.abs(),
        "joint 2: {} vs {predicted}",
        dq[1]
    );
    assert!(
        dq[0].abs() <= 0.02 * predicted.abs(),
        "joint 1 moved {}",
        dq[0]
    );
}

#[test]
fn total_stiffness_inputs_are_checked() {
    let joint = catalog::qa_joint().unwrap();
    let (_, robot) = planar_2r(&joint);
    let sigma = vec![joint.element().sigma_stiffest(); 2];
    let make = |structure| {
        RobotStateFeedback::new(
            &robot,
            joint_scheduler().unwrap(),
            RobotGainPolicy::Scheduled,
            RobotFeedbackConfig {
                structure,
                ..RobotFeedbackConfig::default()
            },
            &sigma,
        )
        .unwrap()
    };
    let d = GainStructure::Decentralised;
    assert!(make(d).with_total_stiffness(&[50.0], 3.0).is_err());
    assert!(make(d).with_total_stiffness(&[50.0, 0.0], 3.0).is_err());
    assert!(make(d)
        .with_total_stiffness(&[50.0, f64::NAN], 3.0)
        .is_err());
    assert!(make(d).with_total_stiffness(&[50.0, 40.0], 1.0).is_err());
    assert!(make(GainStructure::Modal)
        .with_total_stiffness(&[50.0, 40.0], 3.0)
        .is_err());
    assert!(make(d).with_total_stiffness(&[50.0, 40.0], 3.0).is_ok());
}
