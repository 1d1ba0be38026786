//! Long runs from Python: the core works on a scoped thread without the GIL while the
//! calling thread looks for signals (Ctrl-C) every few milliseconds and forwards streamed log
//! segments to a Python callable. A signal (or `RunControl.cancel()` from another Python
//! thread) sets the run's cancel flag; the core stops at its next look and the partial log
//! comes back marked interrupted.
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::dynamics::Plant;
use varistiff_core::sim::{self, BatchCase, LogStream, RunHooks, Scenario, SimConfig, SimResult};
use varistiff_core::{Controller, VsaError};

use crate::controllers::PyCallableController;
use crate::errors::to_py;

/// How often the calling thread looks for signals while the core works.
const POLL: Duration = Duration::from_millis(5);

/// Runs of at most this many physics steps (a few ms of work) run on the calling thread
/// without the GIL and without the supervising thread, whose spawn and polling were most
/// of a short run's cost; Ctrl-C is then seen when the run returns.
pub const INLINE_STEPS: usize = 20_000;

/// The error class reported for a run stopped by Ctrl-C or `RunControl.cancel()`.
pub const INTERRUPTED: &str = "SimulationInterrupted";

/// (signals, error message or None, error class or None, end-stop hits).
/// End-stop hits, then the work: plant evaluations, accepted and rejected steps.
pub type Counts = (u32, u64, u64, u64, f64);
pub type Outcome<'py> = (Bound<'py, PyDict>, Option<String>, Option<String>, Counts);

/// Shared state of a run (or a batch): a cancel flag and the count of control periods done.
/// Python reads `periods_done` for its progress bar and may `cancel()` from any thread.
#[pyclass(module = "varistiff._core", frozen)]
#[derive(Clone, Default)]
pub struct RunControl {
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicUsize>,
}

#[pymethods]
impl RunControl {
    #[new]
    fn new() -> Self {
        Self::default()
    }

    /// Asks the run to stop at its next look (within a few ms of work).
    fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// True once `cancel()` was called or a signal stopped the run.
    #[getter]
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Control periods completed so far (summed over the runs of a batch).
    #[getter]
    fn periods_done(&self) -> usize {
        self.progress.load(Ordering::Relaxed)
    }
}

impl RunControl {
    /// The cancel flag (set by a signal, `cancel()` or a failing consumer).
    pub(crate) fn cancel_flag(&self) -> &AtomicBool {
        &self.cancel
    }

    pub(crate) fn hooks(&self) -> RunHooks<'_> {
        RunHooks {
            cancel: Some(&self.cancel),
            progress: Some(&self.progress),
        }
    }
}

/// Runs `work` on a scoped thread while this thread, without the GIL, looks for signals
/// every `POLL` and hands each message `work` sends to `on_msg` (with the GIL). A signal
/// handler's exception or an `on_msg` error sets the cancel flag and is returned beside
/// `work`'s value.
pub(crate) fn supervise<T: Send, M: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce(std::sync::mpsc::SyncSender<M>) -> T + Send,
    mut on_msg: impl FnMut(Python<'_>, M) -> PyResult<()> + Send,
) -> (T, Option<PyErr>) {
    py.allow_threads(|| {
        std::thread::scope(|s| {
            // capacity 1: a slow consumer holds the worker back, so memory stays bounded
            let (tx, rx) = sync_channel::<M>(1);
            let worker = s.spawn(move || work(tx));
            let mut failure: Option<PyErr> = None;
            loop {
                let polled = match rx.recv_timeout(POLL) {
                    Ok(m) if failure.is_none() => Python::with_gil(|py| on_msg(py, m)),
                    Ok(_) => Ok(()), // already failing: drain, the worker is stopping
                    Err(RecvTimeoutError::Timeout) => Python::with_gil(|py| py.check_signals()),
                    Err(RecvTimeoutError::Disconnected) => break,
                };
                if let Err(e) = polled {
                    cancel.store(true, Ordering::Relaxed);
                    failure.get_or_insert(e);
                }
            }
            let value = match worker.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            };
            (value, failure)
        })
    })
}

/// Signals of a log segment, copied (the core reuses its buffer).
type Segment = Vec<Vec<f64>>;

/// One run of a built-in controller with Ctrl-C, `control` and an optional `stream`
/// (`(segment_len, callable)`: the callable receives each segment as a dict of arrays).
pub fn run<C: Controller + Send>(
    py: Python<'_>,
    plant: &Plant,
    controller: &mut C,
    scenario: &Scenario,
    config: &SimConfig,
    control: Option<&RunControl>,
    stream: Option<(usize, Py<PyAny>)>,
) -> PyResult<Finished> {
    let own = RunControl::default();
    let ctl = control.unwrap_or(&own);
    let hooks = ctl.hooks();
    let short = config
        .validate()
        .is_ok_and(|(n_sub, periods)| n_sub.saturating_mul(periods + 1) <= INLINE_STEPS);
    if stream.is_none() && short {
        let r = py.allow_threads(|| {
            sim::simulate_with(plant, controller, scenario, config, &hooks, None)
        });
        return finish(py, r.map_err(to_py)?, None);
    }
    let (segment_len, callable) = match stream {
        Some((n, f)) => (Some(n.max(1)), Some(f)),
        None => (None, None),
    };
    let (r, failure) = supervise(
        py,
        &ctl.cancel,
        |tx| {
            let cancel = &ctl.cancel;
            let mut sink = |seg: &SimResult| {
                let copy: Segment = seg.signals().map(|(_, v)| v.to_vec()).collect();
                tx.send(copy).is_ok() && !cancel.load(Ordering::Relaxed)
            };
            let stream = segment_len.map(|n| LogStream {
                segment_len: n,
                sink: &mut sink,
            });
            sim::simulate_with(plant, controller, scenario, config, &hooks, stream)
        },
        |py, seg: Segment| match &callable {
            Some(f) => f.bind(py).call1((signals_dict(py, seg)?,)).map(|_| ()),
            None => Ok(()),
        },
    );
    finish(py, r.map_err(to_py)?, failure)
}

