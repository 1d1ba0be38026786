//! Simulation tests: energy conservation and power balance, full -> reduced convergence,
//! batch determinism, typed errors, divergence with partial results.

use super::*;
use crate::catalog;
use crate::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use crate::dynamics::{Adjuster, Dissipation, Gravity, ModelKind, Plant, PlantParams, State};
use crate::error::{Result, VsaError};
use crate::joint::Joint;

/// Motor PD on theta towards q_d (+ a constant offset), constant sigma_d.
#[derive(Clone, Debug)]
struct MotorPd {
    kp: f64,
    kd: f64,
    sigma_d: f64,
    bias: f64,
}

impl Controller for MotorPd {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> Result<Command> {
        let tau = self.bias + self.kp * (r.q - m.theta) + self.kd * (r.dq - m.dtheta);
        Ok(Command {
            tau_theta: tau,
            sigma_d: self.sigma_d,
            theta_d: r.q,
            tau_d: 0.0,
            gains: Gains {
                kp: self.kp,
                kd: self.kd,
                kt: 0.0,
                ks: 0.0,
            },
            bounds_active: false,
        })
    }
}

/// Switches the sigma set-point between two values every `period` seconds.
#[derive(Clone, Debug)]
struct SigmaSwitcher {
    inner: MotorPd,
    lo: f64,
    hi: f64,
    period: f64,
}

impl Controller for SigmaSwitcher {
    fn step(&mut self, m: &Measurement, r: &ReferenceSample) -> Result<Command> {
        let mut c = self.inner.step(m, r)?;
        let phase = ((m.t / self.period).floor() as i64) % 2;
        c.sigma_d = if phase == 0 { self.lo } else { self.hi };
        Ok(c)
    }
}

/// Fails after `n` steps.
struct FailAfter {
    n: usize,
}

impl Controller for FailAfter {
    fn step(&mut self, _m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
        if self.n == 0 {
            return Err(VsaError::NoConvergence {
                what: "test controller",
                iterations: 1,
                residual: 1.0,
            });
        }
        self.n -= 1;
        Ok(Command::default())
    }
}

fn mid_sigma(j: &Joint) -> f64 {
    let (lo, hi) = j.element().sigma_range();
    0.5 * (lo + hi)
}

fn total_energy(r: &SimResult) -> Vec<f64> {
    let (k, p, d, w) = (
        r.get(Signal::EKin),
        r.get(Signal::EPot),
        r.get(Signal::EDiss),
        r.get(Signal::WIn),
    );
    (0..r.len()).map(|i| k[i] + p[i] + d[i] - w[i]).collect()
}

fn conservative_plant(joint: Joint, model: ModelKind) -> Plant {
    let p = PlantParams {
        gravity: Gravity::pendulum(1.0, 0.3, 9.81).unwrap(),
        ..PlantParams::new(model)
    };
    Plant::new(joint, p).unwrap()
}

fn free_swing(plant: &Plant, integrator: Integrator, duration: f64) -> SimResult {
    let sigma = mid_sigma(plant.joint());
    let scen = Scenario {
        initial: State {
            theta: 0.6,
            q: 0.5,
            sigma,
            dtheta: 0.0,
            dq: 1.0,
            dsigma: 0.0,
        },
        ..Scenario::hold(0.0, sigma)
    };
    let cfg = SimConfig {
        integrator,
        ..SimConfig::with_duration(duration)
    };
    let mut c = OpenLoop::new(0.0, sigma).unwrap();
    let r = simulate(plant, &mut c, &scen, &cfg).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    assert_eq!(r.end_stop_hits, 0);
    r
}

#[test]
fn rk4_conserves_energy_full_and_reduced_vs_and_qa() {
    for joint in [catalog::vs_joint().unwrap(), catalog::qa_joint().unwrap()] {
        for model in [ModelKind::Full, ModelKind::Reduced] {
            let plant = conservative_plant(joint.clone(), model);
            let r = free_swing(&plant, Integrator::Rk4, 10.0);
            let e = total_energy(&r);
            let e0 = e[0];
            assert!(e0 > 0.1);
            let drift = e.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
            assert!(
                drift < 1e-6,
                "{} {model:?}: drift {drift}",
                joint.element().kind()
            );
            // energy moves between kinetic and potential (the test is not vacuous)
            let k = r.get(Signal::EKin);
            assert!(k.iter().cloned().fold(0.0, f64::max) > 0.2 * e0);
            assert_eq!(r.len(), 10_001);
        }
    }
}

