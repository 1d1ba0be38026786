//! The simulation loop: controller at the control rate under zero-order hold, physics at
//! the physics rate, logging at the control rate (or a decimation of it).

use super::adaptive::Dopri5;
use super::adaptive_joint::{advance_period, augmented, joint_rhs, JointSystem};
use super::config::{Integrator, Scenario, SimConfig};
use super::integrator::{rk4_into, semi_implicit_euler_into, N};
use super::long_run::{LogStream, RunHooks, CHECK_EVERY_STEPS, CONTROL_STEP_WEIGHT};
use super::result::SimResult;
use super::sensor::Sensor;
use crate::controller::{Command, Controller};
use crate::dynamics::{Inputs, Plant, State};
use crate::error::{finite, Result, VsaError};
use crate::signals::{joint_row_with, JointSample};

/// Simulates `plant` under `controller` for `scenario`.
///
/// Returns `Err` (before any work) for invalid inputs: a bad `config` (dt <= 0, control
/// period not an integer multiple of the physics step, negative duration, ...) or a bad
/// `scenario` (non-finite initial state or reference, sigma/phi outside their ranges), or
/// when the log buffer cannot be allocated (`Invalid { name: "memory" }`, never an abort).
/// Otherwise returns a [`SimResult`]; a run that diverges (non-finite state, |angle| or
/// |rate| beyond `config.bounds`) or whose controller fails stops early with the samples
/// logged so far and `error` set (`VsaError::Diverged` names the time and the reason).
///
/// The controller is `reset()` first; its command is held for one control period; the
/// motor torque saturates at `Joint::tau_theta_max`. No allocation inside the step loop.
pub fn simulate<C: Controller + ?Sized>(
    plant: &Plant,
    controller: &mut C,
    scenario: &Scenario,
    config: &SimConfig,
) -> Result<SimResult> {
    simulate_with(
        plant,
        controller,
        scenario,
        config,
        &RunHooks::default(),
        None,
    )
}

