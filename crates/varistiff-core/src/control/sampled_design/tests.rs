//! The sampling-aware design against an independent sampled loop: the unscaled plant's
//! matrix exponential (dynamic matrices, no delta form) and its eigenvalues.

use super::*;
use crate::control::design::design_gains;
use crate::control::{GainScheduler, DEFAULT_XI};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// The one-period map `Phi - Gamma k'` built directly from `LinearPlant::a()`, `b()` and
/// the gains, in the unscaled state (theta, thetadot, q, qdot).
fn one_period_map(plant: &LinearPlant, g: &Gains, dt: f64) -> DMatrix<f64> {
    let a = plant.a();
    let b = plant.b();
    let mut aug = DMatrix::<f64>::zeros(5, 5);
    for i in 0..4 {
        for j in 0..4 {
            aug[(i, j)] = a[(i, j)] * dt;
        }
        aug[(i, 4)] = b[(i, 0)] * dt;
    }
    let e = aug.exp();
    let k = plant.k_phi();
    let kv = [g.kp + g.kt * k, g.kd + g.ks * k, -g.kt * k, -g.ks * k];
    DMatrix::from_fn(4, 4, |i, j| e[(i, j)] - e[(i, 4)] * kv[j])
}

fn eigenvalues(m: DMatrix<f64>) -> Vec<Complex<f64>> {
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000).unwrap();
    schur.complex_eigenvalues().iter().copied().collect()
}

