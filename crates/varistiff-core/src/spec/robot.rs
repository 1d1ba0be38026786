//! The defaults of a robot run as a front end offers it (Python's `simulate(robot, ...)`,
//! `varistiff simulate --robot`, a sweep's robot study): the controller, the stiffness
//! preset and the joint-space move. One place for them; the per-joint physics take the
//! single joint's defaults (`PlantSpec`, `SettingsSpec`).

use serde::{Deserialize, Serialize};

use super::DesignSpec;

/// The robots' default design of the scheduled controllers ("state-feedback", "modal"):
/// the paper's. Measured in docs/robustness.md ("The multi-joint arms"): on planar_2r the
/// robust design is better in every metric but stable in fewer cases (decentralised 75 %,
/// modal 97.5 % of the impact cases against 100 %), and on arm7 the robust modal design
/// diverges even without model errors (its floor puts the light wrist modes near the
/// 1 kHz control rate).
pub const ROBOT_DESIGN: DesignSpec = DesignSpec::Paper;

/// A robot run's scenario and controller choice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotRunSpec {
    /// Controller name: "state-feedback" (decentralised (12)), "modal", "fixed-gain",
    /// "pd" or "none"; default "modal" (the coupling designed in: docs/control.md Sec. 8).
    pub controller: String,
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
    /// every joint from 0.2 s lasting 1 s; an impact at 0.5 s; no spring damping. The
    /// modal, sampling-aware default is the one whose sampled loop keeps a damping of at
    /// least 0.3 on every built-in robot and preset (tests/test_safe_defaults.py); the
    /// decentralised design ignores the coupling and cannot (arm7 at 10 %: unstable).
    fn default() -> Self {
        Self {
            controller: "modal".into(),
            preset: 1.0,
            reference: "step".into(),
            amplitude: 0.2,
            t0: 0.2,
            move_duration: 1.0,
            impact_time: 0.5,
            spring_damping: 0.0,
            design: ROBOT_DESIGN,
            sampling_aware: true,
        }
    }
}
