//! Controller (12) with feed-forward (11), desired torque (13), gains scheduled every step
//! and the stiffness/position presets (15)-(18).

use super::linear_plant::LinearPlant;
use super::nominal::{desired_torque, nominal, nominal_at, Nominal};
use super::robust::{RobustDesign, INTEGRAL_LIMIT};
use super::scheduler::GainScheduler;
use crate::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use crate::dynamics::Gravity;
use crate::error::{finite, in_range, positive, Result, VsaError};
use crate::joint::Joint;
use crate::preset::solve_preset_in_range;

/// How the stiffness adjuster set-point sigma_d is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StiffnessMode {
    /// A fixed preset sigma (element's sigma unit, inside its range).
    FixedPreset {
        /// sigma_d
        sigma: f64,
    },
    /// A total joint stiffness `k_tot` (N m/rad, > 0) by (15)-(17): the mechanical
    /// stiffness is `mech_ratio * k_tot` (`mech_ratio` > 1) clamped to the range feasible
    /// at tau_d, sigma_d from the inverse, kp tied to kt by (16).
    TotalStiffness {
        /// k_tot (N m/rad)
        k_tot: f64,
        /// k_phi_d / k_tot (dimensionless, > 1)
        mech_ratio: f64,
    },
}

/// Which feed-forward terms are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeedForward {
    /// (12) with tau_ff (11), tau_d (13) and the derivatives of theta_d and tau_d; the
    /// motor reference is theta_d = q_d + phi_d (the last term of (18) is dropped).
    Full,
    /// Motor position and torque feedback only (tau_d = taudot_d = thetadot_d = 0 in the
    /// errors, no tau_ff): the motor reference is (18),
    /// theta_d = q_d + phi_d + tau_d (kt + 1) / kp.
    None,
}

/// Where the gravity torque of (11), (13) is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GravityCompensation {
    /// g(q_d): the link is held by the controller stiffness (valid for kp > 0).
    Desired,
    /// g(q) at the measured link angle: online compensation, needed when k_tot -> 0.
    Online,
}

/// Which stiffness the gains are scheduled on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScheduleOn {
    /// k_phi at the measured (phi, sigma) (default; follows the stiffness variation).
    Measured,
    /// k_phi at the nominal (phi_d, sigma_d).
    Nominal,
}

/// How the gains are obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GainPolicy {
    /// Designed by the scheduler every step.
    Scheduled,
    /// Constant gains (the fixed-gain baseline).
    Fixed(Gains),
}

/// Configuration of [`StateFeedbackController`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// sigma_d policy.
    pub stiffness: StiffnessMode,
    /// Feed-forward mode.
    pub feed_forward: FeedForward,
    /// Gravity compensation.
    pub gravity: GravityCompensation,
    /// Scheduling variable.
    pub schedule_on: ScheduleOn,
    /// Gain policy.
    pub gains: GainPolicy,
    /// Intrinsic spring damping d assumed in the linearisation (N m s/rad, >= 0).
    pub damping: f64,
    /// Additions of the robust design (bandwidth floor, integral action); the default is
    /// the paper's design (none).
    pub robust: RobustDesign,
}

impl ControllerConfig {
    /// Full feed-forward, gravity at q_d, scheduled on the measured stiffness, no damping.
    pub fn fixed_preset(sigma: f64) -> Self {
        Self {
            stiffness: StiffnessMode::FixedPreset { sigma },
            feed_forward: FeedForward::Full,
            gravity: GravityCompensation::Desired,
            schedule_on: ScheduleOn::Measured,
            gains: GainPolicy::Scheduled,
            damping: 0.0,
            robust: RobustDesign::default(),
        }
    }
}

/// The gain-scheduled state-feedback controller (12) of the paper.
#[derive(Clone, Debug)]
pub struct StateFeedbackController {
    joint: Joint,
    gravity: Gravity,
    scheduler: GainScheduler,
    config: ControllerConfig,
    /// The last solved nominal deflection, `(tau_d, sigma_d, phi_d)`: reused by `step`
    /// while tau_d and sigma_d repeat bit for bit (e.g. the reference at rest), which
    /// skips the root solve and gives the identical phi_d. Cleared by `reset`.
    deflection_memo: Option<(f64, f64, f64)>,
    /// The last nominal values at the memoised deflection and the bits of what they are a
    /// function of (the reference sample, sigma_d, g(q) used, phi_d): reused while these
    /// repeat bit for bit (a constant reference), the same values. Cleared by `reset`.
    nominal_memo: Option<([u64; 8], Nominal)>,
    /// Integral torque of the robust design (N m) and the time of the last step (s).
    integral: f64,
    t_prev: Option<f64>,
}

