//! The paper's controller (12) on every joint of a robot, decentralised as DLR ran it:
//! joint i is scheduled every control step on its own k_phi,i, J_q,i = M_ii(q) and
//! dg_i/dq_i = [dg/dq]_ii(q_d), with the single joint's damping targets (14), gain bounds
//! and scheduler.
//!
//! Nominal values generalise (11), (13): tau_d = M(q_d) ddq_d + C(q_d, dq_d) dq_d + g(q_d)
//! (RNEA; g(q) measured with online gravity compensation), phi_d,i = phi_i(tau_d,i,
//! sigma_i), theta_d,i = q_d,i + phi_d,i and tau_ff,i = J_theta,i ddtheta_d,i + tau_d,i.
//! The time derivatives of tau_d that theta_d's derivatives need are those of tau_d along
//! the curve s -> (q_d, dq_d, ddq_d)(t + s) expanded to the reference's 4th derivative:
//! that curve agrees with the trajectory to second order in s in every argument of RNEA,
//! so central differences in s give the exact first and second time derivatives up to
//! O(eps^2) (eps = 1e-4 s: relative error ~1e-8, far below the model errors).

use super::control::{RobotCommand, RobotController, RobotMeasurement};
use super::model::Robot;
use crate::control::nominal::motor_reference;
use crate::control::state_feedback::{feedback_law, torque_estimate};
use crate::control::{
    FeedForward, GainScheduler, GravityCompensation, LinearPlant, Nominal, ScheduleOn,
};
use crate::controller::{Gains, Measurement, ReferenceSample};
use crate::error::{finite, in_range, Result, VsaError};
use crate::preset::deflection_for_torque;
use crate::rigid::{crba, gravity_jacobian, gravity_torque, rnea, RigidBodyData};

/// Virtual time step of the central differences of tau_d along the reference (s).
const EPS: f64 = 1e-4;

/// Settings of [`RobotStateFeedback`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotFeedbackConfig {
    /// Feed-forward mode (as the single joint's).
    pub feed_forward: FeedForward,
    /// Gravity at q_d (Desired) or at the measured q (Online).
    pub gravity: GravityCompensation,
    /// Schedule on the measured or the nominal stiffness.
    pub schedule_on: ScheduleOn,
    /// Intrinsic spring damping assumed in the linearisation (N m s/rad, >= 0).
    pub damping: f64,
}

impl Default for RobotFeedbackConfig {
    /// Full feed-forward, gravity at q_d, measured stiffness, no damping: the single
    /// joint's `ControllerConfig::fixed_preset`.
    fn default() -> Self {
        Self {
            feed_forward: FeedForward::Full,
            gravity: GravityCompensation::Desired,
            schedule_on: ScheduleOn::Measured,
            damping: 0.0,
        }
    }
}

/// The gains of each joint: designed every step, or fixed (the fixed-gain baseline).
#[derive(Clone, Debug, PartialEq)]
pub enum RobotGainPolicy {
    /// Scheduled every control step.
    Scheduled,
    /// Constant gains per joint.
    Fixed(Vec<Gains>),
}

/// Decentralised scheduled state feedback (12) for a robot. No allocation in `step`.
#[derive(Clone, Debug)]
pub struct RobotStateFeedback {
    robot: Robot,
    rigid: RigidBodyData,
    schedulers: Vec<GainScheduler>,
    policy: RobotGainPolicy,
    config: RobotFeedbackConfig,
    sigma: Vec<f64>,
    // workspaces
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: [Vec<f64>; 3],
    g_d: Vec<f64>,
    g_now: Vec<f64>,
    mass: Vec<f64>,
    dg_dq: Vec<f64>,
    gains: Vec<Gains>,
    bounds_active: Vec<bool>,
}

