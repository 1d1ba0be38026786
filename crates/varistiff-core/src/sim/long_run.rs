//! What long runs need beside the step loop: a cancellation flag and a progress counter the
//! loop looks at every few milliseconds of work, log segments handed to a sink as the run
//! goes (so that memory stays bounded for any duration), and the size of the log buffer
//! before it is allocated (so that a too-long run is a typed error, never an abort).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::config::SimConfig;
use super::result::SimResult;
use crate::error::{Result, VsaError};
use crate::signals::N_SIGNALS;

/// Units of work between two looks at the [`RunHooks`]: a physics step counts 1, a
/// controller step [`CONTROL_STEP_WEIGHT`]. A look is a few instructions; between two looks
/// lie at most ~1-3 ms of work on one core: 4096 RK4 steps of ~2,100 instructions each (the
/// reduced VS-Joint, docs/performance.md), or 16 controller steps even when each runs the
/// bounded gain optimisation (~0.8 ms, LM with 3 starts).
pub const CHECK_EVERY_STEPS: u32 = 4096;

/// What one controller step counts towards [`CHECK_EVERY_STEPS`].
pub const CONTROL_STEP_WEIGHT: i64 = 256;

/// Hooks of a run: both optional, both shared with another thread (the caller's, or the
/// other workers of a batch).
#[derive(Clone, Copy, Debug, Default)]
pub struct RunHooks<'a> {
    /// When it reads `true`, the run stops at the next look; the result keeps every sample
    /// logged so far and has [`SimResult::interrupted`] set.
    pub cancel: Option<&'a AtomicBool>,
    /// Incremented by the number of control periods completed since the previous look
    /// (so that a batch can share one counter: it then counts the periods of all its runs).
    pub progress: Option<&'a AtomicUsize>,
}

impl RunHooks<'_> {
    /// Reports `done` completed periods (of which `reported` were reported before) and
    /// returns true when the run must stop.
    #[inline]
    pub(crate) fn look(&self, done: usize, reported: &mut usize) -> bool {
        if let Some(p) = self.progress {
            p.fetch_add(done - *reported, Ordering::Relaxed);
            *reported = done;
        }
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// A sink of log segments: the run hands it the buffer each time `segment_len` samples are
/// logged, then empties the buffer (its capacity is kept: no reallocation). The samples of
/// the last, incomplete segment stay in the returned result (`R`: [`SimResult`] for the
/// single joint, `robot::RobotResult` for a robot). The sink returns `false` to stop the
/// run (e.g. a write failed); the result is then `interrupted`.
pub struct LogStream<'a, R = SimResult> {
    /// Samples per segment (>= 1).
    pub segment_len: usize,
    /// Receives each full segment.
    pub sink: &'a mut dyn FnMut(&R) -> bool,
}

/// Number of logged samples of a run with `config` (validated first).
pub fn log_samples(config: &SimConfig) -> Result<usize> {
    let (_, n_periods) = config.validate()?;
    Ok(n_periods / config.log_every + 1)
}

/// Bytes of the log buffer of a run with `config`: samples x signals x 8 (one `f64` per
/// signal and sample; the Python layer takes these buffers over without a copy). With a
/// [`LogStream`] of `segment_len` samples the buffer holds at most one segment.
pub fn log_bytes(config: &SimConfig, segment_len: Option<usize>) -> Result<f64> {
    let n = log_samples(config)?;
    let n = segment_len.map_or(n, |s| n.min(s.max(1)));
    Ok(n as f64 * (N_SIGNALS * 8) as f64)
}

/// The error of a log buffer that could not be allocated; `bytes` is its size.
pub(crate) fn allocation_failed(bytes: f64) -> VsaError {
    VsaError::Invalid {
        name: "memory",
        value: bytes,
        valid: "the log buffer (bytes) could not be allocated: shorten the duration, log \
                fewer samples (log_every / log_rate) or stream the log to a file",
    }
}