#[test]
fn semi_implicit_euler_energy_error_is_bounded() {
    for joint in [catalog::vs_joint().unwrap(), catalog::qa_joint().unwrap()] {
        for model in [ModelKind::Full, ModelKind::Reduced] {
            let plant = conservative_plant(joint.clone(), model);
            let r = free_swing(&plant, Integrator::SemiImplicitEuler, 10.0);
            let e = total_energy(&r);
            let e0 = e[0];
            let n = e.len();
            let dev = |a: usize, b: usize| {
                e[a..b].iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0
            };
            let first = dev(0, n / 2);
            let second = dev(n / 2, n);
            assert!(second < 1e-2, "{model:?}: {second}");
            assert!(
                second < 1.5 * first,
                "{} {model:?}: energy error grows: {first} -> {second}",
                joint.element().kind()
            );
        }
    }
}

#[test]
fn power_balance_with_damping_friction_servo_and_wall() {
    let vs = catalog::vs_joint().unwrap();
    let p = PlantParams {
        gravity: Gravity::pendulum(1.0, 0.3, 9.81).unwrap(),
        dissipation: Dissipation {
            d_phi: 0.2,
            tau_f_phi: 0.3,
            b_theta: 0.1,
            fc_theta: 0.5,
            b_q: 0.05,
            fc_q: 0.2,
            b_sigma: 0.05,
            v_s: 0.05,
        },
        // servo modes resolved by the 10 kHz step: sqrt(kp / J_sigma) = 316 rad/s,
        // (kd + b_sigma) / J_sigma = 175 1/s
        adjuster: Adjuster::PdServo {
            kp: 200.0,
            kd: 0.3,
            tau_max: 1e4,
            load_compensation: true,
        },
        ..PlantParams::new(ModelKind::Full)
    };
    let plant = Plant::new(vs.clone(), p).unwrap();
    let (lo, hi) = vs.element().sigma_range();
    let scen = Scenario {
        initial: State::at_rest(0.02, 0.0, lo + 0.7 * (hi - lo)),
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.5,
            t0: 0.2,
            duration: 0.5,
        },
        disturbance: ExternalTorque::Wall {
            q_wall: 0.4,
            stiffness: 2000.0,
            damping: 20.0,
            blend: 1e-3,
            side: 1.0,
        },
    };
    let mut c = SigmaSwitcher {
        inner: MotorPd {
            kp: 200.0,
            kd: 10.0,
            sigma_d: 0.0,
            bias: 0.0,
        },
        lo: lo + 0.5 * (hi - lo),
        hi: lo + 0.9 * (hi - lo),
        period: 0.7,
    };
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(3.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    let e = total_energy(&r);
    let ediss = *r.get(Signal::EDiss).last().unwrap();
    let win = r.get(Signal::WIn);
    let scale = win.iter().map(|x| x.abs()).fold(ediss, f64::max);
    assert!(ediss > 0.1, "dissipated {ediss}");
    let err = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7 * scale, "balance error {err} vs scale {scale}");
    // the wall was touched and the adjuster worked against the spring
    assert!(r.get(Signal::TauExt).iter().any(|&t| t < -1.0));
    assert!(r.get(Signal::TauSigma).iter().any(|&t| t.abs() > 1.0));
    // the link does not pass the wall by more than a few mrad
    assert!(r.get(Signal::Q).iter().all(|&q| q < 0.4 + 0.05));
    assert_eq!(r.end_stop_hits, 0);
}

