//! A robot stepped from Python: the core's `RobotStepper` (the robot simulator's
//! integrator, checks and sensor), built as `simulate_robot` builds its plant.
//! Conversion only.
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use varistiff_core::dynamics::{Dissipation, PlantParams};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{Robot, RobotScenario, RobotStepper};
use varistiff_core::sim::{Integrator, SimConfig, Tolerance};
use varistiff_core::spec::{DissipationSpec, IntegratorSpec, NoiseSpec};

use crate::errors::{parameter_error, to_py_with, IntoPy};
use crate::joint::PyJoint;
use crate::plant::steps_of;
use crate::robot::model_kind;

/// How to build one robot plant (the plant half of `simulate_robot`'s arguments).
pub(crate) struct RobotPlantArgs<'a, 'py> {
    pub urdf: &'a str,
    pub joints: &'a [PyRef<'py, PyJoint>],
    pub model: Option<&'a str>,
    pub gravity: Option<[f64; 3]>,
    pub physics_rate: Option<f64>,
    pub integrator: Option<&'a str>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub spring_damping: f64,
    pub dissipation: Option<&'a Bound<'py, PyAny>>,
    pub noise: Option<&'a Bound<'py, PyAny>>,
}

/// The robot and the run settings of `simulate_robot` for these arguments.
pub(crate) fn build(a: &RobotPlantArgs<'_, '_>) -> PyResult<(Robot, SimConfig)> {
    let mut rigid = RigidBodyModel::from_urdf_file(a.urdf).map_err(crate::rigid::urdf_to_py)?;
    if let Some(g) = a.gravity {
        rigid = rigid.with_gravity(g);
    }
    let n = rigid.nv();
    if a.joints.len() != n {
        return Err(parameter_error(
            "joints",
            format!(
                "joints has {} values: the robot has {n} joints",
                a.joints.len()
            ),
        ));
    }
    let dissipation = match a.dissipation {
        Some(d) => crate::spec::parse::<DissipationSpec>(d, "dissipation")?
            .to_dissipation()
            .py()?,
        None => Dissipation {
            d_phi: a.spring_damping,
            ..Dissipation::default()
        },
    };
    let params = PlantParams {
        dissipation,
        ..PlantParams::new(model_kind(a.model)?)
    };
    let robot = Robot::new(
        rigid,
        a.joints.iter().map(|j| j.inner.clone()).collect(),
        params,
    )
    .py()?;
    let mut config = SimConfig::default();
    if let Some(spec) = a.noise {
        config.noise = Some(crate::spec::parse::<NoiseSpec>(spec, "noise")?.to_noise());
    }
    if let Some(rate) = a.physics_rate {
        config.physics_dt = 1.0 / varistiff_core::error::positive("physics_rate", rate).py()?;
    }
    config.integrator = integrator(a.integrator, a.rtol, a.atol)?;
    Ok((robot, config))
}

