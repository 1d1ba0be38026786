//! Dissipation: intrinsic spring damping, motor/link/adjuster friction and friction in the
//! compliance mechanism. The paper omits all of them (footnote 5); every coefficient
//! defaults to 0.
//!
//! Coulomb friction is smoothed as `F_c tanh(v / v_s)` with a smoothing velocity `v_s`
//! (rad/s): below |v| ~ v_s the friction is viscous-like with slope F_c / v_s, above it is
//! ~constant F_c. Smaller `v_s` is closer to ideal Coulomb friction but stiffer to
//! integrate (the local "damping" F_c / v_s must satisfy F_c / v_s * h / J << 1).
//!
//! Compliance-mechanism friction (the dead zone of the paper's Fig. 15 discussion) is a
//! smoothed Coulomb torque `tau_f tanh(phidot / v_s)` acting on the deflection, in parallel
//! with the spring: the torque transmitted to the link is `tau(phi) + d_phi phidot +
//! tau_f tanh(phidot / v_s)`, while a torque estimate from the deflection sees only
//! `tau(phi)`. In a slow deflection cycle the transmitted-torque/deflection curve shows a
//! hysteresis band of width 2 tau_f, i.e. the measured spring torque lags the true one
//! with a dead band of +-tau_f. (No stiction: at rest the friction torque is 0.)
//!
//! Every friction torque `F(v)` here satisfies `F(v) v >= 0`, so each contributes the
//! dissipated power `F(v) v`, which the simulator integrates exactly alongside the state.

use crate::error::{finite, positive, Result, VsaError};

/// Dissipation coefficients of a joint (all >= 0; default: none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dissipation {
    /// Intrinsic viscous spring damping d_phi on phidot (N m s/rad, >= 0).
    pub d_phi: f64,
    /// Compliance-mechanism friction tau_f on phidot (N m, >= 0), smoothed Coulomb.
    pub tau_f_phi: f64,
    /// Motor viscous friction b_theta (N m s/rad, >= 0).
    pub b_theta: f64,
    /// Motor Coulomb friction F_theta (N m, >= 0), smoothed.
    pub fc_theta: f64,
    /// Link viscous friction b_q (N m s/rad, >= 0).
    pub b_q: f64,
    /// Link Coulomb friction F_q (N m, >= 0), smoothed.
    pub fc_q: f64,
    /// Adjuster viscous friction b_sigma (N m s/rad or N s/m per sigma unit, >= 0); only
    /// acts when the adjuster is a dynamic (PD-servo) degree of freedom.
    pub b_sigma: f64,
    /// Smoothing velocity v_s of every Coulomb term (rad/s, > 0; default 1e-3).
    pub v_s: f64,
}

impl Default for Dissipation {
    fn default() -> Self {
        Self {
            d_phi: 0.0,
            tau_f_phi: 0.0,
            b_theta: 0.0,
            fc_theta: 0.0,
            b_q: 0.0,
            fc_q: 0.0,
            b_sigma: 0.0,
            v_s: 1e-3,
        }
    }
}

/// Friction torques and the power they dissipate at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrictionTorques {
    /// Torque on the deflection phi = theta - q (N m), opposing phidot.
    pub phi: f64,
    /// Torque on the motor (N m), opposing dtheta.
    pub theta: f64,
    /// Torque on the link (N m), opposing dq.
    pub q: f64,
    /// Force/torque on the adjuster, opposing dsigma.
    pub sigma: f64,
    /// Dissipated power (W, >= 0).
    pub power: f64,
}

/// Smoothed Coulomb friction `fc tanh(v / v_s)` (same unit as `fc`).
#[inline]
pub fn smooth_coulomb(fc: f64, v: f64, v_s: f64) -> f64 {
    if fc == 0.0 {
        0.0
    } else {
        fc * (v / v_s).tanh()
    }
}

