//! Converts the dicts of `varistiff` (the typed Python configs' `to_dict`) into the core's
//! typed spec (`varistiff_core::spec`) and back. Conversion only: defaults, validation and
//! policy live in the core. An unknown key is a `ParameterError` naming it and the valid
//! ones; a missing key takes the core's default.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::{pythonize, Depythonizer};
use serde::de::DeserializeOwned;
use serde::Serialize;
use varistiff_core::spec::{
    AdjusterSpec, BoundsSpec, ControllerKind, ControllerSpec, DissipationSpec, DisturbanceSpec,
    GravitySpec, InitialSpec, NoiseSpec, PlantSpec, ReferenceSpec, RobotControllerKind,
    RobotControllerSpec, ScenarioSpec, SettingsSpec, SimSpec,
};

use crate::errors::parameter_error;

/// `obj` parsed as `T`; errors name the path of the offending key (e.g.
/// `controller.kpp`) and, for unknown keys, list the valid ones.
pub fn parse<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let mut de = Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        let mut parameter = if path == "." {
            what.to_string()
        } else {
            format!("{what}.{path}")
        };
        // Name the unknown or missing key itself, where the path stops at its parent.
        if let Some(key) = inner
            .strip_prefix("unknown field `")
            .or_else(|| inner.strip_prefix("missing field `"))
            .and_then(|r| r.split('`').next())
        {
            if !parameter.ends_with(&format!(".{key}")) {
                parameter = format!("{parameter}.{key}");
            }
        }
        parameter_error(&parameter, format!("{parameter}: {inner}"))
    })
}

/// `value` as Python objects (dicts, floats, strings, None).
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize(py, value).map_err(|e| parameter_error("spec", e.to_string()))
}

/// The spec of one simulation.
pub fn sim_spec(d: &Bound<'_, PyDict>) -> PyResult<SimSpec> {
    parse(d.as_any(), "spec")
}

/// Parses one section (`"spec"`, `"plant"`, `"scenario"`, `"config"`, `"controller"`,
/// `"reference"`, `"disturbance"`, `"initial"`, `"gravity"`, `"dissipation"`,
/// `"adjuster"`, `"noise"`, `"bounds"`, `"robot_controller"`) and returns it as the core holds it, every field filled in:
/// the echo that lets the tests check that each Python field reaches the core.
#[pyfunction]
pub fn parse_config<'py>(
    py: Python<'py>,
    section: &str,
    value: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    macro_rules! echo {
        ($t:ty) => {
            to_py(py, &parse::<$t>(value, section)?)
        };
    }
    match section {
        "spec" => echo!(SimSpec),
        "plant" => echo!(PlantSpec),
        "scenario" => echo!(ScenarioSpec),
        "config" => echo!(SettingsSpec),
        "controller" => echo!(ControllerSpec),
        "reference" => echo!(ReferenceSpec),
        "disturbance" => echo!(DisturbanceSpec),
        "initial" => echo!(InitialSpec),
        "gravity" => echo!(GravitySpec),
        "dissipation" => echo!(DissipationSpec),
        "adjuster" => echo!(AdjusterSpec),
        "noise" => echo!(NoiseSpec),
        "bounds" => echo!(BoundsSpec),
        "robot_controller" => echo!(RobotControllerSpec),
        s => Err(parameter_error(
            "section",
            format!(
                "section = {s:?} is unknown: spec, plant, scenario, config, controller, \
                 reference, disturbance, initial, gravity, dissipation, adjuster, noise, bounds, \
                 robot_controller"
            ),
        )),
    }
}

/// The core's defaults of every configuration, by section (and by kind for the tagged
/// ones): the single source of the Python configs' default values. The robot
/// controllers: `robot_controller` (the spec's defaults), `robot_controller_kinds` (every
/// kind's name) and `robot_controller_properties` (by name: `feedback`, whether it feeds
/// the measurement back; `scheduled`, the gains
/// designed every step, which takes `design` and `k_tot`; `structure`, "decentralised",
/// "modal" or None for a kind that is not the state feedback (12)).
#[pyfunction]
pub fn config_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("spec", to_py(py, &SimSpec::default())?)?;
    d.set_item("plant", to_py(py, &PlantSpec::default())?)?;
    d.set_item("scenario", to_py(py, &ScenarioSpec::default())?)?;
    d.set_item("config", to_py(py, &SettingsSpec::default())?)?;
    d.set_item("controller", to_py(py, &ControllerSpec::default())?)?;
    d.set_item("initial", to_py(py, &InitialSpec::default())?)?;
    d.set_item("gravity", to_py(py, &GravitySpec::default())?)?;
    d.set_item("dissipation", to_py(py, &DissipationSpec::default())?)?;
    d.set_item("noise", to_py(py, &NoiseSpec::default())?)?;
    d.set_item("bounds", to_py(py, &BoundsSpec::default())?)?;
    d.set_item("controller_kinds", to_py(py, &ControllerKind::ALL)?)?;
    d.set_item("reference", to_py(py, &ReferenceSpec::defaults())?)?;
    d.set_item("disturbance", to_py(py, &DisturbanceSpec::defaults())?)?;
    d.set_item("adjuster", to_py(py, &AdjusterSpec::defaults())?)?;
    d.set_item(
        "robot",
        to_py(py, &varistiff_core::spec::RobotRunSpec::default())?,
    )?;
    d.set_item(
        "robot_controller",
        to_py(py, &RobotControllerSpec::default())?,
    )?;
    d.set_item(
        "robot_controller_kinds",
        to_py(py, &RobotControllerKind::ALL)?,
    )?;
    let props = PyDict::new(py);
    for kind in RobotControllerKind::ALL {
        let p = PyDict::new(py);
        p.set_item("scheduled", kind.is_scheduled())?;
        p.set_item("feedback", kind.has_feedback())?;
        p.set_item(
            "structure",
            kind.structure().map(|s| match s {
                varistiff_core::robot::GainStructure::Decentralised => "decentralised",
                varistiff_core::robot::GainStructure::Modal => "modal",
            }),
        )?;
        props.set_item(to_py(py, &kind)?, p)?;
    }
    d.set_item("robot_controller_properties", props)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(parse_config, m)?)?;
    m.add_function(wrap_pyfunction!(config_defaults, m)?)?;
    Ok(())
}
