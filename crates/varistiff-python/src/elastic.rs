//! Python wrapper of `ElasticElement`: vectorised evaluation over flat numpy arrays.
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::elastic::{CamProfile, ElasticElement};
use varistiff_core::spec::{ElementSpec, CAM_PROFILES, ELEMENT_KINDS};

use crate::errors::IntoPy;

/// An elastic element (immutable, validated at construction).
#[pyclass(name = "Element", module = "varistiff._core", frozen)]
#[derive(Clone)]
pub struct PyElement {
    pub inner: ElasticElement,
}

#[pymethods]
impl PyElement {
    /// The element of a spec dict (`ElementSpec`: `kind` and that kind's parameters, a
    /// cam-roller's `profile` a dict with its own `kind`). A key error names its path
    /// (`element.profile.rho`); a parameter out of range is the core's typed error.
    #[staticmethod]
    fn from_spec(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s: ElementSpec = crate::spec::parse(spec, "element")?;
        Ok(Self {
            inner: s.build().py()?,
        })
    }

    /// The element's spec as a dict: `from_spec(spec())` is this element, bit for bit.
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::spec::to_py(py, &self.inner.spec())
    }

    /// A spline cam's knots (rad), lift values (m) and knot curvatures (m/rad^2), the
    /// spline's own pieces; None for any other element or profile.
    fn cam_spline(&self) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        match &self.inner {
            ElasticElement::CamRoller(c) => match c.profile() {
                CamProfile::Spline(s) => Some((
                    s.knots().to_vec(),
                    s.values().to_vec(),
                    s.curvatures().to_vec(),
                )),
                _ => None,
            },
            _ => None,
        }
    }

    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    #[getter]
    fn sigma_range(&self) -> (f64, f64) {
        self.inner.sigma_range()
    }

    #[getter]
    fn sigma_stiffest(&self) -> f64 {
        self.inner.sigma_stiffest()
    }

    fn phi_max(&self, sigma: f64) -> f64 {
        self.inner.phi_max(sigma)
    }

    #[getter]
    fn phi_max_overall(&self) -> f64 {
        self.inner.phi_max_overall()
    }

    fn sigma_from_fraction(&self, fraction: f64) -> PyResult<f64> {
        self.inner.sigma_from_fraction(fraction).py()
    }

    /// Evaluates at flat arrays phi, sigma of equal length (checked: every point must be in
    /// range). Returns a dict of arrays named like `ElasticEval`'s fields.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        phi: PyReadonlyArray1<'py, f64>,
        sigma: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let phi = phi.as_slice()?;
        let sigma = sigma.as_slice()?;
        if phi.len() != sigma.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "phi and sigma must have the same length",
            ));
        }
        let n = phi.len();
        let mut cols: [Vec<f64>; 8] = Default::default();
        for c in cols.iter_mut() {
            c.reserve_exact(n);
        }
        for (&p, &s) in phi.iter().zip(sigma) {
            let e = self.inner.checked_eval(p, s).py()?;
            for (c, v) in cols.iter_mut().zip([
                e.potential,
                e.tau,
                e.k_phi,
                e.dk_dphi,
                e.dtau_dsigma,
                e.dv_dsigma,
                e.j_r,
                e.dj_r_dphi,
            ]) {
                c.push(v);
            }
        }
        let d = PyDict::new(py);
        let names = [
            "potential",
            "tau",
            "k_phi",
            "dk_dphi",
            "dtau_dsigma",
            "dv_dsigma",
            "j_r",
            "dj_r_dphi",
        ];
        for (name, c) in names.iter().zip(cols) {
            d.set_item(*name, PyArray1::from_vec(py, c))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Element({})", self.inner.kind())
    }
}

/// The element kinds and cam profiles with their parameters (name, unit, valid range,
/// doc, shape) and each kind's default spec (the built-in joint's element):
/// `{"kinds": [...], "profiles": [...], "defaults": {kind: spec}}`.
#[pyfunction]
pub fn element_kinds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kinds", crate::spec::to_py(py, &ELEMENT_KINDS)?)?;
    d.set_item("profiles", crate::spec::to_py(py, &CAM_PROFILES)?)?;
    let defaults = PyDict::new(py);
    for k in ELEMENT_KINDS {
        let spec = ElementSpec::default_of(k.kind).py()?;
        defaults.set_item(k.kind, crate::spec::to_py(py, &spec)?)?;
    }
    d.set_item("defaults", defaults)?;
    Ok(d)
}
