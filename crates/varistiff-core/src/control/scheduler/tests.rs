//! The closed-form output of the scheduler: its poles (taken from the targets, no root
//! finding) must be the true closed-loop poles, checked against the eigenvalues of the
//! closed-loop A matrix computed by nalgebra, independently of the scheduler's polynomial.

use super::*;
use crate::control::design::{closed_loop_polynomial, target_polynomial};
use nalgebra::{Matrix4, RowVector4};
use proptest::prelude::*;

/// Closed-loop A of (8)-(9) under (12): u = -F x with the torque estimate k_phi (theta - q).
fn closed_loop_a(plant: &LinearPlant, g: &Gains) -> Matrix4<f64> {
    let k = plant.k_phi();
    let f = RowVector4::new(g.kp + g.kt * k, g.kd + g.ks * k, -g.kt * k, -g.ks * k);
    plant.a() - plant.b_motor() * f
}

/// Largest distance from a returned pole to its nearest eigenvalue and back (a matching of
/// the two multisets up to `tol`, both ways), relative to `scale`.
fn pole_mismatch(poles: &[Complex<f64>; 4], ev: &[Complex<f64>], scale: f64) -> f64 {
    let nearest = |z: &Complex<f64>, set: &[Complex<f64>]| {
        set.iter()
            .map(|e| (e - z).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let a = poles.iter().map(|p| nearest(p, ev)).fold(0.0, f64::max);
    let b = ev.iter().map(|e| nearest(e, poles)).fold(0.0, f64::max);
    a.max(b) / scale
}

fn unbounded() -> GainBounds {
    let inf = f64::INFINITY;
    GainBounds::new(
        Gains {
            kp: -inf,
            kd: -inf,
            kt: -inf,
            ks: -inf,
        },
        Gains {
            kp: inf,
            kd: inf,
            kt: inf,
            ks: inf,
        },
    )
    .unwrap()
}

/// Coefficients `[c0, c1, c2, c3]` of the monic `prod (s - p_i)` (real parts).
fn poly_from_roots(p: &[Complex<f64>; 4]) -> [f64; 4] {
    // a[k] multiplies s^k; multiply by (s - r) one root at a time
    let zero = Complex::new(0.0, 0.0);
    let mut a = [zero; 5];
    a[0] = Complex::new(1.0, 0.0);
    for r in p.iter() {
        for k in (0..5).rev() {
            let lower = if k > 0 { a[k - 1] } else { zero };
            a[k] = lower - r * a[k];
        }
    }
    assert!((a[4].re - 1.0).abs() < 1e-15);
    [a[0].re, a[1].re, a[2].re, a[3].re]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn closed_form_poles_are_the_eigenvalues_of_the_closed_loop(
        j_theta in 0.01f64..5.0,
        j_q in 0.01f64..5.0,
        k_phi in 1.0f64..5000.0,
        gfrac in -0.5f64..0.5,
        dfrac in 0.0f64..0.05,
        xi1 in 0.05f64..0.95,
        xi2 in 0.05f64..3.0,
        r1 in 0.3f64..0.9,
        r2 in 1.1f64..2.0,
    ) {
        let d = dfrac * (k_phi * j_q).sqrt();
        let plant = LinearPlant::with_damping(j_theta, j_q, k_phi, gfrac * k_phi, d).unwrap();
        let t = PoleTargets::new([xi1, xi2], [r1, r2]).unwrap();
        let mut s = GainScheduler::new(unbounded(), t, 40).unwrap();
        let out = s.schedule(&plant).unwrap();
        prop_assert_eq!(out.mode, DesignMode::ClosedForm);
        prop_assert!(out.poles_valid);
        let w = plant.reference_frequency();
        // the poles came from the targets (the guard did not fall back to root finding)
        let tp = target_polynomial([xi1, xi2], [r1 * w, r2 * w]);
        prop_assert!(polynomials_agree(&closed_loop_polynomial(&plant, &out.gains), &tp, w));
        let ev = closed_loop_a(&plant, &out.gains).complex_eigenvalues();
        let m = pole_mismatch(&out.poles, ev.as_slice(), w);
        prop_assert!(m < 1e-8, "mismatch {m:e}: poles {:?} eigenvalues {:?}", out.poles, ev);
        // damping and cost as the root finder gives them
        let roots = quartic_roots(closed_loop_polynomial(&plant, &out.gains), w).unwrap();
        let xi_ref = sorted_damping(&roots);
        for i in 0..4 {
            prop_assert!((out.damping[i] - xi_ref[i]).abs() < 1e-8, "{:?} vs {:?}", out.damping, xi_ref);
        }
        prop_assert!((out.cost - s.cost(&plant, &out.gains)).abs() < 1e-14);
    }
}

#[test]
fn closed_form_poles_of_a_double_pair_rebuild_the_closed_loop_polynomial() {
    // Both pairs equal (the `benchmarks/` targets): a defective double pair, where an
    // eigenvalue iteration loses half the digits; the target poles are exact, so the
    // polynomial they rebuild must be the closed-loop one up to rounding.
    let plant = LinearPlant::new(0.5, 0.5, 270.0, 0.0).unwrap();
    let t = PoleTargets::new([0.707; 2], [0.9; 2]).unwrap();
    let mut s = GainScheduler::new(GainBounds::default(), t, 40).unwrap();
    let out = s.schedule(&plant).unwrap();
    assert_eq!(out.mode, DesignMode::ClosedForm);
    let c = closed_loop_polynomial(&plant, &out.gains);
    let rebuilt = poly_from_roots(&out.poles);
    for k in 0..4 {
        assert!(
            (rebuilt[k] - c[k]).abs() <= 1e-12 * c[k].abs(),
            "s^{k}: {} vs {}",
            rebuilt[k],
            c[k]
        );
    }
    // and they are the eigenvalues up to the conditioning of a double root (sqrt(eps))
    let w = plant.reference_frequency();
    let ev = closed_loop_a(&plant, &out.gains).complex_eigenvalues();
    assert!(pole_mismatch(&out.poles, ev.as_slice(), w) < 1e-6);
    for x in out.damping {
        assert!((x - 0.707).abs() < 1e-14);
    }
    assert!(out.cost < 1e-26);
}

#[test]
fn real_target_pairs_give_real_poles() {
    // xi > 1: overdamped pairs, real poles, damping 1 each, cost (14) from the targets.
    let plant = LinearPlant::new(0.3, 0.6, 400.0, 0.0).unwrap();
    let t = PoleTargets::new([0.5, 2.0], [0.7, 1.5]).unwrap();
    let mut s = GainScheduler::new(unbounded(), t, 40).unwrap();
    let out = s.schedule(&plant).unwrap();
    assert_eq!(out.mode, DesignMode::ClosedForm);
    assert_eq!(out.poles[2].im, 0.0);
    assert_eq!(out.poles[3].im, 0.0);
    let w = plant.reference_frequency();
    let ev = closed_loop_a(&plant, &out.gains).complex_eigenvalues();
    assert!(pole_mismatch(&out.poles, ev.as_slice(), w) < 1e-8);
    assert!((out.cost - s.cost(&plant, &out.gains)).abs() < 1e-14);
    // the two damping-1 poles miss the target 2: cost 2 (2 - 1)^2
    assert!((out.cost - 2.0).abs() < 1e-12, "{}", out.cost);
}

#[test]
fn polynomial_agreement_guard() {
    let w = 30.0;
    let t = target_polynomial([0.7, 0.7], [0.7 * w, 1.2 * w]);
    assert!(polynomials_agree(&t, &t, w));
    let mut c = t;
    c[1] *= 1.0 + 1e-14;
    assert!(polynomials_agree(&c, &t, w));
    c[1] = t[1] * (1.0 + 1e-6);
    assert!(!polynomials_agree(&c, &t, w));
    c[1] = f64::NAN;
    assert!(!polynomials_agree(&c, &t, w));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// `schedule_gains` returns what `schedule` does, bit for bit, and leaves the same
    /// warm start: inside the default bounds (closed form), against them (bounds active,
    /// the full design), with an unbounded box and with an evaluation budget.
    #[test]
    fn schedule_gains_equals_schedule(
        j_theta in 0.01f64..5.0,
        j_q in 0.01f64..5.0,
        k_phi in 1.0f64..5000.0,
        gfrac in -0.9f64..0.5,
        dfrac in 0.0f64..0.05,
        case in 0usize..3,
    ) {
        let d = dfrac * (k_phi * j_q).sqrt();
        let plant = LinearPlant::with_damping(j_theta, j_q, k_phi, gfrac * k_phi, d).unwrap();
        let t = PoleTargets::default();
        let bounds = if case == 1 { unbounded() } else { GainBounds::default() };
        let mut a = GainScheduler::new(bounds, t, 40).unwrap();
        if case == 2 {
            a = a.with_budget(Budget::Evaluations(48)).unwrap();
        }
        let mut b = a.clone();
        let out = a.schedule(&plant).unwrap();
        let (g, active) = b.schedule_gains(&plant).unwrap();
        let bits = |g: &Gains| [g.kp, g.kd, g.kt, g.ks].map(f64::to_bits);
        prop_assert_eq!(bits(&g), bits(&out.gains));
        prop_assert_eq!(active, out.bounds_active);
        prop_assert_eq!(a.warm_start().map(|g| bits(&g)), b.warm_start().map(|g| bits(&g)));
    }
}

/// The tied design (15)-(16) of a joint without gravity stiffness: its family member
/// nearest the targets has ks = 0 exactly at dg/dq = 0 (arm7's wrist in total-stiffness
/// mode), so rounding of k_phi or of dg/dq must not switch the design between that member
/// and another with a tenth of its kp (it did, every few steps, before members within
/// rounding of the box counted as inside). Unbounded and budgeted alike.
#[test]
fn tied_design_does_not_switch_members_on_rounding_at_zero_gravity_stiffness() {
    for budget in [Budget::Unbounded, Budget::Evaluations(48)] {
        let mut s = GainScheduler::new(GainBounds::default(), PoleTargets::default(), 40)
            .unwrap()
            .with_budget(budget)
            .unwrap();
        let mut first: Option<Gains> = None;
        for k in [120.0, 120.0 + 1e-12, 120.0 - 1e-12, 120.0 + 1e-9] {
            for dg_dq in [0.0, 1e-18, -1e-18, 5.7e-19, -1e-15] {
                s.reset();
                let lin = LinearPlant::with_damping(0.5, 2.4e-4, k, dg_dq, 0.0).unwrap();
                let out = s.schedule_with_stiffness(&lin, 40.0).unwrap();
                assert!(out.stiffness_met);
                assert!(
                    GainBounds::default().contains(&out.gains),
                    "{:?}",
                    out.gains
                );
                let g0 = *first.get_or_insert(out.gains);
                for (a, b) in to_array(&out.gains).iter().zip(to_array(&g0)) {
                    assert!(
                        (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                        "{budget:?} k {k} dg/dq {dg_dq}: {:?} against {g0:?}",
                        out.gains
                    );
                }
                for xi in out.damping {
                    assert!((xi - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{xi}");
                }
            }
        }
    }
}

/// Calls `check(scheduler, plant, case)` for plants without link damping whose k_phi and
/// dg/dq are perturbed by a few ulps and tiny values, each with a freshly reset scheduler
/// of `targets` and the default bounds, unbounded and budgeted.
fn on_rounded_plants(
    targets: PoleTargets,
    mut check: impl FnMut(&mut GainScheduler, &LinearPlant, &str),
) {
    for budget in [Budget::Unbounded, Budget::Evaluations(48)] {
        let mut s = GainScheduler::new(GainBounds::default(), targets, 40)
            .unwrap()
            .with_budget(budget)
            .unwrap();
        for (jt, jq, k0) in [(0.5, 0.3, 120.0), (0.02, 2.4e-4, 35.0), (1.3, 0.7, 2500.0)] {
            for dk in [0.0, 1.0, -1.0, 2.0, -3.0, 5.0] {
                for dg_dq in [0.0, 1e-18, -1e-18, 5.7e-19, -1e-15] {
                    s.reset();
                    let k = k0 * (1.0 + dk * f64::EPSILON);
                    let lin = LinearPlant::with_damping(jt, jq, k, dg_dq, 0.0).unwrap();
                    let case = format!("{:?} {budget:?} {lin:?}", targets.ratio());
                    check(&mut s, &lin, &case);
                }
            }
        }
    }
}

/// The free design's counterpart: with targets whose ratios multiply to more than 1 the
/// closed form has ks < 0 (without link damping ks > 0 iff w1 w2 < w_ref^2, docs/control.md
/// Sec. 2), so under ks >= 0 the free family scan runs, and its member nearest the targets
/// lies on the grid's line `r1 r2 = 1`, where ks = 0 exactly: nodes 12 and 12 of 25 (both
/// ratios 1) for the targets (1, 1.2), nodes 10 and 14 (0.61, 1.65; their product rounds to
/// 1 + 4e-16) for (0.6, 2). Rounding of k_phi or dg/dq must neither switch the design to
/// another member nor reject the nearest one. Unbounded and budgeted alike (the budgeted
/// scan's coarser grid has the same nodes).
#[test]
fn free_design_does_not_switch_members_on_rounding_at_a_box_edge() {
    let xi = crate::control::DEFAULT_XI;
    let node = |i| grid(i, GRID_N, GRID_LO, GRID_HI);
    for (ratio, nodes) in [
        ([1.0, 1.2], (node(12), node(12))),
        ([0.6, 2.0], (node(10), node(14))),
    ] {
        let t = PoleTargets::new([xi; 2], ratio).unwrap();
        on_rounded_plants(t, |s, lin, case| {
            let out = s.schedule(lin).unwrap();
            assert_eq!(out.mode, DesignMode::Family, "{case}");
            assert!(GainBounds::default().contains(&out.gains), "{case}");
            // the member at the grid nodes nearest the targets
            let w = lin.reference_frequency();
            let poly = target_polynomial([xi; 2], [nodes.0 * w, nodes.1 * w]);
            let want = gains_for_polynomial(lin, poly).unwrap();
            let sc = scales(lin);
            let (got, want_a) = (to_array(&out.gains), to_array(&want));
            for ((a, b), s) in got.iter().zip(want_a).zip(sc) {
                assert!(
                    (a - b).abs() <= 1e-6 * s,
                    "{case}: {:?} against the nearest member {want:?}",
                    out.gains
                );
            }
            assert!(out.gains.ks <= 1e-9 * sc[3], "{case}: {:?}", out.gains);
        });
    }
}

/// The closed form passes the same rule: targets with `r1 r2 = 1` put it on ks = 0 itself,
/// and rounding must not send some plants to the family scan (a member at other ratios).
#[test]
fn closed_form_on_a_box_edge_stays_the_design() {
    let t = PoleTargets::new([crate::control::DEFAULT_XI; 2], [0.8, 1.25]).unwrap();
    on_rounded_plants(t, |s, lin, case| {
        let free = crate::control::design_gains(lin, &t).unwrap();
        let out = s.schedule(lin).unwrap();
        let (g, _) = s.clone().schedule_gains(lin).unwrap();
        assert_eq!(out.mode, DesignMode::ClosedForm, "{case}: {:?}", out.gains);
        assert_eq!(out.gains, GainBounds::default().clip(&free), "{case}");
        assert_eq!(g, out.gains, "{case}");
    });
}

/// A total stiffness softer than gravity's destabilising slope (k_tot + dg/dq <= 0) has no
/// stable tied design (the quartic's constant coefficient is (1 + kt) k_phi^2 (k_tot +
/// dg/dq) / (k_phi - k_tot) < 0): the scheduler keeps the free design, stable, and says
/// the stiffness is not met; just above the limit the tie holds and is stable. Unbounded
/// and budgeted.
#[test]
fn total_stiffness_below_the_gravity_slope_keeps_the_free_design() {
    let plant = LinearPlant::new(0.5, 0.143, 270.0, -30.0).unwrap();
    for budget in [Budget::Unbounded, Budget::Evaluations(48)] {
        let mut s = GainScheduler::default().with_budget(budget).unwrap();
        for k_tot in [10.0, 30.0] {
            let out = s.schedule_with_stiffness(&plant, k_tot).unwrap();
            assert!(!out.stiffness_met, "{budget:?} k_tot {k_tot}");
            let c0 = closed_loop_polynomial(&plant, &out.gains)[0];
            assert!(c0 > 0.0 && out.damping[0] > 0.0, "{budget:?}: {out:?}");
        }
        let out = s.schedule_with_stiffness(&plant, 60.0).unwrap();
        assert!(
            out.stiffness_met && out.damping[0] > 0.0,
            "{budget:?}: {out:?}"
        );
    }
}
