//! The stiffness actuator: how the adjuster position sigma follows its set-point sigma_d.
//!
//! The paper regards sigma as an input of the reduced model (6)-(7) ("ideal stiffness
//! actuator") and as a dynamic degree of freedom with inertia J_sigma and torque tau_sigma
//! in the full model (4). Three models are offered:
//!
//! * [`Adjuster::Ideal`]: sigma jumps to the (clamped) set-point at every control instant
//!   and is constant in between. The jump changes the potential; the simulator books that
//!   change as input work, so the energy balance stays exact.
//! * [`Adjuster::Kinematic`]: sigma is prescribed by a smooth rate-limited first-order law
//!   `dsigma/dt = v_max tanh((sigma_d - sigma) / (v_max T))` (for v_max = inf:
//!   `(sigma_d - sigma) / T`). The adjuster's inertia is then part of the ideal drive and not
//!   of the plant (J_sigma is not counted); the drive delivers the power dV/dsigma dsigma.
//! * [`Adjuster::PdServo`]: the full model's third row of (4),
//!   `J_sigma sigmaddot + dV/dsigma = tau_sigma`, with a position PD servo
//!   `tau_sigma = sat(c dV/dsigma + kp (sigma_d - sigma) - kd dsigma, tau_max)` where c = 1
//!   if `load_compensation` else 0. Needs the full model and J_sigma > 0.

use crate::error::{positive, Result, VsaError};

/// Model of the stiffness actuator (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Adjuster {
    /// sigma = sigma_d from each control instant on (steps).
    Ideal,
    /// Rate-limited first-order kinematic law; `time_constant` T (s, > 0), `rate_max`
    /// v_max (sigma unit/s, > 0, may be `f64::INFINITY`).
    Kinematic {
        /// Time constant T of the first-order lag (s, > 0).
        time_constant: f64,
        /// Rate limit v_max (sigma unit/s, > 0, may be infinite).
        rate_max: f64,
    },
    /// Position PD servo with a torque limit, full model with J_sigma > 0 only.
    /// `kp` (> 0, torque per sigma unit), `kd` (>= 0, torque per sigma unit/s), `tau_max`
    /// (> 0, may be infinite), `load_compensation`: feed-forward of dV/dsigma.
    PdServo {
        /// Position gain (torque per sigma unit, > 0).
        kp: f64,
        /// Velocity gain (torque per sigma unit/s, >= 0).
        kd: f64,
        /// Torque limit of the adjuster motor (> 0, may be infinite).
        tau_max: f64,
        /// Feed-forward of the spring's load dV/dsigma.
        load_compensation: bool,
    },
}

impl Default for Adjuster {
    /// A kinematic law with T = 10 ms and no rate limit.
    fn default() -> Self {
        Adjuster::Kinematic {
            time_constant: 0.01,
            rate_max: f64::INFINITY,
        }
    }
}

impl Adjuster {
    /// Checks the parameters (ranges as documented on each variant).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Adjuster::Ideal => Ok(()),
            Adjuster::Kinematic {
                time_constant,
                rate_max,
            } => {
                positive("adjuster time_constant", time_constant)?;
                if rate_max.is_nan() || rate_max <= 0.0 {
                    return Err(VsaError::NotPositive {
                        name: "adjuster rate_max",
                        value: rate_max,
                    });
                }
                Ok(())
            }
            Adjuster::PdServo {
                kp, kd, tau_max, ..
            } => {
                positive("adjuster kp", kp)?;
                crate::error::finite("adjuster kd", kd)?;
                if kd < 0.0 {
                    return Err(VsaError::Invalid {
                        name: "adjuster kd",
                        value: kd,
                        valid: "must be >= 0",
                    });
                }
                if tau_max.is_nan() || tau_max <= 0.0 {
                    return Err(VsaError::NotPositive {
                        name: "adjuster tau_max",
                        value: tau_max,
                    });
                }
                Ok(())
            }
        }
    }

    /// True when sigma is a dynamic degree of freedom (PD servo).
    pub fn is_dynamic(&self) -> bool {
        matches!(self, Adjuster::PdServo { .. })
    }

    /// Kinematic law: `(dsigma/dt, d(dsigma/dt)/d(sigma_d - sigma))` at error `e`.
    /// Zero for the other variants.
    #[inline]
    pub fn kinematic_rate(&self, e: f64) -> (f64, f64) {
        match *self {
            Adjuster::Kinematic {
                time_constant,
                rate_max,
            } => {
                if rate_max.is_finite() {
                    let th = (e / (rate_max * time_constant)).tanh();
                    (rate_max * th, (1.0 - th * th) / time_constant)
                } else {
                    (e / time_constant, 1.0 / time_constant)
                }
            }
            _ => (0.0, 0.0),
        }
    }

    /// PD servo torque at set-point error `e`, velocity `dsigma` and static load `dv_dsigma`;
    /// 0 for the other variants.
    #[inline]
    pub fn servo_torque(&self, e: f64, dsigma: f64, dv_dsigma: f64) -> f64 {
        match *self {
            Adjuster::PdServo {
                kp,
                kd,
                tau_max,
                load_compensation,
            } => {
                let ff = if load_compensation { dv_dsigma } else { 0.0 };
                (ff + kp * e - kd * dsigma).clamp(-tau_max, tau_max)
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinematic_slope_matches_finite_difference() {
        let a = Adjuster::Kinematic {
            time_constant: 0.02,
            rate_max: 0.5,
        };
        let h = 1e-7;
        for &e in &[-0.1, -0.003, 0.0, 0.004, 0.2] {
            let (r, dr) = a.kinematic_rate(e);
            let fd = (a.kinematic_rate(e + h).0 - a.kinematic_rate(e - h).0) / (2.0 * h);
            assert!((fd - dr).abs() < 1e-5 * dr.abs().max(1.0));
            assert!(r.abs() <= 0.5);
        }
        // small errors: first order with time constant T
        let (r, _) = a.kinematic_rate(1e-6);
        assert!((r - 1e-6 / 0.02).abs() < 1e-12);
    }

    #[test]
    fn servo_saturates() {
        let a = Adjuster::PdServo {
            kp: 1e3,
            kd: 1.0,
            tau_max: 2.0,
            load_compensation: false,
        };
        assert_eq!(a.servo_torque(1.0, 0.0, 0.0), 2.0);
        assert_eq!(a.servo_torque(-1.0, 0.0, 0.0), -2.0);
        assert!((a.servo_torque(1e-3, 0.5, 0.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let a = Adjuster::Kinematic {
            time_constant: 0.0,
            rate_max: 1.0,
        };
        assert!(matches!(a.validate(), Err(VsaError::NotPositive { .. })));
        let a = Adjuster::Kinematic {
            time_constant: 0.1,
            rate_max: f64::NAN,
        };
        assert!(matches!(a.validate(), Err(VsaError::NotPositive { .. })));
        let a = Adjuster::PdServo {
            kp: 1.0,
            kd: -1.0,
            tau_max: 1.0,
            load_compensation: true,
        };
        assert!(matches!(a.validate(), Err(VsaError::Invalid { .. })));
        let a = Adjuster::PdServo {
            kp: 1.0,
            kd: 1.0,
            tau_max: 0.0,
            load_compensation: true,
        };
        assert!(matches!(a.validate(), Err(VsaError::NotPositive { .. })));
        assert!(Adjuster::default().validate().is_ok());
    }
}