/// [`simulate`] with the hooks of a long run: `hooks` (a cancellation flag and a progress
/// counter, looked at every [`CHECK_EVERY_STEPS`] units of work: a physics step counts 1, a
/// controller step [`CONTROL_STEP_WEIGHT`]) and an optional `stream`
/// that receives the log in segments as the run goes (the buffer then holds one segment).
/// The run itself is exactly that of [`simulate`]: the concatenated segments plus the
/// returned remainder equal its log bit for bit.
pub fn simulate_with<C: Controller + ?Sized>(
    plant: &Plant,
    controller: &mut C,
    scenario: &Scenario,
    config: &SimConfig,
    hooks: &RunHooks<'_>,
    mut stream: Option<LogStream<'_>>,
) -> Result<SimResult> {
    let (n_sub, n_periods) = config.validate()?;
    scenario.validate(plant)?;
    let n_log = n_periods / config.log_every + 1;
    let segment_len = stream.as_ref().map_or(usize::MAX, |s| s.segment_len.max(1));
    let mut out = SimResult::try_with_capacity(n_log.min(segment_len))?;
    let mut sensor = Sensor::new(config.noise);
    controller.reset();
    let mut budget = CHECK_EVERY_STEPS as i64;
    let mut reported = 0usize;

    let h = config.physics_dt;
    let tc = config.control_dt;
    let sigma_dynamic = plant.sigma_is_dynamic();
    let dist = scenario.disturbance;
    let mut state = scenario.initial;
    let (mut e_diss, mut w_in) = (0.0f64, 0.0f64);
    let mut in_stop = plant.end_stop_engaged(&state);
    let mut dopri = match config.integrator {
        Integrator::Adaptive(tol) => Some(Dopri5::new([0.0; N], tol)),
        _ => None,
    };
    let evals_per_step = match config.integrator {
        Integrator::SemiImplicitEuler => 1,
        _ => 4,
    };

    for k in 0..=n_periods {
        let t = k as f64 * tc;
        let reference = scenario.reference.sample(t);
        let meas = sensor.measure(t, &state);
        let cmd = match controller
            .step(&meas, &reference)
            .and_then(|c| check_command(&c).map(|_| c))
        {
            Ok(c) => c,
            Err(e) => {
                out.error = Some(e);
                break;
            }
        };
        // a controller step may cost as much as hundreds of physics steps (the bounded
        // gain optimisation): it counts towards the next look
        budget -= CONTROL_STEP_WEIGHT;
        w_in += plant.apply_setpoint(&mut state, cmd.sigma_d);
        let tau_ext = dist.torque(t, state.q, state.dq);
        let inputs = Inputs {
            tau_theta: cmd.tau_theta,
            sigma_d: cmd.sigma_d,
            tau_ext,
        };
        out.work.evaluations += 1;
        // the tick's derivative and its spring evaluation, which the log reads too
        let (d, spring) = match plant.derivative_and_spring(&state, &inputs) {
            Ok(ds) => ds,
            Err(e) => {
                out.error = Some(diverged(t, e));
                break;
            }
        };
        if k % config.log_every == 0 {
            out.push(&joint_row_with(
                &JointSample {
                    t,
                    plant,
                    state: &state,
                    derivative: &d,
                    command: &cmd,
                    q_d: reference.q,
                    tau_ext,
                    e_diss,
                    w_in,
                },
                &spring,
            ));
            if out.len() == segment_len {
                if let Some(st) = stream.as_mut() {
                    if !(st.sink)(&out) {
                        out.interrupted = true;
                    }
                }
                out.clear_signals();
                if out.interrupted {
                    break;
                }
            }
        }
        out.final_state = state;
        out.final_time = t;
        if k == n_periods {
            break;
        }

        let mut y = [0.0; N];
        y[..6].copy_from_slice(&state.to_array());
        y[6] = e_diss;
        y[7] = w_in;
        if let Some(dp) = dopri.as_mut() {
            let mut sys = JointSystem {
                plant,
                inputs,
                dist,
                config,
                in_stop,
                end_stop_hits: out.end_stop_hits,
            };
            let t_next = (k + 1) as f64 * tc;
            let before = dp.work;
            let r = advance_period(&mut sys, dp, t, t_next, &mut y, &augmented(&d));
            out.end_stop_hits = sys.end_stop_hits;
            // the tick's derivative was counted above and reused as the first stage
            out.work.evaluations += dp.work.evaluations - before.evaluations;
            out.work.accepted += dp.work.accepted - before.accepted;
            out.work.rejected += dp.work.rejected - before.rejected;
            out.work.h_max = dp.work.h_max;
            in_stop = sys.in_stop;
            let mut s6 = [0.0; 6];
            s6.copy_from_slice(&y[..6]);
            match r {
                Ok(steps) => {
                    state = State::from_array(&s6);
                    out.final_state = state;
                    out.final_time = t_next;
                    e_diss = y[6];
                    w_in = y[7];
                    budget -= steps as i64;
                }
                Err(e) => {
                    // the adaptive integrator left `y` at its last good step (the error's
                    // time): the state a failure message names
                    out.final_state = State::from_array(&s6);
                    out.final_time = dp.t_good;
                    out.error = Some(e);
                    break;
                }
            }
            if budget <= 0 {
                budget = CHECK_EVERY_STEPS as i64;
                if hooks.look(k, &mut reported) {
                    out.interrupted = true;
                    break;
                }
            }
            continue;
        }
        out.work.evaluations += (evals_per_step * n_sub) as u64;
        out.work.accepted += n_sub as u64;
        out.work.h_max = h;
        let mut rhs = |ts: f64, y: &[f64; N], o: &mut [f64; N]| -> Result<()> {
            joint_rhs(plant, &dist, &inputs, ts, y, o)
        };
        let mut failed = None;
        let mut t_good = t;
        for i in 0..n_sub {
            let ts = t + i as f64 * h;
            let r = match config.integrator {
                Integrator::Rk4 | Integrator::Adaptive(_) => rk4_into(&mut rhs, ts, h, &mut y),
                Integrator::SemiImplicitEuler => {
                    semi_implicit_euler_into(&mut rhs, ts, h, &mut y, sigma_dynamic)
                }
            };
            let t_end = ts + h;
            if let Err(e) = r {
                failed = Some(diverged(t_end, e));
                break;
            }
            let mut s6 = [0.0; 6];
            s6.copy_from_slice(&y[..6]);
            let s = State::from_array(&s6);
            if let Some(e) = check_bounds(&s, config, t_end) {
                failed = Some(e);
                break;
            }
            state = s;
            t_good = t_end;
            let engaged = plant.end_stop_engaged(&state);
            if engaged && !in_stop {
                out.end_stop_hits += 1;
            }
            in_stop = engaged;
            budget -= 1;
            if budget <= 0 {
                budget = CHECK_EVERY_STEPS as i64;
                if hooks.look(k, &mut reported) {
                    out.interrupted = true;
                    break;
                }
            }
        }
        // the last good step, once per period (not a store per physics step)
        out.final_state = state;
        out.final_time = t_good;
        e_diss = y[6];
        w_in = y[7];
        if let Some(e) = failed {
            out.error = Some(e);
            break;
        }
        if out.interrupted {
            break;
        }
    }
    if !out.interrupted {
        // a finished run (complete or stopped by an error) counts all its periods
        let _ = hooks.look(n_periods, &mut reported);
    }
    Ok(out)
}

fn check_command(c: &Command) -> Result<()> {
    finite("command tau_theta", c.tau_theta)?;
    finite("command sigma_d", c.sigma_d)?;
    Ok(())
}

/// The `Diverged` error of a failed derivative at `time` (also the robot runner's).
pub(crate) fn diverged(time: f64, e: VsaError) -> VsaError {
    let value = match e {
        VsaError::NonFinite { value, .. } => value,
        _ => f64::NAN,
    };
    VsaError::Diverged {
        time,
        reason: "non-finite state derivative (state left the model's domain)",
        value,
    }
}

pub(crate) fn check_bounds(s: &State, config: &SimConfig, time: f64) -> Option<VsaError> {
    let b = &config.bounds;
    for v in s.to_array() {
        if !v.is_finite() {
            return Some(VsaError::Diverged {
                time,
                reason: "non-finite state",
                value: v,
            });
        }
    }
    for v in [s.theta, s.q] {
        if v.abs() > b.max_angle {
            return Some(VsaError::Diverged {
                time,
                reason: "|theta| or |q| beyond max_angle",
                value: v,
            });
        }
    }
    for v in [s.dtheta, s.dq] {
        if v.abs() > b.max_rate {
            return Some(VsaError::Diverged {
                time,
                reason: "|dtheta| or |dq| beyond max_rate",
                value: v,
            });
        }
    }
    None
}
