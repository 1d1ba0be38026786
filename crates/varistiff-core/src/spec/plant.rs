//! Plant options: model kind, gravity, dissipation, stiffness adjuster.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Adjuster, Dissipation, Gravity, ModelKind, PlantParams};
use crate::error::Result;

/// Which equations of motion to integrate (see [`ModelKind`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The full nonlinear model (4).
    Full,
    /// The reduced model (6)-(7).
    Reduced,
}

impl Default for Model {
    fn default() -> Self {
        Model::from(ModelKind::default())
    }
}

impl From<ModelKind> for Model {
    fn from(m: ModelKind) -> Self {
        match m {
            ModelKind::Full => Model::Full,
            ModelKind::Reduced => Model::Reduced,
        }
    }
}

impl From<Model> for ModelKind {
    fn from(m: Model) -> Self {
        match m {
            Model::Full => ModelKind::Full,
            Model::Reduced => ModelKind::Reduced,
        }
    }
}

/// Link gravity g(q) = mass g com sin q (q = 0 hanging down).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GravitySpec {
    /// Link mass (kg, >= 0).
    pub mass: f64,
    /// Centre-of-mass distance from the axis (m, >= 0).
    pub com: f64,
    /// Gravitational acceleration (m/s^2, >= 0; default 9.81).
    pub g: f64,
}

impl Default for GravitySpec {
    fn default() -> Self {
        Self {
            mass: 0.0,
            com: 0.0,
            g: 9.81,
        }
    }
}

impl GravitySpec {
    /// The validated pendulum load.
    pub fn to_gravity(&self) -> Result<Gravity> {
        let GravitySpec { mass, com, g } = *self;
        Gravity::pendulum(mass, com, g)
    }
}

/// Damping and friction coefficients; the fields and ranges of [`Dissipation`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DissipationSpec {
    /// Spring damping d_phi (N m s/rad, >= 0).
    pub d_phi: f64,
    /// Compliance-mechanism friction (N m, >= 0).
    pub tau_f_phi: f64,
    /// Motor viscous friction (N m s/rad, >= 0).
    pub b_theta: f64,
    /// Motor Coulomb friction (N m, >= 0).
    pub fc_theta: f64,
    /// Link viscous friction (N m s/rad, >= 0).
    pub b_q: f64,
    /// Link Coulomb friction (N m, >= 0).
    pub fc_q: f64,
    /// Adjuster viscous friction (>= 0).
    pub b_sigma: f64,
    /// Coulomb smoothing velocity (rad/s, > 0).
    pub v_s: f64,
}

impl Default for DissipationSpec {
    fn default() -> Self {
        let Dissipation {
            d_phi,
            tau_f_phi,
            b_theta,
            fc_theta,
            b_q,
            fc_q,
            b_sigma,
            v_s,
        } = Dissipation::default();
        Self {
            d_phi,
            tau_f_phi,
            b_theta,
            fc_theta,
            b_q,
            fc_q,
            b_sigma,
            v_s,
        }
    }
}

impl DissipationSpec {
    /// The validated coefficients.
    pub fn to_dissipation(&self) -> Result<Dissipation> {
        let DissipationSpec {
            d_phi,
            tau_f_phi,
            b_theta,
            fc_theta,
            b_q,
            fc_q,
            b_sigma,
            v_s,
        } = *self;
        let d = Dissipation {
            d_phi,
            tau_f_phi,
            b_theta,
            fc_theta,
            b_q,
            fc_q,
            b_sigma,
            v_s,
        };
        d.validate()?;
        Ok(d)
    }
}

/// The stiffness actuator model (see [`Adjuster`]), tagged by `kind`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum AdjusterSpec {
    /// sigma jumps to its set-point at each control instant. (A struct variant: a unit
    /// variant of an internally tagged enum would accept unknown keys.)
    Ideal {},
    /// Rate-limited first-order law.
    Kinematic {
        /// Time constant T (s, > 0; default 0.01).
        #[serde(default = "kinematic_time_constant")]
        time_constant: f64,
        /// Rate limit (sigma unit/s, > 0, may be inf; default inf).
        #[serde(default = "kinematic_rate_max")]
        rate_max: f64,
    },
    /// Position PD servo, full model with J_sigma > 0 only.
    Pd {
        /// Stiffness (> 0, torque per sigma unit; default 1e4).
        #[serde(default = "pd_kp")]
        kp: f64,
        /// Damping (>= 0; default 100).
        #[serde(default = "pd_kd")]
        kd: f64,
        /// Torque limit (> 0, may be inf; default inf).
        #[serde(default = "pd_tau_max")]
        tau_max: f64,
        /// Feed-forward of dV/dsigma (default true).
        #[serde(default = "pd_load_compensation")]
        load_compensation: bool,
    },
}

