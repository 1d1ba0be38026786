//! The robot as a plant advanced one control period at a time by the caller (hardware in
//! the loop, a controller outside this library, the C ABI): the simulator's integrator and
//! checks, with the inputs held over the period, and the scenario's external torques
//! where set ([`RobotStepper::set_disturbances`]); allocation-free after `new`.

use super::adaptive::RobotSystem;
use super::data::RobotData;
use super::dynamics::joint_state;
use super::model::Robot;
use super::sim::{check_bounds, euler, rk4, stop_mask, RobotScenario, RobotSensor};
use crate::control::robot::RobotMeasurement;
use crate::error::{finite, Result, VsaError};
use crate::sim::adaptive::Dopri5;
use crate::sim::runner::diverged;
use crate::sim::{Clock, ExternalTorque, Integrator, SimConfig};

/// A robot plant with its state; `advance` integrates one period of held inputs.
#[derive(Clone, Debug)]
pub struct RobotStepper {
    data: RobotData,
    scenario: RobotScenario,
    y: Vec<f64>,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    /// The state before the current physics step, restored when the step fails.
    backup: Vec<f64>,
    /// Time within the current advance (the physics steps' start times).
    t: f64,
    /// The control instants' clock (the simulator's k * period).
    clock: Clock,
    config: SimConfig,
    /// The simulator's sensor (noise and quantisation joint by joint).
    sensor: RobotSensor,
    /// The state of the last reset (or of `new`).
    initial: Vec<f64>,
    /// The adaptive integrator's workspace (its step size carries over between periods).
    dopri: Option<Dopri5<Vec<f64>>>,
}

impl RobotStepper {
    /// At `initial` = `[theta, q, sigma, dtheta, dq, dsigma]` (6 n values, validated as a
    /// scenario's), time 0; `config` gives the physics step, integrator and divergence
    /// bounds (its duration and control step are not used).
    pub fn new(robot: &Robot, initial: &[f64], config: &SimConfig) -> Result<Self> {
        let n = robot.n();
        let mut scenario = RobotScenario::hold(&vec![0.0; n], &vec![0.0; n]);
        scenario.initial = initial.to_vec();
        scenario.validate(robot)?;
        crate::error::positive("physics_dt", config.physics_dt)?;
        let len = robot.state_len();
        let mut y = vec![0.0; len];
        y[..6 * n].copy_from_slice(initial);
        Ok(Self {
            data: RobotData::new(robot),
            scenario,
            y,
            k: [
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
            ],
            stage: vec![0.0; len],
            backup: vec![0.0; len],
            t: 0.0,
            clock: Clock::default(),
            config: *config,
            sensor: RobotSensor::new(config.noise, n),
            initial: initial.to_vec(),
            dopri: match config.integrator {
                Integrator::Adaptive(tol) => {
                    tol.validate()?;
                    Some(Dopri5::new(vec![0.0; len], tol))
                }
                _ => None,
            },
        })
    }

    /// Back to time 0 at `initial` (6 n values, validated as in `new`; None: the last
    /// initial state), energies 0, the sensor's noise re-seeded with `seed` (None: the
    /// configured seed).
    pub fn reset(
        &mut self,
        robot: &Robot,
        initial: Option<&[f64]>,
        seed: Option<u64>,
    ) -> Result<()> {
        let n = robot.n();
        if let Some(s) = initial {
            let mut scenario = self.scenario.clone();
            scenario.initial = s.to_vec();
            scenario.validate(robot)?;
            self.initial.copy_from_slice(s);
        }
        if let (Some(seed), Some(noise)) = (seed, self.config.noise.as_mut()) {
            noise.seed = seed;
        }
        self.sensor = RobotSensor::new(self.config.noise, n);
        self.y.fill(0.0);
        self.y[..6 * n].copy_from_slice(&self.initial);
        self.t = 0.0;
        self.clock = Clock::default();
        Ok(())
    }

    /// The external torque on each link (one per joint, validated as a scenario's), as
    /// `simulate_robot`'s scenario applies it: evaluated at the physics stages' times on
    /// the plant's clock (an impact, a wall). None everywhere by default.
    pub fn set_disturbances(
        &mut self,
        robot: &Robot,
        disturbances: &[ExternalTorque],
    ) -> Result<()> {
        let mut scenario = self.scenario.clone();
        if disturbances.len() != robot.n() {
            return Err(VsaError::Invalid {
                name: "disturbances",
                value: disturbances.len() as f64,
                valid: "one external torque per joint",
            });
        }
        scenario.disturbances.copy_from_slice(disturbances);
        scenario.validate(robot)?;
        self.scenario = scenario;
        Ok(())
    }

    /// The external torques set by [`Self::set_disturbances`], one per joint.
    pub fn disturbances(&self) -> &[ExternalTorque] {
        &self.scenario.disturbances
    }

