//! Simulation configuration and scenario (plain, validated data).

use super::adaptive::Tolerance;
use super::disturbance::ExternalTorque;
use super::reference::Reference;
use crate::dynamics::{Plant, State};
use crate::error::{finite, in_range, positive, Result, VsaError};

/// Integrator of the physics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Integrator {
    /// Classical 4th-order Runge-Kutta (default).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: velocities first, then positions with the new
    /// velocities. First order; bounded energy error for conservative joints.
    SemiImplicitEuler,
    /// Error-controlled Dormand-Prince 5(4) with the given tolerances: steps land on
    /// every control tick and disturbance edge, end-stop (and wall) contacts are located;
    /// `physics_dt` is not used (see `sim::adaptive`).
    Adaptive(Tolerance),
}

/// One value per measured channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Channels {
    /// Motor position theta (rad).
    pub theta: f64,
    /// Motor velocity (rad/s).
    pub dtheta: f64,
    /// Link position q (rad).
    pub q: f64,
    /// Link velocity (rad/s).
    pub dq: f64,
    /// Adjuster position.
    pub sigma: f64,
    /// Adjuster velocity.
    pub dsigma: f64,
}

impl Channels {
    pub(crate) fn as_array(&self) -> [f64; 6] {
        [
            self.theta,
            self.dtheta,
            self.q,
            self.dq,
            self.sigma,
            self.dsigma,
        ]
    }
}

/// Sensor imperfections applied to the [`crate::Measurement`] the controller sees:
/// additive Gaussian noise (standard deviation per channel, >= 0), then quantisation
/// (step per channel, >= 0; 0 = none). Seeded: runs are reproducible.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorNoise {
    /// Noise standard deviation per channel (channel unit, >= 0).
    pub std: Channels,
    /// Quantisation step per channel (channel unit, >= 0).
    pub quantization: Channels,
    /// Seed of the Pcg64 generator.
    pub seed: u64,
}

/// Bounds beyond which a run is declared diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceBounds {
    /// Largest |theta|, |q| (rad, > 0; default 1e3).
    pub max_angle: f64,
    /// Largest |dtheta|, |dq| (rad/s, > 0; default 1e4).
    pub max_rate: f64,
}

impl Default for DivergenceBounds {
    fn default() -> Self {
        Self {
            max_angle: 1e3,
            max_rate: 1e4,
        }
    }
}

/// Largest number of physics steps per control period (`control_dt / physics_dt`).
pub const MAX_PHYSICS_STEPS_PER_PERIOD: usize = 100_000;
const MAX_STEPS_PER_PERIOD: f64 = MAX_PHYSICS_STEPS_PER_PERIOD as f64;
/// Largest number of physics steps of one run (1e10: about 1e6 simulated seconds at the
/// default 10 kHz, a day of computing on one core).
pub const MAX_PHYSICS_STEPS: f64 = 1e10;

/// How to run a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Physics step h (s, > 0; default 1e-4, 10 kHz).
    pub physics_dt: f64,
    /// Control period (s, > 0, an integer multiple of `physics_dt`; default 1e-3, 1 kHz).
    pub control_dt: f64,
    /// Simulated time (s, >= 0; default 3); the run has floor(duration / control_dt)
    /// control periods.
    pub duration: f64,
    /// Physics integrator.
    pub integrator: Integrator,
    /// Log every `log_every`-th control instant (>= 1; default 1).
    pub log_every: usize,
    /// Optional sensor noise and quantisation.
    pub noise: Option<SensorNoise>,
    /// Divergence bounds.
    pub bounds: DivergenceBounds,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            physics_dt: 1e-4,
            control_dt: 1e-3,
            duration: 3.0,
            integrator: Integrator::Rk4,
            log_every: 1,
            noise: None,
            bounds: DivergenceBounds::default(),
        }
    }
}

impl SimConfig {
    /// Default rates with the given duration (s).
    pub fn with_duration(duration: f64) -> Self {
        Self {
            duration,
            ..Self::default()
        }
    }

