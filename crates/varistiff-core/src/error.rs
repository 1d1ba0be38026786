//! Typed errors of the core. Every variant names the offending parameter, its value and
//! the valid range, so that the Python layer and the CLI can print one clear line.
//! Variants hold only `&'static str` and `f64`: constructing an error never allocates,
//! which keeps the control and integration hot paths allocation-free even when they fail.

use core::fmt;

/// Every way a core call can fail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VsaError {
    /// A parameter that is NaN or infinite.
    NonFinite {
        /// The parameter's name, as in the paper or the configuration.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter outside its closed valid interval `[min, max]`.
    OutOfRange {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Lower end of the valid interval.
        min: f64,
        /// Upper end of the valid interval.
        max: f64,
    },
    /// A parameter that must be strictly positive.
    NotPositive {
        /// The parameter's name.
        name: &'static str,
        /// The value given (<= 0).
        value: f64,
    },
    /// Any other invalid parameter, with a description of what is valid.
    Invalid {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What a valid value is, in words.
        valid: &'static str,
    },
    /// A stiffness that cannot be realised at the requested torque: the feasible interval
    /// `[k_min, k_max]` at that torque is given (empty when `k_min > k_max`).
    InfeasibleStiffness {
        /// The requested torque tau (N m).
        torque: f64,
        /// The requested stiffness k_phi (N m/rad).
        stiffness: f64,
        /// Least stiffness feasible at that torque (N m/rad).
        k_min: f64,
        /// Greatest stiffness feasible at that torque (N m/rad).
        k_max: f64,
    },
    /// A torque that the element cannot produce at any preset inside its ranges.
    InfeasibleTorque {
        /// The requested torque tau (N m).
        torque: f64,
        /// Least torque the element can produce (N m).
        tau_min: f64,
        /// Greatest torque the element can produce (N m).
        tau_max: f64,
    },
    /// A numerical iteration that did not converge within its budget.
    NoConvergence {
        /// Which iteration (e.g. a Newton solve of a preset).
        what: &'static str,
        /// Iterations spent.
        iterations: u32,
        /// Residual at the last iteration (in the solved equation's unit).
        residual: f64,
    },
    /// A simulation that diverged or left the model's domain at time `time`.
    Diverged {
        /// Simulated time of the failure (s).
        time: f64,
        /// What went wrong (e.g. a non-finite state, the deflection limit).
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
}

/// Formats a number for an error message: plain for ordinary magnitudes, scientific for
/// tiny or huge ones (Rust's `{}` prints every digit of 1e-300).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// Six significant digits for a state in an error message (plain for ordinary
/// magnitudes, scientific for tiny or huge ones); built only when a failure is reported.
pub(crate) struct Short(pub(crate) f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() {
            write!(f, "{v}")
        } else if (1e-4..1e6).contains(&a) {
            // digits after the point for six significant ones
            let decimals = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
            write!(f, "{v:.decimals$}")
        } else {
            write!(f, "{v:.5e}")
        }
    }
}

impl VsaError {
    /// The name of the parameter or quantity the error is about.
    pub fn parameter(&self) -> &'static str {
        match self {
            VsaError::NonFinite { name, .. }
            | VsaError::OutOfRange { name, .. }
            | VsaError::NotPositive { name, .. }
            | VsaError::Invalid { name, .. } => name,
            VsaError::InfeasibleStiffness { .. } => "stiffness",
            VsaError::InfeasibleTorque { .. } => "torque",
            VsaError::NoConvergence { what, .. } => what,
            VsaError::Diverged { reason, .. } => reason,
        }
    }
}

impl fmt::Display for VsaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            VsaError::NonFinite { name, value } => {
                write!(f, "{name} = {} is not a finite number", Num(value))
            }
            VsaError::OutOfRange {
                name,
                value,
                min,
                max,
            } => write!(
                f,
                "{name} = {} is outside the valid range [{}, {}]",
                Num(value),
                Num(min),
                Num(max)
            ),
            VsaError::NotPositive { name, value } => {
                write!(f, "{name} = {} must be > 0", Num(value))
            }
            VsaError::Invalid { name, value, valid } => {
                write!(f, "{name} = {} is invalid: {valid}", Num(value))
            }
            VsaError::InfeasibleStiffness {
                torque,
                stiffness,
                k_min,
                k_max,
            } => {
                if k_min <= k_max {
                    write!(
                        f,
                        "stiffness = {} N m/rad is infeasible at torque {} N m: \
                         feasible stiffness is [{}, {}] N m/rad",
                        Num(stiffness),
                        Num(torque),
                        Num(k_min),
                        Num(k_max)
                    )
                } else {
                    write!(
                        f,
                        "stiffness = {} N m/rad is infeasible at torque {} N m: \
                         no stiffness is feasible at this torque",
                        Num(stiffness),
                        Num(torque)
                    )
                }
            }
            VsaError::InfeasibleTorque {
                torque,
                tau_min,
                tau_max,
            } => write!(
                f,
                "torque = {} N m is infeasible: the element produces [{}, {}] N m",
                Num(torque),
                Num(tau_min),
                Num(tau_max)
            ),
            VsaError::NoConvergence {
                what,
                iterations,
                residual,
            } => write!(
                f,
                "{what} did not converge in {iterations} iterations (residual {})",
                Num(residual)
            ),
            VsaError::Diverged {
                time,
                reason,
                value,
            } => write!(
                f,
                "simulation stopped at t = {} s: {reason} (value {})",
                Num(time),
                Num(value)
            ),
        }
    }
}

impl std::error::Error for VsaError {}

/// Result type of the core.
pub type Result<T> = core::result::Result<T, VsaError>;

/// `Ok(value)` when `value` is finite, else a [`VsaError::NonFinite`] naming it.
#[inline]
pub fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(VsaError::NonFinite { name, value })
    }
}

/// `Ok(value)` when `value` is finite and strictly positive.
#[inline]
pub fn positive(name: &'static str, value: f64) -> Result<f64> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(VsaError::NotPositive { name, value })
    }
}

/// `Ok(value)` when `value` is finite and inside `[min, max]`.
#[inline]
pub fn in_range(name: &'static str, value: f64, min: f64, max: f64) -> Result<f64> {
    finite(name, value)?;
    if value >= min && value <= max {
        Ok(value)
    } else {
        Err(VsaError::OutOfRange {
            name,
            value,
            min,
            max,
        })
    }
}
