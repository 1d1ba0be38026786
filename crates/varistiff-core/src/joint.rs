//! A joint's immutable, validated parameters: its elastic element, its inertias and its
//! motor limits (the "model" half of the model/data split; state lives elsewhere).

use crate::elastic::ElasticElement;
use crate::error::{positive, Result, VsaError};

/// Inertias of the full model (4), all on the link side of the gear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertias {
    /// Motor inertia reflected through the gear, J_theta (kg m^2, > 0).
    pub j_theta: f64,
    /// Link inertia about the joint axis, J_q (kg m^2, > 0).
    pub j_q: f64,
    /// Circular-spline inertia J_c (kg m^2, >= 0); enters (4) as alpha^2 J_c.
    pub j_c: f64,
    /// Roller (and slider) inertia J_r in the roller coordinate r (kg for a linear r, >= 0).
    pub j_r: f64,
    /// Stiffness adjuster inertia J_sigma (kg m^2 or kg, per the element's sigma unit, >= 0).
    pub j_sigma: f64,
    /// Harmonic-drive reduction ratio n (> 0); alpha = n / (n + 1) in (1)-(2).
    pub gear_ratio: f64,
}

impl Inertias {
    /// Validates every field: J_theta, J_q, gear_ratio > 0; J_c, J_r, J_sigma >= 0.
    pub fn validate(&self) -> Result<()> {
        positive("J_theta", self.j_theta)?;
        positive("J_q", self.j_q)?;
        positive("gear_ratio", self.gear_ratio)?;
        for (name, v) in [
            ("J_c", self.j_c),
            ("J_r", self.j_r),
            ("J_sigma", self.j_sigma),
        ] {
            crate::error::finite(name, v)?;
            if v < 0.0 {
                return Err(VsaError::Invalid {
                    name,
                    value: v,
                    valid: "must be >= 0",
                });
            }
        }
        Ok(())
    }

    /// alpha = n / (n + 1), eq. (1).
    pub fn alpha(&self) -> f64 {
        self.gear_ratio / (self.gear_ratio + 1.0)
    }
}

/// Default motor speed limit `dtheta_max` of a joint built with [`Joint::new`] (rad/s,
/// link side): none. The built-ins set their own (`catalog`, docs/parameters.md).
pub const DEFAULT_DTHETA_MAX: f64 = f64::INFINITY;
/// Default adjuster speed limit `dsigma_max` of a joint built with [`Joint::new`] (sigma
/// unit/s): none.
pub const DEFAULT_DSIGMA_MAX: f64 = f64::INFINITY;

/// A joint: elastic element, inertias and motor limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    element: ElasticElement,
    inertias: Inertias,
    tau_theta_max: f64,
    dtheta_max: f64,
    dsigma_max: f64,
}

impl Joint {
    /// `tau_theta_max`: the positioning motor's torque limit on the link side (N m, > 0;
    /// `f64::INFINITY` for none).
    pub fn new(element: ElasticElement, inertias: Inertias, tau_theta_max: f64) -> Result<Self> {
        inertias.validate()?;
        if tau_theta_max.is_nan() || tau_theta_max <= 0.0 {
            return Err(VsaError::NotPositive {
                name: "tau_theta_max",
                value: tau_theta_max,
            });
        }
        Ok(Self {
            element,
            inertias,
            tau_theta_max,
            dtheta_max: DEFAULT_DTHETA_MAX,
            dsigma_max: DEFAULT_DSIGMA_MAX,
        })
    }

    /// A copy with the speed limits `dtheta_max` (the positioning motor's speed limit on
    /// the link side, rad/s, > 0, `f64::INFINITY` for none) and `dsigma_max` (the stiffness
    /// adjuster's speed limit, sigma unit/s, > 0, may be infinite). The simulator does not
    /// enforce them (a motor model is the controller's business); the optimal control of
    /// explosive motions (docs/optimal-control.md) takes them as constraints.
    pub fn with_speed_limits(&self, dtheta_max: f64, dsigma_max: f64) -> Result<Self> {
        for (name, v) in [("dtheta_max", dtheta_max), ("dsigma_max", dsigma_max)] {
            if v.is_nan() || v <= 0.0 {
                return Err(VsaError::NotPositive { name, value: v });
            }
        }
        Ok(Self {
            dtheta_max,
            dsigma_max,
            ..self.clone()
        })
    }
    /// The elastic element.
    pub fn element(&self) -> &ElasticElement {
        &self.element
    }
    /// The inertias.
    pub fn inertias(&self) -> &Inertias {
        &self.inertias
    }
    /// Motor torque limit (N m).
    pub fn tau_theta_max(&self) -> f64 {
        self.tau_theta_max
    }
    /// Motor speed limit on the link side (rad/s; infinite for none).
    pub fn dtheta_max(&self) -> f64 {
        self.dtheta_max
    }
    /// Adjuster speed limit (sigma unit/s; infinite for none).
    pub fn dsigma_max(&self) -> f64 {
        self.dsigma_max
    }
    /// A copy with other inertias (validated), e.g. for a changed payload; the limits stay.
    pub fn with_inertias(&self, inertias: Inertias) -> Result<Self> {
        Self::new(self.element.clone(), inertias, self.tau_theta_max)?
            .with_speed_limits(self.dtheta_max, self.dsigma_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;

    #[test]
    fn speed_limits_default_to_none_and_are_validated() {
        let qa = catalog::qa_joint().unwrap();
        let plain = Joint::new(qa.element().clone(), *qa.inertias(), 100.0).unwrap();
        assert_eq!(plain.dtheta_max(), DEFAULT_DTHETA_MAX);
        assert_eq!(plain.dsigma_max(), DEFAULT_DSIGMA_MAX);
        let j = plain.with_speed_limits(2.5, 0.7).unwrap();
        assert_eq!((j.dtheta_max(), j.dsigma_max()), (2.5, 0.7));
        // the limits survive a change of inertias
        let k = j.with_inertias(*qa.inertias()).unwrap();
        assert_eq!((k.dtheta_max(), k.dsigma_max()), (2.5, 0.7));
        assert!(plain
            .with_speed_limits(f64::INFINITY, f64::INFINITY)
            .is_ok());
        for (a, b) in [(0.0, 1.0), (1.0, -1.0), (f64::NAN, 1.0), (1.0, f64::NAN)] {
            assert!(matches!(
                plain.with_speed_limits(a, b),
                Err(VsaError::NotPositive { .. })
            ));
        }
        // the built-ins carry their documented (assumed) limits
        assert_eq!(qa.dtheta_max(), 3.0);
        assert!((qa.dsigma_max() - 1.5).abs() < 1e-12);
    }
}
