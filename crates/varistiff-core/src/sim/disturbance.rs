//! External torque on the link, tau_ext of (4)-(6), as data.

use crate::error::{finite, positive, Result, VsaError};

/// Shape of a torque pulse.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PulseShape {
    /// Constant amplitude over the pulse (discontinuous edges).
    #[default]
    Rectangular,
    /// Raised cosine (1 - cos(2 pi (t - t0) / duration)) / 2: C1, peak = amplitude.
    Smooth,
}

/// An external torque profile tau_ext(t, q, dq) (N m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ExternalTorque {
    /// tau_ext = 0.
    #[default]
    None,
    /// tau_ext = `tau` (N m) from `t0` (s) on, 0 before.
    Constant {
        /// The torque (N m).
        tau: f64,
        /// Start time (s).
        t0: f64,
    },
    /// A pulse of `amplitude` (N m) from `t0` (s) lasting `duration` (s, > 0).
    Pulse {
        /// Peak torque (N m).
        amplitude: f64,
        /// Start time (s).
        t0: f64,
        /// Length of the pulse (s, > 0).
        duration: f64,
        /// Its shape over the duration.
        shape: PulseShape,
    },
    /// A stiff obstacle (spring-damper wall) at `q_wall` (rad) acting on the link.
    /// `side` = +1: the wall blocks q > q_wall; -1: blocks q < q_wall. With penetration
    /// p = side (q - q_wall) > 0:
    /// tau_ext = -side max(0, stiffness p + damping min(p / blend, 1) dp/dt)
    /// (`stiffness` N m/rad > 0, `damping` N m s/rad >= 0, `blend` rad > 0: the damping is
    /// blended in over the first `blend` of penetration so that the contact torque is
    /// continuous at impact; the wall never pulls). Its work is booked as input work W_in.
    Wall {
        /// Link angle of the wall (rad).
        q_wall: f64,
        /// Contact stiffness (N m/rad, > 0).
        stiffness: f64,
        /// Contact damping (N m s/rad, >= 0).
        damping: f64,
        /// Penetration over which the damping is blended in (rad, > 0).
        blend: f64,
        /// +1: the wall blocks q > q_wall; -1: it blocks q < q_wall.
        side: f64,
    },
    /// A slow load on the link, as a bench's loading device applies it (paper Fig. 15):
    /// tau_ext = `amplitude` sin(2 pi (t - t0) / `period`) from `t0` (s) on, 0 before
    /// (continuous at t0; `period` s > 0).
    Sine {
        /// Peak torque (N m).
        amplitude: f64,
        /// Period (s, > 0).
        period: f64,
        /// Start time (s).
        t0: f64,
    },
}

impl ExternalTorque {
    /// Checks every parameter (finite; ranges as documented on the variants).
    pub fn validate(&self) -> Result<()> {
        match *self {
            ExternalTorque::None => {}
            ExternalTorque::Constant { tau, t0 } => {
                finite("tau_ext", tau)?;
                finite("tau_ext t0", t0)?;
            }
            ExternalTorque::Pulse {
                amplitude,
                t0,
                duration,
                ..
            } => {
                finite("pulse amplitude", amplitude)?;
                finite("pulse t0", t0)?;
                positive("pulse duration", duration)?;
            }
            ExternalTorque::Wall {
                q_wall,
                stiffness,
                damping,
                blend,
                side,
            } => {
                finite("wall q_wall", q_wall)?;
                positive("wall stiffness", stiffness)?;
                positive("wall blend", blend)?;
                finite("wall damping", damping)?;
                if damping < 0.0 {
                    return Err(VsaError::Invalid {
                        name: "wall damping",
                        value: damping,
                        valid: "must be >= 0",
                    });
                }
                if side != 1.0 && side != -1.0 {
                    return Err(VsaError::Invalid {
                        name: "wall side",
                        value: side,
                        valid: "must be +1 (blocks q > q_wall) or -1 (blocks q < q_wall)",
                    });
                }
            }
            ExternalTorque::Sine {
                amplitude,
                period,
                t0,
            } => {
                finite("sine amplitude", amplitude)?;
                finite("sine t0", t0)?;
                positive("sine period", period)?;
            }
        }
        Ok(())
    }

    /// The times (s) where the torque or its time derivative jumps (NaN: none): the
    /// adaptive integrator lands a step on each.
    pub fn edges(&self) -> [f64; 2] {
        match *self {
            ExternalTorque::Constant { t0, .. } | ExternalTorque::Sine { t0, .. } => [t0, f64::NAN],
            ExternalTorque::Pulse { t0, duration, .. } => [t0, t0 + duration],
            ExternalTorque::None | ExternalTorque::Wall { .. } => [f64::NAN; 2],
        }
    }

    /// The wall's penetration side (q - q_wall) (rad; > 0 in contact): the event function
    /// of a wall contact; None for the other profiles.
    pub fn wall_penetration(&self, q: f64) -> Option<f64> {
        match *self {
            ExternalTorque::Wall { q_wall, side, .. } => Some(side * (q - q_wall)),
            _ => None,
        }
    }

