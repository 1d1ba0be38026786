//! Simulation results: named signals over time, kept even when a run stops early.

use crate::dynamics::State;
use core::fmt;

use crate::error::{Short, VsaError};
use crate::signals::{Signal, N_SIGNALS, SIGNAL_NAMES};

/// The outcome of one run. `error` is `Some` when the run stopped early (divergence or a
/// controller error); the signals then hold every sample logged before the stop.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    pub(crate) data: Vec<Vec<f64>>,
    /// Why the run stopped early, if it did.
    pub error: Option<VsaError>,
    /// Number of times the deflection entered the end stop.
    pub end_stop_hits: u32,
    /// The state at the last completed physics step.
    pub final_state: State,
    /// The time of `final_state` (s).
    pub final_time: f64,
    /// True when the run was stopped by its [`super::RunHooks::cancel`] flag or its
    /// [`super::LogStream`] sink before its end (the signals hold what was logged).
    pub interrupted: bool,
    /// Work done: plant evaluations, accepted and rejected steps.
    pub work: super::WorkCounters,
}

impl SimResult {
    pub(crate) fn with_capacity(n: usize) -> Self {
        Self {
            data: (0..N_SIGNALS).map(|_| Vec::with_capacity(n)).collect(),
            error: None,
            end_stop_hits: 0,
            final_state: State::default(),
            final_time: 0.0,
            interrupted: false,
            work: super::WorkCounters::default(),
        }
    }

    /// An empty result with room for `n` samples, or a typed error when that memory cannot
    /// be had (never the process abort of a failed `Vec::with_capacity`).
    pub(crate) fn try_with_capacity(n: usize) -> crate::error::Result<Self> {
        let mut r = Self::with_capacity(0);
        for v in &mut r.data {
            v.try_reserve_exact(n).map_err(|_| {
                super::long_run::allocation_failed(n as f64 * (N_SIGNALS * 8) as f64)
            })?;
        }
        Ok(r)
    }

    /// Empties the signals, keeping their capacity (after a segment was streamed).
    pub(crate) fn clear_signals(&mut self) {
        for v in &mut self.data {
            v.clear();
        }
    }

    /// The signal buffers in storage order (see [`SIGNAL_NAMES`]), without a copy.
    pub fn into_signals(self) -> Vec<Vec<f64>> {
        self.data
    }

    /// Pushes one sample (no allocation while within the reserved capacity).
    #[inline]
    pub(crate) fn push(&mut self, row: &[f64; N_SIGNALS]) {
        for (v, x) in self.data.iter_mut().zip(row) {
            v.push(*x);
        }
    }

    /// One signal.
    pub fn get(&self, s: Signal) -> &[f64] {
        &self.data[s as usize]
    }

    /// A signal by name (see [`SIGNAL_NAMES`]), or `None`.
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        SIGNAL_NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| self.data[i].as_slice())
    }

    /// Every signal with its name, in storage order.
    pub fn signals(&self) -> impl Iterator<Item = (&'static str, &[f64])> {
        SIGNAL_NAMES
            .iter()
            .zip(self.data.iter())
            .map(|(n, v)| (*n, v.as_slice()))
    }

    /// Number of logged samples.
    pub fn len(&self) -> usize {
        self.data[0].len()
    }

    /// True when nothing was logged.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when the run reached its end.
    pub fn completed(&self) -> bool {
        self.error.is_none() && !self.interrupted
    }

    /// The error's message, and for a divergence (`VsaError::Diverged`: a collapsed step,
    /// a non-finite state, a bound) the state it left with its time: `final_state` at
    /// `final_time`, the last good step (a collapse's own time; a bound is found at the
    /// end of the step after it).
    /// Built (and allocated) only here, when the failure is reported, never in the loop.
    pub fn failure_message(&self) -> Option<String> {
        let e = self.error.as_ref()?;
        Some(JointFailure::new(e, self.final_time, &self.final_state).to_string())
    }
}

/// An error, and for a divergence (`VsaError::Diverged`) the joint's state it left with its
/// time, as one line: the message of a failed run ([`SimResult::failure_message`]) and of a
/// failed stepped plant ([`super::JointStepper::failure`]). Formatting writes into the
/// caller's sink, so the C ABI writes it into its fixed buffer without allocating.
#[derive(Clone, Copy, Debug)]
pub struct JointFailure<'a> {
    error: &'a VsaError,
    time: f64,
    state: &'a State,
}

impl<'a> JointFailure<'a> {
    /// `error`, with `state` at `time` (s) named when it is a divergence.
    pub fn new(error: &'a VsaError, time: f64, state: &'a State) -> Self {
        Self { error, time, state }
    }
}

impl fmt::Display for JointFailure<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.error)?;
        if !matches!(self.error, VsaError::Diverged { .. }) {
            return Ok(());
        }
        let s = self.state;
        write!(
            f,
            "; state at t = {} s: theta = {} rad, q = {} rad, dtheta = {} rad/s, dq = {} rad/s",
            self.time,
            Short(s.theta),
            Short(s.q),
            Short(s.dtheta),
            Short(s.dq)
        )
    }
}
