//! Python wrapper of the robot simulator: a URDF's links with one VSA joint each.
//! Conversion only; defaults that are not given come from the core (`SimConfig::default`,
//! `ModelKind::default`).
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::controller::ReferenceSample;
use varistiff_core::dynamics::{Dissipation, ModelKind, PlantParams};
use varistiff_core::observer::{
    BandPass, ObservedController, ObserverSettings, Reaction, TorqueSource,
};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    design_at, signal_names, simulate_robot_streamed, Robot, RobotCommand, RobotController,
    RobotData, RobotMeasurement, RobotResult, RobotScenario,
};
use varistiff_core::sim::{ExternalTorque, LogStream, PulseShape, Reference, RunHooks, SimConfig};
use varistiff_core::spec::{
    DissipationSpec, DisturbanceSpec, NoiseSpec, RobotControllerKind, RobotControllerSpec,
};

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
                r.failure_message(),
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
        (
            r.end_stop_hits,
            w.evaluations,
            w.accepted,
            w.rejected,
            w.h_max,
        ),
        None,
    ))
}

/// Named columns of a log (name, values).
type Columns = Vec<(String, Vec<f64>)>;

/// The observer's columns of `rows` logged rows: r_i (residual, N m) and tau_ext_i (the
/// applied external torque at the logged state, N m) per joint, and r_bp_i (the residual
/// after the band-pass, N m) with a band-pass. `r(i, k)` / `bp(i, k)`: the residual of
/// joint i at row k; `t`, `q`, `dq` the rows' time and link state.
fn observer_columns(
    scenario: &RobotScenario,
    band: bool,
    (t, q, dq): (&[f64], &[&[f64]], &[&[f64]]),
    r: impl Fn(usize, usize) -> f64,
    bp: impl Fn(usize, usize) -> f64,
) -> Columns {
    let mut out = Vec::new();
    for (i, d) in scenario.disturbances.iter().enumerate() {
        let col: Vec<f64> = (0..t.len()).map(|k| r(i, k)).collect();
        let ext: Vec<f64> = (0..t.len())
            .map(|k| d.torque(t[k], q[i][k], dq[i][k]))
            .collect();
        out.push((format!("r_{}", i + 1), col));
        out.push((format!("tau_ext_{}", i + 1), ext));
        if band {
            out.push((
                format!("r_bp_{}", i + 1),
                (0..t.len()).map(|k| bp(i, k)).collect(),
            ));
        }
    }
    out
}

/// The names of [`observer_columns`] for `n` joints.
fn observer_names(n: usize, band: bool) -> Vec<String> {
    let mut out = Vec::new();
    for i in 1..=n {
        out.push(format!("r_{i}"));
        out.push(format!("tau_ext_{i}"));
        if band {
            out.push(format!("r_bp_{i}"));
        }
    }
    out
}

/// The first time in `t` at which a tau_ext column of `cols` (name, values) is not zero.
fn first_contact(t: &[f64], cols: &[(String, Vec<f64>)]) -> Option<f64> {
    cols.iter()
        .filter(|(name, _)| name.starts_with("tau_ext_"))
        .filter_map(|(_, v)| v.iter().position(|&x| x != 0.0))
        .min()
        .and_then(|k| t.get(k).copied())
}

/// A run's time and link state, joint by joint (empty where missing).
fn link_state(r: &RobotResult) -> (&[f64], Vec<&[f64]>, Vec<&[f64]>) {
    let n = r.n();
    let get = |s: &str| r.signal(s).unwrap_or(&[]);
    (
        get("t"),
        (1..=n).map(|i| get(&format!("q_{i}"))).collect(),
        (1..=n).map(|i| get(&format!("dq_{i}"))).collect(),
    )
}

