//! Elastic elements: the potential `V(phi, sigma)` of a joint's spring mechanism and its
//! derivatives. `phi = theta - q` is the deflection (rad), `sigma` the stiffness adjuster
//! position (unit per element, documented on each). The joint torque is `tau = dV/dphi`
//! and the instantaneous stiffness `k_phi = dtau/dphi` (paper eqs. (7), (10)).
//!
//! Elements are an enum rather than trait objects: parameters are plain data, evaluation is
//! statically dispatched and allocation-free, and the Python layer can hold any of them.

pub mod antagonistic;
mod bavs;
mod cam_profile;
mod cam_roller;
mod linear;
mod quasi_antagonistic;
mod sinh_antagonistic;
mod spline;

pub use bavs::Bavs;
pub use cam_profile::{CamLift, CamProfile};
pub use cam_roller::CamRollerSpring;
pub use linear::LinearSpring;
pub use quasi_antagonistic::QuasiAntagonistic;
pub use sinh_antagonistic::SinhAntagonistic;
pub use spline::SplineProfile;

use crate::error::{finite, in_range, Result, VsaError};

/// Construction check shared by the elements: at the corners and midpoints of the valid
/// domain (sigma at both ends and the middle, phi at 0 and +-phi_max(sigma)) every field of
/// the evaluation is finite and k_phi is a positive normal number. Rejects parameter sets
/// so extreme that the model overflows or its stiffness underflows inside the ranges (the
/// inverses and the controller rely on a finite, positive k_phi).
pub(crate) fn check_representable(
    eval: impl Fn(f64, f64) -> ElasticEval,
    phi_max: impl Fn(f64) -> f64,
    sigma_min: f64,
    sigma_max: f64,
) -> Result<()> {
    const VALID: &str = "the potential, torque and stiffness must stay finite with k_phi > 0 \
                         over |phi| <= phi_max and the sigma range (parameters too extreme)";
    let mid = 0.5 * sigma_min + 0.5 * sigma_max;
    for sigma in [sigma_min, mid, sigma_max] {
        let m = phi_max(sigma);
        for phi in [0.0, m, -m, 0.5 * m, -0.5 * m, 0.25 * m] {
            let e = eval(phi, sigma);
            let all = [
                e.potential,
                e.tau,
                e.k_phi,
                e.dk_dphi,
                e.dtau_dsigma,
                e.dv_dsigma,
                e.j_r,
                e.dj_r_dphi,
            ];
            if let Some(v) = all.iter().find(|v| !v.is_finite()) {
                return Err(VsaError::Invalid {
                    name: "parameters",
                    value: *v,
                    valid: VALID,
                });
            }
            if e.k_phi.is_nan() || e.k_phi < f64::MIN_POSITIVE {
                return Err(VsaError::Invalid {
                    name: "parameters",
                    value: e.k_phi,
                    valid: VALID,
                });
            }
        }
    }
    Ok(())
}

/// Value and derivatives of an elastic element at one `(phi, sigma)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElasticEval {
    /// Potential energy V (J).
    pub potential: f64,
    /// Joint torque tau = dV/dphi (N m).
    pub tau: f64,
    /// Instantaneous stiffness k_phi = dtau/dphi (N m/rad).
    pub k_phi: f64,
    /// dk_phi/dphi (N m/rad^2).
    pub dk_dphi: f64,
    /// dtau/dsigma (N m per sigma unit).
    pub dtau_dsigma: f64,
    /// dV/dsigma: the static load on the stiffness adjuster (N or N m, per sigma unit).
    pub dv_dsigma: f64,
    /// Roller transmission j_r = dr/dphi of the roller coordinate r (m/rad; 0 where the
    /// element has no modelled roller). Enters the variable inertia J_rv = j_r^2 J_r of (4).
    pub j_r: f64,
    /// dj_r/dphi (m/rad^2), for the centrifugal terms c_theta, c_q of (4).
    pub dj_r_dphi: f64,
}

/// A joint's elastic mechanism.
#[derive(Clone, Debug, PartialEq)]
pub enum ElasticElement {
    /// Cam disk, roller and linear spring (DLR VS-Joint, eqs. (3), (7), (10)).
    CamRoller(CamRollerSpring),
    /// Quasi-antagonistic exponential law (DLR QA-Joint, eqs. (19)-(20)).
    QuasiAntagonistic(QuasiAntagonistic),
    /// Linear spring (series elastic actuator, fixed stiffness).
    Linear(LinearSpring),
    /// Antagonistic sinh springs, two motors (qbmove / VSA-Cube family).
    SinhAntagonistic(SinhAntagonistic),
    /// Bidirectional antagonistic springs with cams, two motors (DLR BAVS, ref. \[19\]).
    Bavs(Bavs),
}

