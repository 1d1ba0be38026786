//! Deflection limit: a stiff, one-sided spring-damper end stop beyond |phi| = phi_max(sigma).
//!
//! Beyond the limit the spring mechanism is blocked: the elastic element is evaluated at the
//! clamped deflection `clamp(phi, -phi_max, phi_max)` (its torque stays at tau(phi_max), its
//! potential is extended linearly, C1) and the stop adds, with penetration
//! `p = |phi| - phi_max > 0` and `s = sign(phi)`,
//!
//!   F        = max(0, k_s p + d_s min(p / p_b, 1) dp/dt)   (never pulls)
//!   tau_stop = s F,   V_stop = k_s p^2 / 2,   P_diss = (F - k_s p) dp/dt >= 0
//!
//! The damping is blended in over the first `p_b` of penetration (Hunt-Crossley-like), so
//! the contact torque is continuous at the moment of impact (a damper switched on at
//! p = 0 would make the force jump by d_s dp/dt, which is unphysical and spoils the
//! accuracy of any fixed-step integrator). The stop never creates energy and its losses
//! are booked exactly.

use crate::elastic::ElasticElement;
use crate::error::{finite, positive, Result, VsaError};

/// End-stop parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStop {
    /// Contact stiffness k_s (N m/rad, > 0).
    pub stiffness: f64,
    /// Contact damping d_s (N m s/rad, >= 0), reached after `blend` of penetration.
    pub damping: f64,
    /// Penetration p_b over which the damping is blended in (rad, > 0; default 1e-3).
    pub blend: f64,
}

/// End-stop torque, potential and dissipated power at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EndStopEval {
    /// Torque on the deflection coordinate (N m, same sign as phi).
    pub tau: f64,
    /// Stored energy (J).
    pub potential: f64,
    /// Dissipated power (W, >= 0).
    pub power: f64,
    /// True when |phi| > phi_max.
    pub engaged: bool,
}

impl EndStop {
    /// Validated parameters (see the fields).
    pub fn new(stiffness: f64, damping: f64, blend: f64) -> Result<Self> {
        let s = Self {
            stiffness,
            damping,
            blend,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks `stiffness` > 0, `damping` >= 0, `blend` > 0 (all finite).
    pub fn validate(&self) -> Result<()> {
        positive("end_stop stiffness", self.stiffness)?;
        positive("end_stop blend", self.blend)?;
        finite("end_stop damping", self.damping)?;
        if self.damping < 0.0 {
            return Err(VsaError::Invalid {
                name: "end_stop damping",
                value: self.damping,
                valid: "must be >= 0",
            });
        }
        Ok(())
    }

    /// Default stop of a joint: 20 times the largest element stiffness at the deflection
    /// limit (over both ends of the sigma range), critically damped for the reduced
    /// deflection inertia `j_red` = J_theta J_q / (J_theta + J_q) (kg m^2, > 0).
    pub fn default_for(element: &ElasticElement, j_red: f64) -> Self {
        let (lo, hi) = element.sigma_range();
        let mut k = 0.0f64;
        for s in [lo, hi] {
            let m = element.phi_max(s);
            k = k.max(element.eval(m, s).k_phi.abs());
            k = k.max(element.eval(-m, s).k_phi.abs());
        }
        let stiffness = if k.is_finite() && k > 0.0 {
            20.0 * k
        } else {
            1e4
        };
        Self {
            stiffness,
            damping: 2.0 * (stiffness * j_red).sqrt(),
            blend: 1e-3,
        }
    }

    /// Evaluates the stop at deflection `phi` (rad), rate `dphi` (rad/s), limit `phi_max`.
    #[inline]
    pub fn eval(&self, phi: f64, dphi: f64, phi_max: f64) -> EndStopEval {
        let p = phi.abs() - phi_max;
        if p <= 0.0 {
            return EndStopEval::default();
        }
        let s = if phi > 0.0 { 1.0 } else { -1.0 };
        let dp = s * dphi;
        let spring = self.stiffness * p;
        let force = (spring + self.damping * (p / self.blend).min(1.0) * dp).max(0.0);
        EndStopEval {
            tau: s * force,
            potential: 0.5 * spring * p,
            power: (force - spring) * dp,
            engaged: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn never_pulls_and_never_creates_energy(
            phi in -1.0f64..1.0, dphi in -10.0f64..10.0, k in 1.0f64..1e5, d in 0.0f64..100.0,
        ) {
            let st = EndStop::new(k, d, 1e-3).unwrap();
            let e = st.eval(phi, dphi, 0.3);
            prop_assert!(e.power >= -1e-9 * (1.0 + k));
            prop_assert!(e.tau * phi >= 0.0);
            prop_assert_eq!(e.engaged, phi.abs() > 0.3);
        }
    }

    #[test]
    fn potential_gradient_is_the_spring_part() {
        let st = EndStop::new(1e3, 0.0, 1e-3).unwrap();
        let h = 1e-7;
        let phi = 0.35;
        let fd = (st.eval(phi + h, 0.0, 0.3).potential - st.eval(phi - h, 0.0, 0.3).potential)
            / (2.0 * h);
        assert!((fd - st.eval(phi, 0.0, 0.3).tau).abs() < 1e-5);
    }

    #[test]
    fn limit_slope_matches_finite_differences_for_every_catalog_joint() {
        for name in crate::catalog::JOINT_NAMES {
            let joint = crate::catalog::by_name(name).unwrap().unwrap();
            let el = joint.element();
            let (lo, hi) = el.sigma_range();
            let h = 1e-6 * (hi - lo).max(1e-3);
            for f in [0.0, 0.3, 0.7, 1.0] {
                let s = lo + f * (hi - lo);
                // one-sided differences inside the range
                let (a, b) = if f < 1.0 { (s, s + h) } else { (s - h, s) };
                let fd = (el.phi_max(b) - el.phi_max(a)) / (b - a);
                let d = el.dphi_max_dsigma(s);
                assert!((fd - d).abs() < 1e-6, "{name} sigma {s}: {fd} vs {d}");
            }
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        assert!(matches!(
            EndStop::new(0.0, 1.0, 1e-3),
            Err(VsaError::NotPositive { .. })
        ));
        assert!(matches!(
            EndStop::new(1.0, -1.0, 1e-3),
            Err(VsaError::Invalid { .. })
        ));
        assert!(matches!(
            EndStop::new(1.0, f64::NAN, 1e-3),
            Err(VsaError::NonFinite { .. })
        ));
    }
}
