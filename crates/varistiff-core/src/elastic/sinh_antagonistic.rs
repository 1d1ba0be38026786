//! Antagonistic sinh springs: the qbmove / VSA-Cube family (Pisa), two motors.
//!
//! Mapping (see [`super::antagonistic`]): phi_1 = phi + sigma, phi_2 = phi - sigma, with
//! sigma = (theta_1 - theta_2)/2 the co-contraction (rad, in [0, sigma_max]; larger is
//! stiffer). Each spring's potential is (k/a)(cosh(a phi_i) - 1), so
//!
//!   V       = (k/a) [cosh(a phi_1) + cosh(a phi_2) - 2]
//!   tau     = k [sinh(a phi_1) + sinh(a phi_2)]   = 2k sinh(a phi) cosh(a sigma)
//!   k_phi   = a k [cosh(a phi_1) + cosh(a phi_2)] = 2ak cosh(a phi) cosh(a sigma)
//!   dk/dphi = a^2 k [sinh(a phi_1) + sinh(a phi_2)]
//!   dtau/dsigma = a k [cosh(a phi_1) - cosh(a phi_2)]
//!   dV/dsigma   = k [sinh(a phi_1) - sinh(a phi_2)]
//!
//! The reference law tau = k sinh(a phi_1) + k sinh(a phi_2) is dV/dphi of this V. V(0, 0) = 0.
//! Evaluated in the product forms (V = (2k/a)(cosh(a phi) cosh(a sigma) - 1),
//! dtau/dsigma = 2ak sinh(a phi) sinh(a sigma), dV/dsigma = 2k cosh(a phi) sinh(a sigma)),
//! which avoid the cancellation of the two large spring terms at high co-contraction.

use super::antagonistic::validate_range;
use super::ElasticEval;
use crate::error::{positive, Result};

/// qbmove-type element.
#[derive(Clone, Debug, PartialEq)]
pub struct SinhAntagonistic {
    k: f64,
    a: f64,
    sigma_max: f64,
    limit: f64,
}

impl SinhAntagonistic {
    /// `k`: torque scale of one spring (N m, > 0); `a`: exponent (1/rad, > 0);
    /// `sigma_max`: largest co-contraction (rad, 0 < sigma_max < deflection_limit);
    /// `deflection_limit`: largest deflection of one spring |phi_i| (rad, > 0).
    pub fn new(k: f64, a: f64, sigma_max: f64, deflection_limit: f64) -> Result<Self> {
        positive("k", k)?;
        positive("a", a)?;
        validate_range(deflection_limit, sigma_max)?;
        let e = Self {
            k,
            a,
            sigma_max,
            limit: deflection_limit,
        };
        super::check_representable(|p, s| e.eval(p, s), |s| e.phi_max(s), 0.0, sigma_max)?;
        Ok(e)
    }
    /// Torque scale k (N m).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// Exponent a (1/rad).
    pub fn a(&self) -> f64 {
        self.a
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
        let (k, a) = (self.k, self.a);
        // Product forms (sum-to-product of the two springs' terms): no cancellation at large
        // co-contraction, where each spring's torque is much larger than their sum.
        let (sp, cp) = ((a * phi).sinh(), (a * phi).cosh());
        let (ss, cs) = ((a * sigma).sinh(), (a * sigma).cosh());
        ElasticEval {
            // (k/a)(cosh x1 + cosh x2 - 2) = (2k/a)(cp cs - 1), grouped for precision near 0
            potential: 2.0 * k / a * ((cp - 1.0) * cs + (cs - 1.0)),
            tau: 2.0 * k * sp * cs,
            k_phi: 2.0 * a * k * cp * cs,
            dk_dphi: 2.0 * a * a * k * sp * cs,
            dtau_dsigma: 2.0 * a * k * sp * ss,
            dv_dsigma: 2.0 * k * cp * ss,
            j_r: 0.0,
            dj_r_dphi: 0.0,
        }
    }
}
