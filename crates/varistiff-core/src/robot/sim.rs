//! The robot simulation loop: the controller at the control rate under zero-order hold,
//! RK4 (or semi-implicit Euler) physics at the physics rate, logging at the control rate
//! (or a decimation of it), as the single joint's `sim::simulate`.

use super::adaptive::{advance_period, RobotSystem};
use super::data::RobotData;
use super::dynamics::{derivative, energy, joint_state};
use super::model::Robot;
use super::result::RobotResult;
use crate::control::robot::{RobotCommand, RobotController, RobotMeasurement};
use crate::controller::ReferenceSample;
use crate::error::{finite, in_range, Result, VsaError};
use crate::signals::{
    robot_joint_row, robot_total_row, RobotJointSample, RobotTotalSample, ROBOT_JOINT,
};
use crate::sim::adaptive::Dopri5;
use crate::sim::runner::diverged;
use crate::sim::sensor::Sensor;
use crate::sim::{
    ExternalTorque, Integrator, LogStream, Reference, RunHooks, SimConfig, CHECK_EVERY_STEPS,
    CONTROL_STEP_WEIGHT,
};

/// What to simulate on a robot: initial state, one link reference and one external
/// torque per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotScenario {
    /// Initial `[theta, q, sigma, dtheta, dq, dsigma]`, each block n long (6 n values).
    pub initial: Vec<f64>,
    /// Link reference of each joint.
    pub references: Vec<Reference>,
    /// External torque on each joint.
    pub disturbances: Vec<ExternalTorque>,
}

impl RobotScenario {
    /// At rest at `q` with zero deflection, adjusters at `sigma`, holding `q`, no
    /// disturbance.
    pub fn hold(q: &[f64], sigma: &[f64]) -> Self {
        let n = q.len();
        let mut initial = vec![0.0; 6 * n];
        initial[..n].copy_from_slice(q);
        initial[n..2 * n].copy_from_slice(q);
        initial[2 * n..3 * n].copy_from_slice(sigma);
        Self {
            initial,
            references: q.iter().map(|&q| Reference::Hold { q }).collect(),
            disturbances: vec![ExternalTorque::None; n],
        }
    }

    /// Validates against `robot`: lengths, finite values, sigma in range, |phi| within
    /// each deflection limit, valid references and disturbances.
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        let n = robot.n();
        if self.initial.len() != 6 * n || self.references.len() != n || self.disturbances.len() != n
        {
            return Err(VsaError::Invalid {
                name: "scenario",
                value: self.initial.len() as f64,
                valid: "6 n initial values, n references and n disturbances",
            });
        }
        for &v in &self.initial {
            finite("initial state", v)?;
        }
        for (i, plant) in robot.transmissions().iter().enumerate() {
            let s = joint_state(&self.initial, n, i);
            let el = plant.joint().element();
            let (lo, hi) = el.sigma_range();
            in_range("initial sigma", s.sigma, lo, hi)?;
            let m = el.phi_max(s.sigma);
            in_range("initial phi", s.phi(), -m, m)?;
            self.references[i].validate()?;
            self.disturbances[i].validate()?;
        }
        Ok(())
    }
}

/// Simulates `robot` under `controller` for `scenario`, in the workspace `data`.
///
/// Returns `Err` before any work for invalid inputs (config, scenario) or when the log
/// cannot be allocated. A run that diverges or whose controller fails stops early with
/// the samples logged so far and `error` set. `config.noise` applies to every joint's
/// measurement as the single joint's sensor does (one seeded stream, joint by joint).
/// The step loop allocates nothing: every buffer is in `data` or reserved up front.
pub fn simulate_robot<C: RobotController + ?Sized>(
    robot: &Robot,
    data: &mut RobotData,
    controller: &mut C,
    scenario: &RobotScenario,
    config: &SimConfig,
) -> Result<RobotResult> {
    simulate_robot_with(
        robot,
        data,
        controller,
        scenario,
        config,
        &RunHooks::default(),
    )
}