/// The observer's outputs added to a run's outcome: its columns ([`observer_columns`], from
/// `cols` when the run was streamed, else from the observer's log) and the `collision`
/// summary (detected, t_detect, delay after the contact's start, joint from 1, sign, gain,
/// threshold per joint, band). The contact starts at `impact_start` (a pulse's start),
/// else at the first logged sample of non-zero external torque (`contact`, found in the
/// streamed segments, or in this log).
#[allow(clippy::too_many_arguments)]
fn with_observer<'py, C: RobotController>(
    py: Python<'py>,
    mut out: Outcome<'py>,
    r: &RobotResult,
    observed: &ObservedController<C>,
    scenario: &RobotScenario,
    log_every: usize,
    impact_start: Option<f64>,
    streamed: Option<(Columns, Option<f64>)>,
) -> PyResult<Outcome<'py>> {
    let band = observed.detector().band();
    let (t, q, dq) = link_state(r);
    let (cols, contact) = match streamed {
        Some(s) => s,
        None => {
            let log = observed.log();
            let at = |c: &[Vec<f64>], i: usize, k: usize| {
                c.get(i)
                    .and_then(|c| c.get(k * log_every))
                    .copied()
                    .unwrap_or(f64::NAN)
            };
            let cols = observer_columns(
                scenario,
                band.is_some(),
                (t, &q, &dq),
                |i, k| at(&log.r, i, k),
                |i, k| at(&log.filtered, i, k),
            );
            let contact = first_contact(t, &cols);
            (cols, contact)
        }
    };
    for (name, v) in cols {
        out.0.set_item(&name, numpy::PyArray1::from_vec(py, v))?;
        out.1.push(name);
    }
    let c = PyDict::new(py);
    let det = observed.detection();
    c.set_item("detected", det.is_some())?;
    c.set_item("t_detect", det.map(|d| d.t))?;
    let start = impact_start.or(contact);
    c.set_item("contact_start", start)?;
    c.set_item("delay", det.zip(start).map(|(d, t0)| d.t - t0))?;
    c.set_item("joint", det.map(|d| d.joint + 1))?;
    c.set_item("sign", det.map(|d| d.sign))?;
    c.set_item("gain", observed.observer().gain().to_vec())?;
    c.set_item("torque", observed.torque_source().name())?;
    c.set_item("threshold", observed.detector().threshold().to_vec())?;
    c.set_item("band", band.map(|b| (b.low_hz, b.high_hz)))?;
    c.set_item("peak_ratio", observed.detector().peak_ratio())?;
    out.5 = Some(c);
    Ok(out)
}

/// The observer's residual, sampled at the logged rows of a streamed run: a controller
/// that steps `inner` and keeps r (and the band-passed r) of every `every`-th control step
/// in `rows`, which the stream's sink drains segment by segment (the controller and the
/// sink run on the same worker thread; the lock is never contended).
struct ResidualTap<'a, C> {
    inner: &'a mut ObservedController<C>,
    every: usize,
    count: usize,
    rows: std::sync::Arc<std::sync::Mutex<TapRows>>,
}

/// The residual rows a [`ResidualTap`] kept and not yet handed on, and the first contact
/// time found in the segments handed on so far.
#[derive(Default)]
struct TapRows {
    r: Vec<Vec<f64>>,
    bp: Vec<Vec<f64>>,
    contact: Option<f64>,
}

impl TapRows {
    /// The observer's columns of the `rows` logged rows of a segment (the oldest kept
    /// residual rows, then dropped) and the first contact time among them.
    fn take(
        &mut self,
        scenario: &RobotScenario,
        band: bool,
        state: (&[f64], &[&[f64]], &[&[f64]]),
    ) -> Columns {
        let rows = state.0.len();
        let at = |c: &[Vec<f64>], i: usize, k: usize| {
            c.get(i).and_then(|c| c.get(k)).copied().unwrap_or(f64::NAN)
        };
        let cols = observer_columns(
            scenario,
            band,
            state,
            |i, k| at(&self.r, i, k),
            |i, k| at(&self.bp, i, k),
        );
        for c in self.r.iter_mut().chain(self.bp.iter_mut()) {
            c.drain(..rows.min(c.len()));
        }
        if self.contact.is_none() {
            self.contact = first_contact(state.0, &cols);
        }
        cols
    }
}

impl<C: RobotController> RobotController for ResidualTap<'_, C> {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> varistiff_core::Result<()> {
        self.inner.step(meas, reference, cmd)?;
        if self.count.is_multiple_of(self.every) {
            let mut rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
            let TapRows { r, bp, .. } = &mut *rows;
            for (c, &v) in r.iter_mut().zip(self.inner.observer().residual()) {
                c.push(v);
            }
            for (c, &v) in bp.iter_mut().zip(self.inner.detector().filtered()) {
                c.push(v);
            }
        }
        self.count += 1;
        Ok(())
    }

    fn joint_torque_sensor(&mut self) -> Option<&mut [f64]> {
        self.inner.joint_torque_sensor()
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.count = 0;
        let mut rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        let TapRows { r, bp, contact } = &mut *rows;
        for c in r.iter_mut().chain(bp.iter_mut()) {
            c.clear();
        }
        *contact = None;
    }
}

