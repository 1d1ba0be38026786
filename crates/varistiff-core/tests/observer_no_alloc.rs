//! The observer allocates nothing per step: its update, the detector's (with a band-pass)
//! and a whole observed run that detects and reacts make as many allocations for 10x the
//! length as for a short one (the buffers reserved up front); the same with tau_J measured
//! (`step_with_torque`, the simulated joint-torque sensor).

use crate::observer_common;

use observer_common::*;
use varistiff_core::observer::{BandPass, Detector, MomentumObserver, Reaction, TorqueSource};
use varistiff_core::robot::{simulate_robot, RobotData, RobotMeasurement};
use varistiff_core::sim::SimConfig;
use varistiff_test_support::counted;

#[test]
fn observer_and_detector_steps_allocate_nothing() {
    for name in ["planar_2r", "arm7"] {
        let robot = robot(name);
        let n = robot.n();
        let mut obs = MomentumObserver::new(&robot, &vec![50.0; n]).unwrap();
        let mut measured = obs.clone();
        let tau = vec![1.5; n];
        let band = BandPass {
            low_hz: 0.5,
            high_hz: 40.0,
        };
        let mut det = Detector::new(&vec![1.0; n], Some(band)).unwrap();
        let mut y = vec![0.0; 5 * n];
        let (_, allocs) = counted(|| {
            for k in 0..2000 {
                let t = k as f64 * 1e-3;
                for (j, v) in y.iter_mut().enumerate() {
                    *v = (0.3 * t * (j + 1) as f64).sin();
                }
                let meas = RobotMeasurement {
                    t,
                    theta: &y[..n],
                    q: &y[n..2 * n],
                    sigma: &y[2 * n..3 * n],
                    dtheta: &y[3 * n..4 * n],
                    dq: &y[4 * n..5 * n],
                };
                measured.step_with_torque(&meas, &tau).unwrap();
                let r = obs.step(&meas).unwrap();
                det.update(t, r).unwrap();
            }
        });
        assert_eq!(allocs, 0, "{name}");
    }
}

fn allocations_of_an_observed_run(
    duration: f64,
    band: Option<BandPass>,
    torque: TorqueSource,
) -> usize {
    let robot = robot("planar_2r");
    let s = sigma(&robot, 0.6);
    let mut scenario = rest(&robot, &[0.3, -0.2], &s);
    scenario.disturbances[0] = pulse(20.0, 0.05, 0.02);
    let config = SimConfig::with_duration(duration);
    let mut c = observed_with_band(&robot, &s, (50.0, 2.0), Reaction::Float, 20_000, band)
        .with_torque_source(torque);
    let mut data = RobotData::new(&robot);
    let (out, allocs) = counted(|| simulate_robot(&robot, &mut data, &mut c, &scenario, &config));
    assert!(out.unwrap().error.is_none());
    assert!(c.detection().is_some());
    // with a band-pass the log keeps the filtered residual beside r, step for step
    let log = c.log();
    let expect = if band.is_some() { robot.n() } else { 0 };
    assert_eq!(log.filtered.len(), expect);
    for col in log.r.iter().chain(&log.filtered) {
        assert_eq!(col.len(), log.t.len());
    }
    allocs
}

#[test]
fn an_observed_run_allocates_nothing_per_step() {
    let band = BandPass {
        low_hz: 1.0,
        high_hz: 100.0,
    };
    for b in [None, Some(band)] {
        for torque in [TorqueSource::Deflection, TorqueSource::Sensor] {
            assert_eq!(
                allocations_of_an_observed_run(0.1, b, torque),
                allocations_of_an_observed_run(1.0, b, torque)
            );
        }
    }
}
