//! Zero false detections in 10 minutes of simulated collision-free motion on a test bed at
//! the automatic threshold: the one-link joint (full model, J_q 10 % above the observer's
//! nominal, the test bed's friction, quantised and noisy encoders, one control step of
//! delay), moves of 0.6 rad at three speeds and two presets, each threshold calibrated on
//! its own collision-free run (another noise seed), then 10 runs of 10 s per case.

use crate::observer_common;

use observer_common::*;
use varistiff_core::catalog;
use varistiff_core::dynamics::{Dissipation, ModelKind, PlantParams};
use varistiff_core::observer::{ObservedController, ObserverSettings, Reaction};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{simulate_robot, Robot, RobotData, RobotDelayed};
use varistiff_core::sim::{Channels, Reference, SensorNoise, SimConfig};

const TAU: f64 = std::f64::consts::TAU;

fn one_link(j_q: f64, model: ModelKind, dissipation: Dissipation) -> Robot {
    let rigid = RigidBodyModel::single_link("joint", 2.0, 0.3, j_q).unwrap();
    let params = PlantParams {
        dissipation,
        ..PlantParams::new(model)
    };
    Robot::new(rigid, vec![catalog::vs_joint().unwrap()], params).unwrap()
}

/// The test bed's friction (python/varistiff/sim/testbed.py defaults) on the VS-Joint.
fn testbed_friction(tmax: f64) -> Dissipation {
    Dissipation {
        d_phi: 0.05,
        tau_f_phi: 0.002 * 72.0,
        b_theta: 0.005 * tmax / 100.0,
        fc_theta: 0.005 * tmax,
        fc_q: 0.0005 * tmax,
        v_s: 1e-3,
        ..Dissipation::default()
    }
}

fn testbed_config(seed: u64) -> SimConfig {
    let z = Channels {
        theta: 0.0,
        dtheta: 0.0,
        q: 0.0,
        dq: 0.0,
        sigma: 0.0,
        dsigma: 0.0,
    };
    let (d_theta, d_q) = (TAU / 2f64.powi(14) / 100.0, TAU / 2f64.powi(17));
    SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                theta: 0.5 * d_theta,
                q: 0.5 * d_q,
                dtheta: 1e-3,
                dq: 5e-3,
                ..z
            },
            quantization: Channels {
                theta: d_theta,
                q: d_q,
                ..z
            },
            seed,
        }),
        ..SimConfig::with_duration(10.0)
    }
}

/// (detections, largest |r| / threshold) over the case's runs.
fn case(move_time: f64, preset: f64, runs: u64) -> (usize, f64) {
    let tmax = catalog::vs_joint().unwrap().tau_theta_max();
    let nominal = one_link(0.25, ModelKind::Reduced, Dissipation::default());
    let plant = one_link(0.275, ModelKind::Full, testbed_friction(tmax));
    let s = sigma(&plant, preset);
    let mut scenario = rest(&nominal, &[0.2], &s);
    scenario.references[0] = Reference::SmoothStep {
        q0: 0.2,
        q1: -0.4,
        t0: 1.0,
        duration: move_time,
    };
    let settings = ObserverSettings {
        gain: vec![ObserverSettings::DEFAULT_GAIN],
        threshold: vec![1.0],
        band: None,
        reaction: Reaction::None,
    };
    let inner = RobotDelayed::new(motor_pd(&plant, &s), 1, 1).unwrap();
    let mut c = ObservedController::new(&nominal, inner, &settings, 0).unwrap();
    let mut data = RobotData::new(&plant);
    let seed = (move_time * 1000.0) as u64 * 10 + (preset * 10.0) as u64;
    let threshold = c
        .calibrate(&plant, &mut data, &scenario, &testbed_config(seed))
        .unwrap()[0];
    let (mut detections, mut worst) = (0, 0.0f64);
    for run in 0..runs {
        let cfg = testbed_config(seed * 1000 + run + 1);
        let out = simulate_robot(&plant, &mut data, &mut c, &scenario, &cfg).unwrap();
        assert!(out.error.is_none(), "{:?}", out.error);
        detections += usize::from(c.detection().is_some());
        worst = worst.max(c.detector().peak_ratio());
    }
    eprintln!("move {move_time} s, preset {preset}: threshold {threshold:.3} N m, {detections} detections, peak |r|/threshold {worst:.3}");
    (detections, worst)
}

#[test]
fn ten_minutes_of_collision_free_motion_give_no_detection() {
    let cases: Vec<(f64, f64)> = [0.4, 1.0, 2.5]
        .iter()
        .flat_map(|&m| [0.3, 1.0].map(|p| (m, p)))
        .collect();
    let results: Vec<(usize, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = cases
            .chunks(3)
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(m, p)| case(m, p, 10))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    // 6 cases x 10 runs x 10 s = 600 s
    for (&(m, p), &(d, worst)) in cases.iter().zip(&results) {
        assert_eq!(
            d, 0,
            "move {m} s, preset {p}: {d} detections (peak ratio {worst})"
        );
        assert!(
            worst > 0.05,
            "the residual must see the model error: {worst}"
        );
    }
}
