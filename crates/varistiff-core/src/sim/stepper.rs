//! The single joint as a plant advanced by the caller, one held command at a time (a
//! controller outside the simulator: Python, reinforcement learning, hardware in the
//! loop): the very arithmetic of [`super::simulate`]'s loop (set-point at the control
//! instant, then physics steps under the held inputs with the energy integrals
//! alongside, the same divergence checks and sensor), so that stepping it under the same
//! controller reproduces a simulation. Allocation-free after `new`.

use super::adaptive::{Dopri5, WorkCounters};
use super::adaptive_joint::{advance_period, joint_rhs, JointSystem};
use super::config::{Integrator, Scenario, SensorNoise, SimConfig};
use super::disturbance::ExternalTorque;
use super::integrator::{rk4_into, semi_implicit_euler_into, N};
use super::runner::{check_bounds, diverged};
use super::sensor::Sensor;
use crate::controller::Measurement;
use crate::dynamics::{Inputs, Plant, State};
use crate::error::{finite, Result, VsaError};

/// Largest number of physics steps of one [`JointStepper::advance`].
pub const MAX_STEPS_PER_ADVANCE: usize = 100_000;

/// A stepped plant's clock, the simulator's: advances of one period T after a start at
/// t_0 put the control instants at t_0 + k T (not at a sum of k periods, whose rounding
/// would differ from the simulator's k * control_dt); a new period starts a new count.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clock {
    base: f64,
    period: f64,
    count: u64,
}

impl Clock {
    /// A clock starting at `t0` (s).
    pub fn starting_at(t0: f64) -> Self {
        Self {
            base: t0,
            ..Self::default()
        }
    }

    /// The time (s).
    pub fn time(&self) -> f64 {
        self.base + self.count as f64 * self.period
    }

    /// Moves on by one advance of `period` (s).
    pub fn tick(&mut self, period: f64) {
        if period != self.period {
            self.base = self.time();
            self.period = period;
            self.count = 0;
        }
        self.count += 1;
    }
}

/// A joint plant with its state, clock, energy integrals and sensor.
#[derive(Clone, Debug)]
pub struct JointStepper {
    plant: Plant,
    config: SimConfig,
    disturbance: ExternalTorque,
    initial: State,
    /// The time of the initial state (s; 0 unless [`JointStepper::reset_at`] set it).
    t0: f64,
    sensor: Sensor,
    state: State,
    clock: Clock,
    e_diss: f64,
    w_in: f64,
    inputs: Inputs,
    /// The external torque acting over the current period: the disturbance, or a torque
    /// given with the command and held ([`JointStepper::apply`]).
    acting: ExternalTorque,
    in_stop: bool,
    end_stop_hits: u32,
    /// The adaptive pair's workspace and step-size memory (`Integrator::Adaptive`), as the
    /// simulator keeps it over a run: fresh at every reset.
    dopri: Option<Dopri5<[f64; N]>>,
    /// The time of `state` after a failed period (s): its last good step's, set only on
    /// a failure, for [`JointStepper::failure`].
    t_good: f64,
}

impl JointStepper {
    /// At `scenario.initial`, time 0, inputs tau_theta = 0 and sigma_d = sigma; the
    /// scenario's disturbance acts on the link (its reference is the controller's
    /// business); `config` gives the physics step, integrator, bounds and sensor noise
    /// (its duration and control period are not used).
    pub fn new(plant: Plant, scenario: &Scenario, config: &SimConfig) -> Result<Self> {
        scenario.validate(&plant)?;
        let check = SimConfig {
            control_dt: config.physics_dt,
            duration: 0.0,
            ..*config
        };
        check.validate()?;
        let s = scenario.initial;
        let mut me = Self {
            t_good: 0.0,
            sensor: Sensor::new(config.noise),
            in_stop: false,
            plant,
            config: *config,
            disturbance: scenario.disturbance,
            initial: s,
            t0: 0.0,
            state: s,
            clock: Clock::default(),
            e_diss: 0.0,
            w_in: 0.0,
            inputs: Inputs::default(),
            acting: scenario.disturbance,
            end_stop_hits: 0,
            dopri: None,
        };
        me.restart();
        Ok(me)
    }

