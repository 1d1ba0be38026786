//! Criterion benchmarks of the hot paths of the core (see docs/performance.md).
//!
//! * `scheduler/*`: one gain-scheduling step (14) on the VS-Joint at the 100 % preset:
//!   unconstrained (closed form inside the default box), and constrained by bounds that
//!   force the zero-cost-family search and the projected Levenberg-Marquardt optimiser;
//!   also with the `benchmarks/` targets (a double pole pair) and the scheduler's two
//!   parts (closed-form design, one eigenvalue computation of the quartic).
//! * `controller/step`: one `StateFeedbackController::step` (12) (gains scheduled,
//!   full feed-forward (11), (13)) at rest and in the middle of a smooth step.
//! * `rk4/*`: one classical RK4 step (4 `Plant::derivative` calls) of the full (4) and of
//!   the reduced (6)-(7) model.
//! * `closed_loop/1s`: one simulated second, 1 kHz control, 10 kHz RK4 physics, scheduled
//!   state feedback on the reduced model; on the VS-Joint (smooth step) and on the joint,
//!   gains and step of `benchmarks/`.
//! * `batch/*`: 10,000 short scenarios (0.03 s) with `simulate_batch` (rayon, all cores)
//!   and the same cases one after the other.
//!
//! Budget: the whole `cargo bench -p varistiff-bench` stays under ~3 minutes.

mod common;

use std::hint::black_box;
use std::time::Duration;

use common::{bench_controller, bench_joint, bench_step, controller, rk4_step, vs_joint};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode};
use varistiff_core::control::{
    closed_loop_polynomial, design_gains, quartic_roots, GainBounds, GainScheduler, LinearPlant,
    PoleTargets, StateFeedbackController,
};
use varistiff_core::dynamics::{Inputs, Plant, State};
use varistiff_core::sim::{simulate, simulate_batch, BatchCase, Reference, Scenario, SimConfig};
use varistiff_core::{Controller, Gains, Joint, Measurement};

fn linear_plant(joint: &Joint, sigma: f64) -> LinearPlant {
    let k = joint.element().eval(0.02, sigma).k_phi;
    let i = joint.inertias();
    LinearPlant::new(i.j_theta, i.j_q, k, 0.0).expect("plant")
}

/// Link step 0 -> 0.5 rad at 0.2 s over 0.3 s, starting at rest.
fn step_scenario(sigma: f64) -> Scenario {
    Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.5,
            t0: 0.2,
            duration: 0.3,
        },
        ..Scenario::hold(0.0, sigma)
    }
}

fn scheduler(c: &mut Criterion) {
    let (joint, sigma) = vs_joint();
    let plant = linear_plant(&joint, sigma);
    let mut g = c.benchmark_group("scheduler");
    g.measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));

    // Its parts: the closed-form pole placement alone, and one eigenvalue computation of
    // the closed-loop quartic (the scheduler computes the poles for its output and again
    // inside the cost (14)).
    let targets = PoleTargets::default();
    g.bench_function("part_closed_form_design", |b| {
        b.iter(|| design_gains(black_box(&plant), black_box(&targets)))
    });
    let g0 = design_gains(&plant, &targets).expect("design");
    let poly = closed_loop_polynomial(&plant, &g0);
    let w = plant.reference_frequency();
    g.bench_function("part_quartic_roots", |b| {
        b.iter(|| quartic_roots(black_box(poly), black_box(w)))
    });

    let mut free = GainScheduler::default();
    g.bench_function("unconstrained", |b| {
        b.iter(|| free.schedule(black_box(&plant)))
    });
    // Both pairs at 0.9 w_ref (the `benchmarks/` targets): a double pole pair, for which
    // the eigenvalue iteration converges slowly.
    let (_, _, mut double) = bench_joint();
    g.bench_function("unconstrained_double_poles", |b| {
        b.iter(|| double.schedule(black_box(&plant)))
    });

    // The closed form and the preferred design have kp ~ 1.9e2 N m/rad here; a box
    // kp <= 100 excludes them but keeps zero-cost family members (slower pairs).
    let unbounded = GainScheduler::default().schedule(&plant).expect("schedule");
    let kp_max = 0.5 * unbounded.gains.kp;
    let fam_bounds = GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -1.0,
            ks: 0.0,
        },
        Gains {
            kp: kp_max,
            kd: f64::INFINITY,
            kt: f64::INFINITY,
            ks: f64::INFINITY,
        },
    )
    .expect("bounds");
    let mut fam = GainScheduler::new(fam_bounds, PoleTargets::default(), 40).expect("sched");
    let mode = fam.schedule(&plant).expect("schedule").mode;
    g.bench_function(format!("constrained_{mode:?}").to_lowercase(), |b| {
        b.iter(|| fam.schedule(black_box(&plant)))
    });

    // ks <= 0 (no torque-rate feedback) and kt <= 0: the family has no member inside the
    // box, so (14) is minimised by the optimiser (40 iterations budget, warm-started).
    let opt_bounds = GainBounds::new(
        Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -1.0,
            ks: 0.0,
        },
        Gains {
            kp: f64::INFINITY,
            kd: f64::INFINITY,
            kt: 0.0,
            ks: 0.0,
        },
    )
    .expect("bounds");
    let mut opt = GainScheduler::new(opt_bounds, PoleTargets::default(), 40).expect("sched");
    let mode = opt.schedule(&plant).expect("schedule").mode;
    g.bench_function(format!("constrained_{mode:?}").to_lowercase(), |b| {
        b.iter(|| opt.schedule(black_box(&plant)))
    });
    g.finish();
}