fn kinematic_defaults() -> (f64, f64) {
    match Adjuster::default() {
        Adjuster::Kinematic {
            time_constant,
            rate_max,
        } => (time_constant, rate_max),
        _ => unreachable!("the default adjuster is kinematic"),
    }
}
fn kinematic_time_constant() -> f64 {
    kinematic_defaults().0
}
fn kinematic_rate_max() -> f64 {
    kinematic_defaults().1
}
fn pd_kp() -> f64 {
    1e4
}
fn pd_kd() -> f64 {
    100.0
}
fn pd_tau_max() -> f64 {
    f64::INFINITY
}
fn pd_load_compensation() -> bool {
    true
}

impl Default for AdjusterSpec {
    fn default() -> Self {
        AdjusterSpec::from(Adjuster::default())
    }
}

impl From<Adjuster> for AdjusterSpec {
    fn from(a: Adjuster) -> Self {
        match a {
            Adjuster::Ideal => AdjusterSpec::Ideal {},
            Adjuster::Kinematic {
                time_constant,
                rate_max,
            } => AdjusterSpec::Kinematic {
                time_constant,
                rate_max,
            },
            Adjuster::PdServo {
                kp,
                kd,
                tau_max,
                load_compensation,
            } => AdjusterSpec::Pd {
                kp,
                kd,
                tau_max,
                load_compensation,
            },
        }
    }
}

impl AdjusterSpec {
    /// The default of each kind (`"ideal"`, `"kinematic"`, `"pd"`).
    pub fn defaults() -> [AdjusterSpec; 3] {
        [
            AdjusterSpec::Ideal {},
            AdjusterSpec::Kinematic {
                time_constant: kinematic_time_constant(),
                rate_max: kinematic_rate_max(),
            },
            AdjusterSpec::Pd {
                kp: pd_kp(),
                kd: pd_kd(),
                tau_max: pd_tau_max(),
                load_compensation: pd_load_compensation(),
            },
        ]
    }

    /// The validated adjuster.
    pub fn to_adjuster(&self) -> Result<Adjuster> {
        let a = match *self {
            AdjusterSpec::Ideal {} => Adjuster::Ideal,
            AdjusterSpec::Kinematic {
                time_constant,
                rate_max,
            } => Adjuster::Kinematic {
                time_constant,
                rate_max,
            },
            AdjusterSpec::Pd {
                kp,
                kd,
                tau_max,
                load_compensation,
            } => Adjuster::PdServo {
                kp,
                kd,
                tau_max,
                load_compensation,
            },
        };
        a.validate()?;
        Ok(a)
    }
}

/// Everything about the plant besides the joint (`None`: no gravity, no dissipation,
/// the default adjuster).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantSpec {
    /// Full (4) or reduced (6)-(7) equations (default: full).
    pub model: Model,
    /// Gravity load on the link.
    pub gravity: Option<GravitySpec>,
    /// Damping and friction.
    pub dissipation: Option<DissipationSpec>,
    /// Stiffness actuator model.
    pub adjuster: Option<AdjusterSpec>,
}

impl PlantSpec {
    /// The validated plant parameters (the end stop stays the joint's default).
    pub fn to_params(&self) -> Result<PlantParams> {
        let PlantSpec {
            model,
            gravity,
            dissipation,
            adjuster,
        } = *self;
        Ok(PlantParams {
            gravity: match gravity {
                Some(g) => g.to_gravity()?,
                None => Gravity::None,
            },
            dissipation: dissipation.unwrap_or_default().to_dissipation()?,
            adjuster: adjuster.unwrap_or_default().to_adjuster()?,
            ..PlantParams::new(model.into())
        })
    }
}
