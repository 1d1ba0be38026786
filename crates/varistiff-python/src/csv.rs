//! Bulk CSV writer of a signal buffer: numbers in their shortest exact form (ryu), so a
//! float read back with a correctly rounding parser (Python's `float`, `numpy.loadtxt`,
//! `pandas.read_csv` of pandas 3) is bit-identical. Non-finite values are
//! `nan`, `inf`, `-inf` (as Python writes them). No Python object per number.
use std::fs::OpenOptions;
use std::io::Write;
use std::path::PathBuf;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

use crate::errors::parameter_error;

/// Rows of the file formatted before each write.
const BLOCK: usize = 4096;

/// Appends one number to `out`.
#[inline]
fn push_number(out: &mut Vec<u8>, fmt: &mut ryu::Buffer, x: f64) {
    if x.is_finite() {
        out.extend_from_slice(fmt.format_finite(x).as_bytes());
    } else if x.is_nan() {
        out.extend_from_slice(b"nan");
    } else if x > 0.0 {
        out.extend_from_slice(b"inf");
    } else {
        out.extend_from_slice(b"-inf");
    }
}

/// Writes columns `rows` of `buffer` (signals x samples, C-contiguous float64), one line per
/// sample, after `header` (a line, when given). `append` adds to an existing file.
/// Returns the number of samples written. Ctrl-C is looked for after every block.
#[pyfunction]
#[pyo3(signature = (path, buffer, rows, header=None, append=false))]
pub fn write_csv(
    py: Python<'_>,
    path: PathBuf,
    buffer: PyReadonlyArray2<'_, f64>,
    rows: Vec<usize>,
    header: Option<&str>,
    append: bool,
) -> PyResult<usize> {
    let [n_signals, n] = [buffer.shape()[0], buffer.shape()[1]];
    let flat = buffer
        .as_slice()
        .map_err(|_| parameter_error("buffer", "the signal buffer must be C-contiguous".into()))?;
    if let Some(&bad) = rows.iter().find(|&&r| r >= n_signals) {
        return Err(parameter_error(
            "rows",
            format!("row {bad} does not exist: the buffer has {n_signals} signals"),
        ));
    }
    let io = |e: std::io::Error| PyOSError::new_err(format!("{}: {e}", path.display()));
    let mut file = OpenOptions::new()
        .write(true)
        .create(true)
        .append(append)
        .truncate(!append)
        .open(&path)
        .map_err(io)?;
    let mut out: Vec<u8> = Vec::with_capacity(BLOCK * rows.len() * 24);
    if let Some(h) = header {
        out.extend_from_slice(h.as_bytes());
        out.push(b'\n');
    }
    let mut fmt = ryu::Buffer::new();
    for start in (0..n).step_by(BLOCK) {
        for k in start..(start + BLOCK).min(n) {
            for (j, &r) in rows.iter().enumerate() {
                if j > 0 {
                    out.push(b',');
                }
                push_number(&mut out, &mut fmt, flat[r * n + k]);
            }
            out.push(b'\n');
        }
        file.write_all(&out).map_err(io)?;
        out.clear();
        py.check_signals()?; // a long file stays interruptible, as numpy.savetxt was
    }
    file.write_all(&out).map_err(io)?;
    Ok(n)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(write_csv, m)?)?;
    Ok(())
}
