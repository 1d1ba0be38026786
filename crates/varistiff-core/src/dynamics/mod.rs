//! Dynamics of a VSA joint: the full nonlinear model (4) in the generic form (5), the
//! reduced model (6)-(7), gravity, dissipation, the stiffness actuator and the end stop.
//! See `docs/dynamics.md` for the derivation and the modelling choices.

mod adjuster;
mod dissipation;
mod end_stop;
mod generic_form;
mod gravity;
mod momentum_form;
mod plant;
mod state;

#[cfg(test)]
mod tests;

pub use adjuster::Adjuster;
pub use dissipation::{smooth_coulomb, Dissipation, FrictionTorques};
pub use end_stop::{EndStop, EndStopEval};
pub use gravity::Gravity;
pub use momentum_form::MomentumForm;
pub use plant::{ModelKind, Plant, PlantParams, SpringState, TransmissionForces};
pub use state::{Energy, Inputs, State, StateDerivative};
