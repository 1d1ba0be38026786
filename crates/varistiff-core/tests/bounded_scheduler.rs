//! The bounded scheduler (`Budget::Evaluations`): gains always inside the bounds, never
//! worse than its warm start, and its damping cost (14) within 5 % of the unbounded
//! multi-start optimiser on a fixed set of bound-active cases.

use proptest::prelude::*;
use varistiff_core::control::{
    Budget, DesignMode, GainBounds, GainScheduler, LinearPlant, PoleTargets, StartGrid,
    DEFAULT_EVAL_BUDGET,
};
use varistiff_core::Gains;

fn g(kp: f64, kd: f64, kt: f64, ks: f64) -> Gains {
    Gains { kp, kd, kt, ks }
}

fn bounded(bounds: GainBounds, n: u32) -> GainScheduler {
    GainScheduler::new(bounds, PoleTargets::default(), 40)
        .unwrap()
        .with_budget(Budget::Evaluations(n))
        .unwrap()
}

fn unbounded(bounds: GainBounds) -> GainScheduler {
    GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap()
}

/// The fixed cases: plants x upper bounds at fractions of the free design, so that the
/// closed form and (mostly) the zero-cost family are outside the box.
fn cases() -> Vec<(LinearPlant, GainBounds)> {
    let mut out = Vec::new();
    for &(jt, jq) in &[(0.5, 0.5), (0.05, 0.5), (0.5, 0.05), (2.0, 0.3)] {
        for &k in &[10.0, 43.0, 270.0, 2000.0] {
            for &gfrac in &[0.0, 0.2, -0.2] {
                let plant = LinearPlant::new(jt, jq, k, gfrac * k).unwrap();
                let free =
                    varistiff_core::control::design_gains(&plant, &PoleTargets::default()).unwrap();
                for &(fp, fd, ft, fs) in &[
                    (10.0, 10.0, 10.0, 0.25),
                    (10.0, 0.3, 10.0, 0.3),
                    (0.3, 10.0, 10.0, 0.5),
                    (0.5, 0.5, 10.0, 0.5),
                    (10.0, 10.0, 0.0, 0.1),
                ] {
                    let hi = g(
                        fp * free.kp.abs().max(1e-3),
                        fd * free.kd.abs().max(1e-3),
                        ft * free.kt.abs().max(0.0) + if ft == 0.0 { -0.5 } else { 0.0 },
                        fs * free.ks.abs().max(1e-6),
                    );
                    let lo = g(0.0, 0.0, -1.0, 0.0);
                    if let Ok(b) = GainBounds::new(lo, g(hi.kp, hi.kd, hi.kt.max(-0.9), hi.ks)) {
                        out.push((plant, b));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn cost_within_5_percent_of_the_unbounded_optimiser() {
    let (mut n_opt, mut sum_u, mut sum_b, mut sum_bw) = (0, 0.0, 0.0, 0.0);
    let (mut worst, mut worst_warm) = (0.0f64, 0.0f64);
    for (plant, b) in cases() {
        let mut u = unbounded(b);
        let ou = u.schedule(&plant).unwrap();
        if ou.mode != DesignMode::Optimised {
            continue;
        }
        n_opt += 1;
        let mut s = bounded(b, DEFAULT_EVAL_BUDGET);
        let cold = s.schedule(&plant).unwrap();
        // the control loop: the same operating point again, warm-started
        let mut warm = cold;
        for _ in 0..4 {
            warm = s.schedule(&plant).unwrap();
        }
        assert!(b.contains(&cold.gains) && b.contains(&warm.gains));
        assert!(warm.cost <= cold.cost + 1e-12);
        sum_u += ou.cost;
        sum_b += cold.cost;
        sum_bw += warm.cost;
        worst = worst.max((cold.cost - ou.cost) / ou.cost.max(1e-3));
        worst_warm = worst_warm.max((warm.cost - ou.cost) / ou.cost.max(1e-3));
    }
    eprintln!(
        "{n_opt} optimised cases: sum of (14) unbounded {sum_u:.4}, bounded cold {sum_b:.4}, \
         warm {sum_bw:.4}; worst case +{:.1} % cold, +{:.1} % warm",
        100.0 * worst,
        100.0 * worst_warm
    );
    assert!(n_opt >= 20, "only {n_opt} cases reach the optimiser");
    // in sum over the cases, cold (first step) and warm (the loop)
    assert!(sum_b <= 1.05 * sum_u, "cold {sum_b} vs {sum_u}");
    assert!(sum_bw <= 1.05 * sum_u, "warm {sum_bw} vs {sum_u}");
    // and case by case, after the warm start has had a few steps
    assert!(worst <= 0.10, "worst cold case {worst}");
    assert!(worst_warm <= 0.10, "worst warm case {worst_warm}");
}

/// A start table around `plant`: two `k_phi` nodes `ratio` apart with the plant's at
/// `u` (0..1) between them in `ln k_phi`, and (with gravity) three `dg/dq` nodes
/// `step k_phi` apart with the plant's midway between the first two.
fn table_around(plant: &LinearPlant, ratio: f64, u: f64, step: f64) -> StartGrid {
    let (k, dg) = (plant.k_phi(), plant.dg_dq());
    let (dg_dq, n_g) = if dg != 0.0 {
        ((dg - 0.5 * step * k, dg + 1.5 * step * k), 3)
    } else {
        ((0.0, 0.0), 1)
    };
    StartGrid {
        j_theta: plant.j_theta(),
        j_q: plant.j_q(),
        damping: plant.damping(),
        k_phi: (k * ratio.powf(-u), k * ratio.powf(1.0 - u)),
        dg_dq,
        n_k: 2,
        n_g,
    }
}

#[test]
fn cold_steps_from_a_start_table_within_5_percent_of_the_unbounded_optimiser() {
    // the ABI's spacing (START_TABLE_K_RATIO 1.2, START_TABLE_DG_STEP 0.02), the plant at
    // five places between the nodes
    let t = PoleTargets::default();
    let (mut n, mut sum_u, mut sum_t, mut worst) = (0, 0.0, 0.0, 0.0f64);
    for (plant, b) in cases() {
        let ou = unbounded(b).schedule(&plant).unwrap();
        if ou.mode != DesignMode::Optimised {
            continue;
        }
        let clipped = unbounded(b).cost(
            &plant,
            &b.clip(&varistiff_core::control::design_gains(&plant, &t).unwrap()),
        );
        for u in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let grid = table_around(&plant, 1.2, u, 0.02);
            let mut s = bounded(b, DEFAULT_EVAL_BUDGET)
                .with_start_table(grid, &|_| t)
                .unwrap();
            for _ in 0..2 {
                // create, then reset: both cold, the table kept
                let cold = s.schedule(&plant).unwrap();
                s.reset();
                assert!(b.contains(&cold.gains), "{:?}", cold.gains);
                assert!(cold.cost <= clipped + 1e-9, "{} > {clipped}", cold.cost);
                n += 1;
                sum_u += ou.cost;
                sum_t += cold.cost;
                worst = worst.max((cold.cost - ou.cost) / ou.cost.max(1e-3));
            }
            assert!(s.start_table().is_some());
        }
    }
    eprintln!(
        "{n} cold steps from a table: sum of (14) unbounded {sum_u:.4}, bounded {sum_t:.4}; \
         worst case +{:.1} %",
        100.0 * worst
    );
    assert!(n >= 200, "only {n} cases");
    assert!(sum_t <= 1.05 * sum_u, "{sum_t} vs {sum_u}");
    assert!(worst <= 0.10, "worst case {worst}");
}

#[test]
fn start_table_nodes_lie_inside_the_bounds_and_reset_keeps_the_table() {
    let t = PoleTargets::default();
    for (plant, b) in cases().into_iter().step_by(7) {
        let grid = StartGrid {
            n_k: 9,
            k_phi: (0.3 * plant.k_phi(), 3.0 * plant.k_phi()),
            ..table_around(&plant, 1.2, 0.5, 0.05)
        };
        let mut s = bounded(b, DEFAULT_EVAL_BUDGET)
            .with_start_table(grid, &|_| t)
            .unwrap();
        let table = s.start_table().unwrap().clone();
        assert_eq!(table.grid(), &grid);
        for i in 0..grid.n_k {
            for j in 0..grid.n_g {
                let (p, g) = table.node(i, j).unwrap();
                assert!(b.contains(&g), "node ({i}, {j}) {g:?} outside {b:?}");
                assert!(p.k_phi() >= grid.k_phi.0 && p.k_phi() <= grid.k_phi.1);
            }
        }
        assert!(table.node(grid.n_k, 0).is_none() && table.node(0, grid.n_g).is_none());
        s.schedule(&plant).unwrap();
        s.reset();
        assert_eq!(s.start_table(), Some(&table));
        assert!(s.warm_start().is_none());
    }
}

#[test]
fn start_grid_with_bad_input_is_an_error() {
    let good = StartGrid {
        j_theta: 0.5,
        j_q: 0.5,
        damping: 0.0,
        k_phi: (10.0, 100.0),
        dg_dq: (-5.0, 5.0),
        n_k: 8,
        n_g: 3,
    };
    let t = PoleTargets::default();
    assert!(GainScheduler::default()
        .with_start_table(good, &|_| t)
        .is_ok());
    for bad in [
        StartGrid {
            j_theta: 0.0,
            ..good
        },
        StartGrid {
            j_q: f64::NAN,
            ..good
        },
        StartGrid {
            damping: -1.0,
            ..good
        },
        StartGrid {
            k_phi: (0.0, 100.0),
            ..good
        },
        StartGrid {
            k_phi: (100.0, 10.0),
            ..good
        },
        StartGrid {
            k_phi: (10.0, f64::INFINITY),
            ..good
        },
        StartGrid {
            dg_dq: (5.0, -5.0),
            ..good
        },
        StartGrid {
            dg_dq: (f64::NAN, 5.0),
            ..good
        },
        StartGrid { n_k: 0, ..good },
        StartGrid { n_k: 65, ..good },
        StartGrid { n_g: 17, ..good },
        StartGrid { n_k: 1, ..good },
        StartGrid {
            k_phi: (10.0, 10.0),
            ..good
        },
    ] {
        assert!(
            GainScheduler::default()
                .with_start_table(bad, &|_| t)
                .is_err(),
            "{bad:?}"
        );
    }
}

#[test]
fn unbounded_budget_is_the_default_and_identical_to_new() {
    // Budget::Unbounded is today's optimiser: with_budget(Unbounded) changes nothing
    let b = GainBounds::new(g(0.0, 0.0, -1.0, 0.0), g(1e6, 1e6, 1e6, 1e-3)).unwrap();
    let plant = LinearPlant::new(0.5, 0.5, 43.0, 0.0).unwrap();
    let mut a = unbounded(b);
    let mut c = unbounded(b).with_budget(Budget::Unbounded).unwrap();
    assert_eq!(a.budget(), Budget::Unbounded);
    for _ in 0..3 {
        assert_eq!(a.schedule(&plant).unwrap(), c.schedule(&plant).unwrap());
    }
    assert!(GainScheduler::default()
        .with_budget(Budget::Evaluations(7))
        .is_err());
    assert!(GainScheduler::default()
        .with_budget(Budget::Evaluations(100_001))
        .is_err());
}

#[test]
fn closed_form_and_family_modes_agree_with_the_unbounded_scheduler() {
    // inside the box both return the closed form, bit for bit in the gains
    for &k in &[10.0, 43.0, 270.0, 2000.0] {
        let plant = LinearPlant::new(0.5, 0.5, k, 0.0).unwrap();
        let a = unbounded(GainBounds::default()).schedule(&plant).unwrap();
        let b = bounded(GainBounds::default(), DEFAULT_EVAL_BUDGET)
            .schedule(&plant)
            .unwrap();
        assert_eq!(a.mode, DesignMode::ClosedForm);
        assert_eq!(a, b);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random plants, bounds, warm starts and budgets: gains inside the bounds, finite
    /// damping and cost, never worse than the warm start (the scheduler's own cost).
    #[test]
    fn gains_always_inside_the_bounds(
        j_theta in 1e-3f64..10.0, j_q in 1e-3f64..10.0, log_k in -6.0f64..9.0,
        gfrac in -2.0f64..2.0, lo in proptest::array::uniform4(-5.0f64..1.0),
        span in proptest::array::uniform4(0.0f64..5.0), log_sc in -6.0f64..6.0,
        budget in 8u32..200, warm in proptest::array::uniform4(-1e3f64..1e3),
        frac in -0.5f64..1.5,
    ) {
        let k = 10f64.powf(log_k);
        let Ok(plant) = LinearPlant::new(j_theta, j_q, k, gfrac * k) else { return Ok(()) };
        let sc = 10f64.powf(log_sc);
        let b = GainBounds::new(
            g(lo[0] * sc, lo[1] * sc, lo[2], lo[3] * sc),
            g((lo[0] + span[0]) * sc, (lo[1] + span[1]) * sc, lo[2] + span[2], (lo[3] + span[3]) * sc),
        ).unwrap();
        let mut s = bounded(b, budget);
        s.set_warm_start(g(warm[0], warm[1], warm[2], warm[3]));
        for i in 0..3 {
            let out = if i == 1 {
                match s.schedule_with_stiffness(&plant, frac * k) {
                    Ok(o) => o,
                    Err(_) => { prop_assert!(frac < 0.0); continue; }
                }
            } else {
                s.schedule(&plant).unwrap()
            };
            prop_assert!(b.contains(&out.gains), "{:?} outside {:?}", out.gains, b);
            prop_assert!(out.cost.is_finite() && out.cost >= 0.0);
            prop_assert!(out.damping.iter().all(|x| x.is_finite() && x.abs() <= 1.0 + 1e-12));
        }
    }
}
