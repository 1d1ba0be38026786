//! `sampled_damping` against the damping read off an independent one-period map (the
//! unscaled 5 x 5 exponential of plant and held torque), and its continuous limit.

use super::*;
use crate::control::design::design_gains;
use crate::control::{PoleTargets, DEFAULT_XI};
use nalgebra::Complex;
use nalgebra::DMatrix;

/// min over the eigenvalues z of `[Phi - Gamma k']` of the damping of ln(z) / T.
fn independent_min_damping(plant: &LinearPlant, g: &Gains, dt: f64) -> f64 {
    let (a, b, k) = (plant.a(), plant.b(), plant.k_phi());
    let aug = DMatrix::from_fn(5, 5, |i, j| match (i, j) {
        (4, _) => 0.0,
        (_, 4) => b[(i, 0)] * dt,
        _ => a[(i, j)] * dt,
    })
    .exp();
    let kv = [g.kp + g.kt * k, g.kd + g.ks * k, -g.kt * k, -g.ks * k];
    let map = DMatrix::from_fn(4, 4, |i, j| aug[(i, j)] - aug[(i, 4)] * kv[j]);
    let schur = nalgebra::linalg::Schur::try_new(map, f64::EPSILON, 10_000).unwrap();
    schur
        .complex_eigenvalues()
        .iter()
        .map(|z: &Complex<f64>| damping_ratio(z.ln() / dt))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn equals_the_damping_of_an_independent_one_period_map() {
    let wrist = LinearPlant::new(0.5, 2.4e-4, 270.0, 0.0).unwrap();
    let cases = [
        (LinearPlant::new(0.5, 0.143, 270.0, 0.0).unwrap(), 1e-3),
        (LinearPlant::new(0.5, 3.1426, 276.8, -50.0).unwrap(), 1e-3),
        (
            LinearPlant::with_damping(0.3, 0.6, 50.0, 3.0, 0.4).unwrap(),
            2e-3,
        ),
        (wrist, 1e-3),
        (wrist, 1e-4),
    ];
    for (plant, dt) in cases {
        let g = design_gains(&plant, &PoleTargets::default()).unwrap();
        let ours = sampled_damping(&plant, &g, dt).unwrap();
        let theirs = independent_min_damping(&plant, &g, dt);
        assert!(
            (ours - theirs).abs() < 1e-7,
            "{plant:?} {dt}: {ours} vs {theirs}"
        );
    }
    // the light wrist under the continuous design at 1 kHz: unstable as sampled
    let g = design_gains(&wrist, &PoleTargets::default()).unwrap();
    assert!(sampled_damping(&wrist, &g, 1e-3).unwrap() < 0.0);
}

#[test]
fn tends_to_the_continuous_design_damping_at_a_fast_rate() {
    let plant = LinearPlant::new(0.5, 0.143, 270.0, 0.0).unwrap();
    let g = design_gains(&plant, &PoleTargets::default()).unwrap();
    let xi = sampled_damping(&plant, &g, 1e-7).unwrap();
    assert!((xi - DEFAULT_XI).abs() < 1e-4, "{xi}");
}

#[test]
fn bad_periods_and_gains_are_errors() {
    let plant = LinearPlant::new(0.5, 0.143, 270.0, 0.0).unwrap();
    let g = design_gains(&plant, &PoleTargets::default()).unwrap();
    for dt in [0.0, -1e-3, f64::NAN] {
        assert!(sampled_damping(&plant, &g, dt).is_err());
    }
    let bad = Gains { kp: f64::NAN, ..g };
    assert!(sampled_damping(&plant, &bad, 1e-3).is_err());
}
