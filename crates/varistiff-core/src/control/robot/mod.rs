//! The robot controllers (Section IV on n joints): the interface between the robot
//! simulator (or a real-time loop) and a controller, the paper's (12) decentralised and
//! modal, the held-gain and motor-PD baselines, zero torque, the delay, and the analysis of
//! the coupled closed loop (linearised, sampled). The robot model they control is
//! [`crate::robot::Robot`]; [`crate::robot`] re-exports this module's public API, and
//! [`crate::spec::RobotControllerSpec::build`] is the one factory.

mod controller;
mod delayed;
mod design;
mod linear;
pub mod modal;
mod modal_online;
mod modal_total_stiffness;
mod sampled;
pub(crate) mod state_feedback;

pub use controller::{
    RigidTerms, RobotCommand, RobotController, RobotMeasurement, RobotMotorPd, RobotOpenLoop,
};
pub use delayed::RobotDelayed;
pub use design::design_at;
pub use linear::CoupledLoop;
pub use state_feedback::{
    joint_scheduler, modal_scheduler, scheduler_for, GainStructure, RobotFeedbackConfig,
    RobotGainPolicy, RobotStateFeedback,
};
