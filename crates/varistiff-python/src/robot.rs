//! Python wrapper of the robot simulator: a URDF's links with one VSA joint each.
//! Conversion only; defaults that are not given come from the core (`SimConfig::default`,
//! `ModelKind::default`).
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::control::{Design, FeedForward, GravityCompensation};
use varistiff_core::dynamics::{Dissipation, ModelKind, PlantParams};
use varistiff_core::observer::{ObservedController, ObserverSettings, Reaction};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    design_at, scheduler_for, signal_names, simulate_robot_streamed, GainStructure, Robot,
    RobotController, RobotData, RobotDelayed, RobotFeedbackConfig, RobotGainPolicy, RobotMotorPd,
    RobotOpenLoop, RobotResult, RobotScenario, RobotStateFeedback,
};
use varistiff_core::sim::{
    ExternalTorque, Integrator, LogStream, PulseShape, Reference, RunHooks, SimConfig, Tolerance,
};
use varistiff_core::spec::{ControllerSpec, DesignSpec, DissipationSpec, NoiseSpec, RobotRunSpec};

use crate::errors::{parameter_error, to_py, IntoPy};
use crate::joint::PyJoint;
use crate::long_run::{self, RunControl};

type Outcome<'py> = (
    Bound<'py, PyDict>,
    Vec<String>,
    Option<String>,
    Option<String>,
    long_run::Counts,
    Option<Bound<'py, PyDict>>,
);

pub(crate) fn model_kind(model: Option<&str>) -> PyResult<ModelKind> {
    match model {
        None => Ok(ModelKind::default()),
        Some("full") => Ok(ModelKind::Full),
        Some("reduced") => Ok(ModelKind::Reduced),
        Some(other) => Err(parameter_error(
            "model",
            format!("model = {other:?} is unknown: valid are full, reduced"),
        )),
    }
}

fn per_joint(name: &str, v: &[f64], n: usize) -> PyResult<()> {
    if v.len() != n {
        return Err(parameter_error(
            name,
            format!("{name} has {} values: the robot has {n} joints", v.len()),
        ));
    }
    Ok(())
}

fn outcome<'py>(py: Python<'py>, r: &RobotResult) -> PyResult<Outcome<'py>> {
    let signals: Vec<(&str, &[f64])> = r.signals().collect();
    let d = crate::signal_buffer::signals_dict(py, signals.into_iter())?;
    let (msg, class) = match r.error {
        _ if r.interrupted => {
            let t = r.signal("t").and_then(|t| t.last()).copied().unwrap_or(0.0);
            (
                Some(format!(
                    "interrupted at t = {t} s (the partial log is kept)"
                )),
                Some(long_run::INTERRUPTED.to_string()),
            )
        }
        Some(e) => {
            let err = to_py(e);
            (
                Some(e.to_string()),
                Some(err.get_type(py).name()?.to_string()),
            )
        }
        None => (None, None),
    };
    let w = r.work;
    Ok((
        d,
        r.names().to_vec(),
        msg,
        class,
        (r.end_stop_hits, w.evaluations, w.accepted, w.rejected),
        None,
    ))
}