pub(crate) fn reaction_for(name: &str) -> PyResult<Reaction> {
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
/// `q1`: target of a smooth point-to-point move from `t0` (s) lasting `move_duration` (s)
/// (None: the core's move timing, `RobotRunSpec::default()`), or None to hold q0; `controller`: the core's `RobotControllerSpec` as a dict (or a
/// kind's name, the other fields at their defaults), see [`controller_spec`];
/// `impact`: (joint index from 0, peak torque N m, start s, width s), a smooth pulse.
/// `stream`: `(segment_len, callable)`, the callable receives the log in segments (a dict
/// of arrays, every signal) as the run goes, as the single joint's (see `long_run.rs`).
/// `integrator`: "rk4" (default), "semi-implicit" (or "euler") or "adaptive" (Dormand-Prince 5(4) with `rtol`,
/// `atol`; None: the core's defaults).
/// `observer_gain` (1/s) runs the momentum observer with `observer_threshold` (N m, one or
/// per joint; None: calibrated), `observer_band` ((low_hz, high_hz), the detector's
/// band-pass; None: none) and `reaction`; `observer_torque`: the observer's tau_J,
/// "deflection" (default: the measured deflection through the model's element) or
/// "sensor" (a joint-torque sensor: the plant's true spring torque). `disturbances`: (joint index from 0, a
/// disturbance spec dict, e.g. `{"kind": "wall", ...}`) on other joints than the impact's.
/// A streamed observer run hands the observer's columns on in every segment.
/// Returns (signals, signal names in order, error message or None, error class or None,
/// (end-stop hits, evaluations, accepted steps, rejected steps)).
#[pyfunction]
#[pyo3(signature = (urdf, joints, sigma, q0, controller, *, q1=None, t0=None, move_duration=None,
    model=None, duration=None, control_rate=None, physics_rate=None,
    integrator=None, spring_damping=0.0, impact=None, gravity=None,
    noise=None, log_every=1, control=None, stream=None, dissipation=None,
    controller_urdf=None, controller_joints=None, observer_gain=None, observer_threshold=None, observer_band=None, reaction="none",
    observer_torque="deflection", rtol=None, atol=None, disturbances=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_robot<'py>(
    py: Python<'py>,
    urdf: &str,
    joints: Vec<PyRef<'py, PyJoint>>,
    sigma: Vec<f64>,
    q0: Vec<f64>,
    controller: Bound<'py, PyAny>,
    q1: Option<Vec<f64>>,
    t0: Option<f64>,
    move_duration: Option<f64>,
    model: Option<&str>,
    duration: Option<f64>,
    control_rate: Option<f64>,
    physics_rate: Option<f64>,
    integrator: Option<&str>,
    spring_damping: f64,
    impact: Option<(usize, f64, f64, f64)>,
    gravity: Option<[f64; 3]>,
    noise: Option<Bound<'py, PyAny>>,
    log_every: usize,
    control: Option<PyRef<'py, RunControl>>,
    stream: Option<(usize, Py<PyAny>)>,
    dissipation: Option<Bound<'py, PyAny>>,
    controller_urdf: Option<&str>,
    controller_joints: Option<Vec<PyRef<'py, PyJoint>>>,
    observer_gain: Option<f64>,
    observer_threshold: Option<Thresholds>,
    observer_band: Option<(f64, f64)>,
    reaction: &str,
    observer_torque: &str,
    rtol: Option<f64>,
    atol: Option<f64>,
    disturbances: Option<Vec<(usize, Bound<'py, PyAny>)>>,
) -> PyResult<Outcome<'py>> {
    let spec = controller_spec(&controller)?;
    let reaction = reaction_for(reaction)?;
    let torque = TorqueSource::parse(observer_torque).ok_or_else(|| {
        parameter_error(
            "observer_torque",
            format!("observer_torque = {observer_torque:?} must be 'deflection' or 'sensor'"),
        )
    })?;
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
    let (t0, move_duration) = move_timing(t0, move_duration);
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
    scenario.disturbances = external_torques(n, impact, disturbances)?;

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
    config.integrator = crate::robot_plant::integrator(integrator, rtol, atol)?;

    let mut ctrl = spec
        .build(model_robot, &sigma, &q0, config.control_dt)
        .py()?;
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
        let (r, failure) = run_streamed(py, ctl, run, &mut data, &mut ctrl, stream, None);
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
    let threshold = match &observer_threshold {
        None => None,
        Some(Thresholds::One(t)) => Some(vec![*t; n]),
        Some(Thresholds::PerJoint(t)) => {
            per_joint("observer_threshold", t, n)?;
            Some(t.clone())
        }
    };
    for &t in threshold.iter().flatten() {
        if t.is_nan() || t <= 0.0 {
            return Err(parameter_error(
                "observer_threshold",
                format!("observer threshold = {t} N m must be > 0 (or auto)"),
            ));
        }
    }
    let band = observer_band.map(|(low_hz, high_hz)| BandPass { low_hz, high_hz });
    let settings = ObserverSettings {
        gain: vec![gain; n],
        threshold: threshold.clone().unwrap_or_else(|| vec![f64::INFINITY; n]),
        band,
        reaction,
    };
    let steps = config.validate().py()?.1 + 1;
    // a streamed run keeps the residual of one segment (the tap's), not the whole run's
    let capacity = if stream.is_some() { 0 } else { steps };
    let mut observed = ObservedController::new(model_robot, ctrl, &settings, capacity)
        .py()?
        .with_torque_source(torque);
    if threshold.is_none() {
        observed
            .calibrate(&robot, &mut data, &scenario, &config)
            .py()?;
    }
    let start = impact.map(|(_, _, t0, _)| t0);
    let Some((segment_len, _)) = stream.as_ref().map(|(k, f)| (*k, f)) else {
        let (r, failure) = run_streamed(py, ctl, run, &mut data, &mut observed, None, None);
        let r = finished(py, r, failure)?;
        let out = outcome(py, &r)?;
        return with_observer(
            py,
            out,
            &r,
            &observed,
            &scenario,
            config.log_every,
            start,
            None,
        );
    };
    let reserve = |m: usize| {
        (0..n)
            .map(|_| Vec::with_capacity(segment_len.max(1) + 1))
            .take(m)
            .collect::<Vec<Vec<f64>>>()
    };
    let rows = std::sync::Arc::new(std::sync::Mutex::new(TapRows {
        r: reserve(n),
        bp: reserve(if band.is_some() { n } else { 0 }),
        contact: None,
    }));
    let mut tap = ResidualTap {
        inner: &mut observed,
        every: config.log_every.max(1),
        count: 0,
        rows: rows.clone(),
    };
    let shared = Some((&*rows, band.is_some()));
    let (r, failure) = run_streamed(py, ctl, run, &mut data, &mut tap, stream, shared);
    drop(tap);
    let r = finished(py, r, failure)?;
    let out = outcome(py, &r)?;
    let (t, q, dq) = link_state(&r);
    let mut kept = rows.lock().unwrap_or_else(|e| e.into_inner());
    let cols = kept.take(&scenario, band.is_some(), (t, &q, &dq));
    let contact = kept.contact;
    drop(kept);
    let streamed = Some((cols, contact));
    with_observer(
        py,
        out,
        &r,
        &observed,
        &scenario,
        config.log_every,
        start,
        streamed,
    )
}