    fn restart(&mut self) {
        self.state = self.initial;
        self.clock = Clock::starting_at(self.t0);
        self.e_diss = 0.0;
        self.w_in = 0.0;
        self.inputs = Inputs {
            tau_theta: 0.0,
            sigma_d: self.initial.sigma,
            tau_ext: 0.0,
        };
        self.acting = self.disturbance;
        self.in_stop = self.plant.end_stop_engaged(&self.state);
        self.end_stop_hits = 0;
        self.dopri = match self.config.integrator {
            Integrator::Adaptive(tol) => Some(Dopri5::new([0.0; N], tol)),
            _ => None,
        };
    }

    /// The adaptive integrator's work since the reset (None for the fixed-step ones).
    pub fn work(&self) -> Option<WorkCounters> {
        self.dopri.as_ref().map(|d| d.work)
    }

    /// Back to time 0 at `initial` (validated as a scenario's initial state; None: the
    /// last initial state), with the sensor's noise re-seeded with `seed` (None: the
    /// configured seed).
    pub fn reset(&mut self, initial: Option<State>, seed: Option<u64>) -> Result<()> {
        self.reset_at(initial, seed, 0.0)
    }

    /// As [`Self::reset`], with the clock starting at `t0` (s, finite) instead of 0 (the
    /// C ABI's `vst_plant_set_state`); a later reset goes back to this time only through
    /// [`Self::start_time`].
    pub fn reset_at(&mut self, initial: Option<State>, seed: Option<u64>, t0: f64) -> Result<()> {
        finite("t0", t0)?;
        if let Some(s) = initial {
            let scenario = Scenario {
                initial: s,
                reference: super::Reference::Hold { q: 0.0 },
                disturbance: ExternalTorque::None,
            };
            scenario.validate(&self.plant)?;
            self.initial = s;
        }
        if let (Some(seed), Some(noise)) = (seed, self.config.noise.as_mut()) {
            noise.seed = seed;
        }
        self.t0 = t0;
        self.sensor = Sensor::new(self.config.noise);
        self.restart();
        Ok(())
    }

    /// The time of the initial state (s): 0, or the `t0` of the last [`Self::reset_at`].
    pub fn start_time(&self) -> f64 {
        self.t0
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The sensor noise (with its current seed), if any.
    pub fn noise(&self) -> Option<SensorNoise> {
        self.config.noise
    }

    /// The physics step h (s).
    pub fn physics_dt(&self) -> f64 {
        self.config.physics_dt
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// The state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Dissipated energy and input work since the reset (J).
    pub fn energies(&self) -> (f64, f64) {
        (self.e_diss, self.w_in)
    }

    /// The inputs held now (tau_ext as at the last control instant).
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// End-stop engagements counted since the reset.
    pub fn end_stop_hits(&self) -> u32 {
        self.end_stop_hits
    }

    /// What the sensor measures now at the current time (noise drawn where configured).
    pub fn measure(&mut self) -> Measurement {
        let t = self.time();
        self.sensor.measure(t, &self.state)
    }

    /// Applies the command at the current instant (the adjuster set-point `sigma_d`,
    /// clamped to the element's range as the simulator does, whose potential change an ideal adjuster books as input work, and the held motor
    /// torque `tau_theta`, N m, saturated inside the model) and integrates `n_steps`
    /// physics steps over `duration` (s, a whole number, 1 to [`MAX_STEPS_PER_ADVANCE`], of
    /// physics steps). On a divergence the state stays at the last good step (the clock
    /// at the start of the advance) and the error names the time.
    pub fn advance(&mut self, tau_theta: f64, sigma_d: f64, duration: f64) -> Result<()> {
        finite("tau_theta", tau_theta)?;
        finite("sigma_d", sigma_d)?;
        let h = self.config.physics_dt;
        let n_steps = if self.dopri.is_some() {
            adaptive_period(duration, h)?;
            0
        } else {
            steps_of(duration, h)?
        };
        self.command(tau_theta, sigma_d, None);
        self.run(h, n_steps, duration)
    }

    /// Applies a command at the current instant, as [`Self::advance`] does before it
    /// integrates: the adjuster set-point `sigma_d` (its potential change booked as input
    /// work) and the held motor torque `tau_theta` (N m); `tau_ext` (N m) Some: an external
    /// link torque held over the period in place of the disturbance's (the C ABI's plant,
    /// whose caller gives it), None: the disturbance's. [`Self::integrate`] then advances.
    pub fn apply(&mut self, tau_theta: f64, sigma_d: f64, tau_ext: Option<f64>) -> Result<()> {
        finite("tau_theta", tau_theta)?;
        finite("sigma_d", sigma_d)?;
        if let Some(tau) = tau_ext {
            finite("tau_ext", tau)?;
        }
        self.command(tau_theta, sigma_d, tau_ext);
        Ok(())
    }

    /// Integrates the inputs held since the last command (or reset) over `n_steps` physics
    /// steps of `h` (s, finite and > 0): the fixed-step integrators take exactly these
    /// steps (sub-step times t + i h), the adaptive one integrates the period n_steps h to
    /// the next tick (at most [`MAX_STEPS_PER_ADVANCE`] steps of `h`). The clock advances
    /// by the period n_steps h (none for 0 steps). On a divergence as [`Self::advance`].
    pub fn integrate(&mut self, h: f64, n_steps: usize) -> Result<()> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(VsaError::Invalid {
                name: "h",
                value: h,
                valid: "finite and > 0 s",
            });
        }
        if n_steps == 0 {
            return Ok(());
        }
        let duration = n_steps as f64 * h;
        if self.dopri.is_some() {
            adaptive_period(duration, h)?;
        }
        self.run(h, n_steps, duration)
    }
}

