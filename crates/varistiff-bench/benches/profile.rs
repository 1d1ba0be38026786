//! Fixed-work runs of the hot paths, for profilers that count instructions (callgrind,
//! cachegrind) or time whole processes (`perf stat`, `/usr/bin/time`): unlike criterion the
//! amount of work is known, so counts divide into per-step figures.
//!
//!     cargo bench -p varistiff-bench --bench profile                 # all, a short run each
//!     target/release/deps/profile-<hash> rk4_reduced 100000         # one workload, n times
//!     valgrind --tool=callgrind target/release/deps/profile-<hash> scheduler 1000
//!
//! Workloads: `scheduler` (one unconstrained scheduling step), `controller` (one
//! `StateFeedbackController::step` in motion), `rk4_reduced`, `rk4_full` (one RK4 step),
//! `closed_loop` (one simulated second, 1 kHz control, 10 kHz RK4, reduced VS-Joint),
//! `quartic_roots` (one eigenvalue computation of the closed-loop quartic),
//! `scheduler_double` (the scheduler with both pole pairs at 0.9 w_ref, as in `benchmarks/`),
//! `closed_loop_bench_joint` (one simulated second of the `benchmarks/` joint and step),
//! `closed_loop_adaptive`, `closed_loop_bench_joint_adaptive` (the same under the adaptive
//! integrator at 1e-6), `closed_loop_bench_joint_rk4_1k` (RK4 at 1 kHz),
//! `closed_loop_arm7` (one simulated second of `arm7` with VS-Joints, motor PD, RK4 10 kHz),
//! `closed_loop_arm7_modal` / `_modal_rk4` (one simulated second of `vs.simulate(arm7,
//! reference="step", amplitude=0.3)`: the default joints at the stiffest preset, the
//! default robot controller (modal, sampling-aware at 1 kHz), full model, the move
//! 0 -> 0.3 rad from t0 = 0.2 s over 0.5 s; adaptive at rtol = atol = 1e-6 / RK4 10 kHz).

mod common;

use std::hint::black_box;
use std::time::Instant;

use common::{bench_controller, bench_step, controller, rk4_step, vs_joint};
use varistiff_core::control::{
    closed_loop_polynomial, design_gains, quartic_roots, GainBounds, GainScheduler, LinearPlant,
    PoleTargets,
};
use varistiff_core::dynamics::{Inputs, ModelKind, Plant, PlantParams, State};
use varistiff_core::joint::Joint;
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    joint_scheduler, modal_scheduler, simulate_robot, GainStructure, Robot, RobotCommand,
    RobotController, RobotData, RobotFeedbackConfig, RobotGainPolicy, RobotMeasurement,
    RobotMotorPd, RobotScenario, RobotStateFeedback,
};
use varistiff_core::sim::{simulate, Integrator, Reference, Scenario, SimConfig, Tolerance};
use varistiff_core::spec::RobotControllerSpec;
use varistiff_core::ReferenceSample;
use varistiff_core::{Controller, Measurement};

const WORKLOADS: [&str; 18] = [
    "closed_loop_adaptive",
    "closed_loop_bench_joint_adaptive",
    "closed_loop_bench_joint_rk4_1k",
    "closed_loop_arm7_modal",
    "closed_loop_arm7_modal_rk4",
    "controller_arm7_decentralised",
    "controller_arm7_modal",
    "controller_arm7_decentralised_sampled",
    "controller_arm7_modal_sampled",
    "closed_loop_arm7",
    "scheduler",
    "scheduler_double",
    "closed_loop_bench_joint",
    "quartic_roots",
    "controller",
    "rk4_reduced",
    "rk4_full",
    "closed_loop",
];

/// arm7 with `joint` on every link, `model` (4) full or (6) reduced.
fn arm7(joint: &Joint, model: ModelKind) -> Robot {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/varistiff/data/robots/arm7.urdf"
    );
    let rigid = RigidBodyModel::from_urdf_file(urdf).expect("arm7");
    let dof = rigid.nv();
    Robot::new(rigid, vec![joint.clone(); dof], PlantParams::new(model)).expect("robot")
}

