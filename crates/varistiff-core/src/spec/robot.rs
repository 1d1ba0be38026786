//! The defaults of a robot run as a front end offers it (Python's `simulate(robot, ...)`,
//! `varistiff simulate --robot`, a sweep's robot study): the controller, the stiffness
//! preset and the joint-space move. One place for them; the per-joint physics take the
//! single joint's defaults (`PlantSpec`, `SettingsSpec`).
//!
//! The robot controllers as one typed spec ([`RobotControllerSpec`]) and the one factory
//! that builds them ([`RobotControllerSpec::build`]): the paper's (12) decentralised or
//! modal, the held-gain and motor-PD baselines, zero torque. Python, the CLI and the C ABI
//! build their robot controllers here.

use serde::{Deserialize, Serialize};

use super::{ControllerSpec, DesignSpec, FeedForwardSpec, GravityCompensationSpec, StepSpec};
use crate::control::{Design, FeedForward, GravityCompensation};
use crate::error::{Result, VsaError};
use crate::robot::{
    design_at, scheduler_for, GainStructure, Robot, RobotController, RobotDelayed,
    RobotFeedbackConfig, RobotGainPolicy, RobotMotorPd, RobotOpenLoop, RobotStateFeedback,
};

/// The robots' default design of the scheduled controllers ("state-feedback", "modal"):
/// the paper's. Measured in docs/robustness.md ("The multi-joint arms"): on planar_2r the
/// robust design is better in every metric but stable in fewer cases (decentralised 75 %,
/// modal 97.5 % of the impact cases against 100 %), and on arm7 the robust modal design
/// diverges even without model errors (its floor puts the light wrist modes near the
/// 1 kHz control rate).
pub const ROBOT_DESIGN: DesignSpec = DesignSpec::Paper;

/// Which robot controller. The serde names are the Python/CLI/TOML names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RobotControllerKind {
    /// (12) on every joint, scheduled on k_phi,i, M_ii(q), [dg/dq]_ii.
    #[serde(rename = "state-feedback")]
    StateFeedback,
    /// (12) mode by mode of (K_phi + dg/dq, M(q)), coupled back (docs/control.md Sec. 8);
    /// the default: the coupling designed in.
    #[default]
    #[serde(rename = "modal")]
    Modal,
    /// The decentralised gains of (12) designed once at rest at the start configuration
    /// (the paper's design) and held.
    #[serde(rename = "fixed-gain")]
    FixedGain,
    /// Decentralised motor PD with gravity through the springs.
    #[serde(rename = "pd")]
    Pd,
    /// Zero motor torque, the adjusters held.
    #[serde(rename = "none")]
    None,
}

impl RobotControllerKind {
    /// Every kind, in the order front ends list them.
    pub const ALL: [RobotControllerKind; 5] = [
        RobotControllerKind::StateFeedback,
        RobotControllerKind::Modal,
        RobotControllerKind::FixedGain,
        RobotControllerKind::Pd,
        RobotControllerKind::None,
    ];

    /// The state feedback (12)'s gain structure; `None` for the kinds that are not (12).
    /// The kinds with one take `feed_forward`, `gravity_compensation`, `sampling_aware`.
    pub fn structure(self) -> Option<GainStructure> {
        match self {
            RobotControllerKind::StateFeedback | RobotControllerKind::FixedGain => {
                Some(GainStructure::Decentralised)
            }
            RobotControllerKind::Modal => Some(GainStructure::Modal),
            RobotControllerKind::Pd | RobotControllerKind::None => None,
        }
    }

    /// Whether the kind feeds the measurement back (every kind but the zero torque "none").
    pub fn has_feedback(self) -> bool {
        self != RobotControllerKind::None
    }

    /// Whether the gains are designed every control step (gain scheduling (14)): such a
    /// kind takes `design` and `k_tot`, and has a designed loop to analyse (`gains
    /// --robot`, the sampled damping check).
    pub fn is_scheduled(self) -> bool {
        matches!(
            self,
            RobotControllerKind::StateFeedback | RobotControllerKind::Modal
        )
    }
}

