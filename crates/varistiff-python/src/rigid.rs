//! Python wrapper of the rigid-body dynamics (`varistiff_core::rigid`): a model with its
//! workspace, returning numpy arrays. Inputs are checked for length and finiteness here so
//! that Python gets a typed `ParameterError` rather than NaNs.
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use varistiff_core::rigid::{self, RigidBodyData, RigidBodyModel, UrdfError};

use crate::errors::{parameter_error, IntoPy};

/// Converts a core `UrdfError` to `varistiff.errors.UrdfError(message, element, problem, kind)`.
pub fn urdf_to_py(err: UrdfError) -> PyErr {
    Python::with_gil(|py| {
        let made = py
            .import("varistiff.errors")
            .and_then(|m| m.getattr("UrdfError"))
            .and_then(|c| c.call1((err.to_string(), err.element(), err.problem(), err.kind())));
        match made {
            Ok(obj) => PyErr::from_value(obj),
            Err(e) => e,
        }
    })
}

/// A vector argument: a float64 numpy array (read without the slow sequence protocol) or
/// any sequence of numbers.
#[derive(FromPyObject)]
pub enum Floats<'py> {
    Array(PyReadonlyArray1<'py, f64>),
    Seq(Vec<f64>),
}

impl Floats<'_> {
    fn into_vec(self) -> Vec<f64> {
        match self {
            Floats::Array(a) => a.as_array().to_vec(),
            Floats::Seq(v) => v,
        }
    }
}

/// A kinematic tree of revolute joints with its dynamics workspace.
#[pyclass(name = "RigidBody", module = "varistiff._core")]
#[derive(Clone)]
pub struct PyRigidBody {
    pub model: RigidBodyModel,
    data: RigidBodyData,
    urdf_path: Option<String>,
}

impl PyRigidBody {
    fn wrap(model: RigidBodyModel, urdf_path: Option<String>) -> Self {
        let data = RigidBodyData::new(&model);
        Self {
            model,
            data,
            urdf_path,
        }
    }

    fn check(&self, name: &str, v: &[f64]) -> PyResult<()> {
        let n = self.model.nv();
        if v.len() != n {
            return Err(parameter_error(
                name,
                format!("{name} has {} values; the robot has {n} joints", v.len()),
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(parameter_error(
                name,
                format!("{name} = {x} is not a finite number"),
            ));
        }
        Ok(())
    }

    /// The argument as a vector, checked for length and finiteness.
    fn vec(&self, name: &str, v: Floats<'_>) -> PyResult<Vec<f64>> {
        let v = v.into_vec();
        self.check(name, &v)?;
        Ok(v)
    }

    fn matrix<'py>(&self, py: Python<'py>, m: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.nv();
        PyArray1::from_vec(py, m).reshape([n, n])
    }
}

#[pymethods]
impl PyRigidBody {
    /// Reads a URDF file; raises `UrdfError` naming the link or joint at fault.
    #[staticmethod]
    fn from_urdf(path: std::path::PathBuf) -> PyResult<Self> {
        let model = RigidBodyModel::from_urdf_file(&path).map_err(urdf_to_py)?;
        Ok(Self::wrap(model, Some(path.display().to_string())))
    }

    /// Parses URDF text.
    #[staticmethod]
    fn from_urdf_str(xml: &str) -> PyResult<Self> {
        let model = RigidBodyModel::from_urdf_str(xml).map_err(urdf_to_py)?;
        Ok(Self::wrap(model, None))
    }

    /// One link about the y axis: mass m (kg), centre of mass l (m) below the axis at
    /// q = 0, inertia j_q (kg m^2) about the axis; g(q) = m g l sin q.
    #[staticmethod]
    fn single_link(name: &str, m: f64, l: f64, j_q: f64) -> PyResult<Self> {
        let model = RigidBodyModel::single_link(name, m, l, j_q).map_err(urdf_to_py)?;
        Ok(Self::wrap(model, None))
    }

    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of joints (degrees of freedom).
    #[getter]
    fn n(&self) -> usize {
        self.model.nv()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Path of the URDF file read, or None.
    #[getter]
    fn urdf_path(&self) -> Option<String> {
        self.urdf_path.clone()
    }

    /// Gravitational acceleration in the base frame (m/s^2).
    #[getter]
    fn gravity_vector(&self) -> [f64; 3] {
        self.model.gravity()
    }

    /// The same robot with another gravity vector (m/s^2, finite).
    fn with_gravity(&self, g: [f64; 3]) -> PyResult<Self> {
        self.check_gravity(&g)?;
        Ok(Self::wrap(
            self.model.with_gravity(g),
            self.urdf_path.clone(),
        ))
    }

    /// M(q) (kg m^2), n x n.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.vec("q", q)?;
        let n = self.model.nv();
        let mut m = vec![0.0; n * n];
        rigid::crba(&self.model, &mut self.data, &q, &mut m).py()?;
        self.matrix(py, m)
    }

