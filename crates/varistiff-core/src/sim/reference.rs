//! Link reference trajectories as data. Every variant gives q_d and its first four time
//! derivatives ([`ReferenceSample`]), as the feed-forward (11), (13) and the torque-rate
//! reference of (12) need.

use crate::controller::ReferenceSample;
use crate::error::{finite, positive, Result};

/// Smooth step s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9 on u in [0, 1]: s(0) = 0,
/// s(1) = 1, derivatives 1 to 4 zero at both ends (C4 when held constant outside).
const STEP: [f64; 10] = [0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0];
/// Its integral S(u) = int_0^u s, S(1) = 1/2.
const STEP_INT: [f64; 11] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 21.0, -60.0, 67.5, -35.0, 7.0];

/// Value and derivatives 1..=5 of the polynomial `sum c[i] u^i` at `u`.
fn poly(c: &[f64], u: f64) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (k, o) in out.iter_mut().enumerate() {
        // k-th derivative: sum_{i >= k} c_i i!/(i-k)! u^(i-k), by Horner from the top.
        let mut acc = 0.0;
        for i in (k..c.len()).rev() {
            let mut fall = 1.0;
            for j in 0..k {
                fall *= (i - j) as f64;
            }
            acc = acc * u + c[i] * fall;
        }
        *o = acc;
    }
    out
}

/// The smooth step and its derivatives w.r.t. u, held at 0 / 1 outside [0, 1].
fn smooth_step(u: f64) -> [f64; 6] {
    if u <= 0.0 {
        [0.0; 6]
    } else if u >= 1.0 {
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    } else {
        poly(&STEP, u)
    }
}

/// Integral of the smooth step and its derivatives w.r.t. u (S, s, s', s'', s''', s'''').
fn smooth_step_integral(u: f64) -> [f64; 6] {
    if u <= 0.0 {
        [0.0; 6]
    } else if u >= 1.0 {
        [0.5 + (u - 1.0), 1.0, 0.0, 0.0, 0.0, 0.0]
    } else {
        poly(&STEP_INT, u)
    }
}

/// A desired link trajectory q_d(t) (rad, s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// Constant q_d = `q` (rad).
    Hold {
        /// The held angle (rad).
        q: f64,
    },
    /// From `q0` to `q1` (rad) in `duration` (s, > 0) starting at `t0` (s), with the C4
    /// polynomial s(u) above (derivatives up to the 4th continuous).
    SmoothStep {
        /// Start angle (rad).
        q0: f64,
        /// End angle (rad).
        q1: f64,
        /// Start time (s).
        t0: f64,
        /// Transition time (s, > 0).
        duration: f64,
    },
    /// q_d = q0 + rate (t - t0) for t in [t0, t0 + duration], held before and after
    /// (`rate` rad/s, `duration` s > 0). Velocity is discontinuous at the corners (higher
    /// derivatives are reported as 0): a deliberately non-smooth test input.
    Ramp {
        /// Start angle (rad).
        q0: f64,
        /// Slope (rad/s).
        rate: f64,
        /// Start time (s).
        t0: f64,
        /// Length of the ramp (s, > 0).
        duration: f64,
    },
    /// Rectangular velocity profile (paper Fig. 16) with smoothed edges: the velocity rises
    /// from 0 to `velocity` (rad/s) over `edge` (s, > 0) from `t0`, and falls back to 0 over
    /// `edge` from `t0 + duration` (s, > 0), each edge the C4 smooth step. The travel is
    /// exactly `velocity * duration`; q_d is C5.
    VelocityProfile {
        /// Start angle (rad).
        q0: f64,
        /// Plateau velocity (rad/s).
        velocity: f64,
        /// Start of the rising edge (s).
        t0: f64,
        /// Time from the start of the rising edge to the start of the falling one (s, > 0).
        duration: f64,
        /// Length of each edge (s, > 0).
        edge: f64,
    },
}