impl RobotStateFeedback {
    /// `scheduler`: the single joint's scheduler (bounds, targets), cloned per joint;
    /// `sigma`: one preset per joint. Fixed gains must be finite, one per joint.
    pub fn new(
        robot: &Robot,
        scheduler: GainScheduler,
        policy: RobotGainPolicy,
        config: RobotFeedbackConfig,
        sigma: &[f64],
    ) -> Result<Self> {
        let n = robot.n();
        if sigma.len() != n {
            return Err(VsaError::Invalid {
                name: "sigma",
                value: sigma.len() as f64,
                valid: "one adjuster preset per joint",
            });
        }
        for (plant, &s) in robot.transmissions().iter().zip(sigma) {
            let (lo, hi) = plant.joint().element().sigma_range();
            in_range("sigma", s, lo, hi)?;
        }
        finite("damping", config.damping)?;
        if config.damping < 0.0 {
            return Err(VsaError::Invalid {
                name: "damping",
                value: config.damping,
                valid: "must be >= 0",
            });
        }
        if let RobotGainPolicy::Fixed(g) = &policy {
            if g.len() != n {
                return Err(VsaError::Invalid {
                    name: "gains",
                    value: g.len() as f64,
                    valid: "one set of fixed gains per joint",
                });
            }
            for gi in g {
                for (name, v) in [("kp", gi.kp), ("kd", gi.kd), ("kt", gi.kt), ("ks", gi.ks)] {
                    finite(name, v)?;
                }
            }
        }
        let z = |m: usize| vec![0.0; m];
        Ok(Self {
            rigid: RigidBodyData::new(robot.rigid()),
            robot: robot.clone(),
            schedulers: vec![scheduler; n],
            policy,
            config,
            sigma: sigma.to_vec(),
            q: z(n),
            v: z(n),
            a: z(n),
            tau: [z(n), z(n), z(n)],
            g_d: z(n),
            g_now: z(n),
            mass: z(n * n),
            dg_dq: z(n * n),
            gains: vec![Gains::default(); n],
            bounds_active: vec![false; n],
        })
    }

    /// The gains of the last step, per joint.
    pub fn gains(&self) -> &[Gains] {
        &self.gains
    }
    /// Whether a gain bound was active in the last step, per joint.
    pub fn bounds_active(&self) -> &[bool] {
        &self.bounds_active
    }

    /// tau_d at virtual time `s` along the reference's Taylor curve, into `self.tau[slot]`.
    fn desired_torque_at(
        &mut self,
        reference: &[ReferenceSample],
        s: f64,
        slot: usize,
    ) -> Result<()> {
        for (i, r) in reference.iter().enumerate() {
            let (s2, s3, s4) = (s * s / 2.0, s * s * s / 6.0, s * s * s * s / 24.0);
            self.q[i] = r.q + s * r.dq + s2 * r.ddq + s3 * r.d3q + s4 * r.d4q;
            self.v[i] = r.dq + s * r.ddq + s2 * r.d3q + s3 * r.d4q;
            self.a[i] = r.ddq + s * r.d3q + s2 * r.d4q;
        }
        rnea(
            self.robot.rigid(),
            &mut self.rigid,
            &self.q,
            &self.v,
            &self.a,
            &mut self.tau[slot],
        )
    }
}

