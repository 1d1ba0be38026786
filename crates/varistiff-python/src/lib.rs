//! PyO3 glue for varistiff-core: thin wrappers only, no physics here.
use pyo3::prelude::*;

mod elastic;
mod element_params;
mod errors;
mod joint;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<elastic::PyElement>()?;
    m.add_class::<joint::PyJoint>()?;
    Ok(())
}
