//! Gravity torque of a single pendulum link, `g(q) = m g l sin q` (q = 0 hanging down), in the
//! convention of the reduced model (6): `J_q qddot + g(q) = tau + tau_ext`.

use crate::error::{finite, Result};

/// Gravity load `m g l` (N m, finite; 0 for a horizontal joint).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gravity {
    mgl: f64,
}

impl Gravity {
    /// `mgl`: mass times gravity times centre-of-mass distance (N m, finite, any sign).
    pub fn new(mgl: f64) -> Result<Self> {
        finite("mgl", mgl)?;
        Ok(Self { mgl })
    }
    /// No gravity.
    pub fn none() -> Self {
        Self { mgl: 0.0 }
    }
    /// m g l (N m).
    pub fn mgl(&self) -> f64 {
        self.mgl
    }
    /// g(q) = m g l sin q (N m).
    #[inline]
    pub fn torque(&self, q: f64) -> f64 {
        self.mgl * q.sin()
    }
    /// dg/dq = m g l cos q (N m/rad), the gravity term of (9).
    #[inline]
    pub fn stiffness(&self, q: f64) -> f64 {
        self.mgl * q.cos()
    }
    /// d2g/dq2 = -m g l sin q (N m/rad^2).
    #[inline]
    pub fn curvature(&self, q: f64) -> f64 {
        -self.mgl * q.sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn derivatives_match_finite_differences() {
        let g = Gravity::new(3.7).unwrap();
        let h = 1e-6;
        for &q in &[-1.0, 0.0, 0.3, 2.0] {
            let d1 = (g.torque(q + h) - g.torque(q - h)) / (2.0 * h);
            let d2 = (g.stiffness(q + h) - g.stiffness(q - h)) / (2.0 * h);
            assert!((d1 - g.stiffness(q)).abs() < 1e-8);
            assert!((d2 - g.curvature(q)).abs() < 1e-8);
        }
        assert!(Gravity::new(f64::NAN).is_err());
    }
}
