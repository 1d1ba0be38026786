//! Tests of the long-run hooks: streamed segments equal the one-piece log bit for bit,
//! cancellation keeps the partial log, progress counts every period, bounded work and
//! memory are typed errors.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use crate::catalog;
use crate::controller::{Command, Controller, Measurement, ReferenceSample};
use crate::dynamics::Plant;
use crate::error::{Result, VsaError};
use crate::sim::*;

#[derive(Clone)]
struct Pd;

impl Controller for Pd {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> Result<Command> {
        Ok(Command {
            tau_theta: 80.0 * (r.q - m.theta) - 3.0 * m.dtheta,
            sigma_d: m.sigma,
            theta_d: r.q,
            ..Command::default()
        })
    }
}

fn setup() -> (Plant, Scenario, SimConfig) {
    let plant = Plant::reduced(catalog::qa_joint().unwrap()).unwrap();
    let (lo, hi) = plant.joint().element().sigma_range();
    let scen = Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.4,
            t0: 0.1,
            duration: 0.2,
        },
        ..Scenario::hold(0.0, 0.5 * (lo + hi))
    };
    let cfg = SimConfig {
        log_every: 3,
        noise: Some(SensorNoise {
            std: Channels {
                theta: 1e-4,
                dq: 1e-3,
                ..Channels::default()
            },
            seed: 7,
            ..SensorNoise::default()
        }),
        ..SimConfig::with_duration(1.0)
    };
    (plant, scen, cfg)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn streamed_segments_equal_the_one_piece_log_bit_for_bit() {
    let (plant, scen, cfg) = setup();
    let whole = simulate(&plant, &mut Pd, &scen, &cfg).unwrap();
    assert!(whole.completed());
    for seg in [1usize, 7, 64, 334, 10_000] {
        let mut got: Vec<Vec<f64>> = vec![Vec::new(); N_SIGNALS];
        let mut calls = 0;
        let mut sink = |r: &SimResult| {
            assert_eq!(r.len(), seg);
            for (g, (_, v)) in got.iter_mut().zip(r.signals()) {
                g.extend_from_slice(v);
            }
            calls += 1;
            true
        };
        let stream = LogStream {
            segment_len: seg,
            sink: &mut sink,
        };
        let rest = simulate_with(
            &plant,
            &mut Pd,
            &scen,
            &cfg,
            &RunHooks::default(),
            Some(stream),
        )
        .unwrap();
        assert!(rest.completed());
        assert!(rest.len() < seg);
        assert_eq!(calls, whole.len() / seg);
        for (g, (_, v)) in got.iter_mut().zip(rest.signals()) {
            g.extend_from_slice(v);
        }
        for (name, v) in whole.signals() {
            let i = SIGNAL_NAMES.iter().position(|n| *n == name).unwrap();
            assert_eq!(bits(&got[i]), bits(v), "segment {seg}, signal {name}");
        }
        assert_eq!(rest.final_state, whole.final_state);
        assert_eq!(rest.end_stop_hits, whole.end_stop_hits);
    }
}

#[test]
fn a_sink_that_refuses_stops_the_run() {
    let (plant, scen, cfg) = setup();
    let mut n = 0;
    let mut sink = |_: &SimResult| {
        n += 1;
        n < 3
    };
    let r = simulate_with(
        &plant,
        &mut Pd,
        &scen,
        &cfg,
        &RunHooks::default(),
        Some(LogStream {
            segment_len: 10,
            sink: &mut sink,
        }),
    )
    .unwrap();
    assert_eq!(n, 3);
    assert!(r.interrupted && !r.completed() && r.error.is_none());
}

