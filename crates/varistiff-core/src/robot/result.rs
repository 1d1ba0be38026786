//! The robot simulation's result: named per-joint signals over time.

use crate::error::{Result, VsaError};

/// The per-joint signals, in storage order; joint i (counted from 1) gets the suffix `_i`.
/// Units: theta, q, phi, q_d rad; dtheta, dq rad/s; sigma the element's unit; tau, tau_m
/// N m; k_phi N m/rad.
pub const ROBOT_JOINT_SIGNALS: [&str; 10] = [
    "theta", "q", "sigma", "phi", "dtheta", "dq", "tau", "k_phi", "tau_m", "q_d",
];

/// The whole-robot signals after the per-joint ones: kinetic energy, potential energy
/// (springs, end stops and gravity, zero gravity potential at q = 0), dissipated energy
/// and input work since t = 0 (J).
pub const ROBOT_TOTAL_SIGNALS: [&str; 4] = ["E_kin", "E_pot", "E_diss", "W_in"];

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
}