impl StateFeedbackController {
    /// Validates the configuration against the joint (preset inside the sigma range,
    /// k_tot > 0, mech_ratio > 1, damping >= 0).
    pub fn new(
        joint: Joint,
        gravity: Gravity,
        scheduler: GainScheduler,
        config: ControllerConfig,
    ) -> Result<Self> {
        match config.stiffness {
            StiffnessMode::FixedPreset { sigma } => {
                let (lo, hi) = joint.element().sigma_range();
                in_range("sigma", sigma, lo, hi)?;
            }
            StiffnessMode::TotalStiffness { k_tot, mech_ratio } => {
                check_total_stiffness(k_tot, mech_ratio)?;
            }
        }
        finite("damping", config.damping)?;
        if config.damping < 0.0 {
            return Err(VsaError::Invalid {
                name: "damping",
                value: config.damping,
                valid: "must be >= 0",
            });
        }
        if let GainPolicy::Fixed(g) = config.gains {
            for (n, v) in [("kp", g.kp), ("kd", g.kd), ("kt", g.kt), ("ks", g.ks)] {
                finite(n, v)?;
            }
        }
        in_range("w_floor", config.robust.w_floor, 0.0, f64::MAX)?;
        in_range("integral_ratio", config.robust.integral_ratio, 0.0, 100.0)?;
        Ok(Self {
            joint,
            gravity,
            scheduler,
            config,
            deflection_memo: None,
            nominal_memo: None,
            integral: 0.0,
            t_prev: None,
        })
    }

    /// The joint.
    pub fn joint(&self) -> &Joint {
        &self.joint
    }
    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// sigma_d and the stiffness target for this step.
    fn preset(&self, tau_d: f64) -> Result<(f64, Option<f64>)> {
        match self.config.stiffness {
            StiffnessMode::FixedPreset { sigma } => Ok((sigma, None)),
            StiffnessMode::TotalStiffness { k_tot, mech_ratio } => Ok((
                total_stiffness_preset(self.joint.element(), tau_d, k_tot, mech_ratio)?,
                Some(k_tot),
            )),
        }
    }

    /// The nominal values of this step (desired torque, preset, theta_d, feed-forward).
    pub fn nominal(&self, meas: &Measurement, r: &ReferenceSample) -> Result<(Nominal, f64)> {
        let (g_now, tau_d) = self.desired(meas, r);
        let (sigma_d, _) = self.preset(tau_d)?;
        Ok((
            nominal(&self.joint, &self.gravity, r, sigma_d, g_now)?,
            sigma_d,
        ))
    }

    /// Gravity torque of (11), (13) and the desired torque (13) of this step.
    fn desired(&self, meas: &Measurement, r: &ReferenceSample) -> (f64, f64) {
        let g_now = match self.config.gravity {
            GravityCompensation::Desired => self.gravity.torque(r.q),
            GravityCompensation::Online => self.gravity.torque(meas.q),
        };
        (g_now, desired_torque(&self.joint, r, g_now))
    }

    /// [`Self::nominal`], reusing the deflection of the previous step when tau_d and
    /// sigma_d are bitwise the same (same result: the solve is deterministic).
    fn nominal_memo(&mut self, meas: &Measurement, r: &ReferenceSample) -> Result<(Nominal, f64)> {
        let (g_now, td) = self.desired(meas, r);
        let (sigma_d, _) = self.preset(td)?;
        if let Some((t, s, phi_d)) = self.deflection_memo {
            if t.to_bits() == td.to_bits() && s.to_bits() == sigma_d.to_bits() {
                let key = [r.q, r.dq, r.ddq, r.d3q, r.d4q, sigma_d, g_now, phi_d].map(f64::to_bits);
                if let Some((k, nom)) = self.nominal_memo {
                    if k == key {
                        return Ok((nom, sigma_d));
                    }
                }
                let nom = nominal_at(&self.joint, &self.gravity, r, sigma_d, g_now, phi_d);
                self.nominal_memo = Some((key, nom));
                return Ok((nom, sigma_d));
            }
        }
        let nom = nominal(&self.joint, &self.gravity, r, sigma_d, g_now)?;
        self.deflection_memo = Some((td, sigma_d, nom.phi_d));
        Ok((nom, sigma_d))
    }
}

/// The total-stiffness specification (15)-(16): `k_tot` > 0 (N m/rad), `mech_ratio` > 1.
pub(crate) fn check_total_stiffness(k_tot: f64, mech_ratio: f64) -> Result<()> {
    positive("k_tot", k_tot)?;
    finite("mech_ratio", mech_ratio)?;
    if mech_ratio <= 1.0 {
        return Err(VsaError::Invalid {
            name: "mech_ratio",
            value: mech_ratio,
            valid: "must be > 1 (k_phi must exceed k_tot in (16))",
        });
    }
    Ok(())
}

