//! Python wrappers of the simulator: one run, or a batch in parallel on all cores.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::types::PyTuple;
use varistiff_core::delay::Delayed;
use varistiff_core::signals::{ROBOT_JOINT_SIGNALS, ROBOT_TOTAL_SIGNALS, SIGNALS};
use varistiff_core::sim::{BatchCase, SIGNAL_NAMES};
use varistiff_core::spec::{AnyController, Prepared, SimSpec};

use crate::controllers::PyCallableController;
use crate::errors::IntoPy;
use crate::joint::PyJoint;
use crate::long_run::{self, RunControl};
use crate::spec;

type Outcome<'py> = long_run::Outcome<'py>;

/// The typed spec of `d` and its runtime objects for `joint`.
fn prepare(joint: &PyJoint, d: &Bound<'_, PyDict>) -> PyResult<(SimSpec, Prepared)> {
    let spec = spec::sim_spec(d)?;
    let prepared = spec.prepare(&joint.inner).py()?;
    Ok((spec, prepared))
}

/// A run's spec parsed once (`parse_spec`): `simulate` takes it instead of the dict, so a
/// caller running the same spec again skips the dict's conversion (most of a short run's
/// fixed cost in the glue). Immutable; the runtime objects are still built per run.
#[pyclass(module = "varistiff._core", frozen, name = "ParsedSpec")]
pub struct ParsedSpec {
    spec: SimSpec,
}

/// The spec dict `spec` (as `simulate` takes it) parsed into the core's typed spec; the
/// same errors as `simulate` gives for the dict.
#[pyfunction]
pub fn parse_spec(spec: &Bound<'_, PyDict>) -> PyResult<ParsedSpec> {
    Ok(ParsedSpec {
        spec: spec::sim_spec(spec)?,
    })
}

/// Runs one simulation. `spec` holds plant, scenario, config and controller dicts;
/// `controller_joint` is the controller's model (default: the plant's joint);
/// `py_controller` a Python callable used instead of the built-in controllers.
/// Returns (signals, error message or None, error class or None, (end-stop hits,
/// evaluations, accepted steps, rejected steps)).
/// `control`: a `RunControl` (cancel flag, progress); `stream`: `(segment_len, callable)`,
/// the callable receives the log in segments as the run goes (see `long_run.rs`).
/// `spec` may also be a `ParsedSpec` (`parse_spec`). `buffer=True`: the signals come back
/// as the one (signals x samples) float64 array, rows in the order of `SIGNAL_NAMES`,
/// instead of the dict of its row views (whose views cost more than the run of a 1 ms
/// simulation).
#[pyfunction]
#[pyo3(signature = (joint, spec, controller_joint=None, py_controller=None, control=None, stream=None, buffer=false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    joint: &PyJoint,
    spec: &Bound<'py, PyAny>,
    controller_joint: Option<&PyJoint>,
    py_controller: Option<Py<PyAny>>,
    control: Option<PyRef<'py, RunControl>>,
    stream: Option<(usize, Py<PyAny>)>,
    buffer: bool,
) -> PyResult<RunOutcome<'py>> {
    let parsed;
    let s: &SimSpec = match spec.downcast::<ParsedSpec>() {
        Ok(h) => &h.get().spec,
        Err(_) => {
            parsed = spec::sim_spec(spec.downcast::<PyDict>()?)?;
            &parsed
        }
    };
    let p = s.prepare(&joint.inner).py()?;
    let outcome = |r| -> PyResult<RunOutcome<'py>> {
        if buffer {
            long_run::outcome_buffer(py, r).map(RunOutcome::Buffer)
        } else {
            long_run::outcome(py, r).map(RunOutcome::Dict)
        }
    };
    let model = controller_joint.unwrap_or(joint);
    if let Some(callable) = py_controller {
        let mut c = PyCallableController {
            callable,
            sigma: p.sigma,
            error: None,
        };
        let ctl = control.as_deref();
        let r = long_run::run_callable(py, &p.plant, &mut c, &p.scenario, &p.config, ctl)?;
        return outcome(r);
    }
    let mut c = s.controller(&model.inner, &p.plant).py()?;
    let ctl = control.as_deref();
    let r = long_run::run(py, &p.plant, &mut c, &p.scenario, &p.config, ctl, stream)?;
    outcome(r)
}

/// `simulate`'s outcome: the signals as a dict of row views, or as the buffer.
#[derive(pyo3::IntoPyObject)]
pub enum RunOutcome<'py> {
    Dict(Outcome<'py>),
    Buffer(long_run::BufferOutcome<'py>),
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
        let (s, p) = prepare(j, d)?;
        let model: &PyJoint = match &controller_joints {
            Some(c) => &c[i],
            None => j,
        };
        let c = s.controller(&model.inner, &p.plant).py()?;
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

/// Checks the adaptive integrator's tolerances (rtol, atol) against the core's ranges:
/// a `ParameterError` naming the value and the range, else None.
#[pyfunction]
pub fn check_tolerance(rtol: f64, atol: f64) -> PyResult<()> {
    varistiff_core::sim::Tolerance { rtol, atol }
        .validate()
        .py()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check_tolerance, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(parse_spec, m)?)?;
    m.add_class::<ParsedSpec>()?;
    // physics steps up to which a run runs on the calling thread (long_run.rs)
    m.add("INLINE_STEPS", long_run::INLINE_STEPS)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    // the core's signal table (varistiff_core::signals): names, and (name, unit,
    // description) per signal; a robot's per-joint and whole-robot lists
    let py = m.py();
    m.add("SIGNAL_NAMES", PyTuple::new(py, SIGNAL_NAMES)?)?;
    let info = SIGNALS.iter().map(|s| (s.name, s.unit, s.description));
    m.add("SIGNALS", PyTuple::new(py, info)?)?;
    m.add(
        "ROBOT_JOINT_SIGNALS",
        PyTuple::new(py, ROBOT_JOINT_SIGNALS)?,
    )?;
    m.add(
        "ROBOT_TOTAL_SIGNALS",
        PyTuple::new(py, ROBOT_TOTAL_SIGNALS)?,
    )?;
    spec::register(m)?;
    m.add_class::<RunControl>()?;
    Ok(())
}
