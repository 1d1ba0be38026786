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
        let (x1, x2) = (a * (phi + sigma), a * (phi - sigma));
        let (s1, c1) = (x1.sinh(), x1.cosh());
        let (s2, c2) = (x2.sinh(), x2.cosh());
        ElasticEval {
            potential: k / a * ((c1 - 1.0) + (c2 - 1.0)),
            tau: k * (s1 + s2),
            k_phi: a * k * (c1 + c2),
            dk_dphi: a * a * k * (s1 + s2),
            dtau_dsigma: a * k * (c1 - c2),
            dv_dsigma: k * (s1 - s2),
            j_r: 0.0,
            dj_r_dphi: 0.0,
        }
    }
}
