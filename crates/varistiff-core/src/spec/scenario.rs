//! What to simulate: link reference, external torque and initial state.

use serde::{Deserialize, Serialize};

use crate::dynamics::State;
use crate::error::Result;
use crate::sim::{ExternalTorque, PulseShape, Reference, Scenario};

/// Hold the link at `q` (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HoldSpec {
    /// Link angle (rad).
    pub q: f64,
}

/// The C4 smooth step [`Reference::SmoothStep`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StepSpec {
    /// Start angle (rad).
    pub q0: f64,
    /// End angle (rad).
    pub q1: f64,
    /// Start time (s).
    pub t0: f64,
    /// Transition time (s, > 0).
    pub duration: f64,
}

impl Default for StepSpec {
    /// The front ends' step move, defined here once: 0 -> 0.5 rad from 0.5 s lasting
    /// 0.5 s (`varistiff simulate --reference step`, a sweep's and a robot run's move,
    /// the MuJoCo export's, the C ABI's `vst_reference_default`).
    fn default() -> Self {
        Self {
            q0: 0.0,
            q1: 0.5,
            t0: 0.5,
            duration: 0.5,
        }
    }
}

/// The ramp [`Reference::Ramp`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RampSpec {
    /// Start angle (rad).
    pub q0: f64,
    /// Rate (rad/s).
    pub rate: f64,
    /// Start time (s).
    pub t0: f64,
    /// Ramp time (s, > 0).
    pub duration: f64,
}

impl Default for RampSpec {
    /// The front ends' ramp (`varistiff simulate --reference ramp`): 1 rad/s from 0.5 s
    /// for 1 s.
    fn default() -> Self {
        Self {
            q0: 0.0,
            rate: 1.0,
            t0: 0.5,
            duration: 1.0,
        }
    }
}

/// The rectangular velocity profile [`Reference::VelocityProfile`] (paper Fig. 16).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RectVelocitySpec {
    /// Start angle (rad).
    pub q0: f64,
    /// Plateau velocity (rad/s).
    pub velocity: f64,
    /// Start time (s).
    pub t0: f64,
    /// Plateau length (s, > 0).
    pub duration: f64,
    /// Edge time (s, > 0).
    pub edge: f64,
}

impl Default for RectVelocitySpec {
    fn default() -> Self {
        Self {
            q0: 0.0,
            velocity: 1.0,
            t0: 0.5,
            duration: 1.0,
            edge: 0.05,
        }
    }
}

/// A link reference, tagged by `kind`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ReferenceSpec {
    /// A constant link angle (`HoldSpec`).
    Hold(HoldSpec),
    /// A smooth step (`StepSpec`).
    Step(StepSpec),
    /// A ramp, then hold (`RampSpec`).
    Ramp(RampSpec),
    /// A rectangular velocity profile, paper Fig. 16 (`RectVelocitySpec`).
    RectVelocity(RectVelocitySpec),
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::Hold(HoldSpec::default())
    }
}

impl ReferenceSpec {
    /// The default of each kind.
    pub fn defaults() -> [ReferenceSpec; 4] {
        [
            ReferenceSpec::Hold(HoldSpec::default()),
            ReferenceSpec::Step(StepSpec::default()),
            ReferenceSpec::Ramp(RampSpec::default()),
            ReferenceSpec::RectVelocity(RectVelocitySpec::default()),
        ]
    }

    /// The validated reference.
    pub fn to_reference(&self) -> Result<Reference> {
        let r = match *self {
            ReferenceSpec::Hold(HoldSpec { q }) => Reference::Hold { q },
            ReferenceSpec::Step(StepSpec {
                q0,
                q1,
                t0,
                duration,
            }) => Reference::SmoothStep {
                q0,
                q1,
                t0,
                duration,
            },
            ReferenceSpec::Ramp(RampSpec {
                q0,
                rate,
                t0,
                duration,
            }) => Reference::Ramp {
                q0,
                rate,
                t0,
                duration,
            },
            ReferenceSpec::RectVelocity(RectVelocitySpec {
                q0,
                velocity,
                t0,
                duration,
                edge,
            }) => Reference::VelocityProfile {
                q0,
                velocity,
                t0,
                duration,
                edge,
            },
        };
        r.validate()?;
        Ok(r)
    }
}

/// No external torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoTorqueSpec {}

/// A constant torque `tau` (N m) from `t0` (s) on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantSpec {
    /// Torque (N m).
    pub tau: f64,
    /// Onset (s); zero torque before.
    pub t0: f64,
}

/// Shape of a torque pulse.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PulseShapeSpec {
    /// Raised cosine (1 - cos(2 pi u)) / 2, u = (t - t0) / width: C1, peak = amplitude.
    #[default]
    Smooth,
    /// Constant amplitude over the pulse.
    Rectangular,
}

/// A torque pulse of `amplitude` (N m) from `t0` (s) lasting `width` (s, > 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PulseSpec {
    /// Peak torque (N m).
    pub amplitude: f64,
    /// Start (s).
    pub t0: f64,
    /// Length (s, > 0; default 0.01).
    pub width: f64,
    /// Shape (default smooth, the raised cosine).
    pub shape: PulseShapeSpec,
}

impl Default for PulseSpec {
    fn default() -> Self {
        Self {
            amplitude: 0.0,
            t0: 0.0,
            width: 0.01,
            shape: PulseShapeSpec::default(),
        }
    }
}

