//! Cam lift profiles `f(phi)` of the cam-roller mechanism: the roller displacement (m) as a
//! function of the deflection (rad). Every profile is even, with f(0) = 0 and f'(0) = 0.

use super::spline::SplineProfile;
use crate::error::{positive, Result, VsaError};

/// Cam lift `f(phi)` and its first three derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CamLift {
    /// f (m)
    pub f: f64,
    /// df/dphi (m/rad)
    pub df: f64,
    /// d2f/dphi2 (m/rad^2)
    pub d2f: f64,
    /// d3f/dphi3 (m/rad^3)
    pub d3f: f64,
}

/// A cam lift profile as data.
#[derive(Clone, Debug, PartialEq)]
pub enum CamProfile {
    /// Circular groove: the roller centre runs on a circle of radius `rho` (m) at contact
    /// radius `radius` (m): f = rho - sqrt(rho^2 - (radius phi)^2). Valid for
    /// |radius phi| < rho.
    CircularGroove {
        /// Groove radius rho (m, > 0).
        rho: f64,
        /// Contact radius of the roller on the cam (m, > 0).
        radius: f64,
    },
    /// Even polynomial f = `c[0] phi^2 + c[1] phi^4 + c[2] phi^6 + c[3] phi^8` (m).
    Polynomial {
        /// c[0..4] of phi^2, phi^4, phi^6, phi^8 (m/rad^2, m/rad^4, ...).
        coeffs: [f64; 4],
    },
    /// Even C2 cubic spline through user samples of f(phi) for phi >= 0 (see
    /// [`CamProfile::from_samples`]). Defined for |phi| <= the last sample.
    Spline(SplineProfile),
}

impl CamProfile {
    /// A validated circular-groove profile; `rho` > 0 (m), `radius` > 0 (m).
    pub fn circular_groove(rho: f64, radius: f64) -> Result<Self> {
        positive("rho", rho)?;
        positive("radius", radius)?;
        Ok(CamProfile::CircularGroove { rho, radius })
    }

    /// A validated even polynomial; coefficients finite, `c[0]` > 0 (so that the stiffness
    /// at zero deflection is positive), the others >= 0 (a monotone, convex lift).
    pub fn polynomial(coeffs: [f64; 4]) -> Result<Self> {
        positive("c2", coeffs[0])?;
        for (i, &c) in coeffs.iter().enumerate().skip(1) {
            const NAMES: [&str; 4] = ["c2", "c4", "c6", "c8"];
            crate::error::finite(NAMES[i], c)?;
            if c < 0.0 {
                return Err(VsaError::Invalid {
                    name: NAMES[i],
                    value: c,
                    valid: "must be >= 0 (monotone, convex cam lift)",
                });
            }
        }
        Ok(CamProfile::Polynomial { coeffs })
    }

    /// A validated spline profile through samples `f_samples[i] = f(phi_samples[i])`
    /// (phi in rad, f in m): at least 4 samples, finite, `phi_samples` strictly increasing
    /// from 0, `f_samples[0] = 0`, `f_samples` non-decreasing, and a non-decreasing spline.
    /// f'(0) = 0 holds by the even extension.
    pub fn from_samples(phi_samples: &[f64], f_samples: &[f64]) -> Result<Self> {
        Ok(CamProfile::Spline(SplineProfile::new(
            phi_samples,
            f_samples,
        )?))
    }

    /// The largest |phi| (rad) at which the profile is defined (infinite if unbounded).
    /// Circular groove: open bound rho / radius; spline: closed bound at the last sample.
    pub fn domain_limit(&self) -> f64 {
        match self {
            CamProfile::CircularGroove { rho, radius } => rho / radius,
            CamProfile::Polynomial { .. } => f64::INFINITY,
            CamProfile::Spline(s) => s.phi_end(),
        }
    }

    /// Whether a deflection limit `phi_max` (rad) lies inside the profile's domain.
    pub fn admits(&self, phi_max: f64) -> bool {
        match self {
            CamProfile::Spline(s) => phi_max <= s.phi_end(),
            _ => phi_max < self.domain_limit(),
        }
    }

    /// Lift and derivatives at `phi`.
    #[inline]
    pub fn lift(&self, phi: f64) -> CamLift {
        match *self {
            CamProfile::Spline(ref s) => s.lift(phi),
            CamProfile::CircularGroove { rho, radius } => {
                // f = rho - s, s = sqrt(rho^2 - R^2 phi^2)
                let r2 = radius * radius;
                let s2 = rho * rho - r2 * phi * phi;
                let s = s2.sqrt();
                let f = rho - s;
                let df = r2 * phi / s;
                let d2f = r2 * rho * rho / (s2 * s);
                let d3f = 3.0 * r2 * r2 * rho * rho * phi / (s2 * s2 * s);
                CamLift { f, df, d2f, d3f }
            }
            CamProfile::Polynomial { coeffs: c } => {
                let p2 = phi * phi;
                let f = p2 * (c[0] + p2 * (c[1] + p2 * (c[2] + p2 * c[3])));
                let df =
                    phi * (2.0 * c[0] + p2 * (4.0 * c[1] + p2 * (6.0 * c[2] + p2 * 8.0 * c[3])));
                let d2f = 2.0 * c[0] + p2 * (12.0 * c[1] + p2 * (30.0 * c[2] + p2 * 56.0 * c[3]));
                let d3f = phi * (24.0 * c[1] + p2 * (120.0 * c[2] + p2 * 336.0 * c[3]));
                CamLift { f, df, d2f, d3f }
            }
        }
    }
}
