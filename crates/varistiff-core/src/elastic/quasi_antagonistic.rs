//! Quasi-antagonistic exponential element: the DLR QA-Joint (paper appendix).
//!
//!   V      = (2a/b) e^{-b sigma} (cosh(b phi) - 1)
//!   tau    = 2a e^{-b sigma} sinh(b phi)  = a e^{-b sigma}(e^{b phi} - e^{-b phi})   (19)
//!   k_phi  = 2ab e^{-b sigma} cosh(b phi)                                           (20)
//!   dk/dphi = 2ab^2 e^{-b sigma} sinh(b phi),  dtau/dsigma = -b tau,  dV/dsigma = -b V
//!
//! sigma (rad) is the co-contraction adjuster; a larger sigma is softer. The constant in V
//! is chosen so that V(0, sigma) = 0.

use super::ElasticEval;
use crate::error::{finite, positive, Result, VsaError};

/// QA-Joint element.
#[derive(Clone, Debug, PartialEq)]
pub struct QuasiAntagonistic {
    a: f64,
    b: f64,
    sigma_min: f64,
    sigma_max: f64,
    phi_max: f64,
}

impl QuasiAntagonistic {
    /// `a`: torque scale (N m, > 0); `b`: exponent (1/rad, > 0); `sigma_min < sigma_max`:
    /// adjuster range (rad, finite); `phi_max`: deflection limit (rad, > 0).
    pub fn new(a: f64, b: f64, sigma_min: f64, sigma_max: f64, phi_max: f64) -> Result<Self> {
        positive("a", a)?;
        positive("b", b)?;
        finite("sigma_min", sigma_min)?;
        finite("sigma_max", sigma_max)?;
        if sigma_min >= sigma_max {
            return Err(VsaError::Invalid {
                name: "sigma_min",
                value: sigma_min,
                valid: "must be < sigma_max",
            });
        }
        positive("phi_max", phi_max)?;
        let e = Self {
            a,
            b,
            sigma_min,
            sigma_max,
            phi_max,
        };
        super::check_representable(|p, s| e.eval(p, s), |_| phi_max, sigma_min, sigma_max)?;
        Ok(e)
    }
    /// Torque scale a (N m).
    pub fn a(&self) -> f64 {
        self.a
    }
    /// Exponent b (1/rad).
    pub fn b(&self) -> f64 {
        self.b
    }
    /// Smallest adjuster position (rad).
    pub fn sigma_min(&self) -> f64 {
        self.sigma_min
    }
    /// Largest adjuster position (rad).
    pub fn sigma_max(&self) -> f64 {
        self.sigma_max
    }
    /// Deflection limit (rad).
    pub fn phi_max(&self) -> f64 {
        self.phi_max
    }

    /// Value and derivatives at `(phi, sigma)`.
    #[inline]
    pub fn eval(&self, phi: f64, sigma: f64) -> ElasticEval {
        let (a, b) = (self.a, self.b);
        let e = (-b * sigma).exp();
        let sh = (b * phi).sinh();
        let ch = (b * phi).cosh();
        let potential = 2.0 * a / b * e * (ch - 1.0);
        let tau = 2.0 * a * e * sh;
        ElasticEval {
            potential,
            tau,
            k_phi: 2.0 * a * b * e * ch,
            dk_dphi: 2.0 * a * b * b * e * sh,
            dtau_dsigma: -b * tau,
            dv_dsigma: -b * potential,
            j_r: 0.0,
            dj_r_dphi: 0.0,
        }
    }
}