/// The observer's outputs added to a run's outcome: the columns r_i (residual, N m) and
/// tau_ext_i (the applied external torque at the logged state, N m) and the `collision`
/// summary (detected, t_detect, delay after the impact's start, joint from 1, sign, gain,
/// threshold per joint).
fn with_observer<'py, C: RobotController>(
    py: Python<'py>,
    mut out: Outcome<'py>,
    r: &RobotResult,
    observed: &ObservedController<C>,
    scenario: &RobotScenario,
    log_every: usize,
    impact_start: Option<f64>,
) -> PyResult<Outcome<'py>> {
    let n = scenario.disturbances.len();
    let t = r.signal("t").unwrap_or(&[]);
    let log = observed.log();
    for i in 0..n {
        let col: Vec<f64> = (0..t.len())
            .map(|k| log.r[i].get(k * log_every).copied().unwrap_or(f64::NAN))
            .collect();
        let q = r.signal(&format!("q_{}", i + 1)).unwrap_or(&[]);
        let dq = r.signal(&format!("dq_{}", i + 1)).unwrap_or(&[]);
        let ext: Vec<f64> = (0..t.len())
            .map(|k| scenario.disturbances[i].torque(t[k], q[k], dq[k]))
            .collect();
        for (name, v) in [
            (format!("r_{}", i + 1), col),
            (format!("tau_ext_{}", i + 1), ext),
        ] {
            out.0.set_item(&name, numpy::PyArray1::from_vec(py, v))?;
            out.1.push(name);
        }
    }
    let c = PyDict::new(py);
    let det = observed.detection();
    c.set_item("detected", det.is_some())?;
    c.set_item("t_detect", det.map(|d| d.t))?;
    c.set_item("delay", det.zip(impact_start).map(|(d, t0)| d.t - t0))?;
    c.set_item("joint", det.map(|d| d.joint + 1))?;
    c.set_item("sign", det.map(|d| d.sign))?;
    c.set_item("gain", observed.observer().gain().to_vec())?;
    c.set_item("threshold", observed.detector().threshold().to_vec())?;
    out.5 = Some(c);
    Ok(out)
}

fn reaction_for(name: &str) -> PyResult<Reaction> {
    Ok(match name {
        "none" => Reaction::None,
        "stiffness" => Reaction::Stiffness,
        "float" => Reaction::Float,
        "retract" => Reaction::Retract {
            distance: Reaction::DEFAULT_RETRACT,
        },
        other => {
            return Err(parameter_error(
                "reaction",
                format!(
                    "reaction = {other:?} is unknown: valid are none, stiffness, float, retract"
                ),
            ))
        }
    })
}

