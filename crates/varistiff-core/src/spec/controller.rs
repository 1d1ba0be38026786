//! The built-in controllers as one typed spec, and the factory that builds them: the
//! paper's scheduled state feedback (12), the fixed-gain and motor-PD baselines, open loop.

use serde::{Deserialize, Serialize};

use crate::control::robust::{floor_frequency, robust_bounds, stiffest_k_phi, ROBUST_RATIOS};
use crate::control::{
    gains_at, ControllerConfig, Design, FeedForward, GainBounds, GainPolicy, GainScheduler,
    Gravity, GravityCompensation, MotorPd, PoleTargets, RobustDesign, ScheduleOn,
    StateFeedbackController, StiffnessMode,
};
use crate::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use crate::delay::Delayed;
use crate::error::{Result, VsaError};
use crate::joint::Joint;
use crate::sim::OpenLoop;

/// Which built-in controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControllerKind {
    /// The paper's gain-scheduled state feedback (12).
    #[default]
    #[serde(rename = "state-feedback")]
    StateFeedback,
    /// (12) with gains designed once at `design_preset`.
    #[serde(rename = "fixed-gain")]
    FixedGain,
    /// Motor PD only (Fig. 14).
    #[serde(rename = "pd")]
    Pd,
    /// Constant motor torque `tau` (open loop).
    #[serde(rename = "none")]
    None,
}

impl ControllerKind {
    /// Every kind, in the order front ends list them.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::StateFeedback,
        ControllerKind::Pd,
        ControllerKind::FixedGain,
        ControllerKind::None,
    ];
}

/// Feed-forward of (12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeedForwardSpec {
    /// (11), (13).
    #[default]
    Full,
    /// Feedback only, theta_d from (18).
    None,
}

/// Gravity compensation of (12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GravityCompensationSpec {
    /// Online when a total stiffness `k_tot` is given, desired otherwise: kp -> 0 as
    /// k_tot -> 0 (16), and the link can then not be held by g(q_d) (paper, after (16)).
    #[default]
    Auto,
    /// g(q_d).
    Desired,
    /// g(q) measured.
    Online,
}

/// Scheduling variable of (14).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScheduleOnSpec {
    /// Measured k_phi.
    #[default]
    Measured,
    /// Nominal k_phi.
    Nominal,
}

/// Which design of the scheduled state feedback (12) (docs/control.md, Sec. 9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignSpec {
    /// The paper's: targets (14) at ratios of the link frequency, no integral action.
    Paper,
    /// The paper's damping (14) at faster pole ratios (`ROBUST_RATIOS`, unless `ratios` are
    /// given), a bandwidth floor at the stiffest preset's link frequency and the torque-rate
    /// gain ks free in sign (unless `bounds` are given);
    /// optional integral action (`integral_ratio`, not with `k_tot`).
    #[default]
    Robust,
}

impl DesignSpec {
    /// The runtime design.
    pub fn design(self) -> Design {
        match self {
            DesignSpec::Paper => Design::Paper,
            DesignSpec::Robust => Design::Robust,
        }
    }
}

/// Gain bounds of (14) on (kp, kd, kt, ks) in N m/rad, N m s/rad, 1, s; `None` keeps the
/// core's default (kp, kd, ks >= 0, kt >= -1, no upper bounds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoundsSpec {
    /// Lower bounds.
    pub min: Option<[f64; 4]>,
    /// Upper bounds.
    pub max: Option<[f64; 4]>,
}

fn gains(v: [f64; 4]) -> Gains {
    Gains {
        kp: v[0],
        kd: v[1],
        kt: v[2],
        ks: v[3],
    }
}

impl BoundsSpec {
    /// The validated bounds.
    pub fn to_bounds(&self) -> Result<GainBounds> {
        let BoundsSpec { min, max } = *self;
        let d = GainBounds::default();
        GainBounds::new(
            min.map(gains).unwrap_or(d.min()),
            max.map(gains).unwrap_or(d.max()),
        )
    }
}