/// The external torque on each of `n` links of `simulate_robot`'s `impact` ((joint from 0,
/// peak N m, start s, width s): a smooth pulse) and `disturbances` ((joint from 0, a
/// disturbance's dict), one per joint at most, the impact's included).
pub(crate) fn external_torques<'py>(
    n: usize,
    impact: Option<(usize, f64, f64, f64)>,
    disturbances: Option<Vec<(usize, Bound<'py, PyAny>)>>,
) -> PyResult<Vec<ExternalTorque>> {
    let mut out = vec![ExternalTorque::None; n];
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
        out[joint] = ExternalTorque::Pulse {
            amplitude,
            t0: start,
            duration: width,
            shape: PulseShape::Smooth,
        };
    }
    for (joint, spec) in disturbances.unwrap_or_default() {
        if joint >= n || out[joint] != ExternalTorque::None {
            return Err(parameter_error(
                "disturbances",
                format!(
                    "disturbance on joint {}: valid are joints 1..{n}, one disturbance each \
                     (the impact's included)",
                    joint + 1
                ),
            ));
        }
        let d = crate::spec::parse::<DisturbanceSpec>(&spec, "disturbance")?;
        out[joint] = d.to_torque().py()?;
    }
    Ok(out)
}

/// The observer's thresholds from Python: one for every joint, or one per joint (N m).
#[derive(FromPyObject)]
pub enum Thresholds {
    /// One threshold for every joint.
    One(f64),
    /// One threshold per joint.
    PerJoint(Vec<f64>),
}

