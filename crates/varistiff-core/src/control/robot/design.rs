//! The gain design of a robot controller at a static configuration: what `varistiff gains
//! --robot` prints, and what the eigenvalue tests check.

use super::controller::{RobotCommand, RobotController, RobotMeasurement};
use super::linear::CoupledLoop;
use super::state_feedback::RobotStateFeedback;
use crate::controller::ReferenceSample;
use crate::error::{Result, VsaError};
use crate::preset::deflection_for_torque;
use crate::rigid::{gravity_torque, RigidBodyData};

/// Runs one step of `controller` at rest at the static equilibrium of configuration `q`
/// (each motor at theta_i = q_i + phi_i(g_i(q), sigma_i), the reference holding q) and
/// returns the linearised robot with the gains it designed there.
pub fn design_at(
    controller: &mut RobotStateFeedback,
    q: &[f64],
    sigma: &[f64],
) -> Result<CoupledLoop> {
    let robot = controller.robot().clone();
    let n = robot.n();
    if q.len() != n || sigma.len() != n {
        return Err(VsaError::Invalid {
            name: "q",
            value: q.len() as f64,
            valid: "one value per joint",
        });
    }
    let mut data = RigidBodyData::new(robot.rigid());
    let mut g = vec![0.0; n];
    gravity_torque(robot.rigid(), &mut data, q, &mut g)?;
    let mut theta = vec![0.0; n];
    for (i, plant) in robot.transmissions().iter().enumerate() {
        theta[i] = q[i] + deflection_for_torque(plant.joint().element(), g[i], sigma[i])?;
    }
    let zeros = vec![0.0; n];
    let meas = RobotMeasurement {
        t: 0.0,
        theta: &theta,
        dtheta: &zeros,
        q,
        dq: &zeros,
        sigma,
    };
    let reference: Vec<ReferenceSample> = q
        .iter()
        .map(|&q| ReferenceSample {
            q,
            ..ReferenceSample::default()
        })
        .collect();
    let mut cmd = RobotCommand::zeros(n);
    controller.reset();
    controller.step(&meas, &reference, &mut cmd)?;
    Ok(controller.coupled_loop())
}
