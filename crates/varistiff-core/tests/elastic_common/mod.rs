//! Elements shared by the elastic/preset integration tests (included with `mod`).
#![allow(dead_code)]

use varistiff_core::catalog;
use varistiff_core::elastic::{CamProfile, CamRollerSpring, ElasticElement};

/// Circular-groove lift sampled at 13 points on [0, 0.27] rad.
pub fn sampled_profile() -> CamProfile {
    let (rho, r): (f64, f64) = (0.010, 0.030);
    let phi: Vec<f64> = (0..13).map(|i| 0.0225 * i as f64).collect();
    let f: Vec<f64> = phi
        .iter()
        .map(|p| rho - (rho * rho - (r * p) * (r * p)).sqrt())
        .collect();
    CamProfile::from_samples(&phi, &f).unwrap()
}

/// Every element kind: the five catalog joints, a spline cam and a polynomial cam.
pub fn all_elements() -> Vec<(&'static str, ElasticElement)> {
    let mut v: Vec<(&'static str, ElasticElement)> = catalog::JOINT_NAMES
        .iter()
        .map(|&n| (n, catalog::by_name(n).unwrap().unwrap().element().clone()))
        .collect();
    v.push((
        "spline_cam",
        ElasticElement::CamRoller(
            CamRollerSpring::new(100_000.0, sampled_profile(), 0.002, 0.03, 0.2).unwrap(),
        ),
    ));
    v.push((
        "polynomial_cam",
        ElasticElement::CamRoller(
            CamRollerSpring::new(
                50_000.0,
                CamProfile::polynomial([0.05, 0.3, 0.0, 0.0]).unwrap(),
                0.001,
                0.03,
                0.25,
            )
            .unwrap(),
        ),
    ));
    v
}
