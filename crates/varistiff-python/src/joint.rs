//! Python wrapper of `Joint`.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::{catalog, Inertias, Joint};

use crate::elastic::PyElement;
use crate::errors::IntoPy;

/// A joint: elastic element, inertias, motor torque limit (immutable).
#[pyclass(name = "Joint", module = "varistiff._core", frozen)]
#[derive(Clone)]
pub struct PyJoint {
    pub inner: Joint,
}

#[pymethods]
impl PyJoint {
    #[new]
    #[pyo3(signature = (element, j_theta, j_q, j_c=0.0, j_r=0.0, j_sigma=0.0, gear_ratio=100.0, tau_theta_max=f64::INFINITY, dtheta_max=varistiff_core::joint::DEFAULT_DTHETA_MAX, dsigma_max=varistiff_core::joint::DEFAULT_DSIGMA_MAX))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        element: &PyElement,
        j_theta: f64,
        j_q: f64,
        j_c: f64,
        j_r: f64,
        j_sigma: f64,
        gear_ratio: f64,
        tau_theta_max: f64,
        dtheta_max: f64,
        dsigma_max: f64,
    ) -> PyResult<Self> {
        let inertias = Inertias {
            j_theta,
            j_q,
            j_c,
            j_r,
            j_sigma,
            gear_ratio,
        };
        Ok(Self {
            inner: Joint::new(element.inner.clone(), inertias, tau_theta_max)
                .and_then(|j| j.with_speed_limits(dtheta_max, dsigma_max))
                .py()?,
        })
    }

    /// A built-in joint by name.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        match catalog::by_name(name) {
            Some(j) => Ok(Self { inner: j.py()? }),
            None => Err(crate::errors::parameter_error(
                "joint",
                format!(
                    "joint = {name:?} is unknown: valid names are {}",
                    catalog::JOINT_NAMES.join(", ")
                ),
            )),
        }
    }

    #[staticmethod]
    fn builtin_names() -> Vec<&'static str> {
        catalog::JOINT_NAMES.to_vec()
    }

    #[getter]
    fn element(&self) -> PyElement {
        PyElement {
            inner: self.inner.element().clone(),
        }
    }

    /// Inertias and limits under the paper's names.
    fn inertias<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.inner.inertias();
        let d = PyDict::new(py);
        d.set_item("J_theta", i.j_theta)?;
        d.set_item("J_q", i.j_q)?;
        d.set_item("J_c", i.j_c)?;
        d.set_item("J_r", i.j_r)?;
        d.set_item("J_sigma", i.j_sigma)?;
        d.set_item("gear_ratio", i.gear_ratio)?;
        d.set_item("tau_theta_max", self.inner.tau_theta_max())?;
        Ok(d)
    }

    /// The motor limits: tau_theta_max (N m), dtheta_max (rad/s), dsigma_max (sigma unit/s).
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("tau_theta_max", self.inner.tau_theta_max())?;
        d.set_item("dtheta_max", self.inner.dtheta_max())?;
        d.set_item("dsigma_max", self.inner.dsigma_max())?;
        Ok(d)
    }

    /// The armature a = J_phi J_theta / (J_theta + J_phi) (kg m^2) that the full model (4)
    /// adds to the link at deflection `phi` (rad) and adjuster `sigma` (the element's unit):
    /// theta's acceleration eliminated (docs/dynamics.md, "Full model (4), per joint").
    /// The MuJoCo exporter writes it as the joint's armature.
    fn deflection_armature(&self, phi: f64, sigma: f64) -> PyResult<f64> {
        use varistiff_core::dynamics::{Inputs, ModelKind, Plant, PlantParams, State};
        let plant = Plant::new(self.inner.clone(), PlantParams::new(ModelKind::Full)).py()?;
        let s = State {
            theta: phi,
            q: 0.0,
            sigma,
            dtheta: 0.0,
            dq: 0.0,
            dsigma: 0.0,
        };
        let rest = Inputs {
            tau_theta: 0.0,
            sigma_d: sigma,
            tau_ext: 0.0,
        };
        Ok(plant.momentum_form(&s, 0.0, &rest).py()?.armature)
    }
}