/// Runs `name` `n` times; returns the wall time per run (s).
fn run(name: &str, n: usize) -> Option<f64> {
    let (joint, sigma) = vs_joint();
    let i = *joint.inertias();
    let k = joint.element().eval(0.02, sigma).k_phi;
    let lin = LinearPlant::new(i.j_theta, i.j_q, k, 0.0).expect("plant");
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
    let scen = Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.5,
            t0: 0.2,
            duration: 0.3,
        },
        ..Scenario::hold(0.0, sigma)
    };
    let t0 = Instant::now();
    match name {
        "scheduler" => {
            let mut s = GainScheduler::default();
            for _ in 0..n {
                let _ = black_box(s.schedule(black_box(&lin)));
            }
        }
        "scheduler_double" => {
            let t = PoleTargets::new([0.707; 2], [0.9; 2]).expect("targets");
            let mut s = GainScheduler::new(GainBounds::default(), t, 40).expect("sched");
            for _ in 0..n {
                let _ = black_box(s.schedule(black_box(&lin)));
            }
        }
        "closed_loop_bench_joint"
        | "closed_loop_bench_joint_adaptive"
        | "closed_loop_bench_joint_rk4_1k" => {
            let (bj, _, _) = common::bench_joint();
            let plant = Plant::reduced(bj).expect("plant");
            let cfg = match name {
                "closed_loop_bench_joint_adaptive" => adaptive_config(),
                "closed_loop_bench_joint_rk4_1k" => SimConfig {
                    physics_dt: 1e-3,
                    ..SimConfig::with_duration(1.0)
                },
                _ => SimConfig::with_duration(1.0),
            };
            let mut c = bench_controller();
            let sc = bench_step();
            for _ in 0..n {
                let r = simulate(&plant, &mut c, black_box(&sc), &cfg).expect("simulate");
                assert!(r.completed(), "{:?}", r.error);
                black_box(r);
            }
        }
        "quartic_roots" => {
            let g = design_gains(&lin, &PoleTargets::default()).expect("design");
            let c = closed_loop_polynomial(&lin, &g);
            let w = lin.reference_frequency();
            for _ in 0..n {
                black_box(quartic_roots(black_box(c), black_box(w)));
            }
        }
        "controller" => {
            let mut c = controller(&joint, sigma);
            let m = Measurement {
                t: 0.35,
                theta: 0.27,
                dtheta: 1.9,
                q: 0.25,
                dq: 1.8,
                sigma,
                dsigma: 0.0,
            };
            let r = scen.reference.sample(0.35);
            for _ in 0..n {
                let _ = black_box(c.step(black_box(&m), black_box(&r)));
            }
        }
        "rk4_reduced" | "rk4_full" => {
            let plant = if name == "rk4_full" {
                Plant::full(joint.clone())
            } else {
                Plant::reduced(joint.clone())
            }
            .expect("plant");
            for _ in 0..n {
                let _ = black_box(rk4_step(
                    &plant,
                    black_box(&state),
                    black_box(&inputs),
                    1e-4,
                ));
            }
        }
        "closed_loop" | "closed_loop_adaptive" => {
            let plant = Plant::reduced(joint.clone()).expect("plant");
            let cfg = if name == "closed_loop" {
                SimConfig::with_duration(1.0)
            } else {
                adaptive_config()
            };
            let mut c = controller(&joint, sigma);
            for _ in 0..n {
                let r = simulate(&plant, &mut c, black_box(&scen), &cfg).expect("simulate");
                assert!(r.completed(), "{:?}", r.error);
                black_box(r);
            }
        }
        "controller_arm7_decentralised"
        | "controller_arm7_modal"
        | "controller_arm7_decentralised_sampled"
        | "controller_arm7_modal_sampled" => {
            // one control step of arm7 with VS-Joints in motion (RNEA x3, CRBA, dg/dq,
            // seven schedules; the modal step adds the decomposition); "_sampled": the
            // sampling-aware design at 1 kHz (one 5x5 exponential per joint or mode)
            let robot = arm7(&joint, ModelKind::Reduced);
            let dof = robot.n();
            let modal = name.contains("modal");
            let (structure, scheduler) = if modal {
                (GainStructure::Modal, modal_scheduler().expect("scheduler"))
            } else {
                (
                    GainStructure::Decentralised,
                    joint_scheduler().expect("scheduler"),
                )
            };
            let scheduler = if name.ends_with("_sampled") {
                scheduler.with_control_period(1e-3).expect("period")
            } else {
                scheduler
            };
            let config = RobotFeedbackConfig {
                structure,
                ..RobotFeedbackConfig::default()
            };
            let sig = vec![sigma; dof];
            let mut c = RobotStateFeedback::new(
                &robot,
                scheduler,
                RobotGainPolicy::Scheduled,
                config,
                &sig,
            )
            .expect("controller");
            let q: Vec<f64> = (0..dof).map(|i| 0.1 * i as f64).collect();
            let theta: Vec<f64> = q.iter().map(|q| q + 0.01).collect();
            let v = vec![0.2; dof];
            let refs: Vec<ReferenceSample> = q
                .iter()
                .map(|&q| ReferenceSample {
                    q,
                    dq: 0.2,
                    ddq: 1.0,
                    d3q: 0.0,
                    d4q: 0.0,
                })
                .collect();
            let mut cmd = RobotCommand::zeros(dof);
            for _ in 0..n {
                let m = RobotMeasurement {
                    t: 0.0,
                    theta: &theta,
                    dtheta: &v,
                    q: &q,
                    dq: &v,
                    sigma: &sig,
                };
                c.step(black_box(&m), black_box(&refs), &mut cmd)
                    .expect("step");
                black_box(&cmd);
            }
        }
        "closed_loop_arm7_modal" | "closed_loop_arm7_modal_rk4" => {
            let robot = arm7(&joint, ModelKind::Full);
            let dof = robot.n();
            let sig = vec![sigma; dof];
            let q0 = vec![0.0; dof];
            let mut scen = RobotScenario::hold(&q0, &sig);
            for r in scen.references.iter_mut() {
                *r = Reference::SmoothStep {
                    q0: 0.0,
                    q1: 0.3,
                    t0: 0.2,
                    duration: 0.5,
                };
            }
            let mut cfg = SimConfig::with_duration(1.0);
            if name == "closed_loop_arm7_modal" {
                cfg.integrator = Integrator::Adaptive(Tolerance {
                    rtol: 1e-6,
                    atol: 1e-6,
                });
            }
            let mut c = RobotControllerSpec::default()
                .build(&robot, &sig, &q0, cfg.control_dt)
                .expect("controller");
            let mut data = RobotData::new(&robot);
            for _ in 0..n {
                let r = simulate_robot(&robot, &mut data, &mut *c, black_box(&scen), &cfg)
                    .expect("run");
                assert!(r.completed(), "{:?}", r.error);
                black_box(r);
            }
        }
        "closed_loop_arm7" => {
            // one simulated second of arm7 with VS-Joints, motor PD at 1 kHz, RK4 at 10 kHz
            let robot = arm7(&joint, ModelKind::Reduced);
            let dof = robot.n();
            let sig = vec![sigma; dof];
            let mut scen = RobotScenario::hold(&vec![0.0; dof], &sig);
            for r in scen.references.iter_mut() {
                *r = Reference::SmoothStep {
                    q0: 0.0,
                    q1: 0.2,
                    t0: 0.05,
                    duration: 0.5,
                };
            }
            let mut c =
                RobotMotorPd::new(&robot, &vec![2000.0; dof], &vec![50.0; dof], &sig).expect("pd");
            let mut data = RobotData::new(&robot);
            let cfg = SimConfig::with_duration(1.0);
            for _ in 0..n {
                let r =
                    simulate_robot(&robot, &mut data, &mut c, black_box(&scen), &cfg).expect("run");
                assert!(r.completed(), "{:?}", r.error);
                black_box(r);
            }
        }
        _ => return None,
    }
    Some(t0.elapsed().as_secs_f64() / n as f64)
}

