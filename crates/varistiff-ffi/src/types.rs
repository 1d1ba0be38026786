//! Plain `#[repr(C)]` structs of the ABI: they mirror the core's `Measurement`,
//! `ReferenceSample`, `Gains`, `Command` and the plant `State`. SI units, radians; signs as
//! in the paper: phi = theta - q, tau > 0 drives the link in +q.

use varistiff_core::dynamics::State;
use varistiff_core::{Command, Gains, Measurement, ReferenceSample};

/// What the controller measures at one control instant.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstMeasurement {
    /// Time (s).
    pub t: f64,
    /// Motor position theta, on the link side of the gear (rad).
    pub theta: f64,
    /// Motor velocity (rad/s).
    pub dtheta: f64,
    /// Link position q (rad); the deflection is phi = theta - q.
    pub q: f64,
    /// Link velocity (rad/s).
    pub dq: f64,
    /// Stiffness adjuster position sigma (the element's unit: m for the cam roller, rad for
    /// the antagonistic elements).
    pub sigma: f64,
    /// Adjuster velocity (sigma unit per s).
    pub dsigma: f64,
}

/// The desired link trajectory at one instant and its derivatives (feed-forward (11)).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstReferenceSample {
    /// q_d (rad).
    pub q: f64,
    /// dq_d/dt (rad/s).
    pub dq: f64,
    /// d2q_d/dt2 (rad/s^2).
    pub ddq: f64,
    /// d3q_d/dt3 (rad/s^3).
    pub d3q: f64,
    /// d4q_d/dt4 (rad/s^4).
    pub d4q: f64,
}

/// State-feedback gains of controller (12).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstGains {
    /// Motor position gain k_p (N m/rad).
    pub kp: f64,
    /// Motor velocity gain k_d (N m s/rad).
    pub kd: f64,
    /// Torque gain k_t (1).
    pub kt: f64,
    /// Torque-rate gain k_s (s).
    pub ks: f64,
}

/// What a controller commands for the next control period (held: zero-order hold).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstCommand {
    /// Motor torque tau_theta (N m, link side of the gear), clipped to the joint's
    /// tau_theta_max. Positive accelerates theta in +theta.
    pub tau_theta: f64,
    /// Stiffness adjuster set-point sigma_d (sigma unit).
    pub sigma_d: f64,
    /// Desired motor position theta_d (rad), for logging.
    pub theta_d: f64,
    /// Desired joint torque tau_d (N m), for logging.
    pub tau_d: f64,
    /// The gains used in this step (kt = ks = 0 for the motor PD).
    pub gains: VstGains,
    /// 1 when a gain bound changed this step's design, else 0.
    pub bounds_active: u8,
}

/// The plant state.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VstState {
    /// Motor position theta (rad).
    pub theta: f64,
    /// Link position q (rad).
    pub q: f64,
    /// Adjuster position sigma (sigma unit).
    pub sigma: f64,
    /// Motor velocity (rad/s).
    pub dtheta: f64,
    /// Link velocity (rad/s).
    pub dq: f64,
    /// Adjuster velocity (sigma unit per s).
    pub dsigma: f64,
}

impl From<&VstMeasurement> for Measurement {
    fn from(m: &VstMeasurement) -> Self {
        Measurement {
            t: m.t,
            theta: m.theta,
            dtheta: m.dtheta,
            q: m.q,
            dq: m.dq,
            sigma: m.sigma,
            dsigma: m.dsigma,
        }
    }
}

impl From<&VstReferenceSample> for ReferenceSample {
    fn from(r: &VstReferenceSample) -> Self {
        ReferenceSample {
            q: r.q,
            dq: r.dq,
            ddq: r.ddq,
            d3q: r.d3q,
            d4q: r.d4q,
        }
    }
}

impl From<ReferenceSample> for VstReferenceSample {
    fn from(r: ReferenceSample) -> Self {
        VstReferenceSample {
            q: r.q,
            dq: r.dq,
            ddq: r.ddq,
            d3q: r.d3q,
            d4q: r.d4q,
        }
    }
}

impl From<Gains> for VstGains {
    fn from(g: Gains) -> Self {
        VstGains {
            kp: g.kp,
            kd: g.kd,
            kt: g.kt,
            ks: g.ks,
        }
    }
}

impl From<&VstGains> for Gains {
    fn from(g: &VstGains) -> Self {
        Gains {
            kp: g.kp,
            kd: g.kd,
            kt: g.kt,
            ks: g.ks,
        }
    }
}

impl From<&Command> for VstCommand {
    fn from(c: &Command) -> Self {
        VstCommand {
            tau_theta: c.tau_theta,
            sigma_d: c.sigma_d,
            theta_d: c.theta_d,
            tau_d: c.tau_d,
            gains: c.gains.into(),
            bounds_active: u8::from(c.bounds_active),
        }
    }
}

impl From<&VstCommand> for Command {
    fn from(c: &VstCommand) -> Self {
        Command {
            tau_theta: c.tau_theta,
            sigma_d: c.sigma_d,
            theta_d: c.theta_d,
            tau_d: c.tau_d,
            gains: (&c.gains).into(),
            bounds_active: c.bounds_active != 0,
        }
    }
}

impl From<&State> for VstState {
    fn from(s: &State) -> Self {
        VstState {
            theta: s.theta,
            q: s.q,
            sigma: s.sigma,
            dtheta: s.dtheta,
            dq: s.dq,
            dsigma: s.dsigma,
        }
    }
}

impl From<&VstState> for State {
    fn from(s: &VstState) -> Self {
        State {
            theta: s.theta,
            q: s.q,
            sigma: s.sigma,
            dtheta: s.dtheta,
            dq: s.dq,
            dsigma: s.dsigma,
        }
    }
}
