//! Simulation of a VSA joint: references and disturbances as data, sensors, fixed-step
//! integrators with a physics rate separate from the control rate, the run loop with
//! energy bookkeeping, and parallel batches. See `docs/dynamics.md`.

pub(crate) mod adaptive;
mod adaptive_joint;
mod batch;
mod config;
mod disturbance;
mod integrator;
mod long_run;
mod open_loop;
mod reference;
mod result;
pub(crate) mod runner;
pub(crate) mod sensor;
mod stepper;

#[cfg(test)]
mod tests;

pub use crate::signals::{Signal, N_SIGNALS, SIGNAL_NAMES};
pub use adaptive::{Tolerance, WorkCounters, ATOL_RANGE, MAX_ATTEMPTS_PER_SEGMENT, RTOL_RANGE};
pub use batch::{simulate_batch, simulate_batch_with, simulate_grid, BatchCase};
pub use config::{
    Channels, DivergenceBounds, Integrator, Scenario, SensorNoise, SimConfig, MAX_PHYSICS_STEPS,
    MAX_PHYSICS_STEPS_PER_PERIOD,
};
pub use disturbance::{ExternalTorque, PulseShape};
pub use long_run::{
    log_bytes, log_samples, LogStream, RunHooks, CHECK_EVERY_STEPS, CONTROL_STEP_WEIGHT,
};
pub use open_loop::OpenLoop;
pub use reference::Reference;
pub use result::{JointFailure, SimResult};
pub use runner::{simulate, simulate_with};
pub use stepper::{steps_of, Clock, JointStepper, MAX_STEPS_PER_ADVANCE};