/// [`simulate_robot`] with the hooks of a long run (a cancellation flag and a progress
/// counter), looked at after a bounded amount of work: a physics step counts n units, a
/// controller step `CONTROL_STEP_WEIGHT` n (both scale with the joints), a look every
/// `CHECK_EVERY_STEPS` units. A cancelled run returns its partial log with `interrupted`.
pub fn simulate_robot_with<C: RobotController + ?Sized>(
    robot: &Robot,
    data: &mut RobotData,
    controller: &mut C,
    scenario: &RobotScenario,
    config: &SimConfig,
    hooks: &RunHooks<'_>,
) -> Result<RobotResult> {
    simulate_robot_streamed(robot, data, controller, scenario, config, hooks, None)
}

/// [`simulate_robot_with`] with an optional `stream` that receives the log in segments of
/// `segment_len` samples as the run goes, as the single joint's `sim::simulate_with`: the
/// log buffer then holds one segment (reserved up front, emptied after each hand-over, no
/// reallocation), and the concatenated segments plus the returned remainder equal the
/// one-piece log bit for bit (the same loop runs). A sink returning `false` stops the run
/// with `interrupted` set.
#[allow(clippy::too_many_arguments)]
pub fn simulate_robot_streamed<C: RobotController + ?Sized>(
    robot: &Robot,
    data: &mut RobotData,
    controller: &mut C,
    scenario: &RobotScenario,
    config: &SimConfig,
    hooks: &RunHooks<'_>,
    mut stream: Option<LogStream<'_, RobotResult>>,
) -> Result<RobotResult> {
    let (n_sub, n_periods) = config.validate()?;
    scenario.validate(robot)?;
    let n = robot.n();
    let len = robot.state_len();
    let n_log = n_periods / config.log_every + 1;
    let segment_len = stream.as_ref().map_or(usize::MAX, |s| s.segment_len.max(1));
    let mut out = RobotResult::with_capacity(n, n_log.min(segment_len))?;
    let mut cmd = RobotCommand::zeros(n);
    let mut reference = vec![ReferenceSample::default(); n];
    let mut sensor = RobotSensor::new(config.noise, n);
    controller.reset();
    let mut reported = 0usize; // periods reported to hooks.progress

    // The integrator's buffers leave the workspace for the run (no allocation: a swap).
    let mut y = std::mem::take(&mut data.y);
    let mut k = std::mem::take(&mut data.k);
    let mut stage = std::mem::take(&mut data.stage);
    y.resize(len, 0.0);
    y[..6 * n].copy_from_slice(&scenario.initial);
    y[6 * n] = 0.0;
    y[6 * n + 1] = 0.0;
    let r = run(
        robot,
        data,
        controller,
        scenario,
        config,
        (n_sub, n_periods),
        (&mut y, &mut k, &mut stage),
        (&mut out, &mut cmd, &mut reference),
        (&mut sensor, hooks, &mut reported),
        (stream.as_mut(), segment_len),
    );
    if !out.interrupted {
        // a finished run (complete or stopped by an error) counts all its periods
        let _ = hooks.look(n_periods, &mut reported);
    }
    out.final_state = y.clone();
    data.y = y;
    data.k = k;
    data.stage = stage;
    r.map(|_| out)
}

type Buffers<'a> = (&'a mut Vec<f64>, &'a mut [Vec<f64>; 4], &'a mut Vec<f64>);
type Outputs<'a> = (
    &'a mut RobotResult,
    &'a mut RobotCommand,
    &'a mut Vec<ReferenceSample>,
);
type Looks<'a, 'h> = (&'a mut RobotSensor, &'a RunHooks<'h>, &'a mut usize);
type Stream<'a, 's> = (Option<&'a mut LogStream<'s, RobotResult>>, usize);

/// The measurement of every joint: the true state, or through the single joint's sensor
/// (noise and quantisation) joint by joint into `measured` (`[theta, q, sigma, dtheta, dq]`
/// blocks, n each).
#[derive(Clone, Debug)]
pub(super) struct RobotSensor {
    sensor: Sensor,
    noisy: bool,
    measured: Vec<f64>,
}