/// Runs one robot simulation. `urdf`: path of the URDF; `joints`: one per actuated joint;
/// `sigma`: adjuster presets; `q0`: start configuration (at rest, springs relaxed);
/// `q1`: target of a smooth point-to-point move from `t0` (s) lasting `move_duration` (s),
/// or None to hold q0; `controller`: "pd" or "none"; `kp`, `kd`: PD gains per joint;
/// `impact`: (joint index from 0, peak torque N m, start s, width s), a smooth pulse.
/// `stream`: `(segment_len, callable)`, the callable receives the log in segments (a dict
/// of arrays, every signal) as the run goes, as the single joint's (see `long_run.rs`).
/// `integrator`: "rk4" (default), "euler" or "adaptive" (Dormand-Prince 5(4) with `rtol`,
/// `atol`; None: the core's defaults).
/// Returns (signals, signal names in order, error message or None, error class or None,
/// (end-stop hits, evaluations, accepted steps, rejected steps)).
#[pyfunction]
#[pyo3(signature = (urdf, joints, sigma, q0, controller, *, q1=None, t0=0.0, move_duration=1.0,
    kp=None, kd=None, model=None, duration=None, control_rate=None, physics_rate=None,
    integrator=None, spring_damping=0.0, impact=None, gravity=None, feed_forward=None,
    noise=None, log_every=1, control=None, k_tot=None, mech_ratio=None,
    gravity_compensation=None, stream=None, design=None, dissipation=None,
    controller_urdf=None, controller_joints=None, delay_steps=0, sampling_aware=false,
    observer_gain=None, observer_threshold=None, reaction="none", rtol=None, atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_robot<'py>(
    py: Python<'py>,
    urdf: &str,
    joints: Vec<PyRef<'py, PyJoint>>,
    sigma: Vec<f64>,
    q0: Vec<f64>,
    controller: &str,
    q1: Option<Vec<f64>>,
    t0: f64,
    move_duration: f64,
    kp: Option<Vec<f64>>,
    kd: Option<Vec<f64>>,
    model: Option<&str>,
    duration: Option<f64>,
    control_rate: Option<f64>,
    physics_rate: Option<f64>,
    integrator: Option<&str>,
    spring_damping: f64,
    impact: Option<(usize, f64, f64, f64)>,
    gravity: Option<[f64; 3]>,
    feed_forward: Option<&str>,
    noise: Option<Bound<'py, PyAny>>,
    log_every: usize,
    control: Option<PyRef<'py, RunControl>>,
    k_tot: Option<Vec<f64>>,
    mech_ratio: Option<f64>,
    gravity_compensation: Option<&str>,
    stream: Option<(usize, Py<PyAny>)>,
    design: Option<&str>,
    dissipation: Option<Bound<'py, PyAny>>,
    controller_urdf: Option<&str>,
    controller_joints: Option<Vec<PyRef<'py, PyJoint>>>,
    delay_steps: usize,
    sampling_aware: bool,
    observer_gain: Option<f64>,
    observer_threshold: Option<f64>,
    reaction: &str,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Outcome<'py>> {
    let reaction = reaction_for(reaction)?;
    let mut rigid = RigidBodyModel::from_urdf_file(urdf).map_err(crate::rigid::urdf_to_py)?;
    if let Some(g) = gravity {
        rigid = rigid.with_gravity(g);
    }
    let n = rigid.nv();
    per_joint("joints", &vec![0.0; joints.len()], n)?;
    per_joint("sigma", &sigma, n)?;
    per_joint("q0", &q0, n)?;
    let dissipation = match dissipation {
        Some(d) => crate::spec::parse::<DissipationSpec>(&d, "dissipation")?
            .to_dissipation()
            .py()?,
        None => Dissipation {
            d_phi: spring_damping,
            ..Dissipation::default()
        },
    };
    let params = PlantParams {
        dissipation,
        ..PlantParams::new(model_kind(model)?)
    };
    // the controller's model of the robot: the plant's unless another URDF (e.g. other
    // link masses) or other joints (e.g. another stiffness map) are given
    let model_rigid = match controller_urdf {
        Some(path) => {
            let mut r = RigidBodyModel::from_urdf_file(path).map_err(crate::rigid::urdf_to_py)?;
            if let Some(g) = gravity {
                r = r.with_gravity(g);
            }
            per_joint("controller_urdf joints", &vec![0.0; r.nv()], n)?;
            Some(r)
        }
        None => None,
    };
    let plant_joints: Vec<_> = joints.iter().map(|j| j.inner.clone()).collect();
    let model_joints = match &controller_joints {
        Some(js) => {
            per_joint("controller_joints", &vec![0.0; js.len()], n)?;
            js.iter().map(|j| j.inner.clone()).collect()
        }
        None => plant_joints.clone(),
    };
    let ctrl_robot = match (&model_rigid, &controller_joints) {
        (None, None) => None,
        _ => Some(
            Robot::new(
                model_rigid.unwrap_or_else(|| rigid.clone()),
                model_joints,
                params,
            )
            .py()?,
        ),
    };
    let robot = Robot::new(rigid, plant_joints, params).py()?;
    let model_robot = ctrl_robot.as_ref().unwrap_or(&robot);

    let mut scenario = RobotScenario::hold(&q0, &sigma);
    if let Some(q1) = &q1 {
        per_joint("q1", q1, n)?;
        for (i, r) in scenario.references.iter_mut().enumerate() {
            *r = Reference::SmoothStep {
                q0: q0[i],
                q1: q1[i],
                t0,
                duration: move_duration,
            };
        }
    }
    if let Some((joint, amplitude, start, width)) = impact {
        if joint >= n {
            return Err(parameter_error(
                "impact",
                format!(
                    "impact joint {} does not exist: valid are 1..{n}",
                    joint + 1
                ),
            ));
        }
        scenario.disturbances[joint] = ExternalTorque::Pulse {
            amplitude,
            t0: start,
            duration: width,
            shape: PulseShape::Smooth,
        };
    }

    let defaults = SimConfig::default();
    let mut config = SimConfig {
        duration: duration.unwrap_or(defaults.duration),
        log_every,
        ..defaults
    };
    if let Some(spec) = noise {
        config.noise = Some(crate::spec::parse::<NoiseSpec>(&spec, "noise")?.to_noise());
    }
    if let Some(rate) = control_rate {
        config.control_dt = 1.0 / rate;
    }
    if let Some(rate) = physics_rate {
        config.physics_dt = 1.0 / rate;
    }
    let tol = Tolerance {
        rtol: rtol.unwrap_or(Tolerance::default().rtol),
        atol: atol.unwrap_or(Tolerance::default().atol),
    };
    tol.validate().py()?;
    config.integrator = match integrator {
        None | Some("rk4") => Integrator::Rk4,
        Some("euler") | Some("semi-implicit") | Some("semi-implicit-euler") => {
            Integrator::SemiImplicitEuler
        }
        Some("adaptive") | Some("dopri5") => Integrator::Adaptive(tol),
        Some(other) => {
            return Err(parameter_error(
                "integrator",
                format!("integrator = {other:?} is unknown: valid are rk4, euler, adaptive"),
            ))
        }
    };

    let options = FeedbackOptions {
        feed_forward,
        gravity: gravity_compensation,
        total: k_tot.map(|k| (k, mech_ratio)),
        design: parse_design(design)?,
        control_period: sampling_aware.then_some(config.control_dt),
    };
    let ctrl = controller_for(model_robot, controller, &sigma, &q0, (kp, kd), options)?;
    let mut ctrl = RobotDelayed::new(ctrl, n, delay_steps).py()?;
    let mut data = RobotData::new(&robot);
    let own = RunControl::default();
    let ctl = control.as_deref().unwrap_or(&own);
    let hooks = ctl.hooks();
    let run = Run {
        robot: &robot,
        scenario: &scenario,
        config: &config,
        hooks: &hooks,
    };
    let Some(gain) = observer_gain else {
        let (r, failure) = run_streamed(py, ctl, run, &mut data, &mut ctrl, stream);
        let mut r = r.py()?;
        match failure {
            Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => r.interrupted = true,
            Some(e) => return Err(e),
            None => {}
        }
        return outcome(py, &r);
    };
    // the observer on the controller's model of the robot, the threshold given or set by
    // a collision-free calibration run of the same scenario (docs/safety.md)
    let settings = ObserverSettings {
        gain: vec![gain; n],
        threshold: vec![observer_threshold.unwrap_or(f64::INFINITY); n],
        band: None,
        reaction,
    };
    if let Some(t) = observer_threshold {
        if t.is_nan() || t <= 0.0 {
            return Err(parameter_error(
                "observer_threshold",
                format!("observer threshold = {t} N m must be > 0 (or auto)"),
            ));
        }
    }
    let steps = config.validate().py()?.1 + 1;
    let mut observed = ObservedController::new(model_robot, ctrl, &settings, steps).py()?;
    if observer_threshold.is_none() {
        observed
            .calibrate(&robot, &mut data, &scenario, &config)
            .py()?;
    }
    let (r, failure) = run_streamed(py, ctl, run, &mut data, &mut observed, stream);
    let mut r = r.py()?;
    match failure {
        Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => r.interrupted = true,
        Some(e) => return Err(e),
        None => {}
    }
    let out = outcome(py, &r)?;
    let start = impact.map(|(_, _, t0, _)| t0);
    with_observer(py, out, &r, &observed, &scenario, config.log_every, start)
}