impl JointStepper {
    /// The error `error` that [`Self::advance`] or [`Self::integrate`] returned, as one
    /// line with, for a divergence, the state the plant was left at (its last good step)
    /// and that state's time, as a failed run's [`super::SimResult::failure_message`].
    /// Nothing is allocated: format it into any sink.
    pub fn failure<'a>(&'a self, error: &'a VsaError) -> super::JointFailure<'a> {
        super::JointFailure::new(error, self.t_good, &self.state)
    }
}

/// Checks the period `duration` (s) of an adaptive advance: > 0 and at most
/// [`MAX_STEPS_PER_ADVANCE`] physics steps `h` (s) long.
fn adaptive_period(duration: f64, h: f64) -> Result<()> {
    let longest = MAX_STEPS_PER_ADVANCE as f64 * h;
    if !(duration > 0.0 && duration <= longest) {
        return Err(VsaError::Invalid {
            name: "duration",
            value: duration,
            valid: "> 0 s and at most 100000 physics steps (adaptive integrator)",
        });
    }
    Ok(())
}

impl JointStepper {
    /// The command at the current instant, as the simulator applies it: the adjuster's
    /// set-point (its potential change booked as input work) and the held inputs, tau_ext
    /// from the disturbance now (or `tau_ext` held over the period).
    fn command(&mut self, tau_theta: f64, sigma_d: f64, tau_ext: Option<f64>) {
        let t = self.time();
        self.w_in += self.plant.apply_setpoint(&mut self.state, sigma_d);
        self.acting = match tau_ext {
            // a constant from this instant on: the same torque at every sub-step, no edge
            // inside the period
            Some(tau) => ExternalTorque::Constant { tau, t0: t },
            None => self.disturbance,
        };
        self.inputs = Inputs {
            tau_theta,
            sigma_d,
            tau_ext: self.acting.torque(t, self.state.q, self.state.dq),
        };
    }

    /// The augmented state (state, E_diss, W_in).
    fn augmented_state(&self) -> [f64; N] {
        let mut y = [0.0; N];
        y[..6].copy_from_slice(&self.state.to_array());
        y[6] = self.e_diss;
        y[7] = self.w_in;
        y
    }

