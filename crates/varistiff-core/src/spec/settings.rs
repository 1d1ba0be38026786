//! Simulation settings: rates, duration, integrator, logging, sensor noise.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::sim::{Channels, Integrator, SensorNoise, SimConfig, Tolerance};

/// Fixed-step integrator of the physics (see [`Integrator`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IntegratorSpec {
    /// Classical RK4.
    #[serde(rename = "rk4")]
    Rk4,
    /// Semi-implicit (symplectic) Euler.
    #[serde(
        rename = "semi-implicit",
        alias = "semi_implicit",
        alias = "symplectic",
        alias = "semi-implicit-euler",
        alias = "euler"
    )]
    SemiImplicit,
    /// Error-controlled Dormand-Prince 5(4) with `rtol`, `atol`.
    #[serde(rename = "adaptive", alias = "dopri5")]
    Adaptive,
}

impl IntegratorSpec {
    /// The names [`Self::from_name`] takes, as an error message lists them.
    pub const NAMES: &'static str = "rk4, semi-implicit (euler, symplectic), adaptive (dopri5)";

    /// The integrator of this name (a spec's `integrator` key; see [`Self::NAMES`]), or
    /// `None` for an unknown name.
    pub fn from_name(name: &str) -> Option<Self> {
        use serde::de::value::{Error, StrDeserializer};
        Self::deserialize(StrDeserializer::<Error>::new(name)).ok()
    }

    /// The integrator, with the adaptive pair's tolerances `tol`.
    pub fn to_integrator(self, tol: Tolerance) -> Integrator {
        match self {
            IntegratorSpec::Rk4 => Integrator::Rk4,
            IntegratorSpec::SemiImplicit => Integrator::SemiImplicitEuler,
            IntegratorSpec::Adaptive => Integrator::Adaptive(tol),
        }
    }
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        match Integrator::default() {
            Integrator::Rk4 => IntegratorSpec::Rk4,
            Integrator::SemiImplicitEuler => IntegratorSpec::SemiImplicit,
            Integrator::Adaptive(_) => IntegratorSpec::Adaptive,
        }
    }
}

/// Gaussian measurement noise (standard deviations, >= 0) and quantisation steps (>= 0;
/// 0 = none) per channel (rad, rad/s, element unit), seeded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseSpec {
    /// Motor angle noise (rad).
    pub theta_std: f64,
    /// Link angle noise (rad).
    pub q_std: f64,
    /// Motor velocity noise (rad/s).
    pub dtheta_std: f64,
    /// Link velocity noise (rad/s).
    pub dq_std: f64,
    /// Adjuster position noise.
    pub sigma_std: f64,
    /// Adjuster velocity noise.
    pub dsigma_std: f64,
    /// Motor angle quantisation step (rad).
    pub theta_quant: f64,
    /// Link angle quantisation step (rad).
    pub q_quant: f64,
    /// Motor velocity quantisation step (rad/s).
    pub dtheta_quant: f64,
    /// Link velocity quantisation step (rad/s).
    pub dq_quant: f64,
    /// Adjuster position quantisation step.
    pub sigma_quant: f64,
    /// Adjuster velocity quantisation step.
    pub dsigma_quant: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl NoiseSpec {
    /// The core's noise model.
    pub fn to_noise(&self) -> SensorNoise {
        let NoiseSpec {
            theta_std,
            q_std,
            dtheta_std,
            dq_std,
            sigma_std,
            dsigma_std,
            theta_quant,
            q_quant,
            dtheta_quant,
            dq_quant,
            sigma_quant,
            dsigma_quant,
            seed,
        } = *self;
        SensorNoise {
            std: Channels {
                theta: theta_std,
                dtheta: dtheta_std,
                q: q_std,
                dq: dq_std,
                sigma: sigma_std,
                dsigma: dsigma_std,
            },
            quantization: Channels {
                theta: theta_quant,
                dtheta: dtheta_quant,
                q: q_quant,
                dq: dq_quant,
                sigma: sigma_quant,
                dsigma: dsigma_quant,
            },
            seed,
        }
    }
}

/// How to run: the fields of [`SimConfig`] a front end sets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SettingsSpec {
    /// Simulated time (s, >= 0).
    pub duration: f64,
    /// Physics step (s, > 0).
    pub physics_dt: f64,
    /// Control period (s, an integer multiple of `physics_dt`).
    pub control_dt: f64,
    /// Physics integrator.
    pub integrator: IntegratorSpec,
    /// Relative tolerance of the adaptive integrator (-, in [1e-13, 0.1]).
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrator (rad, rad/s, J; in [1e-15, 1]).
    pub atol: f64,
    /// Log every n-th control instant (>= 1).
    pub log_every: usize,
    /// Sensor noise (`None`: ideal sensors).
    pub noise: Option<NoiseSpec>,
}

impl Default for SettingsSpec {
    fn default() -> Self {
        let d = SimConfig::default();
        Self {
            duration: d.duration,
            physics_dt: d.physics_dt,
            control_dt: d.control_dt,
            integrator: IntegratorSpec::default(),
            rtol: Tolerance::default().rtol,
            atol: Tolerance::default().atol,
            log_every: d.log_every,
            noise: None,
        }
    }
}

impl SettingsSpec {
    /// The validated configuration (divergence bounds: the core's defaults).
    pub fn to_config(&self) -> Result<SimConfig> {
        let SettingsSpec {
            duration,
            physics_dt,
            control_dt,
            integrator,
            rtol,
            atol,
            log_every,
            noise,
        } = *self;
        // checked whatever the integrator: a bad tolerance is a mistake either way
        let tol = Tolerance { rtol, atol };
        tol.validate()?;
        let cfg = SimConfig {
            physics_dt,
            control_dt,
            duration,
            integrator: integrator.to_integrator(tol),
            log_every,
            noise: noise.map(|n| n.to_noise()),
            ..SimConfig::default()
        };
        cfg.validate()?;
        Ok(cfg)
    }
}
