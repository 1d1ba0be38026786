//! Gravity load on the link: a point mass `m` at distance `l` from the joint axis.
//!
//!   V_grav(q) = m g l (1 - cos q)      (q = 0: link hanging straight down, V_grav(0) = 0)
//!   g(q)      = dV_grav/dq = m g l sin q
//!   dg/dq     = m g l cos q
//!
//! g(q) enters the reduced model (6) as `J_q qddot + g(q) = tau + tau_ext` (the sign printed
//! in the paper's (6) is inconsistent with its (9) and (11); this is the Lagrangian form) and
//! dg/dq the linearisation (9).
//!
//! One type for the plant's load and a controller's model of it (`crate::control` re-exports
//! it): the plant is usually given as a pendulum (m, l, g), a controller's model as the
//! one number it needs, m g l ([`Gravity::new`], any sign), which may differ from the
//! plant's (a robustness study's model error).

use crate::error::{finite, Result, VsaError};

/// Gravity model of the link.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Gravity {
    /// No gravity load (horizontal joint axis or compensated).
    #[default]
    None,
    /// Pendulum: mass `m` (kg, >= 0), centre-of-mass distance `l` (m, >= 0), gravitational
    /// acceleration `g` (m/s^2, >= 0, e.g. 9.81).
    Pendulum {
        /// Link mass (kg, >= 0).
        m: f64,
        /// Distance of the centre of mass from the joint axis (m, >= 0).
        l: f64,
        /// Gravitational acceleration (m/s^2, >= 0).
        g: f64,
    },
    /// The load through its product m g l alone (N m, finite, any sign).
    Lumped {
        /// m g l (N m).
        mgl: f64,
    },
}

impl Gravity {
    /// A validated pendulum load; `m`, `l`, `g` finite and >= 0.
    pub fn pendulum(m: f64, l: f64, g: f64) -> Result<Self> {
        let gr = Gravity::Pendulum { m, l, g };
        gr.validate()?;
        Ok(gr)
    }

    /// The load `mgl` = m g l (N m, finite, any sign; 0: no load), as a controller's model
    /// holds it.
    pub fn new(mgl: f64) -> Result<Self> {
        finite("mgl", mgl)?;
        Ok(Gravity::Lumped { mgl })
    }

    /// No load, as a controller's model (m g l = 0).
    pub fn none() -> Self {
        Gravity::Lumped { mgl: 0.0 }
    }

    /// Checks that every parameter is finite (and, for a pendulum, >= 0).
    pub fn validate(&self) -> Result<()> {
        if let Gravity::Lumped { mgl } = *self {
            finite("mgl", mgl)?;
        }
        if let Gravity::Pendulum { m, l, g } = *self {
            for (name, v) in [("m", m), ("l", l), ("g", g)] {
                finite(name, v)?;
                if v < 0.0 {
                    return Err(VsaError::Invalid {
                        name,
                        value: v,
                        valid: "must be >= 0",
                    });
                }
            }
        }
        Ok(())
    }

    /// m g l (N m); 0 for [`Gravity::None`].
    #[inline]
    pub fn scale(&self) -> f64 {
        match *self {
            Gravity::None => 0.0,
            Gravity::Pendulum { m, l, g } => m * g * l,
            Gravity::Lumped { mgl } => mgl,
        }
    }

    /// m g l (N m), the same as [`Self::scale`].
    #[inline]
    pub fn mgl(&self) -> f64 {
        self.scale()
    }

    /// Gravity potential V_grav(q) = m g l (1 - cos q) (J); `q` in rad.
    #[inline]
    pub fn potential(&self, q: f64) -> f64 {
        match *self {
            // `0 * q`, not a plain 0: a non-finite q still gives NaN, as m g l (1 - cos q)
            // did, so a state that left the domain is still reported (same in `torque`).
            Gravity::None => 0.0 * q,
            Gravity::Pendulum { .. } | Gravity::Lumped { .. } => self.scale() * (1.0 - q.cos()),
        }
    }

