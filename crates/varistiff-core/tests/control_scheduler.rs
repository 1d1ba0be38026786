//! Properties of the gain scheduler: exact pole placement checked on the closed-loop A
//! matrix (independent of the scheduler's own polynomial and root finder), and the
//! constrained design's guarantees.

use nalgebra::{Matrix4, RowVector4};
use proptest::prelude::*;
use varistiff_core::control::{
    design_gains, DesignMode, GainBounds, GainScheduler, LinearPlant, PoleTargets, DEFAULT_XI,
};
use varistiff_core::Gains;

/// Closed-loop A of (8)-(9) under (12): u = -F x with the torque estimate k_phi (theta - q).
fn closed_loop_a(plant: &LinearPlant, g: &Gains) -> Matrix4<f64> {
    let k = plant.k_phi();
    let f = RowVector4::new(g.kp + g.kt * k, g.kd + g.ks * k, -g.kt * k, -g.ks * k);
    plant.a() - plant.b_motor() * f
}

fn damping_of_matrix(a: &Matrix4<f64>) -> [f64; 4] {
    let ev = a.complex_eigenvalues();
    let mut xi = [0.0; 4];
    for (x, e) in xi.iter_mut().zip(ev.iter()) {
        *x = -e.re / e.norm();
    }
    xi.sort_by(|a, b| a.partial_cmp(b).unwrap());
    xi
}

fn eig_max_re(a: &Matrix4<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::MIN, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn unconstrained_design_places_target_damping(
        j_theta in 0.01f64..5.0,
        j_q in 0.01f64..5.0,
        k_phi in 1.0f64..5000.0,
        gfrac in -0.5f64..0.5,
        xi1 in 0.3f64..0.95,
        xi2 in 0.3f64..0.95,
        r1 in 0.3f64..0.9,
        r2 in 1.1f64..2.0,
    ) {
        let plant = LinearPlant::new(j_theta, j_q, k_phi, gfrac * k_phi).unwrap();
        let t = PoleTargets::new([xi1, xi2], [r1, r2]).unwrap();
        let g = design_gains(&plant, &t).unwrap();
        let xi = damping_of_matrix(&closed_loop_a(&plant, &g));
        let mut want = [xi1, xi1, xi2, xi2];
        want.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for i in 0..4 {
            prop_assert!((xi[i] - want[i]).abs() < 1e-6, "xi {:?} want {:?} gains {:?}", xi, want, g);
        }
    }

    #[test]
    fn default_design_is_sensible_without_gravity(
        j_theta in 0.05f64..2.0,
        j_q in 0.05f64..2.0,
        k_phi in 1.0f64..2000.0,
    ) {
        let plant = LinearPlant::new(j_theta, j_q, k_phi, 0.0).unwrap();
        let mut s = GainScheduler::default();
        let out = s.schedule(&plant).unwrap();
        prop_assert_eq!(out.mode, DesignMode::ClosedForm);
        let g = out.gains;
        prop_assert!(g.kp > 0.0 && g.kd > 0.0 && g.ks > 0.0 && g.kt > -1.0, "{:?}", g);
        for x in out.damping {
            prop_assert!((x - DEFAULT_XI).abs() < 1e-6);
        }
        prop_assert!(out.cost < 1e-10);
    }

    #[test]
    fn constrained_gains_inside_bounds_and_not_worse_than_clipped_start(
        j_theta in 0.01f64..5.0,
        j_q in 0.01f64..5.0,
        log_k in -3.0f64..6.0,
        gfrac in -0.8f64..0.8,
        kp_hi in 0.0f64..3.0,
        kd_hi in 0.0f64..3.0,
        kt_lo in -1.0f64..0.0,
        kt_hi in 0.0f64..2.0,
        ks_hi in 0.0f64..3.0,
        scale_exp in -4.0f64..4.0,
    ) {
        let k_phi = 10f64.powf(log_k);
        let plant = LinearPlant::new(j_theta, j_q, k_phi, gfrac * k_phi).unwrap();
        let sc = 10f64.powf(scale_exp);
        let bounds = GainBounds::new(
            Gains { kp: 0.0, kd: 0.0, kt: kt_lo, ks: 0.0 },
            Gains { kp: kp_hi * sc, kd: kd_hi * sc * 0.1, kt: kt_hi, ks: ks_hi * sc * 1e-3 },
        ).unwrap();
        let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
        let out = s.schedule(&plant).unwrap();
        let g = out.gains;
        prop_assert!(bounds.contains(&g), "{:?}", g);
        prop_assert!(out.cost.is_finite() && out.damping.iter().all(|x| x.is_finite()));
        let start = bounds.clip(&design_gains(&plant, &PoleTargets::default()).unwrap());
        let c0 = s.cost(&plant, &start);
        prop_assert!(out.cost <= c0 + 1e-12, "cost {} > start {}", out.cost, c0);
        // A second call warm-starts from the first result: never worse than it.
        let again = s.schedule(&plant).unwrap();
        prop_assert!(again.cost <= out.cost + 1e-12);
        prop_assert!(bounds.contains(&again.gains));
    }

    #[test]
    fn stiffness_linked_design_meets_15_or_says_so(
        j_theta in 0.05f64..2.0,
        j_q in 0.05f64..2.0,
        k_phi in 2.0f64..2000.0,
        frac in 0.0f64..0.95,
        gfrac in -0.3f64..0.3,
    ) {
        let plant = LinearPlant::new(j_theta, j_q, k_phi, gfrac * k_phi).unwrap();
        let k_tot = frac * k_phi;
        let mut s = GainScheduler::default();
        let out = s.schedule_with_stiffness(&plant, k_tot).unwrap();
        prop_assert!(s.bounds().contains(&out.gains));
        if out.stiffness_met {
            let kt = varistiff_core::control::total_stiffness(k_phi, &out.gains);
            prop_assert!((kt - k_tot).abs() <= 1e-9 * k_phi, "k_tot {} got {}", k_tot, kt);
        }
        if out.mode == DesignMode::Family {
            prop_assert!(out.cost < 1e-8, "family cost {}", out.cost);
        }
    }
}

