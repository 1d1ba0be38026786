//! Every analytic derivative of every element against finite differences of the level
//! below, V(phi) - V(0) against the Simpson integral of tau, and the QA identity.

use crate::elastic_common;
use elastic_common::{all_elements, sampled_profile};
use varistiff_core::elastic::{ElasticElement, ElasticEval};

/// 5-point central difference of `g` at `x` with step `h` (error O(h^4)).
fn d5(g: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (g(x - 2.0 * h) - 8.0 * g(x - h) + 8.0 * g(x + h) - g(x + 2.0 * h)) / (12.0 * h)
}

/// |analytic - fd| <= 1e-7 (|analytic| + natural scale), the scale being |g| / range.
fn check(what: &str, name: &str, an: f64, fd: f64, scale: f64, at: (f64, f64)) {
    let tol = 1e-7 * (an.abs() + scale);
    assert!(
        (an - fd).abs() <= tol,
        "{name}: {what} analytic {an} vs fd {fd} (tol {tol}) at phi, sigma = {at:?}"
    );
}

fn points(e: &ElasticElement) -> Vec<(f64, f64)> {
    let (lo, hi) = e.sigma_range();
    let mut pts = Vec::new();
    for i in 0..7 {
        let s = lo + (hi - lo) * (0.03 + 0.94 * i as f64 / 6.0);
        let s = if hi > lo { s } else { lo };
        let m = e.phi_max(s);
        for j in 0..11 {
            // offsets chosen off the spline knots (multiples of 0.0225 rad)
            let phi = m * (-0.97 + 1.94 * j as f64 / 10.0) + 1.3e-3;
            pts.push((phi.clamp(-m * 0.99, m * 0.99), s));
        }
    }
    pts
}

fn near_knot(phi: f64, h: f64) -> bool {
    let knots: Vec<f64> = (0..13).map(|i| 0.0225 * i as f64).collect();
    knots.iter().any(|k| (phi.abs() - k).abs() < 3.0 * h)
}

#[test]
fn derivatives_match_finite_differences() {
    for (name, e) in all_elements() {
        let (lo, hi) = e.sigma_range();
        let ev = |p: f64, s: f64| -> ElasticEval { e.eval(p, s) };
        for (phi, sigma) in points(&e) {
            let m = e.phi_max(sigma);
            let h = 1e-4 * m;
            let x = ev(phi, sigma);
            let at = (phi, sigma);
            check(
                "tau",
                name,
                x.tau,
                d5(|p| ev(p, sigma).potential, phi, h),
                x.potential.abs() / m,
                at,
            );
            check(
                "k_phi",
                name,
                x.k_phi,
                d5(|p| ev(p, sigma).tau, phi, h),
                x.tau.abs() / m,
                at,
            );
            if !(name == "spline_cam" && near_knot(phi, 2.0 * h)) {
                check(
                    "dk_dphi",
                    name,
                    x.dk_dphi,
                    d5(|p| ev(p, sigma).k_phi, phi, h),
                    x.k_phi.abs() / m,
                    at,
                );
            }
            check(
                "dj_r_dphi",
                name,
                x.dj_r_dphi,
                d5(|p| ev(p, sigma).j_r, phi, h),
                x.j_r.abs() / m,
                at,
            );
            if hi > lo {
                let w = hi - lo;
                let hs = 1e-4 * w;
                let sig = sigma.clamp(lo + 2.0 * hs, hi - 2.0 * hs);
                let y = ev(phi, sig);
                check(
                    "dtau_dsigma",
                    name,
                    y.dtau_dsigma,
                    d5(|s| ev(phi, s).tau, sig, hs),
                    y.tau.abs() / w,
                    at,
                );
                check(
                    "dv_dsigma",
                    name,
                    y.dv_dsigma,
                    d5(|s| ev(phi, s).potential, sig, hs),
                    y.potential.abs() / w,
                    at,
                );
            } else {
                assert_eq!((x.dtau_dsigma, x.dv_dsigma), (0.0, 0.0), "{name}");
            }
            if let ElasticElement::CamRoller(c) = &e {
                // j_r = df/dphi; recover f from dV/dsigma = k (sigma + f)
                let f = |p: f64| ev(p, sigma).dv_dsigma / c.k() - sigma;
                check("j_r", name, x.j_r, d5(f, phi, h), f(phi).abs() / m, at);
            } else {
                assert_eq!((x.j_r, x.dj_r_dphi), (0.0, 0.0), "{name}");
            }
        }
    }
}

#[test]
fn potential_difference_is_integral_of_torque() {
    for (name, e) in all_elements() {
        for (phi, sigma) in points(&e) {
            let n = 2000; // even number of Simpson intervals
            let h = phi / n as f64;
            let mut acc = e.eval(0.0, sigma).tau + e.eval(phi, sigma).tau;
            for i in 1..n {
                let w = if i % 2 == 1 { 4.0 } else { 2.0 };
                acc += w * e.eval(i as f64 * h, sigma).tau;
            }
            let integral = acc * h / 3.0;
            let dv = e.eval(phi, sigma).potential - e.eval(0.0, sigma).potential;
            let tol = 1e-9 * (dv.abs() + e.eval(phi, sigma).tau.abs() * phi.abs());
            assert!(
                (dv - integral).abs() <= tol,
                "{name}: dV {dv} vs integral {integral}"
            );
        }
    }
}

#[test]
fn qa_identity_is_independent_of_phi() {
    let j = varistiff_core::catalog::qa_joint().unwrap();
    let ElasticElement::QuasiAntagonistic(qa) = j.element() else {
        panic!("qa_joint is not QA")
    };
    let b = qa.b();
    for sigma in [0.0, 0.1, 0.3] {
        let x0 = j.element().eval(0.0, sigma);
        let base = x0.k_phi * x0.k_phi;
        for phi in [-0.2, -0.05, 0.07, 0.2] {
            let x = j.element().eval(phi, sigma);
            let inv = x.k_phi * x.k_phi - b * b * x.tau * x.tau;
            assert!(
                (inv - base).abs() <= 1e-12 * x.k_phi * x.k_phi,
                "{inv} vs {base}"
            );
        }
    }
}

#[test]
fn spline_cam_follows_its_samples() {
    // The spline through circular-groove samples stays close to the groove between samples.
    let p = sampled_profile();
    let (rho, r): (f64, f64) = (0.010, 0.030);
    for i in 0..50 {
        let phi = 0.2 * i as f64 / 49.0;
        let exact = rho - (rho * rho - (r * phi) * (r * phi)).sqrt();
        let l = p.lift(phi);
        assert!(
            (l.f - exact).abs() < 2e-3 * exact.max(1e-6) + 1e-9,
            "phi {phi}"
        );
        assert!(l.df >= 0.0);
    }
    assert_eq!(p.lift(0.0).df, 0.0);
}
