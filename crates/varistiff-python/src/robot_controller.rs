//! A robot controller stepped from Python, for a loop outside the library (another
//! simulator's plant, hardware): the very controllers `simulate_robot` runs, with the same
//! link reference sampled inside, so that the same measurements give the same torques.
//! Conversion only: the controllers are the core's.
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use varistiff_core::error::positive;
use varistiff_core::robot::{RobotCommand, RobotController, RobotDelayed, RobotMeasurement};
use varistiff_core::sim::{Reference, SimConfig};
use varistiff_core::ReferenceSample;

use crate::errors::{parameter_error, to_py};
use crate::joint::PyJoint;
use crate::robot::{controller_for, parse_design, robot_for, FeedbackOptions};

/// One robot controller with its reference and command buffers.
#[pyclass(module = "varistiff._core", name = "RobotController")]
pub struct PyRobotController {
    ctrl: Box<dyn RobotController + Send + Sync>,
    references: Vec<Reference>,
    samples: Vec<ReferenceSample>,
    cmd: RobotCommand,
}

#[pymethods]
impl PyRobotController {
    /// The controller `controller` of `simulate_robot` ("state-feedback", "modal",
    /// "fixed-gain", "pd", "none") for the robot of `urdf` with `joints`, presets `sigma`,
    /// start `q0` (rad) and the same options; the reference moves from `q0` to `q1` (rad)
    /// along the C4 smooth step from `t0` (s) lasting `move_duration` (s), or holds `q0`.
    /// `sampling_aware`: the scheduled gains designed for the loop sampled at
    /// `control_rate` (Hz, > 0; default the core's), the rate the caller steps at.
    /// `delay_steps`: the torques come out 0..16 steps late, as in `simulate_robot`.
    #[new]
    #[pyo3(signature = (urdf, joints, sigma, q0, controller, *, q1=None, t0=0.0,
        move_duration=1.0, kp=None, kd=None, model=None, gravity=None, feed_forward=None,
        k_tot=None, mech_ratio=None, gravity_compensation=None, design=None,
        control_rate=None, sampling_aware=false, delay_steps=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        urdf: &str,
        joints: Vec<PyRef<'_, PyJoint>>,
        sigma: Vec<f64>,
        q0: Vec<f64>,
        controller: &str,
        q1: Option<Vec<f64>>,
        t0: f64,
        move_duration: f64,
        kp: Option<Vec<f64>>,
        kd: Option<Vec<f64>>,
        model: Option<&str>,
        gravity: Option<[f64; 3]>,
        feed_forward: Option<&str>,
        k_tot: Option<Vec<f64>>,
        mech_ratio: Option<f64>,
        gravity_compensation: Option<&str>,
        design: Option<&str>,
        control_rate: Option<f64>,
        sampling_aware: bool,
        delay_steps: usize,
    ) -> PyResult<Self> {
        let robot = robot_for(urdf, &joints, model, gravity, 0.0)?;
        let n = robot.n();
        for (name, v) in [("sigma", &sigma), ("q0", &q0)] {
            lengths(name, v.len(), n)?;
        }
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
        let options = FeedbackOptions {
            feed_forward,
            gravity: gravity_compensation,
            total: k_tot.map(|k| (k, mech_ratio)),
            design: parse_design(design)?,
            control_period: match (sampling_aware, control_rate) {
                (false, _) => None,
                (true, None) => Some(SimConfig::default().control_dt),
                (true, Some(rate)) => Some(1.0 / positive("control_rate", rate).map_err(to_py)?),
            },
        };
        let ctrl = controller_for(&robot, controller, &sigma, &q0, (kp, kd), options)?;
        // wrapped as simulate_robot wraps it (with no delay too), so the torques are its own
        let mut ctrl = RobotDelayed::new(ctrl, n, delay_steps).map_err(to_py)?;
        ctrl.reset();
        Ok(Self {
            ctrl: Box::new(ctrl),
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
    /// (rad) instead of the reference set at construction.
    #[pyo3(signature = (t, theta, q, sigma, dtheta, dq, q_d=None))]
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
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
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
            .step(&meas, &self.samples, &mut self.cmd)
            .map_err(to_py)?;
        Ok(PyArray1::from_slice(py, &self.cmd.tau_theta))
    }

    /// The adjuster set-points sigma_d of the last step.
    #[getter]
    fn sigma_d(&self) -> Vec<f64> {
        self.cmd.sigma_d.clone()
    }

    /// Clears the controller's memory (its scheduler's warm start) for a new run.
    fn reset(&mut self) {
        self.ctrl.reset();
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
