//! Typed errors of the core. Every variant names the offending parameter, its value and
//! the valid range, so that the Python layer and the CLI can print one clear line.
//! Variants hold only `&'static str` and `f64`: constructing an error never allocates,
//! which keeps the control and integration hot paths allocation-free even when they fail.

use core::fmt;

/// Every way a core call can fail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VsaError {
    /// A parameter that is NaN or infinite.
    NonFinite { name: &'static str, value: f64 },
    /// A parameter outside its closed valid interval `[min, max]`.
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// A parameter that must be strictly positive.
    NotPositive { name: &'static str, value: f64 },
    /// Any other invalid parameter, with a description of what is valid.
    Invalid {
        name: &'static str,
        value: f64,
        valid: &'static str,
    },
    /// A stiffness that cannot be realised at the requested torque: the feasible interval
    /// `[k_min, k_max]` at that torque is given (empty when `k_min > k_max`).
    InfeasibleStiffness {
        torque: f64,
        stiffness: f64,
        k_min: f64,
        k_max: f64,
    },
    /// A torque that the element cannot produce at any preset inside its ranges.
    InfeasibleTorque {
        torque: f64,
        tau_min: f64,
        tau_max: f64,
    },
    /// A numerical iteration that did not converge within its budget.
    NoConvergence {
        what: &'static str,
        iterations: u32,
        residual: f64,
    },
    /// A simulation that diverged or left the model's domain at time `time`.
    Diverged {
        time: f64,
        reason: &'static str,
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
