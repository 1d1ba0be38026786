//! Builders shared by the observer tests: built-in robots with VS-Joints on the reduced
//! model, rest states under gravity, a motor PD holding them, a rectangular pulse.
#![allow(dead_code)]

use varistiff_core::catalog;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::observer::{ObservedController, ObserverSettings, Reaction};
use varistiff_core::preset::deflection_for_torque;
use varistiff_core::rigid::{gravity_torque, RigidBodyData, RigidBodyModel};
use varistiff_core::robot::{Robot, RobotMotorPd, RobotScenario};
use varistiff_core::sim::{ExternalTorque, PulseShape};

pub fn urdf(name: &str) -> String {
    format!(
        "{}/../../python/varistiff/data/robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// A built-in robot (or "joint": the one-link pendulum, m = 2 kg, l = 0.3 m, J_q = 0.25)
/// with VS-Joints, reduced model.
pub fn robot(name: &str) -> Robot {
    let rigid = if name == "joint" {
        RigidBodyModel::single_link("joint", 2.0, 0.3, 0.25).unwrap()
    } else {
        RigidBodyModel::from_urdf_file(urdf(name)).unwrap()
    };
    let n = rigid.nv();
    let joint = catalog::vs_joint().unwrap();
    Robot::new(rigid, vec![joint; n], PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// Each joint's adjuster at `frac` of its range.
pub fn sigma(robot: &Robot, frac: f64) -> Vec<f64> {
    robot
        .transmissions()
        .iter()
        .map(|p| {
            let (lo, hi) = p.joint().element().sigma_range();
            lo + frac * (hi - lo)
        })
        .collect()
}

/// At rest at `q` under gravity (deflections carry g(q)), holding q.
pub fn rest(robot: &Robot, q: &[f64], sigma: &[f64]) -> RobotScenario {
    let n = robot.n();
    let mut g = vec![0.0; n];
    let rigid = robot.rigid();
    gravity_torque(rigid, &mut RigidBodyData::new(rigid), q, &mut g).unwrap();
    let mut s = RobotScenario::hold(q, sigma);
    for i in 0..n {
        let e = robot.transmissions()[i].joint().element();
        s.initial[i] = q[i] + deflection_for_torque(e, g[i], sigma[i]).unwrap();
    }
    s
}

pub fn pulse(amplitude: f64, t0: f64, duration: f64) -> ExternalTorque {
    ExternalTorque::Pulse {
        amplitude,
        t0,
        duration,
        shape: PulseShape::Rectangular,
    }
}

pub fn motor_pd(robot: &Robot, sigma: &[f64]) -> RobotMotorPd {
    let n = robot.n();
    RobotMotorPd::new(
        robot,
        &vec![RobotMotorPd::DEFAULT_KP; n],
        &vec![RobotMotorPd::DEFAULT_KD; n],
        sigma,
    )
    .unwrap()
}

pub fn observed(
    robot: &Robot,
    sigma: &[f64],
    gain: f64,
    threshold: f64,
    reaction: Reaction,
    steps: usize,
) -> ObservedController<RobotMotorPd> {
    observed_with_band(robot, sigma, (gain, threshold), reaction, steps, None)
}

/// [`observed`] with an optional band-pass on the residual.
pub fn observed_with_band(
    robot: &Robot,
    sigma: &[f64],
    (gain, threshold): (f64, f64),
    reaction: Reaction,
    steps: usize,
    band: Option<varistiff_core::observer::BandPass>,
) -> ObservedController<RobotMotorPd> {
    let n = robot.n();
    let settings = ObserverSettings {
        gain: vec![gain; n],
        threshold: vec![threshold; n],
        band,
        reaction,
    };
    ObservedController::new(robot, motor_pd(robot, sigma), &settings, steps).unwrap()
}

/// tau_ext = A on [t0, t0 + w) through dr/dt = K (tau_ext - r), r(0) = 0, exactly.
pub fn lagged_pulse(a: f64, t0: f64, w: f64, k: f64, t: f64) -> f64 {
    if t < t0 {
        0.0
    } else if t < t0 + w {
        a * (1.0 - (-k * (t - t0)).exp())
    } else {
        a * (1.0 - (-k * w).exp()) * (-k * (t - t0 - w)).exp()
    }
}
