//! Builds a controller from its spec dict: the paper's scheduled state feedback, the
//! fixed-gain and motor-PD baselines, open loop, or a Python callable (slow path).
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::control::{
    fixed_gains_at, ControllerConfig, FeedForward, GainPolicy, GainScheduler, Gravity,
    GravityCompensation, MotorPd, ScheduleOn, StateFeedbackController, StiffnessMode,
};
use varistiff_core::delay::{Delayed, MAX_DELAY_STEPS};
use varistiff_core::sim::OpenLoop;
use varistiff_core::{Command, Controller, Joint, Measurement, ReferenceSample, VsaError};

use crate::control::{bounds_from, targets_from};
use crate::errors::{parameter_error, IntoPy};
use crate::spec::{f, s};

/// Any of the built-in controllers, statically dispatched.
#[derive(Clone)]
pub enum AnyController {
    StateFeedback(Box<StateFeedbackController>),
    MotorPd(MotorPd),
    OpenLoop(OpenLoop),
}

impl Controller for AnyController {
    #[inline]
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> varistiff_core::Result<Command> {
        match self {
            AnyController::StateFeedback(c) => c.step(m, r),
            AnyController::MotorPd(c) => c.step(m, r),
            AnyController::OpenLoop(c) => c.step(m, r),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyController::StateFeedback(c) => c.reset(),
            AnyController::MotorPd(c) => c.reset(),
            AnyController::OpenLoop(c) => c.reset(),
        }
    }
}

fn opt4(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<[f64; 4]>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => Ok(Some(v.extract()?)),
        _ => Ok(None),
    }
}

fn opt2(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<[f64; 2]>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => Ok(Some(v.extract()?)),
        _ => Ok(None),
    }
}

/// Builds the controller; `joint` is the controller's model of the joint (it may differ from
/// the simulated plant, e.g. in a robustness study), `mgl` its gravity model m g l (N m).
pub fn build(joint: &Joint, mgl: f64, d: &Bound<'_, PyDict>) -> PyResult<AnyController> {
    let kind = s(d, "kind", "state-feedback")?;
    let sigma = f(d, "sigma", joint.element().sigma_stiffest())?;
    let gravity = if mgl == 0.0 {
        Gravity::none()
    } else {
        Gravity::new(mgl).py()?
    };
    match kind.as_str() {
        "none" => Ok(AnyController::OpenLoop(
            OpenLoop::new(f(d, "tau", 0.0)?, sigma).py()?,
        )),
        "pd" => {
            let c = MotorPd::new(
                joint.clone(),
                gravity,
                f(d, "kp", 2000.0)?,
                f(d, "kd", 50.0)?,
                sigma,
            )
            .py()?;
            Ok(AnyController::MotorPd(c))
        }
        "state-feedback" | "fixed-gain" => {
            let targets = targets_from(opt2(d, "xi")?, opt2(d, "ratios")?)?;
            let scheduler = GainScheduler::new(
                bounds_from(opt4(d, "gains_min")?, opt4(d, "gains_max")?)?,
                targets,
                40,
            )
            .py()?;
            let mut cfg = ControllerConfig::fixed_preset(sigma);
            if let Some(k_tot) = d.get_item("k_tot")?.filter(|v| !v.is_none()) {
                cfg.stiffness = StiffnessMode::TotalStiffness {
                    k_tot: k_tot.extract()?,
                    mech_ratio: f(d, "mech_ratio", 3.0)?,
                };
            }
            cfg.feed_forward = match s(d, "feed_forward", "full")?.as_str() {
                "full" => FeedForward::Full,
                "none" => FeedForward::None,
                v => {
                    return Err(parameter_error(
                        "feed_forward",
                        format!("feed_forward = {v:?} is unknown: full, none"),
                    ))
                }
            };
            cfg.gravity = match s(d, "gravity_compensation", "desired")?.as_str() {
                "desired" => GravityCompensation::Desired,
                "online" => GravityCompensation::Online,
                v => {
                    return Err(parameter_error(
                        "gravity_compensation",
                        format!("gravity_compensation = {v:?} is unknown: desired, online"),
                    ))
                }
            };
            cfg.schedule_on = match s(d, "schedule_on", "measured")?.as_str() {
                "measured" => ScheduleOn::Measured,
                "nominal" => ScheduleOn::Nominal,
                v => {
                    return Err(parameter_error(
                        "schedule_on",
                        format!("schedule_on = {v:?} is unknown: measured, nominal"),
                    ))
                }
            };
            cfg.damping = f(d, "damping", 0.0)?;
            if kind == "fixed-gain" {
                let k_design = f(
                    d,
                    "design_k_phi",
                    joint
                        .element()
                        .eval(0.0, joint.element().sigma_stiffest())
                        .k_phi,
                )?;
                cfg.gains = GainPolicy::Fixed(fixed_gains_at(joint, k_design, 0.0, &targets).py()?);
            }
            let c = StateFeedbackController::new(joint.clone(), gravity, scheduler, cfg).py()?;
            Ok(AnyController::StateFeedback(Box::new(c)))
        }
        k => Err(parameter_error(
            "controller",
            format!("controller = {k:?} is unknown: state-feedback, fixed-gain, pd, none"),
        )),
    }
}