/// One run of a Python-callable controller: it needs the GIL at every step, so it runs on
/// this thread; Ctrl-C raises inside the callable, and the partial log is kept.
pub fn run_callable(
    py: Python<'_>,
    plant: &Plant,
    controller: &mut PyCallableController,
    scenario: &Scenario,
    config: &SimConfig,
    control: Option<&RunControl>,
) -> PyResult<Finished> {
    let own = RunControl::default();
    let ctl = control.unwrap_or(&own);
    let r = sim::simulate_with(plant, controller, scenario, config, &ctl.hooks(), None);
    let r = r.map_err(to_py)?;
    finish(py, r, controller.error.take())
}

/// A batch with Ctrl-C and `control`; the results are in the order of `cases`.
/// The flag is true when Ctrl-C arrived (even if every run had finished by then).
pub fn run_batch<C: Controller + Send>(
    py: Python<'_>,
    cases: Vec<BatchCase<'_, C>>,
    control: Option<&RunControl>,
) -> PyResult<(Vec<Result<Finished, VsaError>>, bool)> {
    let own = RunControl::default();
    let ctl = control.unwrap_or(&own);
    let hooks = ctl.hooks();
    let (results, failure) = supervise(
        py,
        &ctl.cancel,
        |_tx: std::sync::mpsc::SyncSender<()>| sim::simulate_batch_with(cases, &hooks),
        |_, ()| Ok(()),
    );
    let stop = match failure {
        Some(e) if !e.is_instance_of::<PyKeyboardInterrupt>(py) => return Err(e),
        other => other.is_some(),
    };
    let finished = results
        .into_iter()
        .map(|r| {
            r.map(|result| Finished {
                interrupted: result.interrupted,
                result,
            })
        })
        .collect();
    Ok((finished, stop || ctl.cancelled()))
}

/// A run's result and whether it was stopped by a signal or `cancel()`.
pub struct Finished {
    pub result: SimResult,
    pub interrupted: bool,
}

fn finish(py: Python<'_>, result: SimResult, failure: Option<PyErr>) -> PyResult<Finished> {
    match failure {
        // Ctrl-C: the partial result goes back, marked; Python raises SimulationInterrupted
        Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => Ok(Finished {
            interrupted: true,
            result,
        }),
        Some(e) => Err(e), // a failing segment writer, or another signal handler's exception
        None => Ok(Finished {
            interrupted: result.interrupted,
            result,
        }),
    }
}

fn signals_dict(py: Python<'_>, signals: Vec<Vec<f64>>) -> PyResult<Bound<'_, PyDict>> {
    crate::signal_buffer::signals_dict(py, sim::SIGNAL_NAMES.iter().copied().zip(signals))
}

/// (the log as one (signals x samples) buffer, error message, error class, counts).
pub type BufferOutcome<'py> = (
    Bound<'py, numpy::PyArray2<f64>>,
    Option<String>,
    Option<String>,
    Counts,
);

/// The outcome of a finished run as [`outcome`] gives it, with the log as the buffer
/// itself (rows in the order of `SIGNAL_NAMES`) rather than a dict of its row views.
pub fn outcome_buffer(py: Python<'_>, f: Finished) -> PyResult<BufferOutcome<'_>> {
    let (msg, class, hits) = outcome_parts(py, &f)?;
    let buffer = crate::signal_buffer::signals_buffer(py, f.result.into_signals().into_iter())?;
    Ok((buffer, msg, class, hits))
}

/// The error message, error class and counts of a finished run.
fn outcome_parts(
    py: Python<'_>,
    f: &Finished,
) -> PyResult<(Option<String>, Option<String>, Counts)> {
    let r = &f.result;
    let hits = (
        r.end_stop_hits,
        r.work.evaluations,
        r.work.accepted,
        r.work.rejected,
        r.work.h_max,
    );
    let (msg, class) = match r.error {
        _ if f.interrupted => {
            let t = r.get(sim::Signal::T).last().copied().unwrap_or(0.0);
            (
                Some(format!(
                    "interrupted at t = {t} s (the partial log is kept)"
                )),
                Some(INTERRUPTED.to_string()),
            )
        }
        Some(e) => {
            let err = to_py(e);
            let class = err.get_type(py).name()?.to_string();
            (r.failure_message(), Some(class))
        }
        None => (None, None),
    };
    Ok((msg, class, hits))
}

/// The outcome tuple of a finished run; the log goes into one numpy buffer (a memcpy per
/// signal, each freed once copied), the dict holds row views of it.
pub fn outcome(py: Python<'_>, f: Finished) -> PyResult<Outcome<'_>> {
    let (msg, class, hits) = outcome_parts(py, &f)?;
    Ok((signals_dict(py, f.result.into_signals())?, msg, class, hits))
}