/// sigma_d of the total-stiffness preset (15)-(17): the mechanical stiffness
/// `mech_ratio * k_tot`, clamped to the range feasible at `tau_d`, through the element's
/// inverse. Also each joint's preset of the robot controller.
pub(crate) fn total_stiffness_preset(
    el: &crate::elastic::ElasticElement,
    tau_d: f64,
    k_tot: f64,
    mech_ratio: f64,
) -> Result<f64> {
    let p = solve_preset_in_range(el, tau_d, |kmin, kmax| {
        let k_d = (mech_ratio * k_tot).clamp(kmin, kmax);
        if k_d <= k_tot {
            return Err(VsaError::InfeasibleStiffness {
                torque: tau_d,
                stiffness: k_tot,
                k_min: kmin,
                k_max: kmax,
            });
        }
        Ok(k_d)
    })?;
    // the preset's sigma is in range; the clamp guards the set-point sent to the
    // adjuster against any rounding beyond the ends.
    let (lo, hi) = el.sigma_range();
    Ok(finite("sigma_d", p.sigma)?.clamp(lo, hi))
}

/// Torque from the deflection through the element (no torque sensor, Sec. V.B) and its
/// rate k_phi (dtheta - dq): `(tau_hat, taudot_hat, k_meas)`. `k_fallback` replaces a
/// measured stiffness that is not finite and positive.
#[inline(always)]
pub(crate) fn torque_estimate(
    joint: &Joint,
    meas: &Measurement,
    k_fallback: f64,
) -> Result<(f64, f64, f64)> {
    let el = joint.element();
    let (lo, hi) = el.sigma_range();
    let sigma_m = meas.sigma.clamp(lo, hi);
    let phi = meas.theta - meas.q;
    let pm = el.phi_max(sigma_m);
    let ev = el.eval(phi.clamp(-pm, pm), sigma_m);
    let tau_hat = finite("tau_hat", ev.tau)?;
    let k_meas = if ev.k_phi.is_finite() && ev.k_phi > 0.0 {
        ev.k_phi
    } else {
        k_fallback
    };
    let taudot_hat = k_meas * (meas.dtheta - meas.dq);
    Ok((tau_hat, taudot_hat, k_meas))
}

/// Controller (12): the motor torque from the gains, the nominal values and the torque
/// estimate; with `FeedForward::None` the motor reference is (18). Returns
/// `(theta_d, tau_theta)` before saturation.
#[inline(always)]
pub(crate) fn feedback_law(
    feed_forward: FeedForward,
    gains: &Gains,
    nom: &Nominal,
    meas: &Measurement,
    tau_hat: f64,
    taudot_hat: f64,
) -> Result<(f64, f64)> {
    Ok(match feed_forward {
        FeedForward::Full => {
            let tau = nom.tau_ff
                + gains.kp * (nom.theta_d - meas.theta)
                + gains.kd * (nom.dtheta_d - meas.dtheta)
                + gains.kt * (nom.tau_d - tau_hat)
                + gains.ks * (nom.dtau_d - taudot_hat);
            (nom.theta_d, tau)
        }
        FeedForward::None => {
            let kp = positive("kp", gains.kp)?;
            let theta_d = nom.theta_d + nom.tau_d * (gains.kt + 1.0) / kp;
            let tau = kp * (theta_d - meas.theta)
                - gains.kd * meas.dtheta
                - gains.kt * tau_hat
                - gains.ks * taudot_hat;
            (theta_d, tau)
        }
    })
}

/// Every measured and reference value finite (`VsaError::NonFinite` naming it).
pub(crate) fn check_inputs(m: &Measurement, r: &ReferenceSample) -> Result<()> {
    // the common case in one branch (x * 0 is 0 for every finite x, NaN otherwise, and a
    // sum of zeros never overflows); otherwise the first non-finite value is named
    let zero = m.theta * 0.0
        + m.dtheta * 0.0
        + m.q * 0.0
        + m.dq * 0.0
        + m.sigma * 0.0
        + r.q * 0.0
        + r.dq * 0.0
        + r.ddq * 0.0
        + r.d3q * 0.0
        + r.d4q * 0.0;
    if zero == 0.0 {
        return Ok(());
    }
    for (n, v) in [
        ("theta", m.theta),
        ("dtheta", m.dtheta),
        ("q", m.q),
        ("dq", m.dq),
        ("sigma", m.sigma),
        ("q_d", r.q),
        ("dq_d", r.dq),
        ("ddq_d", r.ddq),
        ("d3q_d", r.d3q),
        ("d4q_d", r.d4q),
    ] {
        finite(n, v)?;
    }
    Ok(())
}

