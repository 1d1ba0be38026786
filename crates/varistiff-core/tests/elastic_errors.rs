//! Every bad input returns its typed error naming the parameter.

use varistiff_core::catalog;
use varistiff_core::elastic::{
    Bavs, CamProfile, CamRollerSpring, LinearSpring, QuasiAntagonistic, SinhAntagonistic,
};
use varistiff_core::preset::{
    deflection_for_torque, preset_curves, preset_curves_at, solve_preset, stiffness_envelope,
    stiffness_range_at_torque, torque_range_at_sigma,
};
use varistiff_core::VsaError;

fn named<T: std::fmt::Debug>(r: Result<T, VsaError>, name: &str) -> VsaError {
    let e = r.expect_err("expected an error");
    assert_eq!(e.parameter(), name, "{e:?}");
    assert!(!e.to_string().is_empty());
    e
}

#[test]
fn element_constructors() {
    let nan = f64::NAN;
    let g = || CamProfile::circular_groove(0.01, 0.03).unwrap();
    assert!(matches!(
        named(CamProfile::circular_groove(0.0, 0.03), "rho"),
        VsaError::NotPositive { .. }
    ));
    assert!(matches!(
        named(CamProfile::circular_groove(0.01, nan), "radius"),
        VsaError::NonFinite { .. }
    ));
    named(CamProfile::polynomial([-1.0, 0.0, 0.0, 0.0]), "c2");
    named(CamProfile::polynomial([1.0, -1.0, 0.0, 0.0]), "c4");
    named(CamProfile::polynomial([1.0, 0.0, f64::INFINITY, 0.0]), "c6");
    named(CamRollerSpring::new(0.0, g(), 0.0, 0.01, 0.2), "k");
    named(CamRollerSpring::new(-5.0, g(), 0.0, 0.01, 0.2), "k");
    named(
        CamRollerSpring::new(1e5, g(), -0.001, 0.01, 0.2),
        "sigma_min",
    );
    named(CamRollerSpring::new(1e5, g(), 0.01, 0.01, 0.2), "sigma_min");
    named(CamRollerSpring::new(1e5, g(), 0.0, nan, 0.2), "sigma_max");
    named(CamRollerSpring::new(1e5, g(), 0.0, 0.01, 0.0), "phi_max");
    assert!(matches!(
        named(CamRollerSpring::new(1e5, g(), 0.0, 0.01, 0.34), "phi_max"),
        VsaError::OutOfRange { .. }
    ));
    named(QuasiAntagonistic::new(0.0, 8.0, 0.0, 0.3, 0.2), "a");
    named(QuasiAntagonistic::new(1.0, -8.0, 0.0, 0.3, 0.2), "b");
    named(QuasiAntagonistic::new(1.0, 8.0, nan, 0.3, 0.2), "sigma_min");
    named(QuasiAntagonistic::new(1.0, 8.0, 0.3, 0.3, 0.2), "sigma_min");
    named(QuasiAntagonistic::new(1.0, 8.0, 0.0, 0.3, nan), "phi_max");
    named(LinearSpring::new(0.0, 0.2), "k");
    named(LinearSpring::new(100.0, -0.2), "phi_max");
    named(SinhAntagonistic::new(0.0, 9.0, 0.5, 0.8), "k");
    named(SinhAntagonistic::new(0.002, nan, 0.5, 0.8), "a");
    named(SinhAntagonistic::new(0.002, 9.0, 0.0, 0.8), "sigma_max");
    assert!(matches!(
        named(SinhAntagonistic::new(0.002, 9.0, 0.8, 0.8), "sigma_max"),
        VsaError::OutOfRange { .. }
    ));
    named(
        SinhAntagonistic::new(0.002, 9.0, 0.5, 0.0),
        "deflection_limit",
    );
    named(Bavs::new(0.0, 0.4, 8.7, 0.1, 0.27), "ka");
    named(Bavs::new(0.2, -0.4, 8.7, 0.1, 0.27), "kb");
    named(Bavs::new(0.4, 0.2, 8.7, 0.1, 0.27), "kb");
    named(Bavs::new(0.2, 0.4, 0.0, 0.1, 0.27), "ke");
    named(Bavs::new(0.2, 0.4, 8.7, 0.3, 0.27), "sigma_max");
    named(
        Bavs::new(0.2, 0.4, 8.7, 0.1, f64::INFINITY),
        "deflection_limit",
    );
}