/// Balance error of a run that slams the deflection into the end stop (a kink in the
/// force law, where a fixed-step integrator loses its order) with physics step `h`.
fn end_stop_balance_error(h: f64) -> (f64, f64, u32) {
    let sea = catalog::sea().unwrap();
    let plant = Plant::reduced(sea.clone()).unwrap();
    // a torque step of 0.6 k phi_max on both sides: undamped, the deflection overshoots
    // to 1.2 phi_max and enters the stop on every swing
    let tau = 0.6 * 300.0 * sea.element().phi_max(0.0);
    assert!(tau < sea.tau_theta_max());
    let mut c = OpenLoop::new(tau, 0.0).unwrap();
    let scen = Scenario {
        disturbance: ExternalTorque::Constant { tau: -tau },
        ..Scenario::hold(0.0, 0.0)
    };
    let cfg = SimConfig {
        physics_dt: h,
        ..SimConfig::with_duration(1.0)
    };
    let r = simulate(&plant, &mut c, &scen, &cfg).unwrap();
    let e = total_energy(&r);
    let err = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    (err, *r.get(Signal::EDiss).last().unwrap(), r.end_stop_hits)
}

#[test]
fn end_stop_energy_bookkeeping_converges_with_the_step() {
    // the bookkeeping is exact in continuous time: the balance error is pure integration
    // error and vanishes as h -> 0 (faster than h^1.6 over each 10x / 4x refinement)
    let (e1, diss, hits) = end_stop_balance_error(1e-4);
    let (e2, _, _) = end_stop_balance_error(1e-5);
    let (e3, _, _) = end_stop_balance_error(2.5e-6);
    assert!(hits >= 4 && diss > 1.0, "{hits} {diss}");
    assert!(e1 < 1e-5 * diss);
    assert!(e2 < e1 / 10.0 && e3 < e2 / 10.0, "{e1} {e2} {e3}");
}

#[test]
fn ideal_adjuster_jumps_are_booked_as_input_work() {
    let qa = catalog::qa_joint().unwrap();
    let p = PlantParams {
        adjuster: Adjuster::Ideal,
        ..PlantParams::new(ModelKind::Reduced)
    };
    let plant = Plant::new(qa.clone(), p).unwrap();
    let (lo, hi) = qa.element().sigma_range();
    let scen = Scenario {
        initial: State::at_rest(0.1, 0.0, lo),
        ..Scenario::hold(0.0, lo)
    };
    let mut c = SigmaSwitcher {
        inner: MotorPd {
            kp: 0.0,
            kd: 0.0,
            sigma_d: 0.0,
            bias: 0.0,
        },
        lo,
        hi,
        period: 0.25,
    };
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(1.0)).unwrap();
    let e = total_energy(&r);
    let w = r.get(Signal::WIn);
    assert!(w.iter().any(|x| x.abs() > 1e-3), "jumps injected no work");
    let scale = e[0].abs().max(1e-3);
    for x in &e {
        assert!((x - e[0]).abs() < 1e-6 * scale);
    }
    // sigma is a step function of the set-point
    let s = r.get(Signal::Sigma);
    assert_eq!(s[100], lo);
    assert_eq!(s[300], hi);
}

#[test]
fn kinematic_adjuster_respects_its_rate_limit_reduced_and_full_with_zero_j_sigma() {
    let vs = catalog::vs_joint().unwrap();
    let (lo, hi) = vs.element().sigma_range();
    let mut inr = *vs.inertias();
    inr.j_sigma = 0.0;
    let vs0 = vs.with_inertias(inr).unwrap();
    let rate = 0.02;
    for (joint, model) in [(vs, ModelKind::Reduced), (vs0, ModelKind::Full)] {
        let p = PlantParams {
            adjuster: Adjuster::Kinematic {
                time_constant: 0.005,
                rate_max: rate,
            },
            ..PlantParams::new(model)
        };
        let plant = Plant::new(joint, p).unwrap();
        let mut c = OpenLoop::new(0.0, hi).unwrap();
        let scen = Scenario {
            initial: State::at_rest(0.05, 0.0, lo),
            ..Scenario::hold(0.0, lo)
        };
        let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(2.0)).unwrap();
        let s = r.get(Signal::Sigma);
        let ds = r.get(Signal::Dsigma);
        assert!(ds.iter().all(|&v| v <= rate * (1.0 + 1e-9)));
        // at most rate * t travelled, and the target is reached eventually
        for (i, &x) in s.iter().enumerate() {
            assert!(x - lo <= rate * (i as f64 * 1e-3) + 1e-12);
        }
        assert!((s.last().unwrap() - hi).abs() < 1e-6);
        // stiffening a deflected spring costs work, booked as W_in: the balance holds
        let w = r.get(Signal::WIn);
        assert!(w.last().unwrap().abs() > 1e-3);
        let e = total_energy(&r);
        let scale = w.iter().map(|x| x.abs()).fold(0.0, f64::max);
        for x in &e {
            assert!((x - e[0]).abs() < 1e-7 * scale, "{model:?}");
        }
    }
}

