//! The qualitative facts of the paper that the representative DLR parameter sets must
//! reproduce (the DLR tables are not available), and sanity of the other catalog joints.

use varistiff_core::catalog;
use varistiff_core::elastic::ElasticElement;
use varistiff_core::preset::{stiffness_range_at_torque, torque_limits};

fn dlr() -> Vec<(&'static str, ElasticElement)> {
    vec![
        ("vs_joint", catalog::vs_joint().unwrap().element().clone()),
        ("qa_joint", catalog::qa_joint().unwrap().element().clone()),
    ]
}

#[test]
fn torque_curves_are_progressive() {
    // k_phi grows with |phi| at every preset (Sec. II: progressive characteristic).
    for name in catalog::JOINT_NAMES.iter().filter(|n| **n != "sea") {
        let e = catalog::by_name(name).unwrap().unwrap().element().clone();
        for p in [0.0, 0.1, 0.5, 1.0] {
            let s = e.sigma_from_fraction(p).unwrap();
            let m = e.phi_max(s);
            let mut prev = e.eval(0.0, s).k_phi;
            for i in 1..=20 {
                let phi = m * i as f64 / 20.0;
                let k = e.eval(phi, s).k_phi;
                assert!(k > prev, "{name} p={p}: k_phi not increasing at phi={phi}");
                assert_eq!(k, e.eval(-phi, s).k_phi, "{name}: not symmetric");
                prev = k;
            }
        }
    }
}

#[test]
fn stiffness_varies_by_more_than_two_at_full_preset() {
    // Sec. V-A: "the stiffness varies by more than a factor of two during motion".
    for (name, e) in dlr() {
        let s = e.sigma_from_fraction(1.0).unwrap();
        let ratio = e.eval(e.phi_max(s), s).k_phi / e.eval(0.0, s).k_phi;
        assert!(ratio > 2.0, "{name}: ratio {ratio}");
    }
}

#[test]
fn stiffness_levels_and_torque_are_in_the_paper_s_range() {
    for (name, e) in dlr() {
        let k100 = e.eval(0.0, e.sigma_from_fraction(1.0).unwrap()).k_phi;
        let k10 = e.eval(0.0, e.sigma_from_fraction(0.1).unwrap()).k_phi;
        assert!(
            (200.0..=600.0).contains(&k100),
            "{name}: k at 100 % = {k100}"
        );
        assert!(k100 / k10 >= 3.0, "{name}: k100 / k10 = {}", k100 / k10);
        let (t_lo, t_hi) = torque_limits(&e);
        assert!((20.0..100.0).contains(&t_hi), "{name}: max torque {t_hi}");
        assert_eq!(t_lo, -t_hi, "{name}");
    }
}

#[test]
fn feasible_stiffness_band_at_a_torque() {
    // Figs. 8 and 11: at a given torque a band [k_min, k_max] of stiffness is available; it
    // narrows towards the maximum torque. QA: k > b |tau| (Fig. 11's lower bound).
    for (name, e) in dlr() {
        let t_max = torque_limits(&e).1;
        let (a0, b0) = stiffness_range_at_torque(&e, 0.0).unwrap();
        let (a1, b1) = stiffness_range_at_torque(&e, 0.3 * t_max).unwrap();
        let (a2, b2) = stiffness_range_at_torque(&e, 0.9 * t_max).unwrap();
        assert!(
            b0 / a0 > 3.0 && b1 / a1 > 1.3,
            "{name}: band {a0}..{b0}, {a1}..{b1}"
        );
        assert!(b2 / a2 < b1 / a1, "{name}: band does not narrow");
        assert!(a1 > a0 && a2 > a1, "{name}: k_min must grow with torque");
        if let ElasticElement::QuasiAntagonistic(q) = &e {
            assert!(a1 > q.b() * 0.3 * t_max);
        }
    }
}

#[test]
fn catalog_names_resolve() {
    for n in catalog::JOINT_NAMES {
        let j = catalog::by_name(n).unwrap().unwrap();
        assert!(!j.element().kind().is_empty());
    }
    assert!(catalog::by_name("nope").is_none());
    let j = catalog::vs_joint().unwrap();
    assert_eq!((j.inertias().j_theta, j.inertias().j_q), (0.5, 0.5));
    assert_eq!(j.inertias().gear_ratio, 100.0);
}