impl Controller for StateFeedbackController {
    fn step(&mut self, meas: &Measurement, r: &ReferenceSample) -> Result<Command> {
        check_inputs(meas, r)?;
        let (nom, sigma_d) = self.nominal_memo(meas, r)?;
        let k_tot = match self.config.stiffness {
            StiffnessMode::TotalStiffness { k_tot, .. } => Some(k_tot),
            StiffnessMode::FixedPreset { .. } => None,
        };
        let (tau_hat, taudot_hat, k_meas) = torque_estimate(&self.joint, meas, nom.k_phi_d)?;
        let inert = self.joint.inertias();
        let k_sched = match self.config.schedule_on {
            ScheduleOn::Measured => k_meas,
            ScheduleOn::Nominal => nom.k_phi_d,
        };
        let robust = self.config.robust;
        let (gains, bounds_active, ki) = match self.config.gains {
            GainPolicy::Fixed(g) => (g, false, 0.0),
            GainPolicy::Scheduled => {
                let plant = LinearPlant::with_damping(
                    inert.j_theta,
                    inert.j_q,
                    k_sched,
                    self.gravity.dtorque_dq(r.q),
                    self.config.damping,
                )?;
                if robust.is_paper() && k_tot.is_none() {
                    // The paper's design without a total stiffness uses only the gains and
                    // whether a bound is active: the scheduler's lean path (the same values
                    // and warm start, without the poles and damping of a ScheduleOutput),
                    // as the robot's decentralised step. No integral action.
                    let (g, active) = self.scheduler.schedule_gains(&plant)?;
                    (g, active, 0.0)
                } else {
                    // The robust design's bandwidth floor: the scheduler runs on the floored
                    // targets for this step (the paper's design leaves them untouched).
                    let (out, targets) = robust.schedule(&mut self.scheduler, &plant, k_tot)?;
                    // No integral action under a total-stiffness specification: it would
                    // replace the static stiffness (15) by an infinite one.
                    let ki = match k_tot {
                        Some(_) => 0.0,
                        None => robust.integral_gain(&out.gains, &plant, &targets),
                    };
                    (out.gains, out.bounds_active, ki)
                }
            }
        };
        let (theta_d, tau) = feedback_law(
            self.config.feed_forward,
            &gains,
            &nom,
            meas,
            tau_hat,
            taudot_hat,
        )?;
        // Motor torque saturation: the command is clipped to the motor's limit. (12) has no
        // integrator; the robust design's integral is protected against windup below.
        let tmax = self.joint.tau_theta_max();
        let tau = finite("tau_theta", tau)?;
        // (added only when non-zero: the paper's design stays bit-identical, -0.0 included)
        let tau = if self.integral != 0.0 {
            tau + self.integral
        } else {
            tau
        };
        self.integrate(ki, r.q - meas.q, meas.t, tau, tmax);
        Ok(Command {
            tau_theta: tau.clamp(-tmax, tmax),
            sigma_d,
            theta_d,
            tau_d: nom.tau_d,
            gains,
            bounds_active,
        })
    }

    fn reset(&mut self) {
        self.scheduler.reset();
        self.deflection_memo = None;
        self.nominal_memo = None;
        self.integral = 0.0;
        self.t_prev = None;
    }
}

impl StateFeedbackController {
    /// The robust design's integral torque (N m), 0 under the paper's design.
    pub fn integral_torque(&self) -> f64 {
        self.integral
    }

    /// One step of the integral action `d tau_i = k_i (q_d - q) dt` (robust design) with
    /// anti-windup: no integration while the command `tau` saturates in the direction the
    /// error would push it, and `|tau_i| <= INTEGRAL_LIMIT tau_theta_max`.
    fn integrate(&mut self, ki: f64, err: f64, t: f64, tau: f64, tmax: f64) {
        let dt = match self.t_prev {
            Some(tp) if t > tp && (t - tp).is_finite() => t - tp,
            _ => 0.0,
        };
        self.t_prev = Some(t);
        if !(ki > 0.0) || dt == 0.0 {
            return;
        }
        let d = ki * err * dt;
        let winds_up = tau.abs() >= tmax && d * tau > 0.0;
        if d.is_finite() && !winds_up {
            let lim = INTEGRAL_LIMIT * tmax;
            let next = self.integral + d;
            self.integral = if lim.is_finite() {
                next.clamp(-lim, lim)
            } else {
                next
            };
        }
    }
}

#[cfg(test)]
mod tests;

mod start_table;
pub use start_table::{START_TABLE_DG_STEP, START_TABLE_K_RATIO, START_TABLE_MAX_NODES};