    /// tau_ext (N m) at time `t` (s), link angle `q` (rad) and rate `dq` (rad/s).
    #[inline]
    pub fn torque(&self, t: f64, q: f64, dq: f64) -> f64 {
        match *self {
            ExternalTorque::None => 0.0,
            ExternalTorque::Constant { tau, t0 } => {
                if t >= t0 {
                    tau
                } else {
                    0.0
                }
            }
            ExternalTorque::Pulse {
                amplitude,
                t0,
                duration,
                shape,
            } => {
                let u = (t - t0) / duration;
                if !(0.0..1.0).contains(&u) {
                    0.0
                } else {
                    match shape {
                        PulseShape::Rectangular => amplitude,
                        PulseShape::Smooth => {
                            amplitude * 0.5 * (1.0 - (2.0 * core::f64::consts::PI * u).cos())
                        }
                    }
                }
            }
            ExternalTorque::Wall {
                q_wall,
                stiffness,
                damping,
                blend,
                side,
            } => {
                let p = side * (q - q_wall);
                if p <= 0.0 {
                    0.0
                } else {
                    let d = damping * (p / blend).min(1.0);
                    -side * (stiffness * p + d * side * dq).max(0.0)
                }
            }
            ExternalTorque::Sine {
                amplitude,
                period,
                t0,
            } => {
                if t < t0 {
                    0.0
                } else {
                    amplitude * (2.0 * core::f64::consts::PI * (t - t0) / period).sin()
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_pushes_back_and_never_pulls() {
        let w = ExternalTorque::Wall {
            q_wall: 0.5,
            stiffness: 1e4,
            damping: 10.0,
            blend: 1e-3,
            side: 1.0,
        };
        assert_eq!(w.torque(0.0, 0.4, 1.0), 0.0);
        assert!((w.torque(0.0, 0.51, 0.0) + 100.0).abs() < 1e-9);
        assert_eq!(w.torque(0.0, 0.5001, -100.0), 0.0);
        let w2 = ExternalTorque::Wall {
            q_wall: -0.5,
            stiffness: 1e4,
            damping: 0.0,
            blend: 1e-3,
            side: -1.0,
        };
        assert!(w2.torque(0.0, -0.51, 0.0) > 0.0);
    }

    #[test]
    fn constant_torque_starts_at_t0() {
        let c = ExternalTorque::Constant { tau: 2.0, t0: 0.5 };
        assert_eq!(c.torque(0.4999, 0.0, 0.0), 0.0);
        assert_eq!(c.torque(0.5, 0.0, 0.0), 2.0);
        assert_eq!(c.torque(10.0, 0.0, 0.0), 2.0);
    }

    #[test]
    fn smooth_pulse_is_a_raised_cosine_not_a_half_sine() {
        let p = ExternalTorque::Pulse {
            amplitude: 2.0,
            t0: 1.0,
            duration: 0.2,
            shape: PulseShape::Smooth,
        };
        for k in 0..20 {
            let u = k as f64 / 20.0;
            let want = 2.0 * 0.5 * (1.0 - (2.0 * core::f64::consts::PI * u).cos());
            assert!(
                (p.torque(1.0 + 0.2 * u, 0.0, 0.0) - want).abs() < 1e-12,
                "u = {u}"
            );
        }
        // a half-sine would be 2 sin(pi / 4) = 1.414 at a quarter of the width
        assert!((p.torque(1.05, 0.0, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn pulses_have_the_documented_shape() {
        let p = ExternalTorque::Pulse {
            amplitude: 3.0,
            t0: 1.0,
            duration: 0.1,
            shape: PulseShape::Smooth,
        };
        assert!((p.torque(1.05, 0.0, 0.0) - 3.0).abs() < 1e-12);
        assert_eq!(p.torque(0.99, 0.0, 0.0), 0.0);
        assert_eq!(p.torque(1.1, 0.0, 0.0), 0.0);
        let r = ExternalTorque::Pulse {
            amplitude: 3.0,
            t0: 1.0,
            duration: 0.1,
            shape: PulseShape::Rectangular,
        };
        assert_eq!(r.torque(1.01, 0.0, 0.0), 3.0);
    }

    #[test]
    fn sine_load_starts_at_t0_and_has_its_period() {
        let s = ExternalTorque::Sine {
            amplitude: 5.0,
            period: 4.0,
            t0: 1.0,
        };
        assert_eq!(s.torque(0.99, 0.0, 0.0), 0.0);
        assert_eq!(s.torque(1.0, 0.0, 0.0), 0.0);
        assert!((s.torque(2.0, 0.0, 0.0) - 5.0).abs() < 1e-12);
        assert!((s.torque(4.0, 0.0, 0.0) + 5.0).abs() < 1e-12);
        assert!((s.torque(2.3, 0.0, 0.0) - s.torque(6.3, 0.0, 0.0)).abs() < 1e-12);
        let bad = ExternalTorque::Sine {
            amplitude: 1.0,
            period: 0.0,
            t0: 0.0,
        };
        assert!(matches!(bad.validate(), Err(VsaError::NotPositive { .. })));
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let w = ExternalTorque::Wall {
            q_wall: 0.0,
            stiffness: 1.0,
            damping: 0.0,
            blend: 1e-3,
            side: 0.5,
        };
        assert!(matches!(
            w.validate(),
            Err(VsaError::Invalid {
                name: "wall side",
                ..
            })
        ));
        let w = ExternalTorque::Wall {
            q_wall: 0.0,
            stiffness: 0.0,
            damping: 0.0,
            blend: 1e-3,
            side: 1.0,
        };
        assert!(matches!(w.validate(), Err(VsaError::NotPositive { .. })));
        let p = ExternalTorque::Pulse {
            amplitude: f64::NAN,
            t0: 0.0,
            duration: 1.0,
            shape: PulseShape::Smooth,
        };
        assert!(matches!(p.validate(), Err(VsaError::NonFinite { .. })));
        assert!(matches!(
            ExternalTorque::Constant {
                tau: 1.0,
                t0: f64::NAN
            }
            .validate(),
            Err(VsaError::NonFinite { .. })
        ));
        assert!(matches!(
            ExternalTorque::Constant {
                tau: f64::NAN,
                t0: 0.0
            }
            .validate(),
            Err(VsaError::NonFinite { .. })
        ));
    }
}