impl RobotSensor {
    /// The sensor of `n` joints with `noise` (None: the true state).
    pub(super) fn new(noise: Option<crate::sim::SensorNoise>, n: usize) -> Self {
        Self {
            sensor: Sensor::new(noise),
            noisy: noise.is_some(),
            measured: vec![0.0; 5 * n],
        }
    }

    pub(super) fn measure<'a>(
        &'a mut self,
        t: f64,
        y: &'a [f64],
        n: usize,
    ) -> RobotMeasurement<'a> {
        let src: &'a [f64] = if self.noisy {
            for i in 0..n {
                let m = self.sensor.measure(t, &joint_state(y, n, i));
                for (b, v) in [m.theta, m.q, m.sigma, m.dtheta, m.dq]
                    .into_iter()
                    .enumerate()
                {
                    self.measured[b * n + i] = v;
                }
            }
            &self.measured
        } else {
            y
        };
        RobotMeasurement {
            t,
            theta: &src[..n],
            q: &src[n..2 * n],
            sigma: &src[2 * n..3 * n],
            dtheta: &src[3 * n..4 * n],
            dq: &src[4 * n..5 * n],
        }
    }
}

/// Units of work of one physics step and one controller step of an n-joint robot.
fn step_weights(n: usize) -> (i64, i64) {
    let n = n.max(1) as i64;
    (n, CONTROL_STEP_WEIGHT * n)
}