impl Dissipation {
    /// Checks every coefficient (finite, >= 0; `v_s` > 0).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("d_phi", self.d_phi),
            ("tau_f_phi", self.tau_f_phi),
            ("b_theta", self.b_theta),
            ("fc_theta", self.fc_theta),
            ("b_q", self.b_q),
            ("fc_q", self.fc_q),
            ("b_sigma", self.b_sigma),
        ] {
            finite(name, v)?;
            if v < 0.0 {
                return Err(VsaError::Invalid {
                    name,
                    value: v,
                    valid: "must be >= 0",
                });
            }
        }
        positive("v_s", self.v_s)?;
        Ok(())
    }

    /// True when every coefficient is 0 (a conservative joint).
    pub fn is_none(&self) -> bool {
        self.d_phi == 0.0
            && self.tau_f_phi == 0.0
            && self.b_theta == 0.0
            && self.fc_theta == 0.0
            && self.b_q == 0.0
            && self.fc_q == 0.0
            && self.b_sigma == 0.0
    }

    /// Friction torques at velocities `dtheta`, `dq` (rad/s) and `dsigma` (sigma unit/s);
    /// `sigma_dynamic` says whether the adjuster friction acts.
    #[inline]
    pub fn torques(
        &self,
        dtheta: f64,
        dq: f64,
        dsigma: f64,
        sigma_dynamic: bool,
    ) -> FrictionTorques {
        let dphi = dtheta - dq;
        let vs = self.v_s;
        let phi = self.d_phi * dphi + smooth_coulomb(self.tau_f_phi, dphi, vs);
        let theta = self.b_theta * dtheta + smooth_coulomb(self.fc_theta, dtheta, vs);
        let q = self.b_q * dq + smooth_coulomb(self.fc_q, dq, vs);
        let sigma = if sigma_dynamic {
            self.b_sigma * dsigma
        } else {
            0.0
        };
        let power = phi * dphi + theta * dtheta + q * dq + sigma * dsigma;
        FrictionTorques {
            phi,
            theta,
            q,
            sigma,
            power,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn dissipated_power_is_non_negative(
            dt in -10.0f64..10.0, dq in -10.0f64..10.0, ds in -1.0f64..1.0,
            d in 0.0f64..5.0, f in 0.0f64..5.0, vs in 1e-4f64..1.0,
        ) {
            let diss = Dissipation {
                d_phi: d, tau_f_phi: f, b_theta: d, fc_theta: f, b_q: d, fc_q: f,
                b_sigma: d, v_s: vs,
            };
            let t = diss.torques(dt, dq, ds, true);
            prop_assert!(t.power >= 0.0);
            prop_assert!(t.phi * (dt - dq) >= 0.0);
        }
    }

    #[test]
    fn smoothed_coulomb_saturates_at_fc() {
        assert!((smooth_coulomb(2.0, 1.0, 1e-3) - 2.0).abs() < 1e-12);
        assert!((smooth_coulomb(2.0, -1.0, 1e-3) + 2.0).abs() < 1e-12);
        assert_eq!(smooth_coulomb(2.0, 0.0, 1e-3), 0.0);
    }

    #[test]
    fn bad_coefficients_are_typed_errors() {
        let d = Dissipation {
            b_q: -1.0,
            ..Dissipation::default()
        };
        assert!(matches!(
            d.validate(),
            Err(VsaError::Invalid { name: "b_q", .. })
        ));
        let d = Dissipation {
            v_s: 0.0,
            ..Dissipation::default()
        };
        assert!(matches!(
            d.validate(),
            Err(VsaError::NotPositive { name: "v_s", .. })
        ));
        let d = Dissipation {
            d_phi: f64::NAN,
            ..Dissipation::default()
        };
        assert!(matches!(
            d.validate(),
            Err(VsaError::NonFinite { name: "d_phi", .. })
        ));
        assert!(Dissipation::default().is_none());
    }
}