#[test]
fn adversarial_inputs_give_finite_gains_in_bounds() {
    let tight = GainBounds::new(
        Gains {
            kp: 1.0,
            kd: 1.0,
            kt: 1.0,
            ks: 1.0,
        },
        Gains {
            kp: 1.0,
            kd: 1.0,
            kt: 1.0,
            ks: 1.0,
        },
    )
    .unwrap();
    let wrong_sign = GainBounds::new(
        Gains {
            kp: -10.0,
            kd: -10.0,
            kt: -5.0,
            ks: -1.0,
        },
        Gains {
            kp: -1.0,
            kd: -1.0,
            kt: -2.0,
            ks: -0.1,
        },
    )
    .unwrap();
    for bounds in [tight, wrong_sign, GainBounds::default()] {
        for &k in &[1e-300, 1e-12, 1e-3, 1.0, 1e6, 1e12, 1e300] {
            for &gm in &[0.0, -0.99 * k, 10.0 * k, -10.0 * k] {
                for &(jt, jq) in &[(1e-6, 1e3), (1e3, 1e-6), (0.5, 0.5)] {
                    let plant = LinearPlant::new(jt, jq, k, gm).unwrap();
                    let mut s = GainScheduler::new(bounds, PoleTargets::default(), 30).unwrap();
                    for _ in 0..2 {
                        let out = s.schedule(&plant).unwrap();
                        assert!(bounds.contains(&out.gains), "{out:?}");
                        assert!(out.cost.is_finite());
                        assert!(out.damping.iter().all(|x| x.is_finite()));
                        let o2 = s.schedule_with_stiffness(&plant, 0.5 * k).unwrap();
                        assert!(bounds.contains(&o2.gains), "{o2:?}");
                    }
                }
            }
        }
    }
    // Bounds excluding every good design: the fixed point gains are the only choice.
    let plant = LinearPlant::new(0.5, 0.5, 100.0, 0.0).unwrap();
    let mut s = GainScheduler::new(tight, PoleTargets::default(), 30).unwrap();
    let out = s.schedule(&plant).unwrap();
    assert!(out.bounds_active);
    assert_eq!(
        out.gains,
        Gains {
            kp: 1.0,
            kd: 1.0,
            kt: 1.0,
            ks: 1.0
        }
    );
}

#[test]
fn binding_upper_bound_on_ks_still_stabilises_and_damps() {
    // The unconstrained ks at low stiffness is large; cap it at a quarter.
    let plant = LinearPlant::new(0.3, 0.6, 10.0, 0.0).unwrap();
    let free = design_gains(&plant, &PoleTargets::default()).unwrap();
    let mut max = Gains {
        kp: 1e6,
        kd: 1e6,
        kt: 1e6,
        ks: 0.25 * free.ks,
    };
    max.kp = 1e6;
    let bounds = GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -1.0,
            ks: 0.0,
        },
        max,
    )
    .unwrap();
    let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
    let out = s.schedule(&plant).unwrap();
    assert!(out.bounds_active);
    assert!(bounds.contains(&out.gains));
    // Either an exact member of the zero-cost family or an optimised, stable design.
    assert!(eig_max_re(&closed_loop_a(&plant, &out.gains)) < 0.0);
    if out.mode == DesignMode::Family {
        let xi = damping_of_matrix(&closed_loop_a(&plant, &out.gains));
        for x in xi {
            assert!((x - DEFAULT_XI).abs() < 1e-6);
        }
    }
    assert!(out.cost < s.cost(&plant, &bounds.clip(&free)));
}

#[test]
fn bad_scheduler_inputs_are_typed_errors() {
    assert!(GainScheduler::new(GainBounds::default(), PoleTargets::default(), 0).is_err());
    let plant = LinearPlant::new(0.5, 0.5, 100.0, 0.0).unwrap();
    let mut s = GainScheduler::default();
    assert!(s.schedule_with_stiffness(&plant, f64::NAN).is_err());
    assert!(s.schedule_with_stiffness(&plant, -1.0).is_err());
    let o = s.schedule_with_stiffness(&plant, 200.0).unwrap();
    assert!(!o.stiffness_met);
}
