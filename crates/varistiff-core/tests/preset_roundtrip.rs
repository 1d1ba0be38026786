//! Round trips of the inverse maps over the whole feasible envelope of every element:
//! (sigma, phi) -> (tau, k) -> solve_preset -> (sigma', phi') -> (tau', k') == (tau, k).

use crate::elastic_common;
use elastic_common::all_elements;
use proptest::prelude::*;
use varistiff_core::elastic::ElasticElement;
use varistiff_core::preset::{
    deflection_for_torque, preset_curves, solve_preset, stiffness_envelope,
    stiffness_range_at_torque,
};
use varistiff_core::VsaError;

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()) + 1e-300
}

/// A point of the feasible envelope from u, v in [0, 1]: sigma over the range, phi over the
/// deflection range at that sigma (endpoints included).
fn state(e: &ElasticElement, u: f64, v: f64) -> (f64, f64) {
    let (lo, hi) = e.sigma_range();
    let sigma = if hi > lo {
        (lo + u * (hi - lo)).clamp(lo, hi)
    } else {
        lo
    };
    let m = e.phi_max(sigma);
    (sigma, -m + 2.0 * m * v)
}

fn round_trip(e: &ElasticElement, name: &str, u: f64, v: f64) {
    let (sigma, phi) = state(e, u, v);
    let x = e.eval(phi, sigma);
    let p = solve_preset(e, x.tau, x.k_phi)
        .unwrap_or_else(|err| panic!("{name}: solve_preset({}, {}) failed: {err}", x.tau, x.k_phi));
    e.check_state(p.phi, p.sigma).unwrap();
    let y = e.eval(p.phi, p.sigma);
    assert!(
        rel_close(y.tau, x.tau, 1e-9) || (y.tau - x.tau).abs() <= 1e-12,
        "{name}: tau {} -> {} (sigma {sigma}, phi {phi})",
        x.tau,
        y.tau
    );
    assert!(
        rel_close(y.k_phi, x.k_phi, 1e-9),
        "{name}: k {} -> {} (sigma {sigma} -> {}, phi {phi} -> {})",
        x.k_phi,
        y.k_phi,
        p.sigma,
        p.phi
    );
    // deflection at the original preset returns the original deflection's torque
    let d = deflection_for_torque(e, x.tau, sigma).unwrap();
    assert!(
        rel_close(e.eval(d, sigma).tau, x.tau, 1e-12)
            || (e.eval(d, sigma).tau - x.tau).abs() <= 1e-12
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn solve_preset_round_trips(u in 0.0f64..=1.0, v in 0.0f64..=1.0) {
        for (name, e) in all_elements() {
            round_trip(&e, name, u, v);
        }
    }
}

#[test]
fn round_trips_at_the_envelope_corners() {
    for (name, e) in all_elements() {
        for u in [0.0, 1.0] {
            for v in [0.0, 0.5, 1.0] {
                round_trip(&e, name, u, v);
            }
        }
    }
}

#[test]
fn zero_torque_preset_is_zero_deflection() {
    for (name, e) in all_elements() {
        let (lo, hi) = e.sigma_range();
        let s = 0.5 * (lo + hi);
        let k = e.eval(0.0, s).k_phi;
        let p = solve_preset(&e, 0.0, k).unwrap();
        assert_eq!(p.phi, 0.0, "{name}");
        assert!(rel_close(e.eval(0.0, p.sigma).k_phi, k, 1e-9), "{name}");
    }
}

#[test]
fn stiffness_range_brackets_every_curve_point() {
    // Every (tau, k) on a preset curve lies inside the range at tau, and the range ends
    // are attained (round trip at the ends).
    for (name, e) in all_elements() {
        for c in preset_curves(&e, 5, 9).unwrap() {
            for pt in &c.points {
                let (kmin, kmax) = stiffness_range_at_torque(&e, pt.tau).unwrap_or_else(|err| {
                    panic!("{name} sigma {} phi {}: {err:?}", c.sigma, pt.phi)
                });
                assert!(
                    pt.k_phi >= kmin * (1.0 - 1e-9) && pt.k_phi <= kmax * (1.0 + 1e-9),
                    "{name}"
                );
                for k in [kmin, kmax] {
                    let p = solve_preset(&e, pt.tau, k).unwrap();
                    assert!(rel_close(e.eval(p.phi, p.sigma).k_phi, k, 1e-9), "{name}");
                }
            }
        }
    }
}

#[test]
fn infeasible_stiffness_reports_the_interval() {
    for (name, e) in all_elements() {
        let tau = 0.3 * varistiff_core::preset::torque_limits(&e).1;
        let (kmin, kmax) = stiffness_range_at_torque(&e, tau).unwrap();
        for k in [0.5 * kmin, 2.0 * kmax + 1.0] {
            match solve_preset(&e, tau, k) {
                Err(VsaError::InfeasibleStiffness {
                    k_min,
                    k_max,
                    torque,
                    stiffness,
                }) => {
                    assert_eq!(
                        (k_min, k_max, torque, stiffness),
                        (kmin, kmax, tau, k),
                        "{name}"
                    );
                }
                other => panic!("{name}: expected InfeasibleStiffness, got {other:?}"),
            }
        }
    }
}

#[test]
fn infeasible_torque_is_reported() {
    for (name, e) in all_elements() {
        let (t_lo, t_hi) = varistiff_core::preset::torque_limits(&e);
        let tau = 1.5 * t_hi;
        assert!(
            matches!(
                stiffness_range_at_torque(&e, tau),
                Err(VsaError::InfeasibleTorque { .. })
            ),
            "{name}"
        );
        assert!(
            matches!(
                solve_preset(&e, tau, 1.0),
                Err(VsaError::InfeasibleTorque { .. })
            ),
            "{name}"
        );
        assert!(
            matches!(
                solve_preset(&e, 1.5 * t_lo, 1.0),
                Err(VsaError::InfeasibleTorque { .. })
            ),
            "{name}"
        );
        let (lo, _) = e.sigma_range();
        match deflection_for_torque(&e, tau, lo) {
            Err(VsaError::InfeasibleTorque { tau_max, .. }) => {
                let m = e.phi_max(lo);
                assert_eq!(tau_max, e.eval(m, lo).tau, "{name}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn envelope_matches_range_and_is_a_band() {
    for (name, e) in all_elements() {
        let env = stiffness_envelope(&e, 21).unwrap();
        assert_eq!(env.len(), 21);
        for p in &env {
            assert!(p.k_min <= p.k_max * (1.0 + 1e-12), "{name}");
            assert_eq!(
                stiffness_range_at_torque(&e, p.tau).unwrap(),
                (p.k_min, p.k_max)
            );
        }
    }
}

#[test]
fn linear_spring_has_a_single_stiffness() {
    let j = varistiff_core::catalog::sea().unwrap();
    let e = j.element();
    assert_eq!(e.sigma_range(), (0.0, 0.0));
    let (kmin, kmax) = stiffness_range_at_torque(e, 10.0).unwrap();
    assert_eq!((kmin, kmax), (300.0, 300.0));
    let p = solve_preset(e, 10.0, 300.0 * (1.0 + 0.5e-9)).unwrap();
    assert_eq!(p.sigma, 0.0);
    assert!(rel_close(p.phi, 10.0 / 300.0, 1e-15));
    assert!(matches!(
        solve_preset(e, 10.0, 300.0 * (1.0 + 2e-9)),
        Err(VsaError::InfeasibleStiffness { k_min, k_max, .. }) if k_min == 300.0 && k_max == 300.0
    ));
}

#[test]
fn qa_closed_form_matches_the_corrected_appendix() {
    // tanh(b phi) = b tau / k (from (19)/(20)); the printed (22) has the argument inverted.
    let j = varistiff_core::catalog::qa_joint().unwrap();
    let e = j.element();
    let ElasticElement::QuasiAntagonistic(qa) = e else {
        panic!()
    };
    let (a, b) = (qa.a(), qa.b());
    let (tau, k) = (20.0, 250.0);
    let p = solve_preset(e, tau, k).unwrap();
    assert!(rel_close(p.phi, (b * tau / k).atanh() / b, 1e-12));
    let sigma = -((k * k - b * b * tau * tau).sqrt() / (2.0 * a * b)).ln() / b;
    assert!((p.sigma - sigma).abs() < 1e-14);
}

#[test]
fn torques_near_overflow_round_trip() {
    // fuzz find (preset_inverse): k_phi phi overflowed the Newton's convergence scale
    // to inf, which accepted the first iterate (-phi_max) for an interior torque
    let b = varistiff_core::elastic::Bavs::new(
        1.2158712750006302,
        1.823163722454718,
        0.9333333333307658,
        733.3333333333333,
        753.2587949008683,
    )
    .unwrap();
    let el = ElasticElement::Bavs(b);
    let sigma = 1.437908496732026e2;
    let (t_lo, t_hi) = varistiff_core::preset::torque_range_at_sigma(&el, sigma).unwrap();
    for f in [-0.9, -0.6079, -0.3, 0.3, 0.6079, 0.9] {
        let tau = f * t_hi.max(-t_lo);
        let phi = deflection_for_torque(&el, tau, sigma).unwrap();
        let back = el.eval(phi, sigma).tau;
        assert!(
            (back - tau).abs() <= 1e-9 * tau.abs(),
            "{tau:e}: back {back:e}"
        );
    }
}