#[test]
fn progress_counts_every_period_and_a_cancelled_run_keeps_its_log() {
    let (plant, scen, cfg) = setup();
    let progress = AtomicUsize::new(0);
    let hooks = RunHooks {
        cancel: None,
        progress: Some(&progress),
    };
    let r = simulate_with(&plant, &mut Pd, &scen, &cfg, &hooks, None).unwrap();
    let whole = simulate(&plant, &mut Pd, &scen, &cfg).unwrap();
    assert_eq!(progress.load(Ordering::Relaxed), 1000);
    assert_eq!(bits(r.get(Signal::Q)), bits(whole.get(Signal::Q)));

    // already cancelled: stops at the first look, CHECK_EVERY_STEPS units of work in
    let cancel = AtomicBool::new(true);
    let hooks = RunHooks {
        cancel: Some(&cancel),
        progress: None,
    };
    let r = simulate_with(&plant, &mut Pd, &scen, &cfg, &hooks, None).unwrap();
    assert!(r.interrupted && !r.completed());
    // 10 physics steps and one controller step per period
    let per_period = 10 + CONTROL_STEP_WEIGHT as usize;
    let periods = CHECK_EVERY_STEPS as usize / per_period; // complete periods before the look
    assert_eq!(r.len(), periods / cfg.log_every + 1);
    let n = r.len();
    assert_eq!(bits(r.get(Signal::Q)), bits(&whole.get(Signal::Q)[..n]));
}

#[test]
fn cancel_from_another_thread_stops_a_long_run_quickly() {
    let (plant, scen, _) = setup();
    let cfg = SimConfig::with_duration(1e5); // hours of work if not stopped
    let cfg = SimConfig {
        log_every: 1000,
        ..cfg
    };
    let cancel = AtomicBool::new(false);
    let progress = AtomicUsize::new(0);
    let hooks = RunHooks {
        cancel: Some(&cancel),
        progress: Some(&progress),
    };
    let (r, waited) = std::thread::scope(|s| {
        let h = s.spawn(|| simulate_with(&plant, &mut Pd, &scen, &cfg, &hooks, None));
        std::thread::sleep(Duration::from_millis(200));
        let t0 = Instant::now();
        cancel.store(true, Ordering::Relaxed);
        let r = h.join().unwrap().unwrap();
        (r, t0.elapsed())
    });
    assert!(r.interrupted);
    assert!(progress.load(Ordering::Relaxed) > 0);
    // the stop itself is not timed here (tests do not assert speed); it must have happened
    // long before the run's end
    assert!(
        r.len() < 100_000_000 / 1000,
        "{} samples, {waited:?}",
        r.len()
    );
}

#[test]
fn a_cancelled_batch_marks_every_case_interrupted() {
    let (plant, scen, cfg) = setup();
    let cancel = AtomicBool::new(true);
    let progress = AtomicUsize::new(0);
    let cases: Vec<_> = (0..4)
        .map(|_| BatchCase {
            plant: &plant,
            controller: Pd,
            scenario: &scen,
            config: &cfg,
        })
        .collect();
    let hooks = RunHooks {
        cancel: Some(&cancel),
        progress: Some(&progress),
    };
    for r in simulate_batch_with(cases.clone(), &hooks) {
        assert!(r.unwrap().interrupted);
    }
    cancel.store(false, Ordering::Relaxed);
    for r in simulate_batch_with(cases, &hooks) {
        assert!(r.unwrap().completed());
    }
    assert_eq!(progress.load(Ordering::Relaxed), 4 * 1000);
}

#[test]
fn work_and_memory_bounds_are_typed_errors() {
    let (plant, scen, _) = setup();
    let too_fine = SimConfig {
        physics_dt: 1e-9,
        ..SimConfig::with_duration(1.0)
    };
    let e = simulate(&plant, &mut Pd, &scen, &too_fine).unwrap_err();
    assert!(e.parameter().starts_with("control_dt / physics_dt"), "{e}");
    let too_long = SimConfig {
        physics_dt: 1e-5,
        ..SimConfig::with_duration(2e5)
    };
    let e = simulate(&plant, &mut Pd, &scen, &too_long).unwrap_err();
    assert!(e.parameter().starts_with("duration / physics_dt"), "{e}");
    assert_eq!(log_samples(&SimConfig::with_duration(2.0)).unwrap(), 2001);
    let b = log_bytes(&SimConfig::with_duration(2.0), None).unwrap();
    assert_eq!(b, 2001.0 * N_SIGNALS as f64 * 8.0);
    assert_eq!(
        log_bytes(&SimConfig::with_duration(2.0), Some(100)).unwrap(),
        100.0 * N_SIGNALS as f64 * 8.0
    );
    // a buffer that cannot exist is a typed error, never an abort
    match SimResult::try_with_capacity(usize::MAX / 4) {
        Err(VsaError::Invalid { name, .. }) => assert_eq!(name, "memory"),
        other => panic!("{other:?}"),
    }
}
