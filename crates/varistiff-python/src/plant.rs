//! The single joint stepped from Python: the core's `JointStepper` (the simulator's
//! plant, integrator, checks and sensor) and the very controller `simulate` builds, both
//! from the spec dict of `varistiff.simulate`. Conversion only.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::delay::Delayed;
use varistiff_core::dynamics::State;
use varistiff_core::sim::{JointStepper, Reference};
use varistiff_core::spec::{AnyController, Prepared, SimSpec};
use varistiff_core::{Controller, Measurement, ReferenceSample};

use crate::errors::{parameter_error, to_py_with, IntoPy};
use crate::joint::PyJoint;
use crate::spec;

/// The typed spec of `d` and its runtime objects for `joint`.
pub(crate) fn prepare(joint: &PyJoint, d: &Bound<'_, PyDict>) -> PyResult<(SimSpec, Prepared)> {
    let s = spec::sim_spec(d)?;
    let p = s.prepare(&joint.inner).py()?;
    Ok((s, p))
}

/// The number of physics steps of `duration` (s): a whole number >= 1 of steps `h`.
pub(crate) fn steps_of(duration: f64, h: f64) -> PyResult<usize> {
    varistiff_core::sim::steps_of(duration, h).py()
}

/// `[theta, q, sigma, dtheta, dq, dsigma]` as a state.
pub(crate) fn state_of(s: [f64; 6]) -> State {
    State {
        theta: s[0],
        q: s[1],
        sigma: s[2],
        dtheta: s[3],
        dq: s[4],
        dsigma: s[5],
    }
}

/// A joint plant with its state (one thread at a time).
#[pyclass(module = "varistiff._core", name = "JointPlant")]
pub struct PyJointPlant {
    pub(crate) inner: JointStepper,
}

#[pymethods]
impl PyJointPlant {
    /// The plant of the spec `spec` (the dict `varistiff.simulate` hands the core: plant,
    /// scenario, config sections; the controller's section gives the initial preset).
    #[new]
    fn new(joint: &PyJoint, spec: &Bound<'_, PyDict>) -> PyResult<Self> {
        let (_, p) = prepare(joint, spec)?;
        Ok(Self {
            inner: JointStepper::new(p.plant, &p.scenario, &p.config).py()?,
        })
    }

    /// Back to t = 0 at `state` = `[theta, q, sigma, dtheta, dq, dsigma]` (None: the
    /// initial state), noise re-seeded with `seed` (None: the configured seed).
    #[pyo3(signature = (state=None, seed=None))]
    fn reset(&mut self, state: Option<[f64; 6]>, seed: Option<u64>) -> PyResult<()> {
        self.inner.reset(state.map(state_of), seed).py()
    }

    /// Time (s).
    #[getter]
    fn t(&self) -> f64 {
        self.inner.time()
    }

    /// Physics step (s).
    #[getter]
    fn physics_dt(&self) -> f64 {
        self.inner.physics_dt()
    }

    /// `(theta, q, sigma, dtheta, dq, dsigma)` (rad, rad/s, sigma's unit).
    fn state(&self) -> [f64; 6] {
        self.inner.state().to_array()
    }

    /// `(E_diss, W_in, end_stop_hits)`: dissipated energy and input work (J) since the
    /// reset, end-stop engagements.
    fn energies(&self) -> (f64, f64, u32) {
        let (e, w) = self.inner.energies();
        (e, w, self.inner.end_stop_hits())
    }

    /// `(t, theta, dtheta, q, dq, sigma, dsigma)` as the sensor measures them now.
    fn measure(&mut self) -> [f64; 7] {
        let m = self.inner.measure();
        [m.t, m.theta, m.dtheta, m.q, m.dq, m.sigma, m.dsigma]
    }

    /// Holds the motor torque `tau_theta` (N m) and the adjuster set-point `sigma_d` over
    /// `duration` (s, a whole number of physics steps). A divergence raises
    /// `SimulationError` (the state stays at the last good step).
    fn step(
        &mut self,
        py: Python<'_>,
        tau_theta: f64,
        sigma_d: f64,
        duration: f64,
    ) -> PyResult<()> {
        let n = steps_of(duration, self.inner.physics_dt())?;
        let r = if n > 1000 {
            let inner = &mut self.inner;
            py.allow_threads(|| inner.advance(tau_theta, sigma_d, duration))
        } else {
            self.inner.advance(tau_theta, sigma_d, duration)
        };
        r.map_err(|e| to_py_with(e, self.inner.failure(&e).to_string()))
    }
}

/// A joint controller: the one `simulate` builds from the same spec, with the scenario's
/// reference.
#[pyclass(module = "varistiff._core", name = "JointController")]
pub struct PyJointController {
    ctrl: Delayed<AnyController>,
    reference: Reference,
}

#[pymethods]
impl PyJointController {
    /// The controller of `spec` for `joint` (the plant), designed on `controller_joint`
    /// (default: `joint`), reset.
    #[new]
    #[pyo3(signature = (joint, spec, controller_joint=None))]
    fn new(
        joint: &PyJoint,
        spec: &Bound<'_, PyDict>,
        controller_joint: Option<&PyJoint>,
    ) -> PyResult<Self> {
        let (s, p) = prepare(joint, spec)?;
        let model = controller_joint.unwrap_or(joint);
        let mut ctrl = s.controller(&model.inner, &p.plant).py()?;
        ctrl.reset();
        Ok(Self {
            ctrl,
            reference: p.scenario.reference,
        })
    }

    /// Clears the controller's memory for a new run.
    fn reset(&mut self) {
        self.ctrl.reset();
    }

    /// The command for the period starting at the measurement `m` = `(t, theta, dtheta,
    /// q, dq, sigma, dsigma)`: the spec's reference sampled at t, or the held link angle
    /// `q_d` (rad) when given. Returns `(tau_theta, sigma_d, theta_d, tau_d, kp, kd, kt,
    /// ks, bounds_active)`.
    #[pyo3(signature = (m, q_d=None))]
    fn step(&mut self, m: [f64; 7], q_d: Option<f64>) -> PyResult<[f64; 9]> {
        let meas = Measurement {
            t: m[0],
            theta: m[1],
            dtheta: m[2],
            q: m[3],
            dq: m[4],
            sigma: m[5],
            dsigma: m[6],
        };
        let reference = match q_d {
            Some(q) if !q.is_finite() => {
                return Err(parameter_error(
                    "reference",
                    format!("reference = {q} must be finite"),
                ))
            }
            Some(q) => ReferenceSample {
                q,
                ..ReferenceSample::default()
            },
            None => self.reference.sample(meas.t),
        };
        let c = self.ctrl.step(&meas, &reference).py()?;
        for (name, v) in [
            ("command tau_theta", c.tau_theta),
            ("command sigma_d", c.sigma_d),
        ] {
            varistiff_core::error::finite(name, v).py()?;
        }
        let g = c.gains;
        Ok([
            c.tau_theta,
            c.sigma_d,
            c.theta_d,
            c.tau_d,
            g.kp,
            g.kd,
            g.kt,
            g.ks,
            if c.bounds_active { 1.0 } else { 0.0 },
        ])
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointPlant>()?;
    m.add_class::<PyJointController>()?;
    crate::robot_plant::register(m)?;
    crate::vector_plant::register(m)
}
