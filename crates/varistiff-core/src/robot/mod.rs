//! Robots with a VSA in every joint: a rigid-body kinematic tree (`crate::rigid`) driven
//! through one elastic transmission per joint (the single joint's element, motor, gear,
//! adjuster, dissipation and end stop, [`crate::dynamics::Plant`]).
//!
//! Equations of motion, extending (6)-(7) per joint with phi_i = theta_i - q_i
//! (Spong's reduced assumption: each rotor's kinetic energy is its own spin):
//!
//!   M(q) ddq + C(q, dq) dq + g(q) = tau(phi, sigma) + tau_ext      (link side)
//!   B ddtheta + tau(phi, sigma)    = tau_m                          (motor side)
//!
//! with B = diag(J_theta,i). The full model (4) adds per joint the deflection inertia
//! J_phi,i(phi_i) = alpha^2 J_c + J_r j_r^2 and its centrifugal term c_i; it couples
//! theta_i and q_i only, and is eliminated joint by joint (see [`dynamics`]) so that the
//! link accelerations come from one articulated-body pass with an armature.
//!
//! Model/data split: [`Robot`] is immutable and validated; [`RobotData`] is the
//! preallocated workspace that the step loop reuses (no allocation for any n).

mod adaptive;
mod data;
pub mod dynamics;
mod model;
mod result;
mod sim;
mod stepper;

#[cfg(test)]
mod tests;

// The robot controllers live in `crate::control::robot`; re-exported here so that a
// robot's whole API is one path (`varistiff_core::robot::*`).
pub use crate::control::robot::{
    design_at, joint_scheduler, modal, modal_scheduler, scheduler_for, CoupledLoop, GainStructure,
    RigidTerms, RobotCommand, RobotController, RobotDelayed, RobotFeedbackConfig, RobotGainPolicy,
    RobotMeasurement, RobotMotorPd, RobotOpenLoop, RobotStateFeedback,
};
pub use data::RobotData;
/// The dense matrix type of the analysis API (nalgebra).
pub type Matrix = nalgebra::DMatrix<f64>;
pub use model::Robot;
pub use result::signal_names;
pub use result::{RobotFailure, RobotResult, ROBOT_JOINT_SIGNALS, ROBOT_TOTAL_SIGNALS};
pub use sim::{simulate_robot, simulate_robot_streamed, simulate_robot_with, RobotScenario};
pub use stepper::RobotStepper;