/// The rigid links of `urdf` (with `gravity`, m/s^2, when given) and one transmission per
/// joint: `joints`, `model` ("full"/"reduced"), spring damping d_phi (N m s/rad).
pub(crate) fn robot_for(
    urdf: &str,
    joints: &[PyRef<'_, PyJoint>],
    model: Option<&str>,
    gravity: Option<[f64; 3]>,
    spring_damping: f64,
) -> PyResult<Robot> {
    let mut rigid = RigidBodyModel::from_urdf_file(urdf).map_err(crate::rigid::urdf_to_py)?;
    if let Some(g) = gravity {
        rigid = rigid.with_gravity(g);
    }
    per_joint("joints", &vec![0.0; joints.len()], rigid.nv())?;
    let params = PlantParams {
        dissipation: Dissipation {
            d_phi: spring_damping,
            ..Dissipation::default()
        },
        ..PlantParams::new(model_kind(model)?)
    };
    Robot::new(
        rigid,
        joints.iter().map(|j| j.inner.clone()).collect(),
        params,
    )
    .py()
}

/// The robot controller `controller` ("none", "pd" with `(kp, kd)` per joint, default
/// the core's, or a scheduled state feedback with `options`) at presets `sigma`; "fixed-gain"
/// designs its gains at `q0`.
pub(crate) fn controller_for(
    robot: &Robot,
    controller: &str,
    sigma: &[f64],
    q0: &[f64],
    (kp, kd): (Option<Vec<f64>>, Option<Vec<f64>>),
    options: FeedbackOptions<'_>,
) -> PyResult<Box<dyn RobotController + Send + Sync>> {
    let n = robot.n();
    Ok(match controller {
        "none" => Box::new(RobotOpenLoop::new(robot, sigma).py()?),
        "pd" => {
            let kp = kp.unwrap_or_else(|| vec![RobotMotorPd::DEFAULT_KP; n]);
            let kd = kd.unwrap_or_else(|| vec![RobotMotorPd::DEFAULT_KD; n]);
            per_joint("kp", &kp, n)?;
            per_joint("kd", &kd, n)?;
            Box::new(RobotMotorPd::new(robot, &kp, &kd, sigma).py()?)
        }
        "state-feedback" | "modal" | "fixed-gain" => {
            Box::new(state_feedback(robot, controller, sigma, q0, options)?)
        }
        other => {
            return Err(parameter_error(
                "controller",
                format!(
                    "controller = {other:?} is not available for robots: valid are \
                     state-feedback, modal, fixed-gain, pd, none"
                ),
            ))
        }
    })
}

/// What one robot run needs besides its workspace and controller.
struct Run<'a, 'h> {
    robot: &'a Robot,
    scenario: &'a RobotScenario,
    config: &'a SimConfig,
    hooks: &'a RunHooks<'h>,
}

/// The core on a worker thread without the GIL while this thread looks for Ctrl-C and
/// hands each streamed segment (copied: the core reuses its buffer) to the callable, as
/// the single joint's `long_run::run`.
fn run_streamed(
    py: Python<'_>,
    ctl: &RunControl,
    run: Run<'_, '_>,
    data: &mut RobotData,
    controller: &mut (dyn RobotController + Send),
    stream: Option<(usize, Py<PyAny>)>,
) -> (varistiff_core::Result<RobotResult>, Option<PyErr>) {
    let (segment_len, callable) = match stream {
        Some((n, f)) => (Some(n.max(1)), Some(f)),
        None => (None, None),
    };
    let names = signal_names(run.robot.n());
    let cancel = ctl.cancel_flag();
    long_run::supervise(
        py,
        cancel,
        |tx| {
            let mut sink = |seg: &RobotResult| {
                let copy: Vec<Vec<f64>> = seg.signals().map(|(_, v)| v.to_vec()).collect();
                tx.send(copy).is_ok() && !cancel.load(std::sync::atomic::Ordering::Relaxed)
            };
            let stream = segment_len.map(|n| LogStream {
                segment_len: n,
                sink: &mut sink,
            });
            let Run {
                robot,
                scenario,
                config,
                hooks,
            } = run;
            simulate_robot_streamed(robot, data, controller, scenario, config, hooks, stream)
        },
        |py, seg: Vec<Vec<f64>>| match &callable {
            Some(f) => {
                let signals = names.iter().map(String::as_str).zip(seg);
                let d = crate::signal_buffer::signals_dict(py, signals)?;
                f.bind(py).call1((d,)).map(|_| ())
            }
            None => Ok(()),
        },
    )
}

/// The options of the scheduled controllers beyond the structure: feed-forward
/// ("full"/"none"), gravity compensation ("desired"/"online"; default online with a total
/// stiffness, desired otherwise, as the single joint's "auto") and the total stiffness
/// `(k_tot per joint, mech_ratio)` of (15)-(17), and the design (the paper's or the robust
/// one; "fixed-gain" holds the paper's gains, as the single joint's does).
#[derive(Default)]
pub(crate) struct FeedbackOptions<'a> {
    pub(crate) feed_forward: Option<&'a str>,
    pub(crate) gravity: Option<&'a str>,
    pub(crate) total: Option<(Vec<f64>, Option<f64>)>,
    pub(crate) design: Design,
    /// The control period (s) the scheduled gains are designed for (sampling-aware
    /// design); None: the paper's continuous design.
    pub(crate) control_period: Option<f64>,
}

