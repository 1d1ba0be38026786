//! Python wrapper of `ElasticElement`: vectorised evaluation over flat numpy arrays.
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::elastic::{
    Bavs, CamProfile, CamRollerSpring, ElasticElement, LinearSpring, QuasiAntagonistic,
    SinhAntagonistic,
};

use crate::errors::IntoPy;

/// An elastic element (immutable, validated at construction).
#[pyclass(name = "Element", module = "varistiff._core", frozen)]
#[derive(Clone)]
pub struct PyElement {
    pub inner: ElasticElement,
}

#[pymethods]
impl PyElement {
    #[staticmethod]
    fn cam_roller_circular(
        k: f64,
        rho: f64,
        radius: f64,
        sigma_min: f64,
        sigma_max: f64,
        phi_max: f64,
    ) -> PyResult<Self> {
        let profile = CamProfile::circular_groove(rho, radius).py()?;
        let e = CamRollerSpring::new(k, profile, sigma_min, sigma_max, phi_max).py()?;
        Ok(Self {
            inner: ElasticElement::CamRoller(e),
        })
    }

    #[staticmethod]
    fn cam_roller_polynomial(
        k: f64,
        coeffs: [f64; 4],
        sigma_min: f64,
        sigma_max: f64,
        phi_max: f64,
    ) -> PyResult<Self> {
        let profile = CamProfile::polynomial(coeffs).py()?;
        let e = CamRollerSpring::new(k, profile, sigma_min, sigma_max, phi_max).py()?;
        Ok(Self {
            inner: ElasticElement::CamRoller(e),
        })
    }

    #[staticmethod]
    fn cam_roller_spline(
        k: f64,
        phi_samples: Vec<f64>,
        f_samples: Vec<f64>,
        sigma_min: f64,
        sigma_max: f64,
        phi_max: f64,
    ) -> PyResult<Self> {
        let profile = CamProfile::from_samples(&phi_samples, &f_samples).py()?;
        let e = CamRollerSpring::new(k, profile, sigma_min, sigma_max, phi_max).py()?;
        Ok(Self {
            inner: ElasticElement::CamRoller(e),
        })
    }

    #[staticmethod]
    fn sinh_antagonistic(k: f64, a: f64, sigma_max: f64, deflection_limit: f64) -> PyResult<Self> {
        let e = SinhAntagonistic::new(k, a, sigma_max, deflection_limit).py()?;
        Ok(Self {
            inner: ElasticElement::SinhAntagonistic(e),
        })
    }

    #[staticmethod]
    fn bavs(ka: f64, kb: f64, ke: f64, sigma_max: f64, deflection_limit: f64) -> PyResult<Self> {
        let e = Bavs::new(ka, kb, ke, sigma_max, deflection_limit).py()?;
        Ok(Self {
            inner: ElasticElement::Bavs(e),
        })
    }

    #[staticmethod]
    fn quasi_antagonistic(
        a: f64,
        b: f64,
        sigma_min: f64,
        sigma_max: f64,
        phi_max: f64,
    ) -> PyResult<Self> {
        let e = QuasiAntagonistic::new(a, b, sigma_min, sigma_max, phi_max).py()?;
        Ok(Self {
            inner: ElasticElement::QuasiAntagonistic(e),
        })
    }

    #[staticmethod]
    fn linear(k: f64, phi_max: f64) -> PyResult<Self> {
        Ok(Self {
            inner: ElasticElement::Linear(LinearSpring::new(k, phi_max).py()?),
        })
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

    /// The element's own parameters, by name.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kind", self.inner.kind())?;
        crate::element_params::fill(&self.inner, &d)?;
        Ok(d)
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
