//! Open-loop controller: constant motor torque and constant adjuster set-point.

use crate::controller::{Command, Controller, Measurement, ReferenceSample};
use crate::error::{finite, Result};

/// Constant `tau_theta` (N m) and `sigma_d` (sigma unit); theta_d and tau_d are logged as 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenLoop {
    tau_theta: f64,
    sigma_d: f64,
}

impl OpenLoop {
    /// Both values finite.
    pub fn new(tau_theta: f64, sigma_d: f64) -> Result<Self> {
        finite("tau_theta", tau_theta)?;
        finite("sigma_d", sigma_d)?;
        Ok(Self { tau_theta, sigma_d })
    }
}

impl Controller for OpenLoop {
    fn step(&mut self, _meas: &Measurement, _reference: &ReferenceSample) -> Result<Command> {
        Ok(Command {
            tau_theta: self.tau_theta,
            sigma_d: self.sigma_d,
            ..Command::default()
        })
    }
}