/// The design of the scheduled controllers: "robust" or "paper"; None: the robots' default
/// (`RobotRunSpec::design`).
pub(crate) fn parse_design(design: Option<&str>) -> PyResult<Design> {
    Ok(match design {
        None => RobotRunSpec::default().design,
        Some("robust") => DesignSpec::Robust,
        Some("paper") => DesignSpec::Paper,
        Some(other) => {
            return Err(parameter_error(
                "design",
                format!("design = {other:?} is unknown: valid are robust, paper"),
            ))
        }
    }
    .design())
}

/// The scheduled controllers: decentralised ("state-feedback"), modal, or decentralised
/// gains designed once at `q_design` and then held ("fixed-gain").
fn state_feedback(
    robot: &Robot,
    kind: &str,
    sigma: &[f64],
    q_design: &[f64],
    options: FeedbackOptions<'_>,
) -> PyResult<RobotStateFeedback> {
    let FeedbackOptions {
        feed_forward,
        gravity,
        total,
        design,
        control_period,
    } = options;
    let structure = if kind == "modal" {
        GainStructure::Modal
    } else {
        GainStructure::Decentralised
    };
    let design = if kind == "fixed-gain" {
        Design::Paper
    } else {
        design
    };
    let scheduler = scheduler_for(structure, design).py()?;
    let scheduler = match control_period {
        Some(dt) => scheduler.with_control_period(dt).py()?,
        None => scheduler,
    };
    let defaults = RobotFeedbackConfig::default();
    let config = RobotFeedbackConfig {
        structure,
        feed_forward: match feed_forward {
            None => defaults.feed_forward,
            Some("full") => FeedForward::Full,
            Some("none") => FeedForward::None,
            Some(other) => {
                return Err(parameter_error(
                    "feed_forward",
                    format!("feed_forward = {other:?} is unknown: valid are full, none"),
                ))
            }
        },
        gravity: match gravity {
            None if total.is_some() => GravityCompensation::Online,
            None => defaults.gravity,
            Some("desired") => GravityCompensation::Desired,
            Some("online") => GravityCompensation::Online,
            Some(other) => {
                return Err(parameter_error(
                    "gravity_compensation",
                    format!(
                        "gravity_compensation = {other:?} is unknown: valid are desired, online"
                    ),
                ))
            }
        },
        design,
        ..defaults
    };
    if total.is_some() && !matches!(kind, "state-feedback" | "modal") {
        return Err(parameter_error(
            "k_tot",
            format!(
                "k_tot (total-stiffness mode) needs controller state-feedback or modal, not {kind:?}"
            ),
        ));
    }
    let mut c = RobotStateFeedback::new(
        robot,
        scheduler.clone(),
        RobotGainPolicy::Scheduled,
        config,
        sigma,
    )
    .py()?;
    if kind == "fixed-gain" {
        design_at(&mut c, q_design, sigma).py()?;
        let fixed = RobotGainPolicy::Fixed(c.gains().to_vec());
        c = RobotStateFeedback::new(robot, scheduler, fixed, config, sigma).py()?;
    }
    if let Some((k_tot, ratio)) = total {
        per_joint("k_tot", &k_tot, robot.n())?;
        let ratio = ratio.unwrap_or(ControllerSpec::default().mech_ratio);
        c = c.with_total_stiffness(&k_tot, ratio).py()?;
    }
    Ok(c)
}

