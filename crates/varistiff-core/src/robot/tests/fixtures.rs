//! Builders shared by the robot tests (test-only): the built-in robots, arm7's reference
//! configuration, rest states, measurements and held references.

use super::*;
use crate::catalog;
use crate::control::{GainScheduler, GravityCompensation};
use crate::controller::ReferenceSample;
use crate::dynamics::{ModelKind, PlantParams};
use crate::preset::deflection_for_torque;
use crate::rigid::{gravity_torque, RigidBodyData, RigidBodyModel};

/// The path of the built-in robot `name`'s URDF.
pub(super) fn urdf(name: &str) -> String {
    format!(
        "{}/../../python/varistiff/data/robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// `name` with `qa` or VS joints and gravity scaled by `load`, reduced model.
pub(super) fn robot(name: &str, qa: bool, load: f64) -> Robot {
    let joint = if qa {
        catalog::qa_joint().unwrap()
    } else {
        catalog::vs_joint().unwrap()
    };
    let rigid = RigidBodyModel::from_urdf_file(urdf(name))
        .unwrap()
        .with_gravity([0.0, 0.0, -9.81 * load]);
    let n = rigid.nv();
    Robot::new(rigid, vec![joint; n], PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// arm7 with VS-Joints under gravity, reduced model.
pub(super) fn arm7() -> Robot {
    robot("arm7", false, 1.0)
}

/// `r` on the full model (4), the plant of `vs.simulate`.
pub(super) fn full(r: &Robot) -> Robot {
    Robot::new(
        r.rigid().clone(),
        r.transmissions()
            .iter()
            .map(|p| p.joint().clone())
            .collect(),
        PlantParams::new(ModelKind::Full),
    )
    .unwrap()
}

/// The arm7 cases' set-point q_d = (0.3 .. -0.2) (n joints, linear in the index).
pub(super) fn arm7_q_d(n: usize) -> Vec<f64> {
    (0..n).map(|i| 0.3 - 0.5 * i as f64 / 6.0).collect()
}

/// The arm7 cases' total stiffness k_tot = (80 .. 40) N m/rad (as `tests/test_robot_control.py`).
pub(super) fn arm7_k_tot(n: usize) -> Vec<f64> {
    (0..n).map(|i| 80.0 - 40.0 * i as f64 / 6.0).collect()
}

/// The decentralised controller with online gravity compensation (link-side until
/// `with_total_stiffness`), the single joint's scheduler, adjusters at `sigma`.
pub(super) fn online_feedback(robot: &Robot, sigma: &[f64]) -> RobotStateFeedback {
    online_feedback_with(
        robot,
        sigma,
        joint_scheduler().unwrap(),
        GainStructure::Decentralised,
    )
}

/// [`online_feedback`] with the scheduler `scheduler` of gain structure `structure`.
pub(super) fn online_feedback_with(
    robot: &Robot,
    sigma: &[f64],
    scheduler: GainScheduler,
    structure: GainStructure,
) -> RobotStateFeedback {
    let config = RobotFeedbackConfig {
        gravity: GravityCompensation::Online,
        structure,
        ..RobotFeedbackConfig::default()
    };
    RobotStateFeedback::new(robot, scheduler, RobotGainPolicy::Scheduled, config, sigma).unwrap()
}

/// The static rest at `q` under gravity with the adjusters at `sigma`: the plant state
/// x = (theta, q, sigma, 0, 0, 0), theta_i = q_i + phi_i(g_i(q), sigma_i) through each
/// joint's element inverse.
pub(super) fn rest_state(robot: &Robot, q: &[f64], sigma: &[f64]) -> Vec<f64> {
    let n = robot.n();
    let rigid = robot.rigid();
    let mut g = vec![0.0; n];
    gravity_torque(rigid, &mut RigidBodyData::new(rigid), q, &mut g).unwrap();
    let mut x = vec![0.0; 6 * n];
    for i in 0..n {
        let e = robot.transmissions()[i].joint().element();
        x[i] = q[i] + deflection_for_torque(e, g[i], sigma[i]).unwrap();
        x[n + i] = q[i];
        x[2 * n + i] = sigma[i];
    }
    x
}

/// The references holding `q_d`.
pub(super) fn hold(q_d: &[f64]) -> Vec<ReferenceSample> {
    q_d.iter()
        .map(|&q| ReferenceSample {
            q,
            ..ReferenceSample::default()
        })
        .collect()
}

/// The measurement of the plant state `y` = (theta, q, sigma, dtheta, dq, ..) at time `t`.
pub(super) fn measurement(y: &[f64], n: usize, t: f64) -> RobotMeasurement<'_> {
    RobotMeasurement {
        t,
        theta: &y[..n],
        q: &y[n..2 * n],
        sigma: &y[2 * n..3 * n],
        dtheta: &y[3 * n..4 * n],
        dq: &y[4 * n..5 * n],
    }
}

/// Deterministic uniform numbers in [0, 1).
pub(super) fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}