    /// Validates and returns (physics steps per control period, control periods).
    pub fn validate(&self) -> Result<(usize, usize)> {
        positive("physics_dt", self.physics_dt)?;
        positive("control_dt", self.control_dt)?;
        finite("duration", self.duration)?;
        if self.duration < 0.0 {
            return Err(VsaError::Invalid {
                name: "duration",
                value: self.duration,
                valid: "must be >= 0",
            });
        }
        let ratio = self.control_dt / self.physics_dt;
        let n = ratio.round();
        if n < 1.0 || (ratio - n).abs() > 1e-9 * n {
            return Err(VsaError::Invalid {
                name: "control_dt",
                value: self.control_dt,
                valid: "must be an integer multiple (>= 1) of physics_dt",
            });
        }
        let periods = (self.duration / self.control_dt + 1e-9).floor();
        if periods > 1e9 {
            return Err(VsaError::OutOfRange {
                name: "duration / control_dt",
                value: periods,
                min: 0.0,
                max: 1e9,
            });
        }
        // bounded work: a mistaken rate must be a typed error, not hours of computing
        if n > MAX_STEPS_PER_PERIOD {
            return Err(VsaError::OutOfRange {
                name: "control_dt / physics_dt (physics steps per control period)",
                value: n,
                min: 1.0,
                max: MAX_STEPS_PER_PERIOD,
            });
        }
        if n * periods > MAX_PHYSICS_STEPS {
            return Err(VsaError::OutOfRange {
                name: "duration / physics_dt (physics steps of the run)",
                value: n * periods,
                min: 0.0,
                max: MAX_PHYSICS_STEPS,
            });
        }
        if self.log_every == 0 {
            return Err(VsaError::Invalid {
                name: "log_every",
                value: 0.0,
                valid: "must be >= 1",
            });
        }
        if let Some(noise) = &self.noise {
            for (name, v) in [
                ("noise std", noise.std.as_array()),
                ("noise quantization", noise.quantization.as_array()),
            ] {
                for x in v {
                    finite(name, x)?;
                    if x < 0.0 {
                        return Err(VsaError::Invalid {
                            name,
                            value: x,
                            valid: "must be >= 0",
                        });
                    }
                }
            }
        }
        positive("max_angle", self.bounds.max_angle)?;
        positive("max_rate", self.bounds.max_rate)?;
        if let Integrator::Adaptive(tol) = &self.integrator {
            tol.validate()?;
        }
        Ok((n as usize, periods as usize))
    }
}

/// What to simulate: initial state, link reference and external torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Initial state (e.g. non-zero, for the paper's settling experiments).
    pub initial: State,
    /// Link reference handed to the controller.
    pub reference: Reference,
    /// External torque on the link.
    pub disturbance: ExternalTorque,
}

impl Scenario {
    /// Rest at `q` with zero deflection and adjuster at `sigma`, holding `q`, no disturbance.
    pub fn hold(q: f64, sigma: f64) -> Self {
        Self {
            initial: State::at_rest(q, q, sigma),
            reference: Reference::Hold { q },
            disturbance: ExternalTorque::None,
        }
    }

    /// Validates the scenario for `plant`: finite initial state, sigma in the element's
    /// range, |phi| within the deflection limit, valid reference and disturbance.
    pub fn validate(&self, plant: &Plant) -> Result<()> {
        let s = &self.initial;
        for (name, v) in [
            ("initial theta", s.theta),
            ("initial q", s.q),
            ("initial sigma", s.sigma),
            ("initial dtheta", s.dtheta),
            ("initial dq", s.dq),
            ("initial dsigma", s.dsigma),
        ] {
            finite(name, v)?;
        }
        let el = plant.joint().element();
        let (lo, hi) = el.sigma_range();
        in_range("initial sigma", s.sigma, lo, hi)?;
        let m = el.phi_max(s.sigma);
        in_range("initial phi", s.phi(), -m, m)?;
        self.reference.validate()?;
        self.disturbance.validate()?;
        Ok(())
    }
}
