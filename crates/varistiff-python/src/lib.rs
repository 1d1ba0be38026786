//! PyO3 glue for varistiff-core: thin wrappers only, no physics here.
use pyo3::prelude::*;

mod control;
mod controllers;
mod csv;
mod elastic;
mod errors;
mod joint;
mod long_run;
mod plant;
mod preset;
mod rigid;
mod robot;
mod robot_controller;
mod robot_plant;
mod signal_buffer;
mod sim;
mod spec;
mod vector_plant;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the observer's default K_O (1/s), for varistiff.Observer
    m.add(
        "OBSERVER_DEFAULT_GAIN",
        varistiff_core::observer::ObserverSettings::DEFAULT_GAIN,
    )?;
    m.add_class::<elastic::PyElement>()?;
    m.add_function(wrap_pyfunction!(elastic::element_kinds, m)?)?;
    m.add_class::<joint::PyJoint>()?;
    preset::register(m)?;
    control::register(m)?;
    sim::register(m)?;
    rigid::register(m)?;
    robot::register(m)?;
    robot_controller::register(m)?;
    plant::register(m)?;
    csv::register(m)?;
    Ok(())
}