/// One simulated second at the default rates under the adaptive integrator at
/// rtol = atol = 1e-6 (one step per 1 kHz control period on these closed loops).
fn adaptive_config() -> SimConfig {
    SimConfig {
        integrator: Integrator::Adaptive(Tolerance {
            rtol: 1e-6,
            atol: 1e-6,
        }),
        ..SimConfig::with_duration(1.0)
    }
}

fn default_n(name: &str) -> usize {
    match name {
        "closed_loop_arm7" | "closed_loop_arm7_modal" | "closed_loop_arm7_modal_rk4" => 3,
        name if name.starts_with("closed_loop") => 20,
        name if name.starts_with("controller_arm7") => 20_000,
        "scheduler" | "scheduler_double" | "quartic_roots" | "controller" => 20_000,
        _ => 200_000,
    }
}

fn main() {
    // `cargo bench` passes "--bench"; the first other argument names a workload (or filters
    // them by substring), the second is the number of runs.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let filter = args.first().map(String::as_str).unwrap_or("");
    let selected: Vec<&str> = if WORKLOADS.contains(&filter) {
        vec![filter]
    } else {
        WORKLOADS
            .iter()
            .copied()
            .filter(|w| w.contains(filter))
            .collect()
    };
    if selected.is_empty() {
        eprintln!("no workload matches {filter:?}; workloads: {WORKLOADS:?}");
        std::process::exit(2);
    }
    let n_arg = args.get(1).and_then(|s| s.parse::<usize>().ok());
    for name in selected {
        let n = n_arg.unwrap_or_else(|| default_n(name));
        if let Some(t) = run(name, n) {
            println!("{name:<14} {n:>8} runs  {:>12.1} ns/run", t * 1e9);
        }
    }
}