    /// Gravity torque g(q) = m g l sin q (N m), as in (6), (9), (11), (13).
    #[inline]
    pub fn torque(&self, q: f64) -> f64 {
        match *self {
            Gravity::None => 0.0 * q,
            Gravity::Pendulum { .. } | Gravity::Lumped { .. } => self.scale() * q.sin(),
        }
    }

    /// Gravity stiffness dg/dq = m g l cos q (N m/rad), as in (9).
    #[inline]
    pub fn dtorque_dq(&self, q: f64) -> f64 {
        match *self {
            Gravity::None => 0.0 * q,
            Gravity::Pendulum { .. } | Gravity::Lumped { .. } => self.scale() * q.cos(),
        }
    }

    /// d2g/dq2 = -m g l sin q (N m/rad^2), for the derivatives of (13) along a reference.
    #[inline]
    pub fn d2torque_dq2(&self, q: f64) -> f64 {
        match *self {
            Gravity::None => 0.0 * q,
            Gravity::Pendulum { .. } | Gravity::Lumped { .. } => -self.scale() * q.sin(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let g = Gravity::pendulum(2.0, 0.3, 9.81).unwrap();
        let h = 1e-6;
        for &q in &[-2.0, -0.4, 0.0, 0.7, 3.0] {
            let fd = (g.potential(q + h) - g.potential(q - h)) / (2.0 * h);
            assert!((fd - g.torque(q)).abs() < 1e-7);
            let fd2 = (g.torque(q + h) - g.torque(q - h)) / (2.0 * h);
            assert!((fd2 - g.dtorque_dq(q)).abs() < 1e-7);
        }
        assert_eq!(Gravity::None.torque(1.0), 0.0);
        // without gravity no trigonometry, but a non-finite angle still propagates
        for q in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(Gravity::None.torque(q).is_nan());
            assert!(Gravity::None.potential(q).is_nan());
            assert!(Gravity::None.dtorque_dq(q).is_nan());
        }
        assert_eq!(Gravity::None.potential(-2.5), 0.0);
        assert_eq!(Gravity::None.dtorque_dq(0.3), 0.0);
    }

    /// The lumped load (a controller's model) is the pendulum of the same m g l, of any
    /// sign, with d2g/dq2 the derivative of dg/dq.
    #[test]
    fn lumped_load_is_the_pendulum_of_its_mgl() {
        let p = Gravity::pendulum(2.0, 0.3, 9.81).unwrap();
        let g = Gravity::new(p.scale()).unwrap();
        let h = 1e-6;
        for &q in &[-2.0, -0.4, 0.0, 0.7, 3.0] {
            assert_eq!(g.torque(q), p.torque(q));
            assert_eq!(g.potential(q), p.potential(q));
            let fd = (g.dtorque_dq(q + h) - g.dtorque_dq(q - h)) / (2.0 * h);
            assert!((fd - g.d2torque_dq2(q)).abs() < 1e-7);
            assert_eq!(Gravity::new(-3.7).unwrap().torque(q), -3.7 * q.sin());
            assert_eq!(Gravity::none().torque(q), 0.0 * q.sin());
        }
        assert!(Gravity::new(f64::NAN).is_err());
        assert!(Gravity::Lumped { mgl: f64::INFINITY }.validate().is_err());
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        assert!(matches!(
            Gravity::pendulum(-1.0, 0.3, 9.81),
            Err(VsaError::Invalid { name: "m", .. })
        ));
        assert!(matches!(
            Gravity::pendulum(1.0, f64::NAN, 9.81),
            Err(VsaError::NonFinite { name: "l", .. })
        ));
        assert!(matches!(
            Gravity::pendulum(1.0, 0.3, f64::INFINITY),
            Err(VsaError::NonFinite { name: "g", .. })
        ));
    }
}
