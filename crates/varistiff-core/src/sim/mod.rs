//! Simulation of a VSA joint: references and disturbances as data, sensors, fixed-step
//! integrators with a physics rate separate from the control rate, the run loop with
//! energy bookkeeping, and parallel batches. See `docs/dynamics.md`.

mod batch;
mod config;
mod disturbance;
mod integrator;
mod open_loop;
mod reference;
mod result;
mod runner;
mod sensor;

#[cfg(test)]
mod tests;

pub use batch::{simulate_batch, simulate_grid, BatchCase};
pub use config::{Channels, DivergenceBounds, Integrator, Scenario, SensorNoise, SimConfig};
pub use disturbance::{ExternalTorque, PulseShape};
pub use open_loop::OpenLoop;
pub use reference::Reference;
pub use result::{Signal, SimResult, N_SIGNALS, SIGNAL_NAMES};
pub use runner::simulate;
