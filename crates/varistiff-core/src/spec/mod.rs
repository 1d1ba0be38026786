//! The typed configuration a front end (Python, a C ABI, a config file) hands the core:
//! plant, scenario, simulation settings and controller (a joint's and a robot's), each with its one set of defaults
//! (`Default` here, derived from the runtime types' own defaults where they have them).
//!
//! Every type is plain data with `serde` support: unknown fields are rejected
//! (`deny_unknown_fields`), missing fields take the default, and [`SimSpec::prepare`]
//! turns a spec into the validated runtime objects ([`Plant`], [`Scenario`],
//! [`SimConfig`], a controller). Conversions destructure every spec exhaustively, so a
//! field added here and forgotten in the conversion is a compile error.

mod controller;
mod element;
mod plant;
mod robot;
mod scenario;
mod settings;

#[cfg(test)]
mod tests;

pub use controller::{
    AnyController, BoundsSpec, ControllerKind, ControllerSpec, DesignSpec, FeedForwardSpec,
    GravityCompensationSpec, ScheduleOnSpec,
};
// every item of the element spec (a new kind's spec type needs no line here)
pub use element::*;
pub use plant::{AdjusterSpec, DissipationSpec, GravitySpec, Model, PlantSpec};
pub use robot::{RobotControllerKind, RobotControllerSpec, RobotRunSpec, ROBOT_DESIGN};
pub use scenario::{
    DisturbanceSpec, InitialSpec, PulseShapeSpec, RampSpec, ReferenceSpec, ScenarioSpec, SineSpec,
    StepSpec,
};
pub use settings::{IntegratorSpec, NoiseSpec, SettingsSpec};

use serde::{Deserialize, Serialize};

use crate::delay::Delayed;
use crate::dynamics::Plant;
use crate::error::Result;
use crate::joint::Joint;
use crate::sim::{Scenario, SimConfig};

/// Everything one simulation needs besides the joint.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSpec {
    /// Model, gravity, dissipation and adjuster of the simulated plant.
    pub plant: PlantSpec,
    /// Initial state, link reference and external torque.
    pub scenario: ScenarioSpec,
    /// Rates, duration, integrator, logging and sensor noise.
    pub config: SettingsSpec,
    /// The built-in controller and its settings.
    pub controller: ControllerSpec,
}

/// The validated runtime objects of a [`SimSpec`] for one joint.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The simulated plant.
    pub plant: Plant,
    /// Initial state, reference and disturbance.
    pub scenario: Scenario,
    /// How to run.
    pub config: SimConfig,
    /// The adjuster set-point sigma the controller holds (the initial sigma by default).
    pub sigma: f64,
}

impl SimSpec {
    /// Validates the spec against `joint` and builds plant, scenario and configuration.
    pub fn prepare(&self, joint: &Joint) -> Result<Prepared> {
        let plant = Plant::new(joint.clone(), self.plant.to_params()?)?;
        let sigma = self.controller.sigma(joint);
        let scenario = self.scenario.to_scenario(sigma)?;
        let config = self.config.to_config()?;
        Ok(Prepared {
            plant,
            scenario,
            config,
            sigma,
        })
    }

    /// The controller for `plant`, built on `model` (the controller's model of the joint,
    /// which may differ from the plant's, e.g. in a robustness study).
    pub fn controller(&self, model: &Joint, plant: &Plant) -> Result<Delayed<AnyController>> {
        let control_dt = self.config.to_config()?.control_dt;
        self.controller
            .build_at_period(model, plant.gravity().scale(), control_dt)
    }
}
