//! Maps the core's `VsaError` onto the typed Python exceptions of `varistiff.errors`,
//! carrying the parameter name, value and valid range as attributes.
use pyo3::prelude::*;
use varistiff_core::VsaError;

/// Builds an exception of class `class` (a name in `varistiff.errors`).
pub fn raise(
    class: &str,
    msg: String,
    parameter: Option<&str>,
    value: Option<f64>,
    lo: Option<f64>,
    hi: Option<f64>,
) -> PyErr {
    Python::with_gil(|py| {
        let made = py
            .import("varistiff.errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.call1((msg.clone(), parameter, value, lo, hi)));
        match made {
            Ok(obj) => PyErr::from_value(obj),
            Err(e) => e,
        }
    })
}

/// A `ParameterError` about `parameter`.
pub fn parameter_error(parameter: &str, msg: String) -> PyErr {
    raise("ParameterError", msg, Some(parameter), None, None, None)
}

/// Converts a core error to the matching Python exception.
pub fn to_py(err: VsaError) -> PyErr {
    to_py_with(err, err.to_string())
}

/// Converts a core error to the matching Python exception with the message `msg` (e.g. a
/// stepper's failure, with the state it stopped at).
pub fn to_py_with(err: VsaError, msg: String) -> PyErr {
    let (value, lo, hi): (Option<f64>, Option<f64>, Option<f64>) = match err {
        VsaError::NonFinite { value, .. } => (Some(value), None, None),
        VsaError::OutOfRange {
            value, min, max, ..
        } => (Some(value), Some(min), Some(max)),
        VsaError::NotPositive { value, .. } => (Some(value), Some(0.0), None),
        VsaError::Invalid { value, .. } => (Some(value), None, None),
        VsaError::InfeasibleStiffness {
            stiffness,
            k_min,
            k_max,
            ..
        } => (Some(stiffness), Some(k_min), Some(k_max)),
        VsaError::InfeasibleTorque {
            torque,
            tau_min,
            tau_max,
        } => (Some(torque), Some(tau_min), Some(tau_max)),
        VsaError::NoConvergence { residual, .. } => (Some(residual), None, None),
        VsaError::Diverged { value, .. } => (Some(value), None, None),
    };
    let class = match err {
        VsaError::InfeasibleStiffness { .. } | VsaError::InfeasibleTorque { .. } => {
            "InfeasibleError"
        }
        VsaError::NoConvergence { .. } => "ConvergenceError",
        VsaError::Diverged { .. } => "SimulationError",
        VsaError::Invalid { name: "memory", .. } => "ResourceError",
        _ => "ParameterError",
    };
    raise(class, msg, Some(err.parameter()), value, lo, hi)
}

/// Extension to turn a core `Result` into a `PyResult`.
pub trait IntoPy<T> {
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, VsaError> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
