//! Bidirectional antagonistic variable stiffness with cams (DLR BAVS, Petit et al. 2010,
//! ref. [19] of the paper), two motors.
//!
//! Mapping (see [`super::antagonistic`]): phi_1 = phi + sigma, phi_2 = phi - sigma, with
//! sigma = (theta_1 - theta_2)/2 the co-contraction (rad, in [0, sigma_max]). The reference
//! gives the spring torques, with `ka = kk a`, `kb = kk b` (N m) and `ke` (1/rad):
//!
//!   tau_1 = kb e^{ke phi_1} - ka e^{-ke phi_1},   tau_2 = ka e^{ke phi_2} - kb e^{-ke phi_2}
//!
//! Integrating each over its own deflection gives the potential whose phi-derivative is
//! tau_1 + tau_2 (derived here, not printed in the reference):
//!
//!   V       = (1/ke) [kb e^{ke phi_1} + ka e^{-ke phi_1} + ka e^{ke phi_2} + kb e^{-ke phi_2}] - V_0
//!   tau     = tau_1 + tau_2
//!   k_phi   = ke^2 (V + V_0) = ke [kb e^{ke phi_1} + ka e^{-ke phi_1} + ka e^{ke phi_2} + kb e^{-ke phi_2}]
//!   dk/dphi = ke^2 tau
//!   dtau/dsigma = ke [kb e^{ke phi_1} + ka e^{-ke phi_1} - ka e^{ke phi_2} - kb e^{-ke phi_2}]
//!   dV/dsigma   = tau_1 - tau_2
//!
//! with V_0 = 2 (ka + kb)/ke so that V(0, 0) = 0. Collecting terms, V is separable:
//! V = (2/ke) C(sigma) cosh(ke phi) - V_0 with C = kb e^{ke sigma} + ka e^{-ke sigma}, so
//! tau = 2 C sinh(ke phi), k_phi = 2 ke C cosh(ke phi); these product forms are evaluated
//! (no cancellation between the two springs' large torques at high co-contraction). Sign check: at sigma = 0,
//! tau = 2 (ka + kb) sinh(ke phi), a centring torque (same sign as phi); tau(0, sigma) = 0
//! for every sigma and tau is odd in phi. k_phi(0, sigma) = 2 ke (kb e^{ke sigma} +
//! ka e^{-ke sigma}) grows with sigma >= 0 when kb >= ka.

use super::antagonistic::validate_range;
use super::ElasticEval;
use crate::error::{positive, Result, VsaError};

/// BAVS-type element.
#[derive(Clone, Debug, PartialEq)]
pub struct Bavs {
    ka: f64,
    kb: f64,
    ke: f64,
    sigma_max: f64,
    limit: f64,
}

impl Bavs {
    /// `ka`, `kb`: torque scales kk a and kk b (N m, > 0, `kb >= ka` so that the stiffness
    /// grows with sigma on [0, sigma_max]); `ke`: exponent (1/rad, > 0); `sigma_max`: largest
    /// co-contraction (rad, 0 < sigma_max < deflection_limit); `deflection_limit`: largest
    /// deflection of one spring (rad, > 0).
    pub fn new(ka: f64, kb: f64, ke: f64, sigma_max: f64, deflection_limit: f64) -> Result<Self> {
        positive("ka", ka)?;
        positive("kb", kb)?;
        positive("ke", ke)?;
        if kb < ka {
            return Err(VsaError::Invalid {
                name: "kb",
                value: kb,
                valid: "must be >= ka (stiffness increasing with the co-contraction)",
            });
        }
        validate_range(deflection_limit, sigma_max)?;
        let e = Self {
            ka,
            kb,
            ke,
            sigma_max,
            limit: deflection_limit,
        };
        super::check_representable(|p, s| e.eval(p, s), |s| e.phi_max(s), 0.0, sigma_max)?;
        Ok(e)
    }
    /// kk a (N m).
    pub fn ka(&self) -> f64 {
        self.ka
    }
    /// kk b (N m).
    pub fn kb(&self) -> f64 {
        self.kb
    }
    /// Exponent ke (1/rad).
    pub fn ke(&self) -> f64 {
        self.ke
    }
    /// Largest co-contraction (rad); the range is [0, sigma_max].
    pub fn sigma_max(&self) -> f64 {
        self.sigma_max
    }
    /// Deflection limit of one spring (rad).
    pub fn deflection_limit(&self) -> f64 {
        self.limit
    }
    /// Joint deflection limit limit - |sigma| (rad).
    pub fn phi_max(&self, sigma: f64) -> f64 {
        self.limit - sigma.abs()
    }

    /// Value and derivatives at `(phi, sigma)`.
    #[inline]
    pub fn eval(&self, phi: f64, sigma: f64) -> ElasticEval {
        let (ka, kb, ke) = (self.ka, self.kb, self.ke);
        // Separable product form (no cancellation between the two springs):
        // V = (2/ke) C(sigma) cosh(ke phi) - 2 (ka + kb)/ke, C = kb e^{ke sigma} + ka e^{-ke sigma}.
        let (ep, em) = ((ke * sigma).exp(), (-ke * sigma).exp());
        let c = kb * ep + ka * em;
        let dc = ke * (kb * ep - ka * em);
        let (sp, cp) = ((ke * phi).sinh(), (ke * phi).cosh());
        let tau = 2.0 * c * sp;
        ElasticEval {
            // (2/ke)(C (cosh - 1) + (C - ka - kb)) with cosh - 1 = 2 sinh^2(x/2) and
            // C - ka - kb = kb expm1(ke sigma) + ka expm1(-ke sigma): no cancellation near 0
            potential: 2.0 / ke
                * (c * 2.0 * (0.5 * ke * phi).sinh().powi(2)
                    + (kb * (ke * sigma).exp_m1() + ka * (-ke * sigma).exp_m1())),
            tau,
            k_phi: 2.0 * ke * c * cp,
            dk_dphi: ke * ke * tau,
            dtau_dsigma: 2.0 * dc * sp,
            dv_dsigma: 2.0 / ke * dc * cp,
            j_r: 0.0,
            dj_r_dphi: 0.0,
        }
    }
}
