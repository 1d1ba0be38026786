//! Cam disk, roller and linear spring: the DLR VS-Joint mechanism (paper Figs. 3-4).
//!
//! Sign convention of sigma: the paper writes 2P = k (sigma_p - f)^2 with a signed spring-base
//! position sigma_p that must be negative for a centring torque ("a stiffer preset is
//! achieved by moving the spring base downwards"). We use the preload `sigma = -sigma_p`
//! (m, the spring compression at zero deflection, >= 0) so that a larger sigma is stiffer:
//!
//!   V      = k/2 (sigma + f)^2                       (3)
//!   tau    = k (sigma + f) f'                        (7)
//!   k_phi  = k (f'^2 + (sigma + f) f'')              (10)
//!   dk/dphi = k (3 f' f'' + (sigma + f) f''')
//!   dtau/dsigma = k f',  dV/dsigma = k (sigma + f)

use super::cam_profile::CamProfile;
use super::ElasticEval;
use crate::error::{in_range, positive, Result, VsaError};

/// Cam-roller-spring element.
#[derive(Clone, Debug, PartialEq)]
pub struct CamRollerSpring {
    k: f64,
    profile: CamProfile,
    sigma_min: f64,
    sigma_max: f64,
    phi_max: f64,
}

impl CamRollerSpring {
    /// `k`: spring rate (N/m, > 0); `profile`: cam lift; `sigma_min`, `sigma_max`: preload
    /// range (m, 0 <= sigma_min < sigma_max); `phi_max`: deflection limit (rad, > 0 and
    /// inside the profile's domain).
    pub fn new(
        k: f64,
        profile: CamProfile,
        sigma_min: f64,
        sigma_max: f64,
        phi_max: f64,
    ) -> Result<Self> {
        positive("k", k)?;
        positive("sigma_max", sigma_max)?;
        in_range("sigma_min", sigma_min, 0.0, sigma_max)?;
        if sigma_min >= sigma_max {
            return Err(VsaError::Invalid {
                name: "sigma_min",
                value: sigma_min,
                valid: "must be < sigma_max",
            });
        }
        positive("phi_max", phi_max)?;
        let limit = profile.domain_limit();
        if !profile.admits(phi_max) {
            return Err(VsaError::OutOfRange {
                name: "phi_max",
                value: phi_max,
                min: 0.0,
                max: limit,
            });
        }
        let e = Self {
            k,
            profile,
            sigma_min,
            sigma_max,
            phi_max,
        };
        e.check_stiffness_positive()?;
        super::check_representable(|p, s| e.eval(p, s), |_| phi_max, sigma_min, sigma_max)?;
        Ok(e)
    }

    /// Spring rate k (N/m).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// Cam lift profile.
    pub fn profile(&self) -> &CamProfile {
        &self.profile
    }
    /// Smallest preload (m).
    pub fn sigma_min(&self) -> f64 {
        self.sigma_min
    }
    /// Largest preload (m).
    pub fn sigma_max(&self) -> f64 {
        self.sigma_max
    }
    /// Deflection limit (rad).
    pub fn phi_max(&self) -> f64 {
        self.phi_max
    }

    /// Checks k_phi > 0 for 0 < |phi| <= phi_max at both ends of the sigma range (k_phi is
    /// affine in sigma, so this covers the whole range): the torque is then strictly
    /// increasing in phi and the deflection for a torque is unique. Dense grid of 2000 points
    /// plus the spline knots.
    fn check_stiffness_positive(&self) -> Result<()> {
        const N: usize = 2000;
        let knots: &[f64] = match &self.profile {
            CamProfile::Spline(s) => s.knots(),
            _ => &[],
        };
        let grid = (1..=N).map(|i| self.phi_max * i as f64 / N as f64);
        let extra = knots
            .iter()
            .copied()
            .filter(|&x| x > 0.0 && x <= self.phi_max);
        for phi in grid.chain(extra) {
            for sigma in [self.sigma_min, self.sigma_max] {
                let kp = self.eval(phi, sigma).k_phi;
                if kp.is_nan() || kp <= 0.0 {
                    return Err(VsaError::Invalid {
                        name: "profile",
                        value: phi,
                        valid: "the stiffness k_phi must be > 0 for 0 < |phi| <= phi_max \
                                (cam too concave at this phi)",
                    });
                }
            }
        }
        Ok(())
    }

    /// Value and derivatives at `(phi, sigma)`.
    #[inline]
    pub fn eval(&self, phi: f64, sigma: f64) -> ElasticEval {
        let c = self.profile.lift(phi);
        let s = sigma + c.f;
        let k = self.k;
        ElasticEval {
            potential: 0.5 * k * s * s,
            tau: k * s * c.df,
            k_phi: k * (c.df * c.df + s * c.d2f),
            dk_dphi: k * (3.0 * c.df * c.d2f + s * c.d3f),
            dtau_dsigma: k * c.df,
            dv_dsigma: k * s,
            j_r: c.df,
            dj_r_dphi: c.d2f,
        }
    }
}