/// Max |q_full - q_reduced| over a PD-controlled step, with J_c, J_r, J_sigma scaled by eps.
fn full_vs_reduced_gap(eps: f64) -> f64 {
    let vs = catalog::vs_joint().unwrap();
    let mut inr = *vs.inertias();
    inr.j_c *= eps;
    inr.j_r *= eps;
    inr.j_sigma *= eps;
    let joint = vs.with_inertias(inr).unwrap();
    let sigma = mid_sigma(&joint);
    let scen = Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 1.0,
            t0: 0.1,
            duration: 0.3,
        },
        ..Scenario::hold(0.0, sigma)
    };
    let cfg = SimConfig::with_duration(2.0);
    let run = |model| {
        let plant = Plant::new(joint.clone(), PlantParams::new(model)).unwrap();
        let mut c = MotorPd {
            kp: 300.0,
            kd: 10.0,
            sigma_d: sigma,
            bias: 0.0,
        };
        simulate(&plant, &mut c, &scen, &cfg).unwrap()
    };
    let (f, r) = (run(ModelKind::Full), run(ModelKind::Reduced));
    f.get(Signal::Q)
        .iter()
        .zip(r.get(Signal::Q))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

#[test]
fn full_model_tends_to_reduced_model() {
    let gaps: Vec<f64> = [1.0, 0.1, 0.01, 0.001]
        .iter()
        .map(|&e| full_vs_reduced_gap(e))
        .collect();
    assert!(
        gaps[0] > 1e-4,
        "the small inertias should matter at eps = 1: {gaps:?}"
    );
    for w in gaps.windows(2) {
        // first-order convergence in eps: each 10x reduction shrinks the gap ~10x
        assert!(w[1] < 0.2 * w[0], "{gaps:?}");
    }
    assert!(gaps[3] < 1e-5, "{gaps:?}");
}

#[test]
fn batch_equals_sequential_bit_for_bit() {
    let plants = [
        Plant::full(catalog::vs_joint().unwrap()).unwrap(),
        Plant::reduced(catalog::qa_joint().unwrap()).unwrap(),
    ];
    let scenarios = [
        Scenario {
            reference: Reference::VelocityProfile {
                q0: 0.0,
                velocity: 1.0,
                t0: 0.05,
                duration: 0.3,
                edge: 0.05,
            },
            ..Scenario::hold(0.0, 0.01)
        },
        Scenario {
            disturbance: ExternalTorque::Pulse {
                amplitude: 5.0,
                t0: 0.1,
                duration: 0.02,
                shape: PulseShape::Smooth,
            },
            ..Scenario::hold(0.2, 0.01)
        },
    ];
    let controllers = [
        MotorPd {
            kp: 200.0,
            kd: 5.0,
            sigma_d: 0.015,
            bias: 0.0,
        },
        MotorPd {
            kp: 50.0,
            kd: 2.0,
            sigma_d: 0.1,
            bias: 0.5,
        },
    ];
    let cfg = SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                theta: 1e-4,
                dtheta: 1e-3,
                q: 1e-4,
                dq: 1e-3,
                ..Channels::default()
            },
            quantization: Channels {
                theta: 1e-5,
                ..Channels::default()
            },
            seed: 42,
        }),
        ..SimConfig::with_duration(0.5)
    };
    let batch = simulate_grid(&plants, &scenarios, &controllers, &cfg);
    assert_eq!(batch.len(), 8);
    let mut i = 0;
    for p in &plants {
        for s in &scenarios {
            for c in &controllers {
                let mut c = c.clone();
                let seq = simulate(p, &mut c, s, &cfg).unwrap();
                let b = batch[i].as_ref().unwrap();
                assert!(seq.completed());
                for (x, y) in seq.data.iter().zip(&b.data) {
                    let xb: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
                    let yb: Vec<u64> = y.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(xb, yb);
                }
                i += 1;
            }
        }
    }
}

