//! Simulation results: named signals over time, kept even when a run stops early.

use crate::dynamics::State;
use crate::error::VsaError;

/// The logged signals, in storage order. Units: SI / rad; sigma in the element's unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(usize)]
pub enum Signal {
    /// Time (s).
    T,
    /// Motor angle theta (rad).
    Theta,
    /// Link angle q (rad).
    Q,
    /// Adjuster position sigma.
    Sigma,
    /// Deflection phi = theta - q (rad).
    Phi,
    /// Motor velocity (rad/s).
    Dtheta,
    /// Link velocity (rad/s).
    Dq,
    /// Adjuster velocity.
    Dsigma,
    /// Elastic torque tau = dV/dtheta: element plus end-stop spring (N m), eq. (7).
    Tau,
    /// Instantaneous stiffness k_phi of the element (N m/rad), eq. (10).
    KPhi,
    /// Applied (saturated) motor torque (N m).
    TauM,
    /// Adjuster drive torque tau_sigma (servo output, or dV/dsigma for a kinematic sigma).
    TauSigma,
    /// External torque (N m).
    TauExt,
    /// Link reference q_d (rad).
    QD,
    /// Desired motor angle theta_d from the controller (rad).
    ThetaD,
    /// Adjuster set-point sigma_d from the controller.
    SigmaD,
    /// Desired torque tau_d from the controller (N m).
    TauD,
    /// Kinetic energy (J).
    EKin,
    /// Potential energy: element + end stop + gravity (J).
    EPot,
    /// Dissipated energy since t = 0 (J).
    EDiss,
    /// Input work since t = 0 (J): motor, external torque, adjuster.
    WIn,
    /// Gain k_p of the command (N m/rad).
    Kp,
    /// Gain k_d (N m s/rad).
    Kd,
    /// Gain k_t (-).
    Kt,
    /// Gain k_s (s).
    Ks,
    /// 1.0 when a gain bound was active, else 0.0.
    BoundsActive,
}

impl Signal {
    /// The signal's name in [`SIGNAL_NAMES`].
    pub fn name(self) -> &'static str {
        SIGNAL_NAMES[self as usize]
    }
}

/// Number of signals.
pub const N_SIGNALS: usize = 26;

/// Signal names in storage order (the Python layer uses them as keys).
pub const SIGNAL_NAMES: [&str; N_SIGNALS] = [
    "t",
    "theta",
    "q",
    "sigma",
    "phi",
    "dtheta",
    "dq",
    "dsigma",
    "tau",
    "k_phi",
    "tau_m",
    "tau_sigma",
    "tau_ext",
    "q_d",
    "theta_d",
    "sigma_d",
    "tau_d",
    "E_kin",
    "E_pot",
    "E_diss",
    "W_in",
    "kp",
    "kd",
    "kt",
    "ks",
    "bounds_active",
];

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
}
