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
mod control;
mod data;
mod delayed;
mod design;
pub mod dynamics;
mod linear;
pub mod modal;
mod modal_online;
mod modal_total_stiffness;
mod model;
mod result;
mod sampled;
mod sim;
mod state_feedback;
mod stepper;

#[cfg(test)]
mod conditioning_tests;
#[cfg(test)]
mod linearisation_tests;
#[cfg(test)]
mod long_run_tests;
#[cfg(test)]
mod modal_bounds_tests;
#[cfg(test)]
mod sampled_tests;
#[cfg(test)]
mod stream_tests;
#[cfg(test)]
mod test_fixtures;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod total_stiffness_tests;

pub use control::{
    RigidTerms, RobotCommand, RobotController, RobotMeasurement, RobotMotorPd, RobotOpenLoop,
};
pub use data::RobotData;
pub use delayed::RobotDelayed;
pub use design::design_at;
pub use linear::CoupledLoop;
/// The dense matrix type of the analysis API (nalgebra).
pub type Matrix = nalgebra::DMatrix<f64>;
pub use model::Robot;
pub use result::signal_names;
pub use result::{RobotResult, ROBOT_JOINT_SIGNALS, ROBOT_TOTAL_SIGNALS};
pub use sim::{simulate_robot, simulate_robot_streamed, simulate_robot_with, RobotScenario};
pub use state_feedback::{
    joint_scheduler, modal_scheduler, scheduler_for, GainStructure, RobotFeedbackConfig,
    RobotGainPolicy, RobotStateFeedback,
};
pub use stepper::RobotStepper;
#[cfg(test)]
mod modal_online_tests;
#[cfg(test)]
mod modal_total_stiffness_tests;