fn controller_step(c: &mut Criterion) {
    let (joint, sigma) = vs_joint();
    let mut ctrl = controller(&joint, sigma);
    let scen = step_scenario(sigma);
    let mut g = c.benchmark_group("controller");
    g.measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    let rest = Measurement {
        sigma,
        ..Measurement::default()
    };
    let r_rest = scen.reference.sample(0.0);
    g.bench_function("step_at_rest", |b| {
        b.iter(|| ctrl.step(black_box(&rest), black_box(&r_rest)))
    });
    let moving = Measurement {
        t: 0.35,
        theta: 0.27,
        dtheta: 1.9,
        q: 0.25,
        dq: 1.8,
        sigma,
        dsigma: 0.0,
    };
    let r_mid = scen.reference.sample(0.35);
    g.bench_function("step_in_motion", |b| {
        b.iter(|| ctrl.step(black_box(&moving), black_box(&r_mid)))
    });
    g.finish();
}

fn rk4(c: &mut Criterion) {
    let (joint, sigma) = vs_joint();
    let state = State {
        theta: 0.27,
        q: 0.25,
        sigma,
        dtheta: 1.9,
        dq: 1.8,
        dsigma: 0.0,
    };
    let inputs = Inputs {
        tau_theta: 5.0,
        sigma_d: sigma,
        tau_ext: 0.0,
    };
    let mut g = c.benchmark_group("rk4");
    g.measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    for (name, plant) in [
        ("full", Plant::full(joint.clone()).expect("plant")),
        ("reduced", Plant::reduced(joint.clone()).expect("plant")),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| rk4_step(&plant, black_box(&state), black_box(&inputs), 1e-4))
        });
    }
    g.finish();
}

fn closed_loop(c: &mut Criterion) {
    let (joint, sigma) = vs_joint();
    let plant = Plant::reduced(joint.clone()).expect("plant");
    let scen = step_scenario(sigma);
    let cfg = SimConfig::with_duration(1.0);
    let mut ctrl = controller(&joint, sigma);
    let r = simulate(&plant, &mut ctrl, &scen, &cfg).expect("simulate");
    assert!(r.completed(), "{:?}", r.error);
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    g.bench_function("1s_1kHz_control_10kHz_rk4", |b| {
        b.iter(|| simulate(&plant, &mut ctrl, black_box(&scen), &cfg))
    });
    // The same on the joint, gains and step of `benchmarks/` (double pole pair).
    let bplant = Plant::reduced(bench_joint().0).expect("plant");
    let bscen = bench_step();
    let mut bctrl = bench_controller();
    let r = simulate(&bplant, &mut bctrl, &bscen, &cfg).expect("simulate");
    assert!(r.completed(), "{:?}", r.error);
    g.bench_function("1s_benchmark_joint_double_poles", |b| {
        b.iter(|| simulate(&bplant, &mut bctrl, black_box(&bscen), &cfg))
    });
    g.finish();
}

/// Number of cases and simulated time of each in the batch benchmark.
const BATCH_N: usize = 10_000;
const BATCH_T: f64 = 0.03;

fn batch(c: &mut Criterion) {
    let (joint, _) = vs_joint();
    let plant = Plant::reduced(joint.clone()).expect("plant");
    let el = joint.element();
    // 10,000 cases: presets 30 % .. 100 %, a 0.05 rad smooth step over 0.1 s from t = 0
    // (the run covers its first half, the fastest part).
    let scenarios: Vec<Scenario> = (0..BATCH_N)
        .map(|i| {
            let frac = 0.3 + 0.7 * (i as f64) / (BATCH_N as f64);
            let sigma = el.sigma_from_fraction(frac).expect("fraction");
            Scenario {
                reference: Reference::SmoothStep {
                    q0: 0.0,
                    q1: 0.05,
                    t0: 0.0,
                    duration: 0.1,
                },
                ..Scenario::hold(0.0, sigma)
            }
        })
        .collect();
    let controllers: Vec<StateFeedbackController> = scenarios
        .iter()
        .map(|s| controller(&joint, s.initial.sigma))
        .collect();
    let cfg = SimConfig::with_duration(BATCH_T);
    for i in [0, BATCH_N / 2, BATCH_N - 1] {
        let mut c = controllers[i].clone();
        let r = simulate(&plant, &mut c, &scenarios[i], &cfg).expect("simulate");
        assert!(r.completed(), "batch case {i}: {:?}", r.error);
        assert_eq!(r.len(), (BATCH_T / cfg.control_dt).round() as usize + 1);
    }
    let mut g = c.benchmark_group("batch_10000x0.03s");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_millis(1))
        .sampling_mode(SamplingMode::Flat);
    g.bench_function("simulate_batch", |b| {
        b.iter_batched(
            || {
                scenarios
                    .iter()
                    .zip(&controllers)
                    .map(|(s, c)| BatchCase {
                        plant: &plant,
                        controller: c.clone(),
                        scenario: s,
                        config: &cfg,
                    })
                    .collect::<Vec<_>>()
            },
            simulate_batch,
            BatchSize::PerIteration,
        )
    });
    g.bench_function("sequential", |b| {
        b.iter_batched(
            || controllers.clone(),
            |mut cs| {
                scenarios
                    .iter()
                    .zip(cs.iter_mut())
                    .map(|(s, c)| simulate(&plant, c, s, &cfg))
                    .collect::<Vec<_>>()
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, scheduler, controller_step, rk4, closed_loop, batch);
criterion_main!(benches);
