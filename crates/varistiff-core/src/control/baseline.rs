//! Baseline controllers for comparison: the motor-side PD of the paper's Fig. 14 (no
//! vibration damping). The other baseline, state feedback with constant gains designed at
//! one stiffness, is [`super::StateFeedbackController`] with
//! [`super::GainPolicy::Fixed`] and gains from [`gains_at`].

use super::design::{design_gains, PoleTargets};
use super::linear_plant::LinearPlant;
use crate::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use crate::dynamics::Gravity;
use crate::error::{finite, in_range, Result};
use crate::joint::Joint;
use crate::preset::deflection_for_torque;

/// Motor PD with gravity feed-forward (command clipped to the joint's tau_theta_max, no
/// integrator): `tau_theta = g(q_d) + kp (theta_d - theta) + kd
/// (thetadot_d - thetadot)`, `theta_d = q_d + phi(g(q_d), sigma)` (so that the link rests
/// at q_d), `thetadot_d = qdot_d`.
#[derive(Clone, Debug)]
pub struct MotorPd {
    joint: Joint,
    gravity: Gravity,
    kp: f64,
    kd: f64,
    sigma: f64,
}

impl MotorPd {
    /// `kp` (N m/rad, >= 0), `kd` (N m s/rad, >= 0), `sigma` inside the element's range.
    pub fn new(joint: Joint, gravity: Gravity, kp: f64, kd: f64, sigma: f64) -> Result<Self> {
        in_range("kp", kp, 0.0, f64::MAX)?;
        in_range("kd", kd, 0.0, f64::MAX)?;
        let (lo, hi) = joint.element().sigma_range();
        in_range("sigma", sigma, lo, hi)?;
        Ok(Self {
            joint,
            gravity,
            kp,
            kd,
            sigma,
        })
    }
}

impl Controller for MotorPd {
    fn step(&mut self, meas: &Measurement, r: &ReferenceSample) -> Result<Command> {
        for (n, v) in [
            ("theta", meas.theta),
            ("dtheta", meas.dtheta),
            ("q_d", r.q),
            ("dq_d", r.dq),
        ] {
            finite(n, v)?;
        }
        let g = self.gravity.torque(r.q);
        let theta_d = r.q + deflection_for_torque(self.joint.element(), g, self.sigma)?;
        let tau = g + self.kp * (theta_d - meas.theta) + self.kd * (r.dq - meas.dtheta);
        // Clipped to the motor's limit; no integrator, so no windup.
        let tmax = self.joint.tau_theta_max();
        Ok(Command {
            tau_theta: finite("tau_theta", tau)?.clamp(-tmax, tmax),
            sigma_d: self.sigma,
            theta_d,
            tau_d: g,
            gains: Gains {
                kp: self.kp,
                kd: self.kd,
                kt: 0.0,
                ks: 0.0,
            },
            bounds_active: false,
        })
    }
}

/// Gains of the closed-form design at one operating point: stiffness `k_phi`, gravity
/// stiffness `dg_dq` of `joint`, no gain bounds (what the held-gain baseline holds).
pub fn gains_at(joint: &Joint, k_phi: f64, dg_dq: f64, targets: &PoleTargets) -> Result<Gains> {
    let i = joint.inertias();
    design_gains(&LinearPlant::new(i.j_theta, i.j_q, k_phi, dg_dq)?, targets)
}