#[test]
fn end_stop_hits_are_counted_and_limit_the_deflection() {
    let plant = Plant::reduced(catalog::sea().unwrap()).unwrap();
    let lim = plant.joint().element().phi_max(0.0);
    // a torque well beyond k * phi_max presses the spring into its stop
    let tau = 2.0 * 300.0 * lim;
    let scen = Scenario {
        disturbance: ExternalTorque::Constant { tau: -tau },
        ..Scenario::hold(0.0, 0.0)
    };
    let mut c = OpenLoop::new(tau, 0.0).unwrap();
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(1.0)).unwrap();
    assert!(r.completed());
    assert!(r.end_stop_hits >= 1);
    let phi_max = r.get(Signal::Phi).iter().cloned().fold(0.0, f64::max);
    assert!(phi_max > lim && phi_max < lim + 0.05, "{phi_max}");
}

#[test]
fn motor_torque_saturates_and_command_is_held() {
    let plant = Plant::reduced(catalog::sea().unwrap()).unwrap();
    let lim = plant.joint().tau_theta_max();
    let mut c = OpenLoop::new(1e6, 0.0).unwrap();
    let r = simulate(
        &plant,
        &mut c,
        &Scenario::hold(0.0, 0.0),
        &SimConfig::with_duration(0.01),
    )
    .unwrap();
    assert!(r.get(Signal::TauM).iter().all(|&t| t == lim));
    // under the hold, theta follows the saturated torque: theta(t) - q(t) grows as expected
    let j = plant.joint().inertias().j_theta;
    let th = r.get(Signal::Theta)[1];
    assert!(th > 0.0 && th < 0.5 * lim / j * 1e-6 * 1.01);
}

#[test]
fn a_diverging_run_returns_its_partial_result_and_the_error() {
    let sea = catalog::sea().unwrap();
    let joint = Joint::new(sea.element().clone(), *sea.inertias(), f64::INFINITY).unwrap();
    let plant = Plant::reduced(joint).unwrap();
    // positive feedback: unstable
    let mut c = MotorPd {
        kp: -2000.0,
        kd: 0.0,
        sigma_d: 0.0,
        bias: 0.0,
    };
    let scen = Scenario {
        initial: State::at_rest(0.01, 0.0, 0.0),
        ..Scenario::hold(0.0, 0.0)
    };
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(10.0)).unwrap();
    match r.error {
        Some(VsaError::Diverged { time, .. }) => {
            assert!(time > 0.0 && time < 10.0);
            // samples up to the divergence are kept
            assert!(r.len() > 10 && r.len() < 10_001);
            assert!((r.get(Signal::T)[r.len() - 1] - time).abs() < 1e-3 + 1e-12);
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
    // a failing controller stops the run with its own error
    let mut f = FailAfter { n: 5 };
    let r = simulate(&plant, &mut f, &scen, &SimConfig::with_duration(1.0)).unwrap();
    assert!(matches!(r.error, Some(VsaError::NoConvergence { .. })));
    assert_eq!(r.len(), 5);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let plant = Plant::full(catalog::vs_joint().unwrap()).unwrap();
    let scen = Scenario::hold(0.0, 0.01);
    let mut c = OpenLoop::new(0.0, 0.01).unwrap();
    let mut run = |cfg: SimConfig, s: Scenario| simulate(&plant, &mut c, &s, &cfg).err();
    let d = SimConfig::default();
    let cases: [(SimConfig, &str); 7] = [
        (
            SimConfig {
                physics_dt: 0.0,
                ..d
            },
            "physics_dt",
        ),
        (
            SimConfig {
                physics_dt: -1e-4,
                ..d
            },
            "physics_dt",
        ),
        (
            SimConfig {
                control_dt: 1.5e-4,
                ..d
            },
            "control_dt",
        ),
        (
            SimConfig {
                control_dt: 0.5e-4,
                ..d
            },
            "control_dt",
        ),
        (
            SimConfig {
                duration: -1.0,
                ..d
            },
            "duration",
        ),
        (
            SimConfig {
                duration: f64::NAN,
                ..d
            },
            "duration",
        ),
        (SimConfig { log_every: 0, ..d }, "log_every"),
    ];
    for (cfg, name) in cases {
        let e = run(cfg, scen).expect("must fail");
        assert_eq!(e.parameter(), name, "{e}");
    }
    let noisy = SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                q: -1.0,
                ..Channels::default()
            },
            ..SensorNoise::default()
        }),
        ..d
    };
    assert_eq!(run(noisy, scen).unwrap().parameter(), "noise std");
    let bad_scenarios: [(Scenario, &str); 5] = [
        (
            Scenario {
                reference: Reference::Hold { q: f64::NAN },
                ..scen
            },
            "reference q",
        ),
        (
            Scenario {
                initial: State::at_rest(f64::NAN, 0.0, 0.01),
                ..scen
            },
            "initial theta",
        ),
        (
            Scenario {
                initial: State::at_rest(0.0, 0.0, 1.0),
                ..scen
            },
            "initial sigma",
        ),
        (
            Scenario {
                initial: State::at_rest(1.0, 0.0, 0.01),
                ..scen
            },
            "initial phi",
        ),
        (
            Scenario {
                disturbance: ExternalTorque::Constant { tau: f64::NAN },
                ..scen
            },
            "tau_ext",
        ),
    ];
    for (s, name) in bad_scenarios {
        let e = run(d, s).expect("must fail");
        assert_eq!(e.parameter(), name, "{e}");
    }
    // a non-finite command stops the run with a typed error
    struct NanCmd;
    impl Controller for NanCmd {
        fn step(&mut self, _m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
            Ok(Command {
                tau_theta: f64::NAN,
                ..Command::default()
            })
        }
    }
    let r = simulate(&plant, &mut NanCmd, &scen, &d).unwrap();
    assert!(matches!(
        r.error,
        Some(VsaError::NonFinite {
            name: "command tau_theta",
            ..
        })
    ));
    assert!(OpenLoop::new(f64::NAN, 0.0).is_err());
}

