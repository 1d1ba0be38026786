//! A robot controller stepped from Python, for a loop outside the library (another
//! simulator's plant, hardware): the very controllers `simulate_robot` runs, with the same
//! link reference sampled inside, so that the same measurements give the same torques.
//! Conversion only: the controllers are the core's.
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use varistiff_core::error::positive;
use varistiff_core::observer::{
    auto_threshold, BandPass, ObservedController, ObserverSettings, Reaction, ResidualStats,
    TorqueSource,
};
use varistiff_core::robot::{RobotCommand, RobotController, RobotMeasurement};
use varistiff_core::sim::{Reference, SimConfig};
use varistiff_core::ReferenceSample;

use crate::errors::{parameter_error, to_py};
use crate::joint::PyJoint;
use crate::robot::{controller_spec, reaction_for, robot_for};

/// The core factory's controller (its delay included).
type Delayed = Box<dyn RobotController + Send + Sync>;

/// The controller as `simulate_robot` wraps it: delayed, and watched by the momentum
/// observer when one is given.
enum Wrapped {
    Plain(Delayed),
    Observed(Box<ObservedController<Delayed>>),
}

impl Wrapped {
    fn get(&mut self) -> &mut dyn RobotController {
        match self {
            Wrapped::Plain(c) => c,
            Wrapped::Observed(c) => &mut **c,
        }
    }
    fn observed(&self) -> Option<&ObservedController<Delayed>> {
        match self {
            Wrapped::Plain(_) => None,
            Wrapped::Observed(c) => Some(c),
        }
    }
}

/// One robot controller with its reference and command buffers.
#[pyclass(module = "varistiff._core", name = "RobotController")]
pub struct PyRobotController {
    ctrl: Wrapped,
    /// The filtered residual's RMS and peak since the reset (with an observer), for the
    /// automatic threshold of a collision-free calibration run.
    stats: Option<ResidualStats>,
    references: Vec<Reference>,
    samples: Vec<ReferenceSample>,
    cmd: RobotCommand,
}