/// A run's result, marked interrupted on Ctrl-C; another failure is raised.
fn finished(
    py: Python<'_>,
    r: varistiff_core::Result<RobotResult>,
    failure: Option<PyErr>,
) -> PyResult<RobotResult> {
    let mut r = r.py()?;
    match failure {
        Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => r.interrupted = true,
        Some(e) => return Err(e),
        None => {}
    }
    Ok(r)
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

/// The robot controller spec of `obj`: a dict of the core's `RobotControllerSpec` (an
/// unknown key or kind is a `ParameterError` naming it and listing the valid ones), or a
/// kind's name with every other field at the core's default.
pub(crate) fn controller_spec(obj: &Bound<'_, PyAny>) -> PyResult<RobotControllerSpec> {
    if obj.is_instance_of::<pyo3::types::PyString>() {
        let kind = crate::spec::parse::<RobotControllerKind>(obj, "controller")?;
        return Ok(RobotControllerSpec::of_kind(kind));
    }
    crate::spec::parse(obj, "controller")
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
    tap: Option<(&std::sync::Mutex<TapRows>, bool)>,
) -> (varistiff_core::Result<RobotResult>, Option<PyErr>) {
    let (segment_len, callable) = match stream {
        Some((n, f)) => (Some(n.max(1)), Some(f)),
        None => (None, None),
    };
    let mut names = signal_names(run.robot.n());
    if let Some((_, band)) = tap {
        names.extend(observer_names(run.robot.n(), band));
    }
    let cancel = ctl.cancel_flag();
    let scenario = run.scenario;
    long_run::supervise(
        py,
        cancel,
        |tx| {
            let mut sink = |seg: &RobotResult| {
                let mut copy: Vec<Vec<f64>> = seg.signals().map(|(_, v)| v.to_vec()).collect();
                if let Some((rows, band)) = tap {
                    let (t, q, dq) = link_state(seg);
                    let mut rows = rows.lock().unwrap_or_else(|e| e.into_inner());
                    let cols = rows.take(scenario, band, (t, &q, &dq));
                    copy.extend(cols.into_iter().map(|(_, v)| v));
                }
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

type GainsOutcome = (Vec<Vec<Vec<f64>>>, Vec<f64>, Vec<f64>, Vec<bool>);

/// The gains the controller designs at rest at configuration `q` (static equilibrium)
/// and the damping ratios of the linearised coupled closed loop, sorted, continuous and
/// sampled at `control_rate` (Hz, > 0; default the core's) with the torque held.
/// `controller`: a scheduled kind's spec (dict or name, as `simulate_robot`'s; its
/// `sampling_aware`: the gains designed for that sampled loop). Returns ([Kp, Kd, Kt, Ks,
/// M, B, K, dg_dq] as n x n lists, damping, sampled damping, bounds_active per joint or
/// per mode in ascending modal frequency).
#[pyfunction]
#[pyo3(signature = (urdf, joints, sigma, q, controller, model=None, control_rate=None))]
pub fn robot_gains(
    urdf: &str,
    joints: Vec<PyRef<'_, PyJoint>>,
    sigma: Vec<f64>,
    q: Vec<f64>,
    controller: Bound<'_, PyAny>,
    model: Option<&str>,
    control_rate: Option<f64>,
) -> PyResult<GainsOutcome> {
    let spec = controller_spec(&controller)?;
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
    if !spec.kind.is_scheduled() {
        let valid: Vec<String> = RobotControllerKind::ALL
            .iter()
            .filter(|k| k.is_scheduled())
            .map(|k| crate::spec::to_py(controller.py(), k)?.extract())
            .collect::<PyResult<_>>()?;
        let name: String = crate::spec::to_py(controller.py(), &spec.kind)?.extract()?;
        return Err(parameter_error(
            "controller",
            format!(
                "controller = {name:?} has no gain design: valid are {}",
                valid.join(", ")
            ),
        ));
    }
    let mut c = spec.state_feedback(&robot, &sigma, &q, control_dt).py()?;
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

/// `t0` and `move_duration` (s), each defaulting to the core's robot move
/// (`RobotRunSpec::default()`, the single joint's step timing).
pub(crate) fn move_timing(t0: Option<f64>, move_duration: Option<f64>) -> (f64, f64) {
    let d = varistiff_core::spec::RobotRunSpec::default();
    (t0.unwrap_or(d.t0), move_duration.unwrap_or(d.move_duration))
}