impl RobotController for RobotStateFeedback {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        let n = self.robot.n();
        for (i, r) in reference.iter().enumerate() {
            for (name, v) in [
                ("theta", meas.theta[i]),
                ("dtheta", meas.dtheta[i]),
                ("q", meas.q[i]),
                ("dq", meas.dq[i]),
                ("sigma", meas.sigma[i]),
                ("q_d", r.q),
                ("dq_d", r.dq),
                ("ddq_d", r.ddq),
                ("d3q_d", r.d3q),
                ("d4q_d", r.d4q),
            ] {
                finite(name, v)?;
            }
            self.q[i] = r.q;
        }
        let full = self.config.feed_forward == FeedForward::Full;
        // Gravity stiffness at q_d (as the single joint's (9)) and g(q_d).
        gravity_jacobian(
            self.robot.rigid(),
            &mut self.rigid,
            &self.q,
            &mut self.dg_dq,
        )?;
        gravity_torque(self.robot.rigid(), &mut self.rigid, &self.q, &mut self.g_d)?;
        let online = self.config.gravity == GravityCompensation::Online;
        if online {
            gravity_torque(self.robot.rigid(), &mut self.rigid, meas.q, &mut self.g_now)?;
        } else {
            self.g_now.copy_from_slice(&self.g_d);
        }
        if full {
            self.desired_torque_at(reference, -EPS, 0)?;
            self.desired_torque_at(reference, 0.0, 1)?;
            self.desired_torque_at(reference, EPS, 2)?;
        }
        // Link inertia at the measured configuration: J_q,i = M_ii(q).
        crba(self.robot.rigid(), &mut self.rigid, meas.q, &mut self.mass)?;

        for i in 0..n {
            let plant = &self.robot.transmissions()[i];
            let joint = plant.joint();
            let r = &reference[i];
            let sigma_d = self.sigma[i];
            // (13) generalised: rigid-body torque along q_d, gravity where configured.
            let (tau_d, dtau_d, ddtau_d) = if full {
                let (m, z, p) = (self.tau[0][i], self.tau[1][i], self.tau[2][i]);
                (
                    z - self.g_d[i] + self.g_now[i],
                    (p - m) / (2.0 * EPS),
                    (p - 2.0 * z + m) / (EPS * EPS),
                )
            } else {
                (self.g_now[i], 0.0, 0.0)
            };
            let phi_d = deflection_for_torque(joint.element(), tau_d, sigma_d)?;
            let (k_d, theta_d, dtheta_d, ddtheta_d) =
                motor_reference(joint, r, sigma_d, phi_d, dtau_d, ddtau_d);
            let jt = joint.inertias().j_theta;
            let nom = Nominal {
                tau_d,
                dtau_d,
                ddtau_d,
                phi_d,
                k_phi_d: k_d,
                theta_d,
                dtheta_d,
                ddtheta_d,
                tau_ff: jt * ddtheta_d + tau_d,
            };
            let m = Measurement {
                t: meas.t,
                theta: meas.theta[i],
                dtheta: meas.dtheta[i],
                q: meas.q[i],
                dq: meas.dq[i],
                sigma: meas.sigma[i],
                dsigma: 0.0,
            };
            let (tau_hat, taudot_hat, k_meas) = torque_estimate(joint, &m, k_d)?;
            let k_sched = match self.config.schedule_on {
                ScheduleOn::Measured => k_meas,
                ScheduleOn::Nominal => k_d,
            };
            let (gains, active) = match &self.policy {
                RobotGainPolicy::Fixed(g) => (g[i], false),
                RobotGainPolicy::Scheduled => {
                    let lin = LinearPlant::with_damping(
                        jt,
                        self.mass[i * n + i],
                        k_sched,
                        self.dg_dq[i * n + i],
                        self.config.damping,
                    )?;
                    let out = self.schedulers[i].schedule(&lin)?;
                    (out.gains, out.bounds_active)
                }
            };
            let (theta_cmd, tau) = feedback_law(
                self.config.feed_forward,
                &gains,
                &nom,
                &m,
                tau_hat,
                taudot_hat,
            )?;
            let tmax = joint.tau_theta_max();
            cmd.tau_theta[i] = finite("tau_theta", tau)?.clamp(-tmax, tmax);
            cmd.sigma_d[i] = sigma_d;
            cmd.theta_d[i] = theta_cmd;
            cmd.tau_d[i] = tau_d;
            self.gains[i] = gains;
            self.bounds_active[i] = active;
        }
        Ok(())
    }

    fn reset(&mut self) {
        for s in &mut self.schedulers {
            s.reset();
        }
    }
}