/// [`build`], wrapped to apply its commands `delay_steps` (spec key, default 0) control
/// steps late.
pub fn build_delayed(
    joint: &Joint,
    mgl: f64,
    d: &Bound<'_, PyDict>,
) -> PyResult<Delayed<AnyController>> {
    let steps = f(d, "delay_steps", 0.0)?;
    if !(0.0..=MAX_DELAY_STEPS as f64).contains(&steps) || steps.fract() != 0.0 {
        return Err(parameter_error("delay_steps", format!("delay_steps = {steps} is outside the valid range: an integer in [0, {MAX_DELAY_STEPS}]")));
    }
    Delayed::new(build(joint, mgl, d)?, steps as usize).py()
}

/// A controller written in Python: called each control step with dicts of the
/// measurement and the reference sample; returns the motor torque (N m) or a
/// (torque, sigma_d) pair. The slow, flexible path.
pub struct PyCallableController {
    pub callable: Py<PyAny>,
    pub sigma: f64,
    pub error: Option<PyErr>,
}

impl Controller for PyCallableController {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> varistiff_core::Result<Command> {
        let sigma = self.sigma;
        let res: PyResult<(f64, f64)> = Python::with_gil(|py| {
            let md = PyDict::new(py);
            md.set_item("t", m.t)?;
            md.set_item("theta", m.theta)?;
            md.set_item("dtheta", m.dtheta)?;
            md.set_item("q", m.q)?;
            md.set_item("dq", m.dq)?;
            md.set_item("sigma", m.sigma)?;
            md.set_item("dsigma", m.dsigma)?;
            let rd = PyDict::new(py);
            rd.set_item("q", r.q)?;
            rd.set_item("dq", r.dq)?;
            rd.set_item("ddq", r.ddq)?;
            rd.set_item("d3q", r.d3q)?;
            rd.set_item("d4q", r.d4q)?;
            let out = self.callable.bind(py).call1((md, rd))?;
            if let Ok(tau) = out.extract::<f64>() {
                Ok((tau, sigma))
            } else {
                out.extract::<(f64, f64)>()
            }
        });
        match res {
            Ok((tau, sigma_d)) if tau.is_finite() && sigma_d.is_finite() => Ok(Command {
                tau_theta: tau,
                sigma_d,
                theta_d: r.q,
                ..Command::default()
            }),
            Ok((tau, _)) => Err(VsaError::NonFinite {
                name: "controller output",
                value: tau,
            }),
            Err(e) => {
                self.error = Some(e);
                Err(VsaError::Invalid {
                    name: "controller",
                    value: m.t,
                    valid: "the Python controller raised an exception",
                })
            }
        }
    }
}