impl ElasticElement {
    /// Short machine name of the element kind.
    pub fn kind(&self) -> &'static str {
        match self {
            ElasticElement::CamRoller(_) => "cam_roller",
            ElasticElement::QuasiAntagonistic(_) => "quasi_antagonistic",
            ElasticElement::Linear(_) => "linear",
            ElasticElement::SinhAntagonistic(_) => "sinh_antagonistic",
            ElasticElement::Bavs(_) => "bavs",
        }
    }

    /// Value and derivatives at `(phi, sigma)`. No range check: the hot path. Outside the
    /// valid domain the result may be non-finite; use [`Self::checked_eval`] at API edges.
    #[inline]
    pub fn eval(&self, phi: f64, sigma: f64) -> ElasticEval {
        match self {
            ElasticElement::CamRoller(e) => e.eval(phi, sigma),
            ElasticElement::QuasiAntagonistic(e) => e.eval(phi, sigma),
            ElasticElement::Linear(e) => e.eval(phi, sigma),
            ElasticElement::SinhAntagonistic(e) => e.eval(phi, sigma),
            ElasticElement::Bavs(e) => e.eval(phi, sigma),
        }
    }

    /// [`Self::eval`] after checking that `phi` and `sigma` are finite and in range; a
    /// result that overflows (extreme but valid parameters) is a [`crate::VsaError::NonFinite`]
    /// naming the first non-finite field ("potential", "tau", "k_phi", ...).
    pub fn checked_eval(&self, phi: f64, sigma: f64) -> Result<ElasticEval> {
        self.check_state(phi, sigma)?;
        let e = self.eval(phi, sigma);
        for (name, v) in [
            ("potential", e.potential),
            ("tau", e.tau),
            ("k_phi", e.k_phi),
            ("dk_dphi", e.dk_dphi),
            ("dtau_dsigma", e.dtau_dsigma),
            ("dv_dsigma", e.dv_dsigma),
            ("j_r", e.j_r),
            ("dj_r_dphi", e.dj_r_dphi),
        ] {
            finite(name, v)?;
        }
        Ok(e)
    }

    /// Checks `sigma` against [`Self::sigma_range`] and `|phi|` against [`Self::phi_max`].
    pub fn check_state(&self, phi: f64, sigma: f64) -> Result<()> {
        let (lo, hi) = self.sigma_range();
        in_range("sigma", sigma, lo, hi)?;
        finite("phi", phi)?;
        let m = self.phi_max(sigma);
        in_range("phi", phi, -m, m)?;
        Ok(())
    }

    /// Valid interval of the stiffness adjuster position `[sigma_min, sigma_max]`.
    pub fn sigma_range(&self) -> (f64, f64) {
        match self {
            ElasticElement::CamRoller(e) => (e.sigma_min(), e.sigma_max()),
            ElasticElement::QuasiAntagonistic(e) => (e.sigma_min(), e.sigma_max()),
            ElasticElement::Linear(_) => (0.0, 0.0),
            ElasticElement::SinhAntagonistic(e) => (0.0, e.sigma_max()),
            ElasticElement::Bavs(e) => (0.0, e.sigma_max()),
        }
    }

    /// Mechanical deflection limit |phi| <= phi_max (rad) at preset `sigma`. Constant for the
    /// single-spring elements; `limit - |sigma|` for the two-motor antagonistic ones.
    pub fn phi_max(&self, sigma: f64) -> f64 {
        match self {
            ElasticElement::CamRoller(e) => e.phi_max(),
            ElasticElement::QuasiAntagonistic(e) => e.phi_max(),
            ElasticElement::Linear(e) => e.phi_max(),
            ElasticElement::SinhAntagonistic(e) => e.phi_max(sigma),
            ElasticElement::Bavs(e) => e.phi_max(sigma),
        }
    }

    /// Derivative of the deflection limit [`Self::phi_max`] with respect to sigma (rad per
    /// sigma unit): 0 for the single-spring elements (constant limit), `-sign(sigma)` for
    /// the two-motor antagonistic ones (`limit - |sigma|`; at sigma = 0, the lower end of
    /// their range, the right derivative -1). Needed for dV/dsigma inside the end stop.
    #[inline]
    pub fn dphi_max_dsigma(&self, sigma: f64) -> f64 {
        match self {
            ElasticElement::SinhAntagonistic(_) | ElasticElement::Bavs(_) => {
                if sigma < 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
            ElasticElement::CamRoller(_)
            | ElasticElement::QuasiAntagonistic(_)
            | ElasticElement::Linear(_) => 0.0,
        }
    }

    /// The largest deflection limit over the sigma range (rad).
    pub fn phi_max_overall(&self) -> f64 {
        let (lo, hi) = self.sigma_range();
        self.phi_max(lo).max(self.phi_max(hi))
    }

    /// The adjuster position of the stiffest preset (the "100 % preset").
    pub fn sigma_stiffest(&self) -> f64 {
        let (lo, hi) = self.sigma_range();
        if self.eval(0.0, hi).k_phi >= self.eval(0.0, lo).k_phi {
            hi
        } else {
            lo
        }
    }

    /// The adjuster position of a preset fraction `p` in `[0, 1]`: 1 is the stiffest end
    /// of the sigma range, 0 the softest, linear in sigma in between.
    pub fn sigma_from_fraction(&self, p: f64) -> Result<f64> {
        in_range("preset", p, 0.0, 1.0)?;
        let (lo, hi) = self.sigma_range();
        let stiff = self.sigma_stiffest();
        let soft = if stiff == hi { lo } else { hi };
        // clamped: the interpolation can round one ulp past an end of the range
        Ok((soft + p * (stiff - soft)).clamp(lo, hi))
    }
}