    /// One period under the held inputs: `n_steps` fixed steps of `h`, or the adaptive
    /// pair over `duration` (s), the clock then ticking by `duration`.
    fn run(&mut self, h: f64, n_steps: usize, duration: f64) -> Result<()> {
        if let Some(mut dopri) = self.dopri.take() {
            let r = self.run_adaptive(&mut dopri, duration);
            self.dopri = Some(dopri);
            return r;
        }
        let t = self.time();
        let inputs = self.inputs;
        let mut y = self.augmented_state();
        let plant = &self.plant;
        let dist = self.acting;
        let sigma_dynamic = plant.sigma_is_dynamic();
        // the simulator's right-hand side
        let mut rhs = |ts: f64, y: &[f64; N], o: &mut [f64; N]| -> Result<()> {
            joint_rhs(plant, &dist, &inputs, ts, y, o)
        };
        let mut failed = None;
        let mut last_good = (y[6], y[7]);
        for i in 0..n_steps {
            let ts = t + i as f64 * h;
            let r = match self.config.integrator {
                // (adaptive is run by `run_adaptive`)
                Integrator::Rk4 | Integrator::Adaptive(_) => rk4_into(&mut rhs, ts, h, &mut y),
                Integrator::SemiImplicitEuler => {
                    semi_implicit_euler_into(&mut rhs, ts, h, &mut y, sigma_dynamic)
                }
            };
            let t_end = ts + h;
            if let Err(e) = r {
                failed = Some(diverged(t_end, e));
                self.t_good = ts;
                break;
            }
            let mut s6 = [0.0; 6];
            s6.copy_from_slice(&y[..6]);
            let s = State::from_array(&s6);
            if let Some(e) = check_bounds(&s, &self.config, t_end) {
                failed = Some(e);
                self.t_good = ts;
                break;
            }
            self.state = s;
            last_good = (y[6], y[7]);
            let engaged = plant.end_stop_engaged(&s);
            if engaged && !self.in_stop {
                self.end_stop_hits += 1;
            }
            self.in_stop = engaged;
        }
        (self.e_diss, self.w_in) = last_good;
        match failed {
            Some(e) => Err(e),
            None => {
                self.clock.tick(duration);
                Ok(())
            }
        }
    }

    /// [`Self::run`] under `Integrator::Adaptive` with the pair's workspace `dopri`:
    /// the simulator's control period (steps landing on the end of `duration` and on the
    /// disturbance's edges inside it, contacts located as events).
    fn run_adaptive(&mut self, dopri: &mut Dopri5<[f64; N]>, duration: f64) -> Result<()> {
        let mut clock = self.clock;
        clock.tick(duration);
        let t_next = clock.time();
        let t = self.time();
        let inputs = self.inputs;
        let mut y = self.augmented_state();
        let dist = self.acting;
        // the first stage: the tick's derivative under the new inputs, as the simulator's
        let mut d_tick = [0.0; N];
        joint_rhs(&self.plant, &dist, &inputs, t, &y, &mut d_tick)?;
        let mut sys = JointSystem {
            plant: &self.plant,
            inputs,
            dist,
            config: &self.config,
            in_stop: self.in_stop,
            end_stop_hits: self.end_stop_hits,
        };
        let r = advance_period(&mut sys, dopri, t, t_next, &mut y, &d_tick);
        (self.in_stop, self.end_stop_hits) = (sys.in_stop, sys.end_stop_hits);
        // y is the last accepted step's end, also on an error
        let mut s6 = [0.0; 6];
        s6.copy_from_slice(&y[..6]);
        self.state = State::from_array(&s6);
        (self.e_diss, self.w_in) = (y[6], y[7]);
        if r.is_err() {
            self.t_good = dopri.t_good;
        }
        r?;
        self.clock = clock;
        Ok(())
    }
}

