//! Python wrappers of the preset (inverse) functions of the core.
use pyo3::prelude::*;
use varistiff_core::preset;

use crate::elastic::PyElement;
use crate::errors::IntoPy;

/// (sigma, phi) giving torque `tau_d` (N m) at stiffness `k_d` (N m/rad).
#[pyfunction]
pub fn solve_preset(element: &PyElement, tau_d: f64, k_d: f64) -> PyResult<(f64, f64)> {
    let p = preset::solve_preset(&element.inner, tau_d, k_d).py()?;
    Ok((p.sigma, p.phi))
}

/// Feasible stiffness interval (k_min, k_max) at torque `tau`.
#[pyfunction]
pub fn stiffness_range_at_torque(element: &PyElement, tau: f64) -> PyResult<(f64, f64)> {
    preset::stiffness_range_at_torque(&element.inner, tau).py()
}

/// Deflection phi at which the element gives `tau` at preset `sigma`.
#[pyfunction]
pub fn deflection_for_torque(element: &PyElement, tau: f64, sigma: f64) -> PyResult<f64> {
    preset::deflection_for_torque(&element.inner, tau, sigma).py()
}

/// Torque interval the element gives at preset `sigma` within its deflection limit.
#[pyfunction]
pub fn torque_range_at_sigma(element: &PyElement, sigma: f64) -> PyResult<(f64, f64)> {
    preset::torque_range_at_sigma(&element.inner, sigma).py()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_preset, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness_range_at_torque, m)?)?;
    m.add_function(wrap_pyfunction!(deflection_for_torque, m)?)?;
    m.add_function(wrap_pyfunction!(torque_range_at_sigma, m)?)?;
    Ok(())
}
