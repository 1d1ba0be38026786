//! The momentum observer on the exact model (reduced, no noise, no friction): the logged
//! residual is tau_ext through the first-order lag dr/dt = K_O (tau_ext - r), joint by
//! joint, to 1 % of the pulse's peak, on planar_2r, arm7 and the joint (one-link robot),
//! while the arm moves through a 0.3 rad step on every joint (C' dq and g(q) vary).

use crate::observer_common;

use observer_common::*;
use varistiff_core::observer::Reaction;
use varistiff_core::robot::{simulate_robot, RobotData};
use varistiff_core::sim::{Reference, SimConfig};

fn lag_error(name: &str, joint: usize, amplitude: f64, k: f64) -> (f64, f64) {
    let robot = robot(name);
    let n = robot.n();
    let s = sigma(&robot, 1.0);
    let q0: Vec<f64> = (0..n).map(|i| 0.4 - 0.1 * i as f64).collect();
    let mut scenario = rest(&robot, &q0, &s);
    // a move on every joint so that C(q, dq)' dq and g(q) change along the run
    for (i, r) in scenario.references.iter_mut().enumerate() {
        *r = Reference::SmoothStep {
            q0: q0[i],
            q1: q0[i] - 0.3,
            t0: 0.05,
            duration: 0.6,
        };
    }
    let (t0, w) = (0.2, 0.02);
    scenario.disturbances[joint] = pulse(amplitude, t0, w);
    let config = SimConfig::with_duration(0.7);
    let mut c = observed(&robot, &s, k, f64::INFINITY, Reaction::None, 1000);
    let out = simulate_robot(
        &robot,
        &mut RobotData::new(&robot),
        &mut c,
        &scenario,
        &config,
    )
    .unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    let log = c.log();
    assert_eq!(log.t.len(), 701);
    // inside the deflection limits: an end-stop impact is a torque spike the 1 kHz
    // observer cannot resolve (model error at the control rate, not a lag)
    assert_eq!(out.end_stop_hits, 0);
    let mut worst = 0.0f64;
    for (k_t, &t) in log.t.iter().enumerate() {
        for i in 0..n {
            let want = if i == joint {
                lagged_pulse(amplitude, t0, w, k, t)
            } else {
                0.0
            };
            worst = worst.max((log.r[i][k_t] - want).abs());
        }
    }
    let dq_peak = (1..=n)
        .map(|i| {
            out.signal(&format!("dq_{i}"))
                .unwrap()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
        })
        .fold(0.0, f64::max);
    eprintln!(
        "{name}: worst lag error {:.3e} of the peak, peak dq {dq_peak:.2} rad/s",
        worst / amplitude
    );
    (worst / amplitude, dq_peak)
}

#[test]
fn residual_is_the_lagged_external_torque_on_planar_2r() {
    for joint in 0..2 {
        let (e, dq) = lag_error("planar_2r", joint, 20.0, 50.0);
        assert!(e < 0.01, "joint {joint}: {e}");
        assert!(dq > 0.5, "the arm must move: {dq}");
    }
}

#[test]
fn residual_is_the_lagged_external_torque_on_arm7() {
    let (e, dq) = lag_error("arm7", 3, 10.0, 100.0);
    assert!(e < 0.01, "{e}");
    assert!(dq > 0.5, "the arm must move: {dq}");
}

#[test]
fn residual_is_the_lagged_external_torque_on_the_joint() {
    let (e, dq) = lag_error("joint", 0, 5.0, 50.0);
    assert!(e < 0.01, "{e}");
    assert!(dq > 0.5, "the link must move: {dq}");
}