/// A built-in controller and its settings. Fields a kind does not use are ignored by it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// Adjuster set-point (element unit); `None`: the stiffest end of the range.
    pub sigma: Option<f64>,
    /// Gain bounds of (14).
    pub bounds: Option<BoundsSpec>,
    /// Damping ratios of the two pole pairs (`None`: 1/sqrt(2) each).
    pub xi: Option<[f64; 2]>,
    /// Pole-frequency ratios (`None`: the core's defaults).
    pub ratios: Option<[f64; 2]>,
    /// Desired total stiffness (15) (N m/rad, > 0) instead of the fixed preset `sigma`.
    pub k_tot: Option<f64>,
    /// Mechanical share of the total stiffness, (16) (> 0).
    pub mech_ratio: f64,
    /// Motor PD stiffness (N m/rad, kind "pd").
    pub kp: f64,
    /// Motor PD damping (N m s/rad, kind "pd").
    pub kd: f64,
    /// Constant motor torque (N m, kind "none").
    pub tau: f64,
    /// Feed-forward mode.
    pub feed_forward: FeedForwardSpec,
    /// Gravity compensation.
    pub gravity_compensation: GravityCompensationSpec,
    /// Scheduling variable.
    pub schedule_on: ScheduleOnSpec,
    /// Preset fraction in [0, 1] where "fixed-gain" designs its gains (1 = stiffest).
    pub design_preset: f64,
    /// Spring damping assumed by the linearisation (N m s/rad, >= 0).
    pub damping: f64,
    /// Commands applied this many control steps late (0..=16).
    pub delay_steps: usize,
    /// The controller's gravity model m g l (N m); `None`: the plant's.
    pub mgl: Option<f64>,
    /// Iterations of the gain optimisation (14) per step (1..=1000).
    pub max_iter: u32,
    /// Design of "state-feedback": "robust" (default) or "paper" (ignored by the others;
    /// "fixed-gain" always holds the paper's gains of `design_preset`).
    pub design: DesignSpec,
    /// Integral action of the robust design on the link error: the integral pole over the
    /// slower target frequency (dimensionless, 0..=100; 0: none, the default: it limit-cycles
    /// with Coulomb friction, docs/control.md Sec. 9).
    pub integral_ratio: f64,
    /// "state-feedback", "fixed-gain": design the gains for the loop sampled at the run's
    /// control period with the torque held (`GainScheduler::with_control_period`,
    /// docs/control.md Sec. 8) instead of the paper's continuous design; default false.
    pub sampling_aware: bool,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self {
            kind: ControllerKind::default(),
            sigma: None,
            bounds: None,
            xi: None,
            ratios: None,
            k_tot: None,
            mech_ratio: 3.0,
            kp: 2000.0,
            kd: 50.0,
            tau: 0.0,
            feed_forward: FeedForwardSpec::default(),
            gravity_compensation: GravityCompensationSpec::default(),
            schedule_on: ScheduleOnSpec::default(),
            design_preset: 1.0,
            damping: 0.0,
            delay_steps: 0,
            mgl: None,
            max_iter: 40,
            design: DesignSpec::default(),
            integral_ratio: 0.0,
            sampling_aware: false,
        }
    }
}

/// Any of the built-in controllers, statically dispatched.
#[derive(Clone, Debug)]
pub enum AnyController {
    /// Scheduled or fixed-gain state feedback (12).
    StateFeedback(Box<StateFeedbackController>),
    /// Motor PD.
    MotorPd(Box<MotorPd>),
    /// Open loop.
    OpenLoop(OpenLoop),
}

impl Controller for AnyController {
    #[inline]
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> Result<Command> {
        match self {
            AnyController::StateFeedback(c) => c.step(m, r),
            AnyController::MotorPd(c) => c.step(m, r),
            AnyController::OpenLoop(c) => c.step(m, r),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyController::StateFeedback(c) => c.reset(),
            AnyController::MotorPd(c) => c.reset(),
            AnyController::OpenLoop(c) => c.reset(),
        }
    }
}

impl ControllerSpec {
    /// The adjuster set-point for `joint`: `sigma`, or the stiffest end of its range.
    pub fn sigma(&self, joint: &Joint) -> f64 {
        self.sigma
            .unwrap_or_else(|| joint.element().sigma_stiffest())
    }

    /// The gravity compensation in use ("auto" resolved).
    pub fn gravity_compensation(&self) -> GravityCompensation {
        match self.gravity_compensation {
            GravityCompensationSpec::Desired => GravityCompensation::Desired,
            GravityCompensationSpec::Online => GravityCompensation::Online,
            GravityCompensationSpec::Auto if self.k_tot.is_some() => GravityCompensation::Online,
            GravityCompensationSpec::Auto => GravityCompensation::Desired,
        }
    }