#[test]
fn bad_spline_samples() {
    let phi = [0.0, 0.1, 0.2, 0.3];
    let f = [0.0, 0.001, 0.004, 0.009];
    assert!(CamProfile::from_samples(&phi, &f).is_ok());
    named(CamProfile::from_samples(&phi[..3], &f[..3]), "phi_samples");
    named(CamProfile::from_samples(&phi, &f[..3]), "f_samples");
    named(
        CamProfile::from_samples(&[0.0, 0.1, f64::NAN, 0.3], &f),
        "phi_samples",
    );
    named(
        CamProfile::from_samples(&phi, &[0.0, 0.001, f64::INFINITY, 0.009]),
        "f_samples",
    );
    named(
        CamProfile::from_samples(&[0.05, 0.1, 0.2, 0.3], &f),
        "phi_samples",
    );
    named(
        CamProfile::from_samples(&[0.0, 0.2, 0.1, 0.3], &f),
        "phi_samples",
    );
    named(
        CamProfile::from_samples(&[0.0, 0.1, 0.1, 0.3], &f),
        "phi_samples",
    );
    named(
        CamProfile::from_samples(&phi, &[0.001, 0.001, 0.004, 0.009]),
        "f_samples",
    );
    named(
        CamProfile::from_samples(&phi, &[0.0, 0.004, 0.003, 0.009]),
        "f_samples",
    );
    // monotone samples whose spline overshoots (a step) are rejected
    named(
        CamProfile::from_samples(
            &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5],
            &[0.0, 0.0, 0.0, 0.01, 0.01, 0.01],
        ),
        "f_samples",
    );
    // a valid but too concave profile gives k_phi <= 0 and is rejected by the element
    let flat = CamProfile::from_samples(
        &[0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3],
        &[0.0, 0.002, 0.0035, 0.0045, 0.005, 0.0052, 0.0053],
    )
    .unwrap();
    named(
        CamRollerSpring::new(1e5, flat.clone(), 0.0, 0.01, 0.3),
        "profile",
    );
    // phi_max beyond the last sample
    named(CamRollerSpring::new(1e5, flat, 0.0, 0.01, 0.31), "phi_max");
}

#[test]
fn state_and_preset_inputs() {
    for n in catalog::JOINT_NAMES {
        let j = catalog::by_name(n).unwrap().unwrap();
        let e = j.element();
        let (lo, hi) = e.sigma_range();
        let m = e.phi_max(lo);
        assert!(matches!(
            named(e.check_state(0.0, hi + 1.0), "sigma"),
            VsaError::OutOfRange { .. }
        ));
        named(e.check_state(0.0, f64::NAN), "sigma");
        named(e.check_state(f64::NAN, lo), "phi");
        assert!(matches!(
            named(e.check_state(1.01 * m + 1e-9, lo), "phi"),
            VsaError::OutOfRange { .. }
        ));
        named(e.checked_eval(-1.01 * m - 1e-9, lo), "phi");
        named(e.sigma_from_fraction(1.5), "preset");
        named(deflection_for_torque(e, f64::NAN, lo), "tau");
        named(deflection_for_torque(e, 0.0, lo - 1.0), "sigma");
        named(deflection_for_torque(e, 0.0, f64::INFINITY), "sigma");
        named(torque_range_at_sigma(e, hi + 1.0), "sigma");
        named(solve_preset(e, f64::NAN, 100.0), "tau_d");
        assert!(matches!(
            named(solve_preset(e, 0.0, 0.0), "k_d"),
            VsaError::NotPositive { .. }
        ));
        named(solve_preset(e, 0.0, -3.0), "k_d");
        named(solve_preset(e, 0.0, f64::INFINITY), "k_d");
        named(solve_preset(e, 0.0, 1e12), "stiffness");
        named(solve_preset(e, 1e9, 100.0), "torque");
        named(stiffness_range_at_torque(e, f64::NAN), "tau");
        named(stiffness_range_at_torque(e, -1e9), "torque");
        named(preset_curves(e, 1, 10), "n_sigma");
        named(preset_curves(e, 3, 0), "n_phi");
        named(preset_curves_at(e, &[hi + 1.0], 10), "sigma");
        named(stiffness_envelope(e, 1), "n_tau");
    }
}