    /// M ddq + C dq + g (N m).
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
        dq: Floats<'_>,
        ddq: Floats<'_>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.vec("q", q)?;
        let dq = self.vec("dq", dq)?;
        let ddq = self.vec("ddq", ddq)?;
        let mut tau = vec![0.0; self.model.nv()];
        rigid::rnea(&self.model, &mut self.data, &q, &dq, &ddq, &mut tau).py()?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// h = C(q, dq) dq + g(q) (N m).
    fn nonlinear_effects<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
        dq: Floats<'_>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.vec("q", q)?;
        let dq = self.vec("dq", dq)?;
        let mut h = vec![0.0; self.model.nv()];
        rigid::nonlinear_effects(&self.model, &mut self.data, &q, &dq, &mut h).py()?;
        Ok(PyArray1::from_vec(py, h))
    }

    /// g(q) = dV_grav/dq (N m).
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.vec("q", q)?;
        let mut g = vec![0.0; self.model.nv()];
        rigid::gravity_torque(&self.model, &mut self.data, &q, &mut g).py()?;
        Ok(PyArray1::from_vec(py, g))
    }

    /// dg/dq (N m/rad), n x n, exact.
    fn gravity_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.vec("q", q)?;
        let n = self.model.nv();
        let mut j = vec![0.0; n * n];
        rigid::gravity_jacobian(&self.model, &mut self.data, &q, &mut j).py()?;
        self.matrix(py, j)
    }

    /// Forward dynamics ddq (rad/s^2) of (M + diag(armature)) ddq + h = tau.
    #[pyo3(signature = (q, dq, tau, armature=None))]
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats<'_>,
        dq: Floats<'_>,
        tau: Floats<'_>,
        armature: Option<Floats<'_>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.vec("q", q)?;
        let dq = self.vec("dq", dq)?;
        let tau = self.vec("tau", tau)?;
        let arm = armature.map(Floats::into_vec).unwrap_or_default();
        if !arm.is_empty() {
            self.check("armature", &arm)?;
            if let Some(a) = arm.iter().find(|a| **a < 0.0) {
                return Err(parameter_error(
                    "armature",
                    format!("armature = {a} kg m^2 must be >= 0"),
                ));
            }
        }
        let mut ddq = vec![0.0; self.model.nv()];
        rigid::aba(&self.model, &mut self.data, &q, &dq, &tau, &arm, &mut ddq).py()?;
        Ok(PyArray1::from_vec(py, ddq))
    }

    /// 1/2 dq' M dq (J).
    fn kinetic_energy(&mut self, q: Floats<'_>, dq: Floats<'_>) -> PyResult<f64> {
        let q = self.vec("q", q)?;
        let dq = self.vec("dq", dq)?;
        rigid::kinetic_energy(&self.model, &mut self.data, &q, &dq).py()
    }

    /// Gravity potential sum m_i (-g . c_i) (J), zero at the base origin.
    fn potential_energy(&mut self, q: Floats<'_>) -> PyResult<f64> {
        let q = self.vec("q", q)?;
        rigid::potential_energy(&self.model, &mut self.data, &q).py()
    }

    fn __repr__(&self) -> String {
        format!(
            "RigidBody(name={:?}, n={}, joints={:?})",
            self.model.name(),
            self.model.nv(),
            self.model.joint_names()
        )
    }
}

impl PyRigidBody {
    fn check_gravity(&self, g: &[f64; 3]) -> PyResult<()> {
        if let Some(x) = g.iter().find(|x| !x.is_finite()) {
            return Err(parameter_error(
                "gravity",
                format!("gravity = {x} m/s^2 is not a finite number"),
            ));
        }
        Ok(())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRigidBody>()
}