/// Largest distance from each of `got` to the nearest of `want`, relative to `scale`.
fn set_distance(got: &[Complex<f64>], want: &[Complex<f64>], scale: f64) -> f64 {
    got.iter()
        .map(|a| {
            want.iter()
                .map(|b| (a - b).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
        / scale
}

/// Plants of the field: the paper's joint, arm7's light wrist (M_77 = 2.4e-4 kg m^2 on
/// 270 N m/rad behind a 0.5 kg m^2 motor), a heavy shoulder under gravity, and one with
/// spring damping.
fn plants() -> Vec<LinearPlant> {
    vec![
        LinearPlant::new(0.5, 0.143, 270.0, 0.0).unwrap(),
        LinearPlant::new(0.5, 2.4e-4, 270.0, 0.0).unwrap(),
        LinearPlant::new(0.5, 3.1426, 276.8, -50.0).unwrap(),
        LinearPlant::with_damping(0.3, 0.6, 50.0, 3.0, 0.4).unwrap(),
    ]
}

#[test]
fn sampled_eigenvalues_are_the_target_poles_mapped_by_exp() {
    let targets = PoleTargets::default();
    for plant in plants() {
        for dt in [1e-3, 5e-4, 1e-4] {
            let g = sampled_design_gains(&plant, &targets, dt).unwrap();
            let want: Vec<_> = target_poles(&plant, &targets)
                .iter()
                .map(|s| (s * dt).exp())
                .collect();
            let got = eigenvalues(one_period_map(&plant, &g, dt));
            let err = set_distance(&got, &want, 1.0);
            assert!(err < 1e-9, "{plant:?} dt {dt}: {err:e}");
            // and the delta form's own eigenvalues say the same
            let own = SampledPlant::new(&plant, dt)
                .unwrap()
                .eigenvalues(&g)
                .unwrap();
            assert!(set_distance(&own, &want, 1.0) < 1e-9);
        }
    }
}

#[test]
fn the_continuous_design_loses_damping_where_the_sampled_one_keeps_it() {
    // arm7's wrist at 1 kHz: the paper's continuous gains leave the sampled loop far from
    // the targets (here unstable or nearly); the sampled design meets them.
    let plant = plants()[1];
    let targets = PoleTargets::default();
    let dt = 1e-3;
    let sampled = SampledPlant::new(&plant, dt).unwrap();
    let cont = design_gains(&plant, &targets).unwrap();
    let xi_cont = sampled
        .poles(&cont)
        .unwrap()
        .iter()
        .map(|p| damping_of(*p))
        .fold(f64::INFINITY, f64::min);
    let g = sampled_design_gains(&plant, &targets, dt).unwrap();
    let xi = sampled
        .poles(&g)
        .unwrap()
        .iter()
        .map(|p| damping_of(*p))
        .fold(f64::INFINITY, f64::min);
    assert!(
        xi_cont < 0.3,
        "continuous design in the sampled loop: {xi_cont}"
    );
    assert!((xi - DEFAULT_XI).abs() < 1e-9, "sampled design: {xi}");
}

fn damping_of(p: Complex<f64>) -> f64 {
    crate::control::damping_ratio(p)
}

#[test]
fn sampled_design_tends_to_the_continuous_design() {
    let targets = PoleTargets::default();
    for plant in plants() {
        let w = plant.reference_frequency();
        let cont = design_gains(&plant, &targets).unwrap();
        let a = [cont.kp, cont.kd, cont.kt, cont.ks];
        // relative to each gain, floored at its natural scale J_theta w^2, J_theta w, 1,
        // J_theta w / k_phi (a gain near zero)
        let jt = plant.j_theta();
        let sc = [jt * w * w, jt * w, 1.0, jt * w / plant.k_phi()];
        let err: Vec<f64> = [1e-2, 1e-3, 1e-4]
            .iter()
            .map(|wt| {
                let g = sampled_design_gains(&plant, &targets, wt / w).unwrap();
                let b = [g.kp, g.kd, g.kt, g.ks];
                (0..4)
                    .map(|i| (a[i] - b[i]).abs() / a[i].abs().max(sc[i]))
                    .fold(0.0, f64::max)
            })
            .collect();
        // first order in the period (the hold's half-period delay), down to w T = 1e-4
        // without a floor from rounding (measured coefficients of w T: 0.7 to 10)
        for pair in err.windows(2) {
            let order = (pair[0] / pair[1]).log10();
            assert!((0.8..1.2).contains(&order), "{plant:?}: {err:?}");
        }
        for (e, wt) in err.iter().zip([1e-2, 1e-3, 1e-4]) {
            assert!(*e < 20.0 * wt, "{plant:?}: {err:?}");
        }
    }
}

#[test]
fn poles_of_any_gains_are_the_logarithms_of_the_independent_eigenvalues() {
    let plant = plants()[3];
    let g = Gains {
        kp: 20.0,
        kd: 1.5,
        kt: 0.4,
        ks: 0.02,
    };
    for dt in [2e-2, 1e-3, 1e-5] {
        let want: Vec<_> = eigenvalues(one_period_map(&plant, &g, dt))
            .iter()
            .map(|z| z.ln() / dt)
            .collect();
        let got = SampledPlant::new(&plant, dt).unwrap().poles(&g).unwrap();
        let scale = want.iter().map(|s| s.norm()).fold(0.0, f64::max);
        assert!(set_distance(&got, &want, scale) < 1e-8, "dt {dt}");
    }
}

#[test]
fn scheduler_with_a_control_period_reports_the_sampled_poles_at_the_targets() {
    let plant = plants()[1];
    let dt = 1e-3;
    let mut s = GainScheduler::default().with_control_period(dt).unwrap();
    let out = s.schedule(&plant).unwrap();
    let g = sampled_design_gains(&plant, &PoleTargets::default(), dt).unwrap();
    assert_eq!(out.gains, g);
    assert!(out.cost < 1e-16, "{}", out.cost);
    let want: Vec<_> = target_poles(&plant, &PoleTargets::default()).to_vec();
    let w = plant.reference_frequency();
    assert!(set_distance(&out.poles, &want, w) < 1e-9);
    // schedule_gains gives the same gains (no continuous fast path with a period)
    let mut s2 = GainScheduler::default().with_control_period(dt).unwrap();
    assert_eq!(s2.schedule_gains(&plant).unwrap().0, g);
    // outside the box (kp capped below the sampled design's): both entry points give the
    // continuous strategy's gains, inside the box
    let min = crate::control::GainBounds::default().min();
    let mut max = crate::control::GainBounds::default().max();
    max.kp = 0.5 * g.kp;
    let bounds = crate::control::GainBounds::new(min, max).unwrap();
    let capped = || {
        GainScheduler::new(bounds, PoleTargets::default(), 40)
            .unwrap()
            .with_control_period(dt)
            .unwrap()
    };
    let out = capped().schedule(&plant).unwrap();
    assert_ne!(out.mode, crate::control::DesignMode::ClosedForm);
    assert!(out.gains.kp <= max.kp);
    assert_eq!(
        capped().schedule_gains(&plant).unwrap(),
        (out.gains, out.bounds_active)
    );
    // without a period the scheduler is the paper's continuous one
    let mut c = GainScheduler::default();
    assert_eq!(
        c.schedule(&plant).unwrap().gains,
        design_gains(&plant, &PoleTargets::default()).unwrap()
    );
}

#[test]
fn bad_periods_are_typed_errors() {
    let plant = plants()[0];
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(SampledPlant::new(&plant, dt).is_err(), "{dt}");
        assert!(GainScheduler::default().with_control_period(dt).is_err());
    }
    // a period of thousands of plant oscillations
    assert!(SampledPlant::new(&plant, 1e4).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Arbitrary plants and periods: never a panic; the design is either finite gains
    /// whose independent sampled eigenvalues are the targets, or a typed error.
    #[test]
    fn arbitrary_plants_and_periods_never_panic(
        jt in 1e-4f64..10.0, jq in 1e-5f64..10.0, k in 1.0f64..1e4,
        gm_frac in -0.7f64..2.0, wt in 1e-4f64..3.0,
    ) {
        let plant = LinearPlant::new(jt, jq, k, gm_frac * k).unwrap();
        let dt = wt / plant.reference_frequency();
        let targets = PoleTargets::default();
        // below the Nyquist limit of the plant's fastest open-loop mode; beyond it modes
        // alias onto each other and the placement loses controllability (only no panic)
        // (undamped: w^2 are the roots of jt jq x^2 - (jt (k + gm) + jq k) x + k gm)
        let (bq, cq) = (jt * (k + gm_frac * k) + jq * k, k * gm_frac * k);
        let fastest = ((bq + (bq * bq - 4.0 * jt * jq * cq).max(0.0).sqrt()) / (2.0 * jt * jq)).sqrt();
        if let Ok(g) = sampled_design_gains(&plant, &targets, dt) {
            prop_assert!([g.kp, g.kd, g.kt, g.ks].iter().all(|v| v.is_finite()));
            if fastest * dt > 0.5 * std::f64::consts::PI {
                return Ok(());
            }
            let want: Vec<_> = target_poles(&plant, &targets).iter().map(|s| (s * dt).exp()).collect();
            let got = eigenvalues(one_period_map(&plant, &g, dt));
            // conditioning of pole placement grows with the spread of the plant's modes
            prop_assert!(set_distance(&got, &want, 1.0) < 1e-6, "{:?}", got);
        }
    }
}

/// The scaled undamped joint matrix of `SampledPlant::new`.
fn scaled_undamped(jt: f64, jq: f64, k: f64, gm: f64, w: f64) -> (Matrix4<f64>, f64) {
    let w2 = w * w;
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -k / (jt * w2), -0.0, k / (jt * w2), 0.0,
        0.0, 0.0, 0.0, 1.0,
        k / (jq * w2), 0.0, -(k + gm) / (jq * w2), -0.0,
    );
    (a, 1.0 / (jt * w2))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// The undamped closed form (2 x 2 matrix functions of K, doubled) is the 5 x 5 Pade
    /// exponential to rounding, over inertia ratios, gravity stiffness of either sign
    /// (K indefinite: cosh, sinh) and scaled periods from 1e-4 to 30 (up to 8 doublings).
    #[test]
    fn undamped_closed_form_is_the_pade_exponential(
        jt in 0.05f64..20.0, jq in 0.05f64..20.0, k in 1.0f64..1e4,
        gm_ratio in -0.5f64..2.0, log_t in -4.0f64..1.5,
    ) {
        let gm = gm_ratio * k;
        let w = (k / jq).sqrt();
        let t = 10f64.powf(log_t);
        let (a, b2) = scaled_undamped(jt, jq, k, gm, w);
        let kn = (a[(1, 0)].abs() + a[(1, 2)].abs()).max(a[(3, 0)].abs() + a[(3, 2)].abs());
        let Some((psi, gamma)) = undamped_exponential(&a, b2, t) else {
            // only beyond eight doublings
            prop_assert!(kn * t * t > UNDAMPED_MAX, "{kn} {t}");
            return Ok(());
        };
        let (psi_p, gamma_p) = super::pade_exponential(&a, b2, t);
        // Psi = (Phi - I) / t: Pade's rounding of Phi (~1e-16 |Phi|) over t, plus the
        // rounding of both relative to the entries' size
        let tol = 1e-12 * (psi_p.abs().max() + gamma_p.abs().max() + 1.0 / t);
        prop_assert!((psi - psi_p).abs().max() <= tol, "psi {} vs {}", psi, psi_p);
        prop_assert!((gamma - gamma_p).abs().max() <= tol, "gamma {} vs {}", gamma, gamma_p);
    }
}

#[test]
fn damped_or_out_of_range_joints_take_the_pade_exponential() {
    let (mut a, b2) = scaled_undamped(1.0, 0.5, 100.0, 10.0, (100.0f64 / 0.5).sqrt());
    assert!(undamped_exponential(&a, b2, 0.5).is_some());
    assert!(undamped_exponential(&a, b2, 0.0).is_none());
    assert!(undamped_exponential(&a, b2, f64::NAN).is_none());
    assert!(undamped_exponential(&a, b2, 1e3).is_none()); // |K| t^2 beyond 4^7
    a[(1, 1)] = -0.01; // spring damping
    assert!(undamped_exponential(&a, b2, 0.5).is_none());
    // and the plant with damping still builds (the Pade path)
    let p = LinearPlant::with_damping(1.0, 0.5, 100.0, 10.0, 0.1).unwrap();
    assert!(SampledPlant::new(&p, 1e-3).is_ok());
}