/// A stiff obstacle, [`ExternalTorque::Wall`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WallSpec {
    /// Wall position (rad).
    pub q_wall: f64,
    /// Contact stiffness (N m/rad, > 0; default 1e4).
    pub stiffness: f64,
    /// Contact damping (N m s/rad, >= 0; default 5).
    pub damping: f64,
    /// Penetration over which the damping blends in (rad, > 0; default 1e-3).
    pub blend: f64,
    /// +1: blocks q > q_wall; -1: blocks q < q_wall.
    pub side: f64,
}

impl Default for WallSpec {
    fn default() -> Self {
        Self {
            q_wall: 0.0,
            stiffness: 1e4,
            damping: 5.0,
            blend: 1e-3,
            side: 1.0,
        }
    }
}

/// A slow sinusoidal load on the link, [`ExternalTorque::Sine`] (a bench's loading device,
/// Fig. 15).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SineSpec {
    /// Peak torque (N m).
    pub amplitude: f64,
    /// Period (s, > 0; default 10).
    pub period: f64,
    /// Start (s); zero torque before.
    pub t0: f64,
}

impl Default for SineSpec {
    fn default() -> Self {
        Self {
            amplitude: 0.0,
            period: 10.0,
            t0: 0.0,
        }
    }
}

/// An external torque on the link, tagged by `kind`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DisturbanceSpec {
    /// No torque.
    None(NoTorqueSpec),
    /// A constant external torque from a start time on (`ConstantSpec`).
    Constant(ConstantSpec),
    /// A torque pulse, a hard impact (`PulseSpec`).
    Pulse(PulseSpec),
    /// A one-sided spring-damper wall (`WallSpec`).
    Wall(WallSpec),
    /// [`SineSpec`].
    Sine(SineSpec),
}

impl Default for DisturbanceSpec {
    fn default() -> Self {
        DisturbanceSpec::None(NoTorqueSpec {})
    }
}

impl DisturbanceSpec {
    /// The default of each kind.
    pub fn defaults() -> [DisturbanceSpec; 5] {
        [
            DisturbanceSpec::None(NoTorqueSpec {}),
            DisturbanceSpec::Constant(ConstantSpec::default()),
            DisturbanceSpec::Pulse(PulseSpec::default()),
            DisturbanceSpec::Wall(WallSpec::default()),
            DisturbanceSpec::Sine(SineSpec::default()),
        ]
    }

    /// The validated external torque.
    pub fn to_torque(&self) -> Result<ExternalTorque> {
        let e = match *self {
            DisturbanceSpec::None(NoTorqueSpec {}) => ExternalTorque::None,
            DisturbanceSpec::Constant(ConstantSpec { tau, t0 }) => {
                ExternalTorque::Constant { tau, t0 }
            }
            DisturbanceSpec::Pulse(PulseSpec {
                amplitude,
                t0,
                width,
                shape,
            }) => ExternalTorque::Pulse {
                amplitude,
                t0,
                duration: width,
                shape: match shape {
                    PulseShapeSpec::Smooth => PulseShape::Smooth,
                    PulseShapeSpec::Rectangular => PulseShape::Rectangular,
                },
            },
            DisturbanceSpec::Wall(WallSpec {
                q_wall,
                stiffness,
                damping,
                blend,
                side,
            }) => ExternalTorque::Wall {
                q_wall,
                stiffness,
                damping,
                blend,
                side,
            },
            DisturbanceSpec::Sine(SineSpec {
                amplitude,
                period,
                t0,
            }) => ExternalTorque::Sine {
                amplitude,
                period,
                t0,
            },
        };
        e.validate()?;
        Ok(e)
    }
}

/// Initial positions (rad) and velocities (rad/s); `sigma: None` is the controller's
/// preset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialSpec {
    /// Motor angle (rad).
    pub theta: f64,
    /// Link angle (rad).
    pub q: f64,
    /// Motor velocity (rad/s).
    pub dtheta: f64,
    /// Link velocity (rad/s).
    pub dq: f64,
    /// Adjuster position (element unit); `None`: the preset.
    pub sigma: Option<f64>,
    /// Adjuster velocity (element unit/s; only a PD-servo adjuster uses it).
    pub dsigma: f64,
}

impl InitialSpec {
    /// The state, with `sigma` the preset when not given.
    pub fn to_state(&self, preset: f64) -> State {
        let InitialSpec {
            theta,
            q,
            dtheta,
            dq,
            sigma,
            dsigma,
        } = *self;
        State {
            theta,
            q,
            sigma: sigma.unwrap_or(preset),
            dtheta,
            dq,
            dsigma,
        }
    }
}

/// Initial state, reference and disturbance (`None`: at rest at the preset, hold 0, none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Link reference.
    pub reference: Option<ReferenceSpec>,
    /// External torque.
    pub disturbance: Option<DisturbanceSpec>,
    /// Initial state.
    pub initial: Option<InitialSpec>,
}

impl ScenarioSpec {
    /// The validated scenario (its initial state is checked against the plant by the
    /// simulator); `preset` is the adjuster position when the initial state has none.
    pub fn to_scenario(&self, preset: f64) -> Result<Scenario> {
        let ScenarioSpec {
            reference,
            disturbance,
            initial,
        } = *self;
        Ok(Scenario {
            initial: initial.unwrap_or_default().to_state(preset),
            reference: reference.unwrap_or_default().to_reference()?,
            disturbance: disturbance.unwrap_or_default().to_torque()?,
        })
    }
}