#[allow(clippy::too_many_arguments)]
fn run<C: RobotController + ?Sized>(
    robot: &Robot,
    data: &mut RobotData,
    controller: &mut C,
    scenario: &RobotScenario,
    config: &SimConfig,
    (n_sub, n_periods): (usize, usize),
    (y, k, stage): Buffers<'_>,
    (out, cmd, reference): Outputs<'_>,
    (sensor, hooks, reported): Looks<'_, '_>,
    (mut stream, segment_len): Stream<'_, '_>,
) -> Result<()> {
    let n = robot.n();
    let h = config.physics_dt;
    let tc = config.control_dt;
    let mut in_stop: u64 = stop_mask(robot, y);
    let (physics_weight, control_weight) = step_weights(n);
    let mut dopri = match config.integrator {
        Integrator::Adaptive(tol) => Some(Dopri5::new(vec![0.0; y.len()], tol)),
        _ => None,
    };
    let evals_per_step = match config.integrator {
        Integrator::SemiImplicitEuler => 1,
        _ => 4,
    };
    let mut budget = CHECK_EVERY_STEPS as i64;
    for period in 0..=n_periods {
        let t = period as f64 * tc;
        out.final_time = t;
        for (r, reference_i) in reference.iter_mut().zip(&scenario.references) {
            *r = reference_i.sample(t);
        }
        if let Some(tau) = controller.joint_torque_sensor() {
            // a joint-torque sensor reads the true spring torque (no noise channel)
            super::dynamics::joint_torques(robot, y, tau);
        }
        let meas = sensor.measure(t, y, n);
        budget -= control_weight;
        if let Err(e) = controller
            .step(&meas, reference, cmd)
            .and_then(|_| check_command(cmd))
        {
            out.error = Some(e);
            return Ok(());
        }
        // Adjuster set-points at the control instant (an ideal adjuster jumps).
        for (i, plant) in robot.transmissions().iter().enumerate() {
            let mut s = joint_state(y, n, i);
            y[6 * n + 1] += plant.apply_setpoint(&mut s, cmd.sigma_d[i]);
            y[2 * n + i] = s.sigma;
            y[5 * n + i] = s.dsigma;
        }
        set_disturbance(data, scenario, t, y, n);
        data.tau_theta.copy_from_slice(&cmd.tau_theta);
        data.sigma_d.copy_from_slice(&cmd.sigma_d);
        out.work.evaluations += 1;
        if let Err(e) = derivative(robot, data, y, &mut k[0]) {
            out.error = Some(diverged(t, e));
            return Ok(());
        }
        if period % config.log_every == 0 {
            log_row(robot, data, y, t, reference, out)?;
            if out.len() == segment_len {
                if let Some(st) = stream.as_mut() {
                    if !(st.sink)(out) {
                        out.interrupted = true;
                    }
                }
                out.clear_signals();
                if out.interrupted {
                    return Ok(());
                }
            }
        }
        if period == n_periods {
            return Ok(());
        }
        if let Some(dp) = dopri.as_mut() {
            let before = dp.work;
            let mut sys = RobotSystem::new(robot, data, scenario, config, in_stop);
            let t_next = (period + 1) as f64 * tc;
            let r = advance_period(&mut sys, dp, t, t_next, y, &k[0]);
            in_stop = sys.in_stop;
            out.end_stop_hits += sys.end_stop_hits;
            out.work.evaluations += dp.work.evaluations - before.evaluations;
            out.work.accepted += dp.work.accepted - before.accepted;
            out.work.rejected += dp.work.rejected - before.rejected;
            out.work.h_max = dp.work.h_max;
            if let Err(e) = r {
                // `y` is at the last good step
                out.final_time = dp.t_good;
                out.error = Some(e);
                return Ok(());
            }
            budget -= physics_weight * (dp.work.accepted - before.accepted) as i64;
            if budget <= 0 {
                budget = CHECK_EVERY_STEPS as i64;
                if hooks.look(period, reported) {
                    out.interrupted = true;
                    return Ok(());
                }
            }
            continue;
        }
        out.work.evaluations += (evals_per_step * n_sub) as u64;
        out.work.accepted += n_sub as u64;
        out.work.h_max = h;
        for sub in 0..n_sub {
            let ts = t + sub as f64 * h;
            let step = match config.integrator {
                Integrator::Rk4 | Integrator::Adaptive(_) => {
                    rk4(robot, data, scenario, ts, h, y, k, stage)
                }
                Integrator::SemiImplicitEuler => euler(robot, data, scenario, ts, h, y, k),
            };
            let t_end = ts + h;
            if let Err(e) = step {
                // a failed evaluation leaves `y` at the step's start
                out.final_time = ts;
                out.error = Some(diverged(t_end, e));
                return Ok(());
            }
            if let Some(e) = check_bounds(&y[..6 * n], n, config, t_end) {
                // `y` is the state that failed the check
                out.final_time = t_end;
                out.error = Some(e);
                return Ok(());
            }
            let mask = stop_mask(robot, y);
            out.end_stop_hits += (mask & !in_stop).count_ones();
            in_stop = mask;
            budget -= physics_weight;
            if budget <= 0 {
                budget = CHECK_EVERY_STEPS as i64;
                if hooks.look(period, reported) {
                    out.interrupted = true;
                    return Ok(());
                }
            }
        }
    }
    Ok(())
}

/// Bit i set when joint i's deflection is in its end stop (joints beyond 64: not counted).
pub(super) fn stop_mask(robot: &Robot, y: &[f64]) -> u64 {
    let n = robot.n();
    let mut m = 0u64;
    for (i, plant) in robot.transmissions().iter().enumerate().take(64) {
        if plant.end_stop_engaged(&joint_state(y, n, i)) {
            m |= 1 << i;
        }
    }
    m
}

