//! The robot's preallocated workspace: everything the step loop writes.

use super::model::Robot;
use crate::rigid::RigidBodyData;

/// Workspace of a [`Robot`]: rigid-body data, integrator stages and per-joint buffers.
/// Build once with [`RobotData::new`]; every step reuses it without allocating.
#[derive(Clone, Debug)]
pub struct RobotData {
    pub(super) rigid: RigidBodyData,
    /// Link-side generalised forces handed to the articulated-body pass (N m).
    pub(super) tau_link: Vec<f64>,
    /// Per-joint armature J_phi B / (B + J_phi) of the eliminated full model (kg m^2).
    pub(super) armature: Vec<f64>,
    /// Per-joint motor-side force and J_phi over (B + J_phi) (full model elimination).
    pub(super) motor_force: Vec<f64>,
    pub(super) motor_coupling: Vec<f64>,
    /// Link accelerations from the articulated-body pass (rad/s^2).
    pub(super) ddq: Vec<f64>,
    /// RK4 stages and the stage state, each `state_len` long.
    pub(super) k: [Vec<f64>; 4],
    pub(super) stage: Vec<f64>,
    /// The integrated state `[theta, q, sigma, dtheta, dq, dsigma, E_diss, W_in]`.
    pub y: Vec<f64>,
    /// Per-joint inputs held over a control period.
    pub(super) tau_theta: Vec<f64>,
    pub(super) sigma_d: Vec<f64>,
    pub(super) tau_ext: Vec<f64>,
    /// Applied (saturated) motor torques at the last derivative (N m), for the log.
    pub(super) tau_m: Vec<f64>,
}

impl RobotData {
    /// A workspace sized for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.n();
        let len = robot.state_len();
        let z = |m: usize| vec![0.0; m];
        Self {
            rigid: RigidBodyData::new(&robot.rigid),
            tau_link: z(n),
            armature: z(n),
            motor_force: z(n),
            motor_coupling: z(n),
            ddq: z(n),
            k: [z(len), z(len), z(len), z(len)],
            stage: z(len),
            y: z(len),
            tau_theta: z(n),
            sigma_d: z(n),
            tau_ext: z(n),
            tau_m: z(n),
        }
    }
}
