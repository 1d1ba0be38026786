//! Linear spring (series elastic actuator): V = k phi^2 / 2, tau = k phi, k_phi = k.
//! It has no stiffness adjuster; its sigma range is the single point 0.

use super::ElasticEval;
use crate::error::{positive, Result};

/// Linear spring element.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSpring {
    k: f64,
    phi_max: f64,
}

impl LinearSpring {
    /// `k`: stiffness (N m/rad, > 0); `phi_max`: deflection limit (rad, > 0).
    pub fn new(k: f64, phi_max: f64) -> Result<Self> {
        positive("k", k)?;
        positive("phi_max", phi_max)?;
        let e = Self { k, phi_max };
        super::check_representable(|p, s| e.eval(p, s), |_| phi_max, 0.0, 0.0)?;
        Ok(e)
    }
    /// Stiffness (N m/rad).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// Deflection limit (rad).
    pub fn phi_max(&self) -> f64 {
        self.phi_max
    }
    /// Value and derivatives at `phi` (sigma is ignored).
    #[inline]
    pub fn eval(&self, phi: f64, _sigma: f64) -> ElasticEval {
        ElasticEval {
            potential: 0.5 * self.k * phi * phi,
            tau: self.k * phi,
            k_phi: self.k,
            ..ElasticEval::default()
        }
    }
}