type GainsOutcome = (Vec<Vec<Vec<f64>>>, Vec<f64>, Vec<f64>, Vec<bool>);

/// The gains the controller designs at rest at configuration `q` (static equilibrium)
/// and the damping ratios of the linearised coupled closed loop, sorted, continuous and
/// sampled at `control_rate` (Hz, > 0; default the core's) with the torque held.
/// `sampling_aware`: the gains designed for that sampled loop. Returns ([Kp, Kd, Kt, Ks,
/// M, B, K, dg_dq] as n x n lists, damping, sampled damping, bounds_active per joint or
/// per mode in ascending modal frequency).
#[pyfunction]
#[pyo3(signature = (urdf, joints, sigma, q, controller, model=None, design=None,
    control_rate=None, sampling_aware=false))]
#[allow(clippy::too_many_arguments)]
pub fn robot_gains(
    urdf: &str,
    joints: Vec<PyRef<'_, PyJoint>>,
    sigma: Vec<f64>,
    q: Vec<f64>,
    controller: &str,
    model: Option<&str>,
    design: Option<&str>,
    control_rate: Option<f64>,
    sampling_aware: bool,
) -> PyResult<GainsOutcome> {
    let control_dt = match control_rate {
        None => SimConfig::default().control_dt,
        Some(rate) => {
            varistiff_core::error::positive("control_rate", rate).py()?;
            1.0 / rate
        }
    };
    let rigid = RigidBodyModel::from_urdf_file(urdf).map_err(crate::rigid::urdf_to_py)?;
    let n = rigid.nv();
    per_joint("joints", &vec![0.0; joints.len()], n)?;
    per_joint("sigma", &sigma, n)?;
    per_joint("q", &q, n)?;
    let robot = Robot::new(
        rigid,
        joints.iter().map(|j| j.inner.clone()).collect(),
        PlantParams::new(model_kind(model)?),
    )
    .py()?;
    if !matches!(controller, "state-feedback" | "modal") {
        return Err(parameter_error(
            "controller",
            format!(
                "controller = {controller:?} has no gain design: valid are state-feedback, modal"
            ),
        ));
    }
    let options = FeedbackOptions {
        design: parse_design(design)?,
        control_period: sampling_aware.then_some(control_dt),
        ..FeedbackOptions::default()
    };
    let mut c = state_feedback(&robot, controller, &sigma, &q, options)?;
    let lin = design_at(&mut c, &q, &sigma).py()?;
    let rows = |m: &varistiff_core::robot::Matrix| {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    let damping = lin.damping().py()?;
    let sampled = lin.sampled_damping(control_dt).py()?;
    Ok((
        vec![
            rows(&lin.kp),
            rows(&lin.kd),
            rows(&lin.kt),
            rows(&lin.ks),
            rows(&lin.mass),
            rows(&lin.motor),
            rows(&lin.stiffness),
            rows(&lin.dg_dq),
        ],
        damping,
        sampled,
        c.bounds_active().to_vec(),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate_robot, m)?)?;
    m.add_function(wrap_pyfunction!(robot_gains, m)?)?;
    Ok(())
}
