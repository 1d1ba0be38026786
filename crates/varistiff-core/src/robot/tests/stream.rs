//! The robot runner's streamed log: the segments handed to a sink, plus the returned
//! remainder, equal the one-piece log bit for bit, and a sink that refuses stops the run.

use super::*;
use super::{config, two_link_robot};
use crate::dynamics::{Dissipation, ModelKind};
use crate::sim::{Channels, LogStream, Reference, RunHooks, SensorNoise, SimConfig};

fn setup() -> (Robot, RobotScenario, SimConfig, Vec<f64>) {
    let robot = two_link_robot(ModelKind::Full, Dissipation::default());
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_stiffest())
        .collect();
    let mut scen = RobotScenario::hold(&[0.1, -0.2], &sigma);
    scen.references[0] = Reference::SmoothStep {
        q0: 0.1,
        q1: 0.4,
        t0: 0.05,
        duration: 0.1,
    };
    let cfg = SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                theta: 2e-4,
                q: 1e-4,
                ..Channels::default()
            },
            quantization: Channels::default(),
            seed: 5,
        }),
        log_every: 3,
        ..config(0.3)
    };
    (robot, scen, cfg, sigma)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn streamed_robot_segments_equal_the_one_piece_log_bit_for_bit() {
    let (robot, scen, cfg, sigma) = setup();
    let mut data = RobotData::new(&robot);
    let mut pd = RobotMotorPd::new(&robot, &[500.0, 300.0], &[10.0, 8.0], &sigma).unwrap();
    let whole = simulate_robot(&robot, &mut data, &mut pd, &scen, &cfg).unwrap();
    assert!(whole.completed() && whole.len() > 50);
    for seg in [1usize, 7, 64, whole.len(), 10_000] {
        let mut got: Vec<Vec<f64>> = vec![Vec::new(); whole.names().len()];
        let mut calls = 0usize;
        let mut sink = |r: &RobotResult| {
            assert_eq!(r.len(), seg, "a full segment each time");
            calls += 1;
            for (g, (_, v)) in got.iter_mut().zip(r.signals()) {
                g.extend_from_slice(v);
            }
            true
        };
        let stream = LogStream {
            segment_len: seg,
            sink: &mut sink,
        };
        let hooks = RunHooks::default();
        let rest = simulate_robot_streamed(
            &robot,
            &mut data,
            &mut pd,
            &scen,
            &cfg,
            &hooks,
            Some(stream),
        )
        .unwrap();
        assert!(rest.completed());
        assert!(rest.len() < seg, "the remainder is an incomplete segment");
        assert_eq!(calls, whole.len() / seg);
        assert_eq!(rest.final_state, whole.final_state);
        assert_eq!(rest.end_stop_hits, whole.end_stop_hits);
        for (i, (name, v)) in whole.signals().enumerate() {
            got[i].extend_from_slice(rest.signal(name).unwrap());
            assert_eq!(bits(&got[i]), bits(v), "segment {seg}, signal {name}");
        }
    }
}

#[test]
fn a_refusing_robot_sink_stops_the_run_as_interrupted() {
    let (robot, scen, cfg, sigma) = setup();
    let mut data = RobotData::new(&robot);
    let mut pd = RobotMotorPd::new(&robot, &[500.0, 300.0], &[10.0, 8.0], &sigma).unwrap();
    let mut calls = 0;
    let mut sink = |_: &RobotResult| {
        calls += 1;
        calls < 3
    };
    let stream = LogStream {
        segment_len: 10,
        sink: &mut sink,
    };
    let hooks = RunHooks::default();
    let r = simulate_robot_streamed(
        &robot,
        &mut data,
        &mut pd,
        &scen,
        &cfg,
        &hooks,
        Some(stream),
    )
    .unwrap();
    assert!(r.interrupted && r.error.is_none());
    assert_eq!(calls, 3);
    assert!(
        r.is_empty(),
        "the refused segment was handed over, nothing remains"
    );
}