/// A robot controller and its settings. Fields a kind does not use are ignored by it
/// (`k_tot` is an error on a kind that is not scheduled).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotControllerSpec {
    /// Which controller.
    pub kind: RobotControllerKind,
    /// Motor PD stiffness per joint (N m/rad, >= 0, kind "pd"); `None`:
    /// [`RobotMotorPd::DEFAULT_KP`] on every joint.
    pub kp: Option<Vec<f64>>,
    /// Motor PD damping per joint (N m s/rad, >= 0, kind "pd"); `None`:
    /// [`RobotMotorPd::DEFAULT_KD`] on every joint.
    pub kd: Option<Vec<f64>>,
    /// Feed-forward of (12): "full" (inverse dynamics through the springs, (11), (13)
    /// generalised) or "none" (gravity g(q_d) only, theta_d by (18)).
    pub feed_forward: FeedForwardSpec,
    /// Gravity compensation: "desired" (g(q_d)), "online" (g(q) measured) or "auto"
    /// (online with `k_tot`, desired otherwise).
    pub gravity_compensation: GravityCompensationSpec,
    /// Total-stiffness mode (15)-(17): the total stiffness of every joint (N m/rad, > 0,
    /// one per joint); scheduled kinds only.
    pub k_tot: Option<Vec<f64>>,
    /// Mechanical share of the total stiffness, (16) (> 1).
    pub mech_ratio: f64,
    /// Design of the scheduled kinds: "paper" or "robust" (docs/control.md Secs. 9-10);
    /// "fixed-gain" always holds the paper's gains.
    pub design: DesignSpec,
    /// The gains of (12) designed for the loop sampled at the control period with the
    /// torque held (docs/control.md Sec. 8) instead of the paper's continuous design.
    pub sampling_aware: bool,
    /// Motor torques applied this many control steps late (0..=16).
    pub delay_steps: usize,
}

impl Default for RobotControllerSpec {
    /// The modal controller of the paper's design ([`ROBOT_DESIGN`]), sampling-aware, full
    /// feed-forward, automatic gravity compensation, no delay; the PD's default gains; the
    /// single joint's mechanical share.
    fn default() -> Self {
        Self {
            kind: RobotControllerKind::default(),
            kp: None,
            kd: None,
            feed_forward: FeedForwardSpec::default(),
            gravity_compensation: GravityCompensationSpec::default(),
            k_tot: None,
            mech_ratio: ControllerSpec::default().mech_ratio,
            design: ROBOT_DESIGN,
            sampling_aware: true,
            delay_steps: 0,
        }
    }
}

/// `v` (one value per joint of `n`), or `default` on every joint.
fn per_joint(name: &'static str, v: &Option<Vec<f64>>, default: f64, n: usize) -> Result<Vec<f64>> {
    match v {
        None => Ok(vec![default; n]),
        Some(v) if v.len() == n => Ok(v.clone()),
        Some(v) => Err(VsaError::Invalid {
            name,
            value: v.len() as f64,
            valid: "one value per joint of the robot",
        }),
    }
}

impl RobotControllerSpec {
    /// The spec of `kind` with every other field at its default.
    pub fn of_kind(kind: RobotControllerKind) -> Self {
        Self {
            kind,
            ..Self::default()
        }
    }

    /// The robot controller on `robot` (the controller's model of the robot) at the
    /// adjuster presets `sigma` (one per joint, in each element's range), its torques
    /// delayed by `delay_steps`. "fixed-gain" designs its gains at rest at `q_design`
    /// (rad, one per joint); `control_dt` (s, > 0) is the period of the sampling-aware
    /// design (unused without `sampling_aware`).
    pub fn build(
        &self,
        robot: &Robot,
        sigma: &[f64],
        q_design: &[f64],
        control_dt: f64,
    ) -> Result<Box<dyn RobotController + Send + Sync>> {
        let n = robot.n();
        let inner: Box<dyn RobotController + Send + Sync> = match self.kind {
            RobotControllerKind::None => Box::new(RobotOpenLoop::new(robot, sigma)?),
            RobotControllerKind::Pd => {
                let kp = per_joint("kp", &self.kp, RobotMotorPd::DEFAULT_KP, n)?;
                let kd = per_joint("kd", &self.kd, RobotMotorPd::DEFAULT_KD, n)?;
                Box::new(RobotMotorPd::new(robot, &kp, &kd, sigma)?)
            }
            _ => Box::new(self.state_feedback(robot, sigma, q_design, control_dt)?),
        };
        Ok(Box::new(RobotDelayed::new(inner, n, self.delay_steps)?))
    }

