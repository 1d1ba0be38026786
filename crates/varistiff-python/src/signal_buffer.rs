//! Signals to numpy: one C-contiguous (signals x samples) float64 buffer, filled with one
//! memcpy per signal, and a dict of its rows as views. Python keeps the buffer
//! (`varistiff.results.signal_buffer`), so a DataFrame, an Arrow table or a CSV file are built from
//! it in bulk, never element by element.
use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The dict `{name: row view}` of one buffer holding `signals` (all of equal length) in
/// their order. A signal's own memory is freed as soon as it is copied, so the peak is the
/// buffer plus one signal.
pub fn signals_dict<'py, N, V>(
    py: Python<'py>,
    signals: impl ExactSizeIterator<Item = (N, V)>,
) -> PyResult<Bound<'py, PyDict>>
where
    N: pyo3::IntoPyObject<'py>,
    V: AsRef<[f64]>,
{
    let mut names = Vec::with_capacity(signals.len());
    let buffer = fill(
        py,
        signals.map(|(name, v)| {
            names.push(name);
            v
        }),
    )?;
    let d = PyDict::new(py);
    for (i, name) in names.into_iter().enumerate() {
        d.set_item(name, buffer.get_item(i)?)?;
    }
    Ok(d)
}

/// The one (signals x samples) buffer holding `signals` (all of equal length) in their
/// order, with no dict of views: the caller indexes its rows.
pub fn signals_buffer<'py, V: AsRef<[f64]>>(
    py: Python<'py>,
    signals: impl ExactSizeIterator<Item = V>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    fill(py, signals)
}

/// A new C-contiguous buffer, one row per signal, each signal freed once copied.
fn fill<'py, V: AsRef<[f64]>>(
    py: Python<'py>,
    signals: impl ExactSizeIterator<Item = V>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = signals.len();
    let mut signals = signals.peekable();
    let n = signals.peek().map_or(0, |v| v.as_ref().len());
    let buffer = PyArray2::<f64>::zeros(py, [rows, n], false);
    {
        let mut rw = buffer.readwrite();
        let flat = rw.as_slice_mut()?;
        for (i, values) in signals.enumerate() {
            let v = values.as_ref();
            if v.len() != n {
                return Err(crate::errors::parameter_error(
                    "signals",
                    format!("signal {i} has {} samples, expected {n}", v.len()),
                ));
            }
            flat[i * n..(i + 1) * n].copy_from_slice(v);
        } // each signal's Vec is dropped here, once copied
    }
    Ok(buffer)
}
