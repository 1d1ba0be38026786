//! The robot simulation's result: named per-joint signals over time.

use crate::error::{Result, Short, VsaError};
pub use crate::signals::{ROBOT_JOINT_SIGNALS, ROBOT_TOTAL_SIGNALS};

/// The outcome of one robot run. `error` is `Some` when the run stopped early; the signals
/// then hold every sample logged before the stop.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotResult {
    names: Vec<String>,
    pub(super) data: Vec<Vec<f64>>,
    /// Why the run stopped early, if it did.
    pub error: Option<VsaError>,
    /// Number of times a deflection entered its end stop (all joints).
    pub end_stop_hits: u32,
    /// True when the run was stopped by its `RunHooks::cancel` flag; the signals hold
    /// every sample logged before the stop.
    pub interrupted: bool,
    /// The stacked state `[theta, q, sigma, dtheta, dq, dsigma, E_diss, W_in]` at the last
    /// completed physics step.
    pub final_state: Vec<f64>,
    /// The time of `final_state` (s).
    pub final_time: f64,
    /// Work done: plant evaluations, accepted and rejected steps.
    pub work: crate::sim::WorkCounters,
}

/// The signal names for `n` joints: `t`, then `theta_1 ... q_d_1`, ..., then the totals.
pub fn signal_names(n: usize) -> Vec<String> {
    let mut names = vec!["t".to_string()];
    for i in 1..=n {
        names.extend(ROBOT_JOINT_SIGNALS.iter().map(|s| format!("{s}_{i}")));
    }
    names.extend(ROBOT_TOTAL_SIGNALS.iter().map(|s| s.to_string()));
    names
}

impl RobotResult {
    /// Reserves `samples` rows for `n` joints; an allocation that cannot be made is a
    /// `VsaError::Invalid` naming "duration", never an abort.
    pub(super) fn with_capacity(n: usize, samples: usize) -> Result<Self> {
        let names = signal_names(n);
        let mut data = Vec::with_capacity(names.len());
        for _ in 0..names.len() {
            let mut v: Vec<f64> = Vec::new();
            v.try_reserve_exact(samples)
                .map_err(|_| VsaError::Invalid {
                    name: "duration",
                    value: samples as f64,
                    valid: "the log does not fit in memory: shorten the run or log less often",
                })?;
            data.push(v);
        }
        Ok(Self {
            names,
            data,
            error: None,
            end_stop_hits: 0,
            interrupted: false,
            final_state: Vec::new(),
            final_time: 0.0,
            work: crate::sim::WorkCounters::default(),
        })
    }

    /// Empties the signals, keeping their capacity (after a segment was streamed).
    pub(super) fn clear_signals(&mut self) {
        for v in &mut self.data {
            v.clear();
        }
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        (self.names.len() - 1 - ROBOT_TOTAL_SIGNALS.len()) / ROBOT_JOINT_SIGNALS.len()
    }
    /// Signal names in storage order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// A signal by name, or `None`.
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.data[i].as_slice())
    }
    /// Every signal with its name, in storage order.
    pub fn signals(&self) -> impl Iterator<Item = (&str, &[f64])> {
        self.names
            .iter()
            .zip(self.data.iter())
            .map(|(n, v)| (n.as_str(), v.as_slice()))
    }
    /// Number of logged samples.
    pub fn len(&self) -> usize {
        self.data[0].len()
    }
    /// True when nothing was logged.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// True when the run reached its end (no error, not interrupted).
    pub fn completed(&self) -> bool {
        self.error.is_none() && !self.interrupted
    }

    /// The error's message, and for a divergence (`VsaError::Diverged`: a collapsed step,
    /// a non-finite state, a bound) the state it left, per joint, with its time:
    /// `final_state` at `final_time`, the adaptive integrator's last good step (a
    /// collapse's own time), or the fixed-step state that failed the bound check.
    /// Built (and allocated) only here, when the failure is reported, never in the loop.
    pub fn failure_message(&self) -> Option<String> {
        let e = self.error.as_ref()?;
        Some(RobotFailure::new(e, self.final_time, &self.final_state, self.n()).to_string())
    }
}

/// An error, and for a divergence (`VsaError::Diverged`) the robot's state it left, per
/// joint, with its time, as one line: the message of a failed run
/// ([`RobotResult::failure_message`]) and of a failed stepped plant
/// ([`super::RobotStepper::failure`]). Formatting writes into the caller's sink (no
/// allocation, for the C ABI's fixed buffer).
#[derive(Clone, Copy, Debug)]
pub struct RobotFailure<'a> {
    error: &'a VsaError,
    time: f64,
    /// The stacked state `[theta, q, sigma, dtheta, dq, dsigma]` (6 n values, or more).
    state: &'a [f64],
    n: usize,
}

impl<'a> RobotFailure<'a> {
    /// `error`, with the stacked `state` of `n` joints at `time` (s) named when it is a
    /// divergence (and `state` holds 6 n values).
    pub fn new(error: &'a VsaError, time: f64, state: &'a [f64], n: usize) -> Self {
        Self {
            error,
            time,
            state,
            n,
        }
    }
}

impl core::fmt::Display for RobotFailure<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.error)?;
        let n = self.n;
        if !matches!(self.error, VsaError::Diverged { .. }) || self.state.len() < 6 * n {
            return Ok(());
        }
        write!(f, "; state at t = {} s:", self.time)?;
        // blocks of the stacked state [theta, q, sigma, dtheta, dq, dsigma, ...]
        for (k, (name, block, unit)) in [
            ("theta", 0, "rad"),
            ("q", 1, "rad"),
            ("dtheta", 3, "rad/s"),
            ("dq", 4, "rad/s"),
        ]
        .into_iter()
        .enumerate()
        {
            let sep = if k == 0 { " " } else { ", " };
            write!(f, "{sep}{name} = [")?;
            for (i, v) in self.state[block * n..(block + 1) * n].iter().enumerate() {
                write!(f, "{}{}", if i == 0 { "" } else { ", " }, Short(*v))?;
            }
            write!(f, "] {unit}")?;
        }
        Ok(())
    }
}