    /// The state feedback (12) of a kind with a [`RobotControllerKind::structure`] (not
    /// delayed), for analysis ([`design_at`]); arguments as [`Self::build`]'s.
    pub fn state_feedback(
        &self,
        robot: &Robot,
        sigma: &[f64],
        q_design: &[f64],
        control_dt: f64,
    ) -> Result<RobotStateFeedback> {
        let RobotControllerSpec {
            kind,
            kp: _,
            kd: _,
            feed_forward,
            gravity_compensation,
            k_tot,
            mech_ratio,
            design,
            sampling_aware,
            delay_steps: _,
        } = self;
        let Some(structure) = kind.structure() else {
            return Err(VsaError::Invalid {
                name: "controller",
                value: 0.0,
                valid: "a state feedback (12): state-feedback, modal, fixed-gain",
            });
        };
        if k_tot.is_some() && !kind.is_scheduled() {
            return Err(VsaError::Invalid {
                name: "k_tot",
                value: 0.0,
                valid: "total-stiffness mode needs controller state-feedback or modal",
            });
        }
        let design = match kind {
            RobotControllerKind::FixedGain => Design::Paper,
            _ => design.design(),
        };
        let scheduler = scheduler_for(structure, design)?;
        let scheduler = if *sampling_aware {
            scheduler.with_control_period(control_dt)?
        } else {
            scheduler
        };
        let defaults = RobotFeedbackConfig::default();
        let config = RobotFeedbackConfig {
            structure,
            feed_forward: match feed_forward {
                FeedForwardSpec::Full => FeedForward::Full,
                FeedForwardSpec::None => FeedForward::None,
            },
            gravity: match gravity_compensation {
                GravityCompensationSpec::Desired => GravityCompensation::Desired,
                GravityCompensationSpec::Online => GravityCompensation::Online,
                GravityCompensationSpec::Auto if k_tot.is_some() => GravityCompensation::Online,
                GravityCompensationSpec::Auto => defaults.gravity,
            },
            design,
            ..defaults
        };
        let mut c = RobotStateFeedback::new(
            robot,
            scheduler.clone(),
            RobotGainPolicy::Scheduled,
            config,
            sigma,
        )?;
        if *kind == RobotControllerKind::FixedGain {
            design_at(&mut c, q_design, sigma)?;
            let held = RobotGainPolicy::Fixed(c.gains().to_vec());
            c = RobotStateFeedback::new(robot, scheduler, held, config, sigma)?;
        }
        if let Some(k_tot) = k_tot {
            c = c.with_total_stiffness(k_tot, *mech_ratio)?;
        }
        Ok(c)
    }
}

/// A robot run's scenario and controller choice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotRunSpec {
    /// Which controller (the names of [`RobotControllerKind`]); default "modal" (the
    /// coupling designed in: docs/control.md Sec. 8).
    pub controller: RobotControllerKind,
    /// Stiffness preset of every joint (fraction of its sigma range, 0..1, 1 = stiffest).
    pub preset: f64,
    /// "step" (every joint moves by `amplitude` or to q1) or "hold".
    pub reference: String,
    /// Step size of every joint (rad).
    pub amplitude: f64,
    /// Start of the move (s, >= 0).
    pub t0: f64,
    /// Duration of the C4-smooth move (s, > 0).
    pub move_duration: f64,
    /// Start of the impact pulse (s, >= 0), when one is given.
    pub impact_time: f64,
    /// Intrinsic spring damping d_phi of every joint (N m s/rad, >= 0).
    pub spring_damping: f64,
    /// Design of the scheduled controllers ("state-feedback", "modal"): "paper" or
    /// "robust" (docs/control.md, Secs. 9-10; "fixed-gain" holds the paper's gains);
    /// default [`ROBOT_DESIGN`].
    pub design: DesignSpec,
    /// The scheduled controllers designed for the loop sampled at the control rate
    /// (`GainScheduler::with_control_period`, docs/control.md Sec. 8) instead of the
    /// paper's continuous design; default true: the paper's targets placed as the sampled
    /// loop's eigenvalues, so that the default loop keeps its damping at the control rate
    /// (arm7's light wrists at 1 kHz are unstable under the continuous design).
    pub sampling_aware: bool,
}

impl Default for RobotRunSpec {
    /// The modal controller, sampling-aware, at the stiffest preset; a 0.2 rad move of
    /// every joint with the single joint's step timing ([`StepSpec::default`]: from 0.5 s
    /// lasting 0.5 s); an impact at 0.5 s; no spring damping. The
    /// modal, sampling-aware default is the one whose sampled loop keeps a damping of at
    /// least 0.3 on every built-in robot and preset (tests/test_safe_defaults.py); the
    /// decentralised design ignores the coupling and cannot (arm7 at 10 %: unstable).
    /// The controller's defaults are [`RobotControllerSpec::default`]'s.
    fn default() -> Self {
        let c = RobotControllerSpec::default();
        let step = StepSpec::default();
        Self {
            controller: c.kind,
            preset: 1.0,
            reference: "step".into(),
            amplitude: 0.2,
            t0: step.t0,
            move_duration: step.duration,
            impact_time: 0.5,
            spring_damping: 0.0,
            design: c.design,
            sampling_aware: c.sampling_aware,
        }
    }
}