pub(super) fn set_disturbance(
    data: &mut RobotData,
    scenario: &RobotScenario,
    t: f64,
    y: &[f64],
    n: usize,
) {
    for (i, d) in scenario.disturbances.iter().enumerate() {
        data.tau_ext[i] = d.torque(t, y[n + i], y[4 * n + i]);
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn rk4(
    robot: &Robot,
    data: &mut RobotData,
    scenario: &RobotScenario,
    t: f64,
    h: f64,
    y: &mut [f64],
    k: &mut [Vec<f64>; 4],
    stage: &mut [f64],
) -> Result<()> {
    let n = robot.n();
    let [k1, k2, k3, k4] = k;
    set_disturbance(data, scenario, t, y, n);
    derivative(robot, data, y, k1)?;
    for i in 0..y.len() {
        stage[i] = y[i] + 0.5 * h * k1[i];
    }
    set_disturbance(data, scenario, t + 0.5 * h, stage, n);
    derivative(robot, data, stage, k2)?;
    for i in 0..y.len() {
        stage[i] = y[i] + 0.5 * h * k2[i];
    }
    set_disturbance(data, scenario, t + 0.5 * h, stage, n);
    derivative(robot, data, stage, k3)?;
    for i in 0..y.len() {
        stage[i] = y[i] + h * k3[i];
    }
    set_disturbance(data, scenario, t + h, stage, n);
    derivative(robot, data, stage, k4)?;
    for i in 0..y.len() {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

/// Semi-implicit Euler as the single joint's: velocities and power integrals first, then
/// positions with the new velocities (sigma with its kinematic rate unless dynamic).
pub(super) fn euler(
    robot: &Robot,
    data: &mut RobotData,
    scenario: &RobotScenario,
    t: f64,
    h: f64,
    y: &mut [f64],
    k: &mut [Vec<f64>; 4],
) -> Result<()> {
    let n = robot.n();
    set_disturbance(data, scenario, t, y, n);
    let d = &mut k[0];
    derivative(robot, data, y, d)?;
    for i in 3 * n..y.len() {
        y[i] += h * d[i];
    }
    for (i, plant) in robot.transmissions().iter().enumerate() {
        y[i] += h * y[3 * n + i];
        y[n + i] += h * y[4 * n + i];
        let rate = if plant.sigma_is_dynamic() {
            y[5 * n + i]
        } else {
            d[2 * n + i]
        };
        y[2 * n + i] += h * rate;
    }
    Ok(())
}

fn log_row(
    robot: &Robot,
    data: &mut RobotData,
    y: &[f64],
    t: f64,
    reference: &[ReferenceSample],
    out: &mut RobotResult,
) -> Result<()> {
    let n = robot.n();
    let (kin, pot) = energy(robot, data, y)?;
    let cols = &mut out.data;
    cols[0].push(t);
    let per_joint = ROBOT_JOINT.len();
    for (i, plant) in robot.transmissions().iter().enumerate() {
        let b = 1 + per_joint * i;
        let state = joint_state(y, n, i);
        let spring = plant.spring(&state);
        let values = robot_joint_row(&RobotJointSample {
            plant,
            state: &state,
            spring: &spring,
            tau_m: data.tau_m[i],
            q_d: reference[i].q,
        });
        for (c, v) in values.into_iter().enumerate() {
            cols[b + c].push(v);
        }
    }
    let totals = robot_total_row(&RobotTotalSample {
        kinetic: kin,
        potential: pot,
        e_diss: y[6 * n],
        w_in: y[6 * n + 1],
    });
    let b = 1 + per_joint * n;
    for (c, v) in totals.into_iter().enumerate() {
        cols[b + c].push(v);
    }
    Ok(())
}

pub(super) fn check_command(c: &RobotCommand) -> Result<()> {
    for (&tau, &s) in c.tau_theta.iter().zip(&c.sigma_d) {
        finite("command tau_theta", tau)?;
        finite("command sigma_d", s)?;
    }
    Ok(())
}

pub(super) fn check_bounds(s: &[f64], n: usize, config: &SimConfig, time: f64) -> Option<VsaError> {
    let b = &config.bounds;
    for (j, &v) in s.iter().enumerate() {
        let reason = if !v.is_finite() {
            "non-finite state"
        } else if j < 2 * n && v.abs() > b.max_angle {
            "|theta| or |q| beyond max_angle"
        } else if (3 * n..5 * n).contains(&j) && v.abs() > b.max_rate {
            "|dtheta| or |dq| beyond max_rate"
        } else {
            continue;
        };
        return Some(VsaError::Diverged {
            time,
            reason,
            value: v,
        });
    }
    None
}
