//! A controller written in Python (slow path). The built-in controllers are built by the
//! core from their typed spec (`varistiff_core::spec::ControllerSpec`).
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::{Command, Controller, Measurement, ReferenceSample, VsaError};

/// A controller written in Python: called each control step with dicts of the
/// measurement and the reference sample; returns the motor torque (N m) or a
/// (torque, sigma_d) pair. The slow, flexible path.
pub struct PyCallableController {
    pub callable: Py<PyAny>,
    pub sigma: f64,
    pub error: Option<PyErr>,
}

impl Controller for PyCallableController {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> varistiff_core::Result<Command> {
        let sigma = self.sigma;
        let res: PyResult<(f64, f64)> = Python::with_gil(|py| {
            let md = PyDict::new(py);
            md.set_item("t", m.t)?;
            md.set_item("theta", m.theta)?;
            md.set_item("dtheta", m.dtheta)?;
            md.set_item("q", m.q)?;
            md.set_item("dq", m.dq)?;
            md.set_item("sigma", m.sigma)?;
            md.set_item("dsigma", m.dsigma)?;
            let rd = PyDict::new(py);
            rd.set_item("q", r.q)?;
            rd.set_item("dq", r.dq)?;
            rd.set_item("ddq", r.ddq)?;
            rd.set_item("d3q", r.d3q)?;
            rd.set_item("d4q", r.d4q)?;
            let out = self.callable.bind(py).call1((md, rd))?;
            if let Ok(tau) = out.extract::<f64>() {
                Ok((tau, sigma))
            } else {
                out.extract::<(f64, f64)>()
            }
        });
        match res {
            Ok((tau, sigma_d)) if tau.is_finite() && sigma_d.is_finite() => Ok(Command {
                tau_theta: tau,
                sigma_d,
                theta_d: r.q,
                ..Command::default()
            }),
            Ok((tau, _)) => Err(VsaError::NonFinite {
                name: "controller output",
                value: tau,
            }),
            Err(e) => {
                self.error = Some(e);
                Err(VsaError::Invalid {
                    name: "controller",
                    value: m.t,
                    valid: "the Python controller raised an exception",
                })
            }
        }
    }
}