    /// Builds the controller on `joint` (the controller's model of the joint);
    /// `plant_mgl` is the plant's m g l, used unless `mgl` is given. A sampling-aware spec
    /// needs the control period: [`Self::build_at_period`].
    pub fn build(&self, joint: &Joint, plant_mgl: f64) -> Result<Delayed<AnyController>> {
        self.build_with(joint, plant_mgl, None)
    }

    /// [`Self::build`] for a loop run every `control_dt` (s, > 0), the period of the
    /// sampling-aware design when `sampling_aware` is set.
    pub fn build_at_period(
        &self,
        joint: &Joint,
        plant_mgl: f64,
        control_dt: f64,
    ) -> Result<Delayed<AnyController>> {
        self.build_with(joint, plant_mgl, Some(control_dt))
    }

    fn build_with(
        &self,
        joint: &Joint,
        plant_mgl: f64,
        control_dt: Option<f64>,
    ) -> Result<Delayed<AnyController>> {
        let ControllerSpec {
            kind,
            sigma: _,
            bounds,
            xi,
            ratios,
            k_tot,
            mech_ratio,
            kp,
            kd,
            tau,
            feed_forward,
            gravity_compensation: _,
            schedule_on,
            design_preset,
            damping,
            delay_steps,
            mgl,
            max_iter,
            design,
            integral_ratio,
            sampling_aware,
        } = *self;
        let sigma = self.sigma(joint);
        let mgl = mgl.unwrap_or(plant_mgl);
        let gravity = if mgl == 0.0 {
            Gravity::none()
        } else {
            Gravity::new(mgl)?
        };
        let c = match kind {
            ControllerKind::None => AnyController::OpenLoop(OpenLoop::new(tau, sigma)?),
            ControllerKind::Pd => AnyController::MotorPd(Box::new(MotorPd::new(
                joint.clone(),
                gravity,
                kp,
                kd,
                sigma,
            )?)),
            ControllerKind::StateFeedback | ControllerKind::FixedGain => {
                let robust = kind == ControllerKind::StateFeedback && design == DesignSpec::Robust;
                let d = PoleTargets::default();
                let default_ratios = if robust { ROBUST_RATIOS } else { d.ratio() };
                let targets =
                    PoleTargets::new(xi.unwrap_or(d.xi()), ratios.unwrap_or(default_ratios))?;
                let gain_bounds = match bounds {
                    Some(b) => b.to_bounds()?,
                    None if robust => robust_bounds()?,
                    None => GainBounds::default(),
                };
                let scheduler = GainScheduler::new(gain_bounds, targets, max_iter)?;
                let scheduler = match (sampling_aware, control_dt) {
                    (false, _) => scheduler,
                    (true, Some(dt)) => scheduler.with_control_period(dt)?,
                    (true, None) => {
                        return Err(VsaError::Invalid {
                            name: "sampling_aware",
                            value: 1.0,
                            valid: "needs the control period (ControllerSpec::build_at_period)",
                        })
                    }
                };
                let mut cfg = ControllerConfig::fixed_preset(sigma);
                if let Some(k_tot) = k_tot {
                    cfg.stiffness = StiffnessMode::TotalStiffness { k_tot, mech_ratio };
                }
                cfg.feed_forward = match feed_forward {
                    FeedForwardSpec::Full => FeedForward::Full,
                    FeedForwardSpec::None => FeedForward::None,
                };
                cfg.gravity = self.gravity_compensation();
                cfg.schedule_on = match schedule_on {
                    ScheduleOnSpec::Measured => ScheduleOn::Measured,
                    ScheduleOnSpec::Nominal => ScheduleOn::Nominal,
                };
                cfg.damping = damping;
                if robust {
                    let k_stiff = stiffest_k_phi(joint.element());
                    cfg.robust = RobustDesign {
                        w_floor: floor_frequency(k_stiff, joint.inertias().j_q),
                        integral_ratio,
                    };
                }
                if kind == ControllerKind::FixedGain {
                    let el = joint.element();
                    let k_design = el.eval(0.0, el.sigma_from_fraction(design_preset)?).k_phi;
                    cfg.gains = GainPolicy::Fixed(gains_at(joint, k_design, 0.0, &targets)?);
                }
                AnyController::StateFeedback(Box::new(StateFeedbackController::new(
                    joint.clone(),
                    gravity,
                    scheduler,
                    cfg,
                )?))
            }
        };
        Delayed::new(c, delay_steps)
    }
}