/// The integrator named `name` (the core's names; None: the default) with the adaptive
/// pair's tolerances `rtol`, `atol` (None: the core's defaults), checked whatever the
/// integrator, as a spec's.
pub(crate) fn integrator(
    name: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Integrator> {
    let d = Tolerance::default();
    let tol = Tolerance {
        rtol: rtol.unwrap_or(d.rtol),
        atol: atol.unwrap_or(d.atol),
    };
    tol.validate().py()?;
    let spec = match name {
        None => IntegratorSpec::default(),
        Some(n) => IntegratorSpec::from_name(n).ok_or_else(|| {
            parameter_error(
                "integrator",
                format!(
                    "integrator = {n:?} is unknown: valid are {}",
                    IntegratorSpec::NAMES
                ),
            )
        })?,
    };
    Ok(spec.to_integrator(tol))
}

/// The initial state at rest at `q0` with adjusters at `sigma` (as `simulate_robot`'s).
pub(crate) fn initial(n: usize, q0: &[f64], sigma: &[f64]) -> PyResult<Vec<f64>> {
    for (name, v) in [("q0", q0), ("sigma", sigma)] {
        if v.len() != n {
            return Err(parameter_error(
                name,
                format!("{name} has {} values: the robot has {n} joints", v.len()),
            ));
        }
    }
    Ok(RobotScenario::hold(q0, sigma).initial)
}

/// A robot plant with its state (one thread at a time).
#[pyclass(module = "varistiff._core", name = "RobotPlant")]
pub struct PyRobotPlant {
    pub(crate) robot: Robot,
    pub(crate) inner: RobotStepper,
}

#[pymethods]
impl PyRobotPlant {
    /// The plant of `simulate_robot` for `urdf` with `joints`, at rest at `q0` (rad) with
    /// adjusters at `sigma`; `noise`, `dissipation`: the dicts of `SensorNoise`,
    /// `Dissipation`; `impact`, `disturbances`: the external torques on the links, as
    /// `simulate_robot`'s (an impact (joint from 0, peak N m, start s, width s), a list of
    /// (joint from 0, a disturbance's dict)).
    #[new]
    #[pyo3(signature = (urdf, joints, sigma, q0, *, model=None, gravity=None,
        physics_rate=None, integrator=None, rtol=None, atol=None, spring_damping=0.0,
        dissipation=None, noise=None, impact=None, disturbances=None))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        urdf: &str,
        joints: Vec<PyRef<'py, PyJoint>>,
        sigma: Vec<f64>,
        q0: Vec<f64>,
        model: Option<&str>,
        gravity: Option<[f64; 3]>,
        physics_rate: Option<f64>,
        integrator: Option<&str>,
        rtol: Option<f64>,
        atol: Option<f64>,
        spring_damping: f64,
        dissipation: Option<Bound<'py, PyAny>>,
        noise: Option<Bound<'py, PyAny>>,
        impact: Option<(usize, f64, f64, f64)>,
        disturbances: Option<Vec<(usize, Bound<'py, PyAny>)>>,
    ) -> PyResult<Self> {
        let (robot, config) = build(&RobotPlantArgs {
            urdf,
            joints: &joints,
            model,
            gravity,
            physics_rate,
            integrator,
            rtol,
            atol,
            spring_damping,
            dissipation: dissipation.as_ref(),
            noise: noise.as_ref(),
        })?;
        let y0 = initial(robot.n(), &q0, &sigma)?;
        let mut inner = RobotStepper::new(&robot, &y0, &config).py()?;
        let torques = crate::robot::external_torques(robot.n(), impact, disturbances)?;
        inner.set_disturbances(&robot, &torques).py()?;
        Ok(Self { robot, inner })
    }

    /// Number of joints.
    #[getter]
    fn n(&self) -> usize {
        self.robot.n()
    }

    /// Time (s).
    #[getter]
    fn t(&self) -> f64 {
        self.inner.time()
    }

    /// Physics step (s).
    #[getter]
    fn physics_dt(&self) -> f64 {
        self.inner.config().physics_dt
    }

    /// Back to t = 0 at `state` (`[theta, q, sigma, dtheta, dq, dsigma]` blocks, 6 n
    /// values; None: the initial state), noise re-seeded with `seed`.
    #[pyo3(signature = (state=None, seed=None))]
    fn reset(&mut self, state: Option<Vec<f64>>, seed: Option<u64>) -> PyResult<()> {
        self.inner.reset(&self.robot, state.as_deref(), seed).py()
    }

    /// The state blocks `[theta, q, sigma, dtheta, dq, dsigma]` (6 n values), then the
    /// dissipated energy and the input work (J).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.state())
    }

    /// What an ideal joint-torque sensor reads now (N m, one per joint): each spring's
    /// torque on its link, as `simulate_robot` feeds an observer with `torque="sensor"`.
    fn joint_torque<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.robot.n()];
        self.inner.joint_torques(&self.robot, &mut out).py()?;
        Ok(PyArray1::from_slice(py, &out))
    }

    /// `(t, [theta, q, sigma, dtheta, dq] blocks, 5 n values)` as the sensors measure now.
    fn measure<'py>(&mut self, py: Python<'py>) -> (f64, Bound<'py, PyArray1<f64>>) {
        let n = self.robot.n();
        let m = self.inner.measure(n);
        let out = PyArray1::<f64>::zeros(py, 5 * n, false);
        {
            // SAFETY: freshly created, not shared
            let dst = unsafe { out.as_slice_mut().expect("contiguous") };
            for (b, src) in [m.theta, m.q, m.sigma, m.dtheta, m.dq]
                .into_iter()
                .enumerate()
            {
                dst[b * n..(b + 1) * n].copy_from_slice(src);
            }
        }
        (m.t, out)
    }

    /// Holds the motor torques `tau_theta` (N m) and adjuster set-points `sigma_d` (one
    /// per joint) over `duration` (s, a whole number of physics steps). A divergence
    /// raises `SimulationError` (the state stays at the last good step).
    fn step(
        &mut self,
        py: Python<'_>,
        tau_theta: PyReadonlyArray1<'_, f64>,
        sigma_d: PyReadonlyArray1<'_, f64>,
        duration: f64,
    ) -> PyResult<()> {
        let steps = steps_of(duration, self.inner.config().physics_dt)?;
        let (tau, sd) = (tau_theta.as_slice()?, sigma_d.as_slice()?);
        let (robot, inner) = (&self.robot, &mut self.inner);
        let r = if steps * robot.n() > 1000 {
            py.allow_threads(|| inner.advance(robot, tau, sd, duration))
        } else {
            inner.advance(robot, tau, sd, duration)
        };
        r.map_err(|e| to_py_with(e, inner.failure(&e).to_string()))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobotPlant>()
}