/// The number of physics steps `h` (s) in `duration` (s): a whole number from 1 to
/// [`MAX_STEPS_PER_ADVANCE`].
pub fn steps_of(duration: f64, h: f64) -> Result<usize> {
    finite("duration", duration)?;
    let steps = (duration / h).round();
    if !(1.0..=MAX_STEPS_PER_ADVANCE as f64).contains(&steps)
        || (steps * h - duration).abs() > 1e-9 * h * steps
    {
        return Err(VsaError::Invalid {
            name: "duration",
            value: duration,
            valid: "a whole number (1 to 100000) of physics steps",
        });
    }
    Ok(steps as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;
    use crate::sim::{simulate, ExternalTorque, OpenLoop, PulseShape, Reference, Signal};

    /// Stepping the simulator's plant under the same held command, with a disturbance
    /// that depends on time, reproduces `simulate` bit for bit: same clock, same
    /// sub-step times, same arithmetic.
    #[test]
    fn stepped_open_loop_with_a_pulse_equals_simulate() {
        let joint = catalog::vs_joint().unwrap();
        let plant = Plant::full(joint).unwrap();
        let sigma = plant.joint().element().sigma_range().1;
        let scenario = Scenario {
            initial: State::at_rest(0.0, 0.0, sigma),
            reference: Reference::Hold { q: 0.0 },
            disturbance: ExternalTorque::Pulse {
                amplitude: 3.0,
                t0: 0.05,
                duration: 0.02,
                shape: PulseShape::Smooth,
            },
        };
        let config = SimConfig::with_duration(0.2);
        let mut ctrl = OpenLoop::new(0.7, sigma).unwrap();
        let r = simulate(&plant, &mut ctrl, &scenario, &config).unwrap();
        let mut s = JointStepper::new(plant, &scenario, &config).unwrap();
        let q = r.get(Signal::Q);
        for (k, &qk) in q.iter().enumerate() {
            assert_eq!(s.state().q, qk, "period {k}");
            assert_eq!(s.time(), k as f64 * config.control_dt);
            if k + 1 < q.len() {
                s.advance(0.7, sigma, config.control_dt).unwrap();
            }
        }
        let (e_diss, w_in) = s.energies();
        assert_eq!(w_in, *r.get(Signal::WIn).last().unwrap());
        assert_eq!(e_diss, *r.get(Signal::EDiss).last().unwrap());
        assert!(q.last().unwrap().abs() > 1e-3); // the pulse moves the link
    }

    /// The same under the adaptive integrator: the stepped plant keeps the pair's step-size
    /// memory over the periods as the simulator does, lands on the same ticks and pulse
    /// edges, and so reproduces `simulate` bit for bit, with the same work.
    #[test]
    fn stepped_adaptive_open_loop_with_a_pulse_equals_simulate() {
        use crate::sim::Tolerance;
        let plant = Plant::full(catalog::vs_joint().unwrap()).unwrap();
        let sigma = plant.joint().element().sigma_range().1;
        let scenario = Scenario {
            initial: State::at_rest(0.0, 0.0, sigma),
            reference: Reference::Hold { q: 0.0 },
            disturbance: ExternalTorque::Pulse {
                amplitude: 3.0,
                t0: 0.0503, // edges off the ticks
                duration: 0.0201,
                shape: PulseShape::Rectangular,
            },
        };
        let config = SimConfig {
            integrator: Integrator::Adaptive(Tolerance {
                rtol: 1e-8,
                atol: 1e-10,
            }),
            ..SimConfig::with_duration(0.2)
        };
        let mut ctrl = OpenLoop::new(0.7, sigma).unwrap();
        let r = simulate(&plant, &mut ctrl, &scenario, &config).unwrap();
        let mut s = JointStepper::new(plant, &scenario, &config).unwrap();
        let q = r.get(Signal::Q);
        for (k, &qk) in q.iter().enumerate() {
            assert_eq!(s.state().q, qk, "period {k}");
            if k + 1 < q.len() {
                s.advance(0.7, sigma, config.control_dt).unwrap();
            }
        }
        let (e_diss, w_in) = s.energies();
        assert_eq!(w_in, *r.get(Signal::WIn).last().unwrap());
        assert_eq!(e_diss, *r.get(Signal::EDiss).last().unwrap());
        let work = s.work().unwrap();
        assert_eq!(work.accepted, r.work.accepted);
        assert!(work.accepted < 2 * q.len() as u64, "{work:?}"); // ~one step per period
        assert!(q.last().unwrap().abs() > 1e-3);
        // a period not on the physics grid is fine here; a non-positive one is an error
        s.advance(0.7, sigma, 1.5e-4).unwrap();
        assert!(s.advance(0.7, sigma, 0.0).is_err());
        assert!(s.advance(0.7, sigma, f64::NAN).is_err());
    }

    #[test]
    fn a_duration_off_the_physics_grid_is_an_error_and_changes_nothing() {
        let plant = Plant::full(catalog::vs_joint().unwrap()).unwrap();
        let sigma = plant.joint().element().sigma_range().1;
        let scenario = Scenario::hold(0.0, sigma);
        let mut s = JointStepper::new(plant, &scenario, &SimConfig::default()).unwrap();
        assert!(s.advance(0.1, sigma, 1.5e-4).is_err());
        assert!(s.advance(f64::NAN, sigma, 1e-3).is_err());
        assert_eq!(*s.state(), scenario.initial);
        assert_eq!(s.time(), 0.0);
    }
}
