//! Python wrappers of the simulator: one run, or a batch in parallel on all cores.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::dynamics::Plant;
use varistiff_core::sim::{BatchCase, Scenario, SimConfig};

use crate::controllers::{build_delayed, AnyController, PyCallableController};
use crate::errors::IntoPy;
use crate::joint::PyJoint;
use crate::long_run::{self, RunControl};
use crate::spec;
use varistiff_core::delay::Delayed;

type Outcome<'py> = (Bound<'py, PyDict>, Option<String>, Option<String>, u32);

struct Prepared {
    plant: Plant,
    scenario: Scenario,
    config: SimConfig,
    controller_spec_sigma: f64,
}

fn prepare(joint: &PyJoint, d: &Bound<'_, PyDict>) -> PyResult<(Prepared, f64)> {
    let plant_d = spec::sub(d, "plant")?.unwrap_or_else(|| PyDict::new(d.py()));
    let params = spec::plant_params(&plant_d)?;
    let plant = Plant::new(joint.inner.clone(), params).py()?;
    let ctrl = spec::sub(d, "controller")?.unwrap_or_else(|| PyDict::new(d.py()));
    let sigma = spec::f(&ctrl, "sigma", joint.inner.element().sigma_stiffest())?;
    let scen_d = spec::sub(d, "scenario")?.unwrap_or_else(|| PyDict::new(d.py()));
    let scenario = spec::scenario(&scen_d, sigma)?;
    let cfg_d = spec::sub(d, "config")?.unwrap_or_else(|| PyDict::new(d.py()));
    let config = spec::config(&cfg_d)?;
    let mgl = plant.gravity().scale();
    Ok((
        Prepared {
            plant,
            scenario,
            config,
            controller_spec_sigma: sigma,
        },
        mgl,
    ))
}

/// Runs one simulation. `spec` holds plant, scenario, config and controller dicts;
/// `controller_joint` is the controller's model (default: the plant's joint);
/// `py_controller` a Python callable used instead of the built-in controllers.
/// Returns (signals, error message or None, error class or None, end-stop hits).
/// `control`: a `RunControl` (cancel flag, progress); `stream`: `(segment_len, callable)`,
/// the callable receives the log in segments as the run goes (see `long_run.rs`).
#[pyfunction]
#[pyo3(signature = (joint, spec, controller_joint=None, py_controller=None, control=None, stream=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    joint: &PyJoint,
    spec: &Bound<'py, PyDict>,
    controller_joint: Option<&PyJoint>,
    py_controller: Option<Py<PyAny>>,
    control: Option<PyRef<'py, RunControl>>,
    stream: Option<(usize, Py<PyAny>)>,
) -> PyResult<Outcome<'py>> {
    let (p, mgl) = prepare(joint, spec)?;
    let ctrl_d = spec::sub(spec, "controller")?.unwrap_or_else(|| PyDict::new(py));
    let model = controller_joint.unwrap_or(joint);
    let mgl = spec::f(&ctrl_d, "mgl", mgl)?;
    if let Some(callable) = py_controller {
        let mut c = PyCallableController {
            callable,
            sigma: p.controller_spec_sigma,
            error: None,
        };
        let ctl = control.as_deref();
        let r = long_run::run_callable(py, &p.plant, &mut c, &p.scenario, &p.config, ctl)?;
        return long_run::outcome(py, r);
    }
    let mut c = build_delayed(&model.inner, mgl, &ctrl_d)?;
    let ctl = control.as_deref();
    let r = long_run::run(py, &p.plant, &mut c, &p.scenario, &p.config, ctl, stream)?;
    long_run::outcome(py, r)
}

/// Runs many simulations in parallel (rayon); `joints`, `specs` (and `controller_joints`)
/// have equal lengths. Results are identical to running them one by one.
#[pyfunction]
/// With Ctrl-C (or `control.cancel()`) every run stops and the outcomes come back with the
/// error class `SimulationInterrupted` on the runs that did not finish.
#[pyo3(signature = (joints, specs, controller_joints=None, control=None))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    joints: Vec<PyRef<'py, PyJoint>>,
    specs: Vec<Bound<'py, PyDict>>,
    controller_joints: Option<Vec<PyRef<'py, PyJoint>>>,
    control: Option<PyRef<'py, RunControl>>,
) -> PyResult<(Vec<Outcome<'py>>, bool)> {
    if joints.len() != specs.len()
        || controller_joints
            .as_ref()
            .is_some_and(|c| c.len() != joints.len())
    {
        return Err(crate::errors::parameter_error(
            "specs",
            "joints, specs and controller_joints must have equal lengths".into(),
        ));
    }
    let mut prepared: Vec<(Prepared, Delayed<AnyController>)> = Vec::with_capacity(joints.len());
    for (i, (j, d)) in joints.iter().zip(&specs).enumerate() {
        let (p, mgl) = prepare(j, d)?;
        let ctrl_d = spec::sub(d, "controller")?.unwrap_or_else(|| PyDict::new(py));
        let model: &PyJoint = match &controller_joints {
            Some(c) => &c[i],
            None => j,
        };
        let mgl = spec::f(&ctrl_d, "mgl", mgl)?;
        let c = build_delayed(&model.inner, mgl, &ctrl_d)?;
        prepared.push((p, c));
    }
    let cases: Vec<BatchCase<'_, Delayed<AnyController>>> = prepared
        .iter()
        .map(|(p, c)| BatchCase {
            plant: &p.plant,
            controller: c.clone(),
            scenario: &p.scenario,
            config: &p.config,
        })
        .collect();
    let (results, stopped) = long_run::run_batch(py, cases, control.as_deref())?;
    let outs: PyResult<Vec<Outcome<'py>>> = results
        .into_iter()
        .map(|r| long_run::outcome(py, r.py()?))
        .collect();
    Ok((outs?, stopped))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_class::<RunControl>()?;
    Ok(())
}