/// Counts its calls and records the times it was called at.
struct Counter {
    calls: usize,
    last_t: f64,
    spacing_ok: bool,
}

impl Controller for Counter {
    fn step(&mut self, m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
        if self.calls > 0 && ((m.t - self.last_t) - 1e-3).abs() > 1e-12 {
            self.spacing_ok = false;
        }
        self.calls += 1;
        self.last_t = m.t;
        Ok(Command {
            sigma_d: 0.1,
            ..Command::default()
        })
    }
}

#[test]
fn controller_runs_at_the_control_rate() {
    let plant = Plant::reduced(catalog::qa_joint().unwrap()).unwrap();
    let mut c = Counter {
        calls: 0,
        last_t: 0.0,
        spacing_ok: true,
    };
    let r = simulate(
        &plant,
        &mut c,
        &Scenario::hold(0.0, 0.1),
        &SimConfig::with_duration(0.5),
    )
    .unwrap();
    assert_eq!(c.calls, 501);
    assert!(c.spacing_ok);
    assert_eq!(r.len(), 501);
}

#[test]
fn logging_decimation_and_signal_names() {
    let plant = Plant::reduced(catalog::qa_joint().unwrap()).unwrap();
    let mut c = OpenLoop::new(0.0, 0.1).unwrap();
    let cfg = SimConfig {
        log_every: 10,
        ..SimConfig::with_duration(1.0)
    };
    let r = simulate(&plant, &mut c, &Scenario::hold(0.0, 0.1), &cfg).unwrap();
    assert_eq!(r.len(), 101);
    assert!((r.signal("t").unwrap()[1] - 0.01).abs() < 1e-15);
    for name in SIGNAL_NAMES {
        assert_eq!(r.signal(name).unwrap().len(), 101);
    }
    assert!(r.signal("nope").is_none());
    assert_eq!(Signal::BoundsActive.name(), "bounds_active");
    assert_eq!(Signal::EKin.name(), "E_kin");
    assert_eq!(r.signals().count(), N_SIGNALS);
    for (name, v) in r.signals() {
        assert_eq!(r.signal(name).unwrap(), v);
    }
}