    /// What the sensors measure now (the simulator's measurement, with its noise).
    pub fn measure(&mut self, n: usize) -> RobotMeasurement<'_> {
        self.sensor.measure(self.clock.time(), &self.y, n)
    }

    /// What an ideal joint-torque sensor between each spring and its link reads now (N m,
    /// one per joint, into `out`): the plant's own spring torque, as `simulate_robot` feeds
    /// an observer with `TorqueSource::Sensor`. Errors: `out` not n long.
    pub fn joint_torques(&self, robot: &Robot, out: &mut [f64]) -> Result<()> {
        let n = robot.n();
        if out.len() != n {
            return Err(VsaError::Invalid {
                name: "joint torques",
                value: out.len() as f64,
                valid: "one per joint",
            });
        }
        super::dynamics::joint_torques(robot, &self.y, out);
        Ok(())
    }

    /// The configuration (physics step, integrator, bounds, noise).
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// The state `[theta, q, sigma, dtheta, dq, dsigma]` (6 n values), then the
    /// dissipated energy and the input work (J).
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// The error `error` that [`Self::advance`] returned, as one line with, for a
    /// divergence, the state the robot was left at (its last good step, per joint) and
    /// that state's time, as a failed run's [`super::RobotResult::failure_message`].
    /// Nothing is allocated: format it into any sink.
    pub fn failure<'a>(&'a self, error: &'a VsaError) -> super::RobotFailure<'a> {
        let n = (self.y.len() - 2) / 6;
        super::RobotFailure::new(error, self.t, &self.y, n)
    }

    /// Integrates `duration` s (a whole number of physics steps, >= 1, at most 100,000)
    /// with the motor torques `tau_theta` (N m, before saturation) and adjuster set-points
    /// `sigma_d` held. On a divergence the state is left at the last good step and the
    /// error names the time.
    pub fn advance(
        &mut self,
        robot: &Robot,
        tau_theta: &[f64],
        sigma_d: &[f64],
        duration: f64,
    ) -> Result<()> {
        let n = robot.n();
        if tau_theta.len() != n || sigma_d.len() != n {
            return Err(VsaError::Invalid {
                name: "inputs",
                value: tau_theta.len().min(sigma_d.len()) as f64,
                valid: "one motor torque and one adjuster set-point per joint",
            });
        }
        for (&tau, &s) in tau_theta.iter().zip(sigma_d) {
            finite("tau_theta", tau)?;
            finite("sigma_d", s)?;
        }
        finite("duration", duration)?;
        let h = self.config.physics_dt;
        let steps = (duration / h).round();
        if !(1.0..=100_000.0).contains(&steps) || ((steps * h - duration).abs() > 1e-9 * h) {
            return Err(VsaError::Invalid {
                name: "duration",
                value: duration,
                valid: "a whole number (1 to 100000) of physics steps",
            });
        }
        for (i, plant) in robot.transmissions().iter().enumerate() {
            let (lo, hi) = plant.joint().element().sigma_range();
            crate::error::in_range("sigma_d", sigma_d[i], lo, hi)?;
            let mut s = joint_state(&self.y, n, i);
            self.y[6 * n + 1] += plant.apply_setpoint(&mut s, sigma_d[i]);
            self.y[2 * n + i] = s.sigma;
            self.y[5 * n + i] = s.dsigma;
        }
        self.data.tau_theta.copy_from_slice(tau_theta);
        // the physics steps start at the control instant, as the simulator's
        self.t = self.clock.time();
        self.data.sigma_d.copy_from_slice(sigma_d);
        if let Some(dp) = self.dopri.as_mut() {
            // held inputs: one segment to the end of the period, the command changed
            self.backup.copy_from_slice(&self.y);
            dp.invalidate();
            let in_stop = stop_mask(robot, &self.y);
            let mut sys =
                RobotSystem::new(robot, &mut self.data, &self.scenario, &self.config, in_stop);
            let mut t = self.t;
            let t_end = self.t + steps * h;
            if let Err(e) = dp.advance(&mut sys, &mut t, t_end, &mut self.y) {
                self.y.copy_from_slice(&self.backup);
                return Err(e);
            }
            self.t = t_end;
            self.clock.tick(duration);
            return Ok(());
        }
        for _ in 0..steps as usize {
            self.backup.copy_from_slice(&self.y);
            let step = match self.config.integrator {
                Integrator::Rk4 | Integrator::Adaptive(_) => rk4(
                    robot,
                    &mut self.data,
                    &self.scenario,
                    self.t,
                    h,
                    &mut self.y,
                    &mut self.k,
                    &mut self.stage,
                ),
                Integrator::SemiImplicitEuler => euler(
                    robot,
                    &mut self.data,
                    &self.scenario,
                    self.t,
                    h,
                    &mut self.y,
                    &mut self.k,
                ),
            };
            let t_end = self.t + h;
            let failure = match step {
                Err(e) => Some(diverged(t_end, e)),
                Ok(()) => check_bounds(&self.y[..6 * n], n, &self.config, t_end),
            };
            if let Some(e) = failure {
                self.y.copy_from_slice(&self.backup);
                return Err(e);
            }
            self.t = t_end;
        }
        self.clock.tick(duration);
        Ok(())
    }
}