#[pymethods]
impl PyRobotController {
    /// The controller of `simulate_robot` (`controller`: the core's `RobotControllerSpec`
    /// as a dict, or a kind's name) for the robot of `urdf` with `joints`, presets `sigma`,
    /// start `q0` (rad); the reference moves from `q0` to `q1` (rad) along the C4 smooth
    /// step from `t0` (s) lasting `move_duration` (s) (None: the core's move timing), or holds `q0`. A sampling-aware
    /// spec designs the scheduled gains for the loop sampled at `control_rate` (Hz, > 0;
    /// default the core's), the rate the caller steps at; its `delay_steps` delay the
    /// torques as in `simulate_robot`.
    /// `observer_gain` (K_O, 1/s, > 0) runs the momentum observer on this robot model at
    /// every step, as `simulate_robot`'s, with `observer_threshold` (N m, > 0, one per
    /// joint; infinite: never), `observer_band` ((low_hz, high_hz) or None) and `reaction`
    /// ("none", "stiffness", "float", "retract"), applied from the step after a detection.
    #[new]
    #[pyo3(signature = (urdf, joints, sigma, q0, controller, *, q1=None, t0=None,
        move_duration=None, model=None, gravity=None, control_rate=None, observer_gain=None,
        observer_threshold=None, observer_band=None, reaction="none",
        observer_torque="deflection"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        urdf: &str,
        joints: Vec<PyRef<'_, PyJoint>>,
        sigma: Vec<f64>,
        q0: Vec<f64>,
        controller: Bound<'_, PyAny>,
        q1: Option<Vec<f64>>,
        t0: Option<f64>,
        move_duration: Option<f64>,
        model: Option<&str>,
        gravity: Option<[f64; 3]>,
        control_rate: Option<f64>,
        observer_gain: Option<f64>,
        observer_threshold: Option<Vec<f64>>,
        observer_band: Option<(f64, f64)>,
        reaction: &str,
        observer_torque: &str,
    ) -> PyResult<Self> {
        let spec = controller_spec(&controller)?;
        let torque = TorqueSource::parse(observer_torque).ok_or_else(|| {
            parameter_error(
                "observer_torque",
                format!("observer_torque = {observer_torque:?} must be 'deflection' or 'sensor'"),
            )
        })?;
        let reaction = reaction_for(reaction)?;
        let robot = robot_for(urdf, &joints, model, gravity, 0.0)?;
        let n = robot.n();
        for (name, v) in [("sigma", &sigma), ("q0", &q0)] {
            lengths(name, v.len(), n)?;
        }
        let (t0, move_duration) = crate::robot::move_timing(t0, move_duration);
        let references: Vec<Reference> = match &q1 {
            None => q0.iter().map(|&q| Reference::Hold { q }).collect(),
            Some(q1) => {
                lengths("q1", q1.len(), n)?;
                q0.iter()
                    .zip(q1)
                    .map(|(&a, &b)| Reference::SmoothStep {
                        q0: a,
                        q1: b,
                        t0,
                        duration: move_duration,
                    })
                    .collect()
            }
        };
        for r in &references {
            r.validate().map_err(to_py)?;
        }
        let control_dt = match control_rate {
            None => SimConfig::default().control_dt,
            Some(rate) => 1.0 / positive("control_rate", rate).map_err(to_py)?,
        };
        // delayed as simulate_robot's (with no delay too), so the torques are its own
        let delayed = spec.build(&robot, &sigma, &q0, control_dt).map_err(to_py)?;
        let mut ctrl = match observer_gain {
            None => {
                if reaction != Reaction::None {
                    return Err(parameter_error(
                        "reaction",
                        format!("reaction = {:?} needs an observer", reaction.name()),
                    ));
                }
                Wrapped::Plain(delayed)
            }
            Some(gain) => {
                let threshold = observer_threshold.ok_or_else(|| {
                    parameter_error(
                        "observer_threshold",
                        "a stepped observer needs its thresholds (N m, > 0, one per joint)"
                            .to_string(),
                    )
                })?;
                lengths("observer_threshold", threshold.len(), n)?;
                let settings = ObserverSettings {
                    gain: vec![gain; n],
                    threshold,
                    band: observer_band.map(|(low_hz, high_hz)| BandPass { low_hz, high_hz }),
                    reaction,
                };
                // no residual log: the caller reads the residual at every step
                let observed = ObservedController::new(&robot, delayed, &settings, 0)
                    .map_err(to_py)?
                    .with_torque_source(torque);
                Wrapped::Observed(Box::new(observed))
            }
        };
        ctrl.get().reset();
        Ok(Self {
            stats: ctrl.observed().map(|_| ResidualStats::new(n)),
            ctrl,
            references,
            samples: vec![ReferenceSample::default(); n],
            cmd: RobotCommand::zeros(n),
        })
    }

    /// Number of joints.
    #[getter]
    fn n(&self) -> usize {
        self.cmd.tau_theta.len()
    }

    /// The motor torques tau_theta (N m, one per joint) for the control period starting at
    /// `t` (s), from the measured motor positions `theta` (rad), link positions `q` (rad),
    /// adjusters `sigma`, motor and link velocities `dtheta`, `dq` (rad/s); the adjuster
    /// set-points of the same step are then in `sigma_d`. `q_d`: hold these link angles
    /// (rad) instead of the reference set at construction. `joint_torque`: the measured
    /// joint torques (N m, one per joint), required by and only for an observer built with
    /// `observer_torque="sensor"`.
    #[pyo3(signature = (t, theta, q, sigma, dtheta, dq, q_d=None, joint_torque=None))]
    #[allow(clippy::too_many_arguments)] // the measurement's five signals, as the core's
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        theta: PyReadonlyArray1<'py, f64>,
        q: PyReadonlyArray1<'py, f64>,
        sigma: PyReadonlyArray1<'py, f64>,
        dtheta: PyReadonlyArray1<'py, f64>,
        dq: PyReadonlyArray1<'py, f64>,
        q_d: Option<Vec<f64>>,
        joint_torque: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
        match (self.ctrl.get().joint_torque_sensor(), &joint_torque) {
            (Some(slot), Some(tau)) => {
                let tau = tau.as_slice()?;
                lengths("joint_torque", tau.len(), n)?;
                slot.copy_from_slice(tau);
            }
            (Some(_), None) => {
                return Err(parameter_error(
                    "joint_torque",
                    "the observer reads a joint-torque sensor (torque=\"sensor\"): give the \
                     measured joint torques (N m, one per joint)"
                        .to_string(),
                ))
            }
            (None, Some(_)) => {
                return Err(parameter_error(
                    "joint_torque",
                    "only an observer with torque=\"sensor\" reads measured joint torques"
                        .to_string(),
                ))
            }
            (None, None) => {}
        }
        let arrays = [
            ("theta", &theta),
            ("q", &q),
            ("sigma", &sigma),
            ("dtheta", &dtheta),
            ("dq", &dq),
        ];
        for (name, a) in arrays {
            lengths(name, a.as_slice()?.len(), n)?;
        }
        match &q_d {
            Some(q_d) => {
                lengths("q_d", q_d.len(), n)?;
                for (s, &q) in self.samples.iter_mut().zip(q_d) {
                    *s = ReferenceSample {
                        q,
                        ..ReferenceSample::default()
                    };
                }
            }
            None => {
                for (s, r) in self.samples.iter_mut().zip(&self.references) {
                    *s = r.sample(t);
                }
            }
        }
        let meas = RobotMeasurement {
            t,
            theta: theta.as_slice()?,
            dtheta: dtheta.as_slice()?,
            q: q.as_slice()?,
            dq: dq.as_slice()?,
            sigma: sigma.as_slice()?,
        };
        self.ctrl
            .get()
            .step(&meas, &self.samples, &mut self.cmd)
            .map_err(to_py)?;
        if let (Some(s), Some(o)) = (self.stats.as_mut(), self.ctrl.observed()) {
            s.add(o.detector().filtered());
        }
        Ok(PyArray1::from_slice(py, &self.cmd.tau_theta))
    }

    /// The adjuster set-points sigma_d of the last step.
    #[getter]
    fn sigma_d(&self) -> Vec<f64> {
        self.cmd.sigma_d.clone()
    }

    /// Clears the controller's memory (its scheduler's warm start, the delay line, the
    /// observer's integral, filters and detection) for a new run.
    fn reset(&mut self) {
        self.ctrl.get().reset();
        if let Some(s) = self.stats.as_mut() {
            s.clear();
        }
    }

    /// The automatic thresholds (N m, one per joint) by the core's rule, max(6 rms, 1.5
    /// peak, 0.05 N m) of the filtered residual over every step since the reset: step a
    /// collision-free calibration run (threshold infinite, reaction none), then use these
    /// for the same motion with contacts, as `simulate`'s "auto" and
    /// `vst_observer_auto_threshold` do. None without an observer.
    fn auto_threshold(&self) -> Option<Vec<f64>> {
        let stats = self.stats.as_ref()?;
        let mut t = vec![0.0; self.n()];
        auto_threshold(stats, &mut t);
        Some(t)
    }

    /// Whether the momentum observer runs.
    #[getter]
    fn has_observer(&self) -> bool {
        self.ctrl.observed().is_some()
    }

    /// The observer's residual r at the last step (N m, one per joint), None without one.
    #[getter]
    fn residual(&self) -> Option<Vec<f64>> {
        self.ctrl
            .observed()
            .map(|o| o.observer().residual().to_vec())
    }

    /// The residual after the band-pass at the last step (N m, one per joint; r itself
    /// without a band-pass), None without an observer.
    #[getter]
    fn residual_filtered(&self) -> Option<Vec<f64>> {
        self.ctrl
            .observed()
            .map(|o| o.detector().filtered().to_vec())
    }

    /// The spring torques tau_J the observer used at the last step (N m, one per joint).
    #[getter]
    fn spring_torque(&self) -> Option<Vec<f64>> {
        self.ctrl
            .observed()
            .map(|o| o.observer().spring_torque().to_vec())
    }

    /// The thresholds (N m, one per joint), None without an observer.
    #[getter]
    fn observer_threshold(&self) -> Option<Vec<f64>> {
        self.ctrl
            .observed()
            .map(|o| o.detector().threshold().to_vec())
    }

    /// The first detection since the reset: (t s, joint from 0, sign +1/-1, filtered
    /// residual N m), or None.
    #[getter]
    fn detection(&self) -> Option<(f64, usize, f64, f64)> {
        let d = self.ctrl.observed()?.detection()?;
        Some((d.t, d.joint, d.sign, d.residual))
    }

    /// The largest |filtered r_i| / threshold_i since the reset (0 without an observer).
    #[getter]
    fn peak_ratio(&self) -> f64 {
        self.ctrl
            .observed()
            .map_or(0.0, |o| o.detector().peak_ratio())
    }
}

fn lengths(name: &str, got: usize, n: usize) -> PyResult<()> {
    if got != n {
        return Err(parameter_error(
            name,
            format!("{name} has {got} values: the robot has {n} joints"),
        ));
    }
    Ok(())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobotController>()
}
