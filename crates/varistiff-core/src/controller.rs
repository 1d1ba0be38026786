//! The interface between the simulator (or a real-time loop) and a controller.
//! A controller is called once per control period with what the sensors give and the
//! reference sample; it returns the motor torque and the adjuster set-point. Implementations
//! must not allocate in `step` and must return `Err` rather than a non-finite command.

use crate::error::Result;

/// What the controller measures at one control instant (after noise/quantisation).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Time (s).
    pub t: f64,
    /// Motor position theta, link side of the gear (rad).
    pub theta: f64,
    /// Motor velocity (rad/s).
    pub dtheta: f64,
    /// Link position q (rad); from the deflection sensor, phi = theta - q.
    pub q: f64,
    /// Link velocity (rad/s).
    pub dq: f64,
    /// Stiffness adjuster position sigma.
    pub sigma: f64,
    /// Stiffness adjuster velocity.
    pub dsigma: f64,
}

/// The desired link trajectory at one instant, with the derivatives a feed-forward needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceSample {
    /// q_d (rad)
    pub q: f64,
    /// dq_d/dt (rad/s)
    pub dq: f64,
    /// d2q_d/dt2 (rad/s^2)
    pub ddq: f64,
    /// d3q_d/dt3 (rad/s^3)
    pub d3q: f64,
    /// d4q_d/dt4 (rad/s^4)
    pub d4q: f64,
}

/// State-feedback gains of controller (12).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gains {
    /// Motor position gain k_p (N m/rad).
    pub kp: f64,
    /// Motor velocity gain k_d (N m s/rad).
    pub kd: f64,
    /// Torque gain k_t (dimensionless).
    pub kt: f64,
    /// Torque-rate gain k_s (s).
    pub ks: f64,
}

/// What a controller commands for the next control period (held constant: zero-order hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Motor torque command tau_theta (N m). The controllers of `control` clip it to the
    /// joint's `tau_theta_max`; a simulator may still apply its own motor model.
    pub tau_theta: f64,
    /// Stiffness adjuster set-point sigma_d.
    pub sigma_d: f64,
    /// Desired motor position theta_d (rad), for logging.
    pub theta_d: f64,
    /// Desired joint torque tau_d (N m), for logging.
    pub tau_d: f64,
    /// The gains in use (zeros for controllers without state feedback).
    pub gains: Gains,
    /// True when a gain bound was active in this step's gain design.
    pub bounds_active: bool,
}

/// A controller run at a fixed control period.
pub trait Controller {
    /// Computes the command for the period starting at `meas.t`.
    fn step(&mut self, meas: &Measurement, reference: &ReferenceSample) -> Result<Command>;
    /// Clears internal state (filters, warm starts) before a new run.
    fn reset(&mut self) {}
}