impl Reference {
    /// Checks every parameter: finite, durations and edges > 0.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Reference::Hold { q } => {
                finite("reference q", q)?;
            }
            Reference::SmoothStep {
                q0,
                q1,
                t0,
                duration,
            } => {
                finite("reference q0", q0)?;
                finite("reference q1", q1)?;
                finite("reference t0", t0)?;
                positive("reference duration", duration)?;
            }
            Reference::Ramp {
                q0,
                rate,
                t0,
                duration,
            } => {
                finite("reference q0", q0)?;
                finite("reference rate", rate)?;
                finite("reference t0", t0)?;
                positive("reference duration", duration)?;
            }
            Reference::VelocityProfile {
                q0,
                velocity,
                t0,
                duration,
                edge,
            } => {
                finite("reference q0", q0)?;
                finite("reference velocity", velocity)?;
                finite("reference t0", t0)?;
                positive("reference duration", duration)?;
                positive("reference edge", edge)?;
            }
        }
        Ok(())
    }

    /// The sample at time `t` (s).
    pub fn sample(&self, t: f64) -> ReferenceSample {
        match *self {
            Reference::Hold { q } => ReferenceSample {
                q,
                ..ReferenceSample::default()
            },
            Reference::SmoothStep {
                q0,
                q1,
                t0,
                duration,
            } => {
                let s = smooth_step((t - t0) / duration);
                let a = q1 - q0;
                let d = duration;
                ReferenceSample {
                    q: q0 + a * s[0],
                    dq: a * s[1] / d,
                    ddq: a * s[2] / (d * d),
                    d3q: a * s[3] / (d * d * d),
                    d4q: a * s[4] / (d * d * d * d),
                }
            }
            Reference::Ramp {
                q0,
                rate,
                t0,
                duration,
            } => {
                let tau = (t - t0).clamp(0.0, duration);
                let moving = t > t0 && t < t0 + duration;
                ReferenceSample {
                    q: q0 + rate * tau,
                    dq: if moving { rate } else { 0.0 },
                    ..ReferenceSample::default()
                }
            }
            Reference::VelocityProfile {
                q0,
                velocity,
                t0,
                duration,
                edge,
            } => {
                let up = smooth_step_integral((t - t0) / edge);
                let down = smooth_step_integral((t - t0 - duration) / edge);
                let e = edge;
                let v = velocity;
                let d = |k: usize| up[k] - down[k];
                ReferenceSample {
                    q: q0 + v * e * d(0),
                    dq: v * d(1),
                    ddq: v * d(2) / e,
                    d3q: v * d(3) / (e * e),
                    d4q: v * d(4) / (e * e * e),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::VsaError;

    /// Central differences of each derivative; `ts` avoid the polynomial pieces' joints,
    /// where the first neglected derivative jumps and the difference is only O(h).
    fn check_derivatives(r: &Reference, ts: &[f64]) {
        let h = 1e-5;
        for &t in ts {
            let a = r.sample(t - h);
            let b = r.sample(t + h);
            let c = r.sample(t);
            let pairs = [
                ((b.q - a.q) / (2.0 * h), c.dq),
                ((b.dq - a.dq) / (2.0 * h), c.ddq),
                ((b.ddq - a.ddq) / (2.0 * h), c.d3q),
                ((b.d3q - a.d3q) / (2.0 * h), c.d4q),
            ];
            for (i, (fd, an)) in pairs.iter().enumerate() {
                assert!(
                    (fd - an).abs() < 1e-4 * (1.0 + an.abs()),
                    "t = {t}, derivative {}: fd {fd} vs {an}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn smooth_step_derivatives_match_finite_differences_and_ends() {
        let r = Reference::SmoothStep {
            q0: 0.2,
            q1: 1.2,
            t0: 0.5,
            duration: 0.8,
        };
        check_derivatives(&r, &[0.3, 0.501, 0.51, 0.7, 0.9, 1.1, 1.299, 1.5]);
        assert_eq!(r.sample(0.0).q, 0.2);
        assert_eq!(r.sample(2.0).q, 1.2);
        // C4 at the ends: derivatives 1..4 vanish just inside
        let s = r.sample(0.5 + 1e-9);
        assert!(s.dq.abs() < 1e-9 && s.ddq.abs() < 1e-6 && s.d3q.abs() < 1e-3);
    }

    #[test]
    fn velocity_profile_travels_v_times_duration() {
        let r = Reference::VelocityProfile {
            q0: -0.3,
            velocity: 2.0,
            t0: 0.1,
            duration: 0.5,
            edge: 0.05,
        };
        check_derivatives(&r, &[0.05, 0.101, 0.12, 0.2, 0.4, 0.601, 0.62, 0.649, 0.7]);
        assert!((r.sample(1.0).q - (-0.3 + 1.0)).abs() < 1e-12);
        assert!((r.sample(0.3).dq - 2.0).abs() < 1e-12);
        assert_eq!(r.sample(1.0).dq, 0.0);
    }

    #[test]
    fn ramp_and_hold() {
        let r = Reference::Ramp {
            q0: 0.0,
            rate: 0.5,
            t0: 1.0,
            duration: 2.0,
        };
        assert_eq!(r.sample(0.0).q, 0.0);
        assert!((r.sample(2.0).q - 0.5).abs() < 1e-15);
        assert_eq!(r.sample(2.0).dq, 0.5);
        assert!((r.sample(5.0).q - 1.0).abs() < 1e-15);
        assert_eq!(Reference::Hold { q: 0.4 }.sample(3.0).q, 0.4);
    }

    #[test]
    fn bad_references_are_typed_errors() {
        let cases = [
            Reference::Hold { q: f64::NAN },
            Reference::SmoothStep {
                q0: 0.0,
                q1: f64::INFINITY,
                t0: 0.0,
                duration: 1.0,
            },
            Reference::Ramp {
                q0: 0.0,
                rate: 1.0,
                t0: f64::NAN,
                duration: 1.0,
            },
        ];
        for r in cases {
            assert!(matches!(r.validate(), Err(VsaError::NonFinite { .. })));
        }
        let r = Reference::VelocityProfile {
            q0: 0.0,
            velocity: 1.0,
            t0: 0.0,
            duration: 1.0,
            edge: 0.0,
        };
        assert!(matches!(
            r.validate(),
            Err(VsaError::NotPositive {
                name: "reference edge",
                ..
            })
        ));
        let r = Reference::SmoothStep {
            q0: 0.0,
            q1: 1.0,
            t0: 0.0,
            duration: -1.0,
        };
        assert!(matches!(r.validate(), Err(VsaError::NotPositive { .. })));
    }
}
