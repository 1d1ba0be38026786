//! Simulation tests: energy conservation and power balance, full -> reduced convergence,
//! batch determinism, typed errors, divergence with partial results.

mod adaptive;
mod long_run;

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

/// Elastic potential V_el(phi, sigma) of `joint` (J).
fn v_el(joint: &Joint, phi: f64, sigma: f64) -> f64 {
    joint.element().eval(phi, sigma).potential
}

/// The smallest |phi| in [0, phi_max] with V_el(phi) - V_el(0) = `target` (bisection; the
/// catalog elements are even in phi with V_el increasing in |phi|).
fn deflection_with_energy(joint: &Joint, sigma: f64, target: f64) -> f64 {
    let (mut a, mut b) = (0.0, joint.element().phi_max(sigma));
    let v0 = v_el(joint, 0.0, sigma);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if v_el(joint, m, sigma) - v0 < target {
            a = m;
        } else {
            b = m;
        }
    }
    let phi = 0.5 * (a + b);
    assert!((v_el(joint, phi, sigma) - v0 - target).abs() <= 1e-9 * target);
    phi
}

/// A conservative free swing of `joint` at preset `sigma`, built from the joint's own data
/// so that it can never reach the end stop: with the energy budget
/// E_b = min V_el(+-phi_max) - V_el(0), the initial state holds E_b / 6 in the spring,
/// E_b / 6 as kinetic energy of the whole joint swinging at q0 = 0.5 rad (phidot = 0) and
/// E_b / 6 in gravity (the pendulum's m g l is chosen for that). Every energy besides
/// V_el - V_el(0) is >= 0, so V_el - V_el(0) <= E_b / 2 < E_b for all time: |phi| < phi_max.
struct Swing {
    plant: Plant,
    scenario: Scenario,
    /// Exchangeable energy E - V_el(0, sigma) = E_b / 2 (J), the scale of every check
    /// (the preload energy V_el(0) of the VS-Joint is constant and must not dilute it).
    free_energy: f64,
    /// Duration (s): 10 periods of the slowest linearised mode.
    duration: f64,
}

fn swing(joint: &Joint, model: ModelKind, sigma: f64) -> Swing {
    let el = joint.element();
    let m = el.phi_max(sigma);
    let v0 = v_el(joint, 0.0, sigma);
    let budget = v_el(joint, m, sigma).min(v_el(joint, -m, sigma)) - v0;
    assert!(budget > 0.0);
    let part = budget / 6.0;
    let q0: f64 = 0.5;
    let mgl = part / (1.0 - q0.cos());
    let params = PlantParams {
        gravity: Gravity::pendulum(mgl, 1.0, 1.0).unwrap(),
        ..PlantParams::new(model)
    };
    let plant = Plant::new(joint.clone(), params).unwrap();
    let inr = joint.inertias();
    let w0 = (2.0 * part / (inr.j_theta + inr.j_q)).sqrt();
    let phi0 = deflection_with_energy(joint, sigma, part);
    let initial = State {
        theta: q0 + phi0,
        q: q0,
        sigma,
        dtheta: w0,
        dq: w0,
        dsigma: 0.0,
    };
    let en = plant.energy(&initial);
    let free_energy = en.kinetic + en.potential - v0;
    assert!((free_energy - 0.5 * budget).abs() < 1e-9 * budget);
    // linearised modes at rest (q = 0, phi = 0): M = diag(J_theta, J_q) (J_phi adds to
    // the deflection mode only), K = [[k, -k], [-k, k + m g l]]
    let k = el.eval(0.0, sigma).k_phi;
    let (a, b) = (inr.j_theta, inr.j_q);
    let tr = k / a + (k + mgl) / b;
    let det = k * mgl / (a * b);
    let disc = (tr * tr - 4.0 * det).max(0.0).sqrt();
    let (w_slow, w_fast) = ((0.5 * (tr - disc)).sqrt(), (0.5 * (tr + disc)).sqrt());
    let duration = (10.0 * std::f64::consts::TAU / w_slow * 1e3).ceil() * 1e-3;
    // the 10 kHz step resolves the fastest mode (stiffest point: k_phi at phi_max)
    let k_max = el.eval(m, sigma).k_phi.max(k);
    let w_max = (k_max / a + k_max / b + mgl / b).sqrt().max(w_fast);
    assert!(w_max * SimConfig::default().physics_dt < 0.1, "{w_max}");
    Swing {
        plant,
        scenario: Scenario {
            initial,
            ..Scenario::hold(0.0, sigma)
        },
        free_energy,
        duration,
    }
}

fn free_swing(sw: &Swing, integrator: Integrator) -> SimResult {
    let cfg = SimConfig {
        integrator,
        ..SimConfig::with_duration(sw.duration)
    };
    let mut c = OpenLoop::new(0.0, sw.scenario.initial.sigma).unwrap();
    let r = simulate(&sw.plant, &mut c, &sw.scenario, &cfg).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    assert_eq!(r.end_stop_hits, 0);
    r
}

/// Presets of a joint: softest, middle, stiffest (one for a fixed-stiffness joint).
fn presets(joint: &Joint) -> Vec<f64> {
    let el = joint.element();
    let mut v: Vec<f64> = [0.0, 0.5, 1.0]
        .iter()
        .map(|&p| el.sigma_from_fraction(p).unwrap())
        .collect();
    v.dedup();
    v
}

#[test]
fn rk4_conserves_energy_full_and_reduced_every_catalog_joint() {
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        for sigma in presets(&joint) {
            for model in [ModelKind::Full, ModelKind::Reduced] {
                let sw = swing(&joint, model, sigma);
                let r = free_swing(&sw, Integrator::Rk4);
                let e = total_energy(&r);
                let e_free = sw.free_energy;
                let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / e_free;
                assert!(
                    drift < 1e-6,
                    "{name} sigma {sigma} {model:?}: drift {drift}"
                );
                // energy moves between kinetic and potential (the test is not vacuous)
                let range = |s: Signal| {
                    let v = r.get(s);
                    let hi = v.iter().cloned().fold(f64::MIN, f64::max);
                    let lo = v.iter().cloned().fold(f64::MAX, f64::min);
                    hi - lo
                };
                assert!(range(Signal::EKin) > 0.2 * e_free, "{name} {model:?}");
                assert!(range(Signal::EPot) > 0.2 * e_free, "{name} {model:?}");
                let n = (sw.duration / 1e-3 + 1e-9).floor() as usize + 1;
                assert_eq!(r.len(), n);
            }
        }
    }
}

#[test]
fn adaptive_energy_drift_is_bounded_by_the_tolerance() {
    // every catalog joint at its middle preset, full model: the drift of the lossless
    // swing's energy, relative to the exchangeable energy, within the sum of the local
    // tolerances; and it shrinks with the tolerance (measured: 30x to 70x per 100x)
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
        let sw = swing(&joint, ModelKind::Full, sigma);
        let mut drifts = vec![];
        for rtol in [1e-6, 1e-8, 1e-10] {
            let tol = crate::sim::Tolerance { rtol, atol: rtol };
            // the command is constant: a long control period lets the step size follow
            // the tolerance instead of the tick
            let cfg = SimConfig {
                integrator: Integrator::Adaptive(tol),
                control_dt: 0.02,
                ..SimConfig::with_duration(sw.duration)
            };
            let mut c = OpenLoop::new(0.0, sigma).unwrap();
            let r = simulate(&sw.plant, &mut c, &sw.scenario, &cfg).unwrap();
            assert!(r.completed() && r.end_stop_hits == 0, "{:?}", r.error);
            let e = total_energy(&r);
            let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / sw.free_energy;
            // a local-error controller: each accepted step adds at most ~rtol relative
            // error to the state, ~2 rtol to a quadratic energy (measured: drift / rtol
            // 7 to 450 at 1e-6 over 2,000 to 4,000 steps)
            let bound = 2.0 * rtol * r.work.accepted as f64;
            assert!(drift < bound, "{name} rtol {rtol}: drift {drift} > {bound}");
            drifts.push(drift);
        }
        assert!(drifts[1] < 0.1 * drifts[0], "{name}: {drifts:?}");
        assert!(drifts[2] < 0.1 * drifts[1], "{name}: {drifts:?}");
    }
}

#[test]
fn semi_implicit_euler_energy_error_is_bounded() {
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
        for model in [ModelKind::Full, ModelKind::Reduced] {
            let sw = swing(&joint, model, sigma);
            let r = free_swing(&sw, Integrator::SemiImplicitEuler);
            let e = total_energy(&r);
            let (e0, e_free) = (e[0], sw.free_energy);
            let n = e.len();
            let dev = |a: usize, b: usize| {
                e[a..b].iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e_free
            };
            let first = dev(0, n / 2);
            let second = dev(n / 2, n);
            assert!(second < 1e-2, "{name} {model:?}: {second}");
            assert!(
                second < 1.5 * first,
                "{name} {model:?}: energy error grows: {first} -> {second}"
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
/// Returns (max balance error, dissipated energy, end-stop entries).
fn end_stop_balance_error(h: f64) -> (f64, f64, u32) {
    let sea = catalog::sea().unwrap();
    let plant = Plant::reduced(sea.clone()).unwrap();
    let el = sea.element();
    let (k, m) = (el.eval(0.0, 0.0).k_phi, el.phi_max(0.0));
    // a torque step of 0.6 k phi_max on motor and link: undamped, the deflection would
    // swing between 0 and 1.2 phi_max, so it enters the stop on every swing
    let tau = 0.6 * k * m;
    assert!(tau < sea.tau_theta_max());
    let mut c = OpenLoop::new(tau, 0.0).unwrap();
    let scen = Scenario {
        disturbance: ExternalTorque::Constant { tau: -tau, t0: 0.0 },
        ..Scenario::hold(0.0, 0.0)
    };
    // six periods of the deflection mode sqrt(k / J_red)
    let inr = sea.inertias();
    let j_red = inr.j_theta * inr.j_q / (inr.j_theta + inr.j_q);
    let duration = (6.0 * std::f64::consts::TAU * (j_red / k).sqrt() * 1e3).ceil() * 1e-3;
    let cfg = SimConfig {
        physics_dt: h,
        ..SimConfig::with_duration(duration)
    };
    let r = simulate(&plant, &mut c, &scen, &cfg).unwrap();
    assert!(r.completed());
    let e = total_energy(&r);
    let err = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    (err, *r.get(Signal::EDiss).last().unwrap(), r.end_stop_hits)
}

#[test]
fn end_stop_energy_bookkeeping_converges_with_the_step() {
    // The bookkeeping is exact in continuous time: the balance error is pure integration
    // error and vanishes as h -> 0. The stop makes the right-hand side only C0 (the
    // stiffness jumps at p = 0 and the damping slope at p = p_b), so each crossing costs
    // RK4 a local error c(theta) h^2 whose constant depends on where in the step the
    // crossing falls: the error ratio of two single refinements fluctuates (2.5x to 20x
    // per halving here) and is no test of the order. The order is the least-squares
    // slope of log(error) over log(h) across a 40x range; it must exceed 1.66 (the old
    // "10x less per 4x refinement"; the theory says 2), and every run must balance to
    // 1e-5 of the dissipated energy.
    let hs = [1e-4, 5e-5, 2.5e-5, 1e-5, 5e-6, 2.5e-6];
    let runs: Vec<(f64, f64, u32)> = hs.iter().map(|&h| end_stop_balance_error(h)).collect();
    let (_, diss, hits) = runs[0];
    assert!(hits >= 4 && diss > 1.0, "{hits} {diss}");
    for (h, (e, d, n)) in hs.iter().zip(&runs) {
        assert_eq!(*n, hits, "h {h}: the same impacts at every step");
        assert!((d - diss).abs() < 1e-4 * diss, "h {h}: {d} vs {diss}");
        assert!(*e < 1e-5 * diss, "h {h}: error {e}");
    }
    let x: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let y: Vec<f64> = runs.iter().map(|r| r.0.ln()).collect();
    let (mx, my) = (
        x.iter().sum::<f64>() / x.len() as f64,
        y.iter().sum::<f64>() / y.len() as f64,
    );
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let order = sxy / sxx;
    let errs: Vec<f64> = runs.iter().map(|r| r.0).collect();
    assert!(order > 1.66, "fitted order {order}: {errs:?}");
    // and the finest run is below the coarsest scaled by that order
    let ratio = hs[0] / hs[hs.len() - 1];
    assert!(
        errs[errs.len() - 1] < errs[0] / ratio.powf(1.66),
        "{errs:?}"
    );
}

#[test]
fn ideal_adjuster_jumps_are_booked_as_input_work() {
    // QA joint: V_el = (2a/b) e^{-b sigma} (cosh(b phi) - 1) is separable, so a jump from
    // the soft to the stiff preset multiplies the spring energy by exactly
    // r = V_stiff / V_soft = e^{b (sigma_soft - sigma_stiff)} (11 for the catalog joint)
    // and a jump to the soft preset lowers it. Switching at arbitrary phases pumps the
    // oscillation (parametric excitation): after n stiffening jumps the energy is at most
    // r^n E0. The start deflection is chosen from that bound so that the deflection never
    // reaches phi_max, neither stiff nor soft; the end stop (whose kink the fixed-step
    // integrator resolves only to O(h^2)) is then not part of the test.
    let qa = catalog::qa_joint().unwrap();
    let el = qa.element();
    let p = PlantParams {
        adjuster: Adjuster::Ideal,
        ..PlantParams::new(ModelKind::Reduced)
    };
    let plant = Plant::new(qa.clone(), p).unwrap();
    let stiff = el.sigma_stiffest();
    let soft = el.sigma_from_fraction(0.0).unwrap();
    let m = el.phi_max(stiff);
    assert_eq!(m, el.phi_max(soft));
    assert_eq!(v_el(&qa, 0.0, stiff), 0.0);
    assert_eq!(v_el(&qa, 0.0, soft), 0.0);
    // the energy ratio of the presets, from the element (constant in phi for QA)
    let ratios: Vec<f64> = (1..=20)
        .map(|i| {
            let phi = m * i as f64 / 20.0;
            v_el(&qa, phi, stiff) / v_el(&qa, phi, soft)
        })
        .collect();
    let r_max = ratios.iter().cloned().fold(1.0, f64::max);
    // switch every 1.3 periods of the stiff mode (jumps land at ever other phases)
    let inr = qa.inertias();
    let j_red = inr.j_theta * inr.j_q / (inr.j_theta + inr.j_q);
    let t_stiff = std::f64::consts::TAU * (j_red / el.eval(0.0, stiff).k_phi).sqrt();
    let period = (1.3 * t_stiff * 1e3).round() * 1e-3;
    let duration = 4.0 * period;
    // stiff on [0, T), soft on [T, 2T), stiff on [2T, 3T), soft on [3T, 4T]: one
    // stiffening jump followed by integration, then a soft phase: E <= r E0 <= V_soft(m)
    // needs E0 <= V_stiff(m) / r^2 (half of it for margin)
    let e0 = 0.5 * v_el(&qa, m, stiff) / (r_max * r_max);
    let phi0 = deflection_with_energy(&qa, stiff, e0);
    let scen = Scenario {
        initial: State::at_rest(phi0, 0.0, stiff),
        ..Scenario::hold(0.0, stiff)
    };
    let mut c = SigmaSwitcher {
        inner: MotorPd {
            kp: 0.0,
            kd: 0.0,
            sigma_d: 0.0,
            bias: 0.0,
        },
        lo: stiff,
        hi: soft,
        period,
    };
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(duration)).unwrap();
    assert!(r.completed());
    assert_eq!(r.end_stop_hits, 0);
    let e = total_energy(&r);
    let w = r.get(Signal::WIn);
    let w_max = w.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(
        w_max > 0.1 * e0,
        "jumps injected little work: {w_max} vs E0 {e0}"
    );
    for x in &e {
        assert!((x - e[0]).abs() < 1e-6 * e0, "{} vs {}", x, e[0]);
    }
    // sigma is a step function of the set-point
    let s = r.get(Signal::Sigma);
    let k_t = (period * 1e3).round() as usize;
    assert_eq!(s[k_t / 2], stiff);
    assert_eq!(s[k_t + k_t / 2], soft);
    assert_eq!(s[2 * k_t + k_t / 2], stiff);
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
        disturbance: ExternalTorque::Constant { tau: -tau, t0: 0.0 },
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
                disturbance: ExternalTorque::Constant {
                    tau: f64::NAN,
                    t0: 0.0,
                },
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

/// The free swing of [`swing`] with damping and friction, all from the joint's data:
/// 5 % viscous damping of the deflection mode and of the pendulum mode, compliance
/// friction of 1 % of the initial spring torque smoothed over a tenth of the initial
/// swing rate. It only loses energy, so it still never reaches the end stop.
fn lossy_swing(joint: &Joint, model: ModelKind, sigma: f64) -> Swing {
    let sw = swing(joint, model, sigma);
    let el = joint.element();
    let inr = joint.inertias();
    let (a, b) = (inr.j_theta, inr.j_q);
    let k = el.eval(0.0, sigma).k_phi;
    let mgl = sw.plant.gravity().scale();
    let s0 = sw.scenario.initial;
    let tau0 = el.eval(s0.phi(), sigma).tau;
    let v_s = 0.1 * s0.dq;
    let dissipation = Dissipation {
        d_phi: 2.0 * 0.05 * (k * a * b / (a + b)).sqrt(),
        b_q: 2.0 * 0.05 * (mgl * (a + b)).sqrt(),
        tau_f_phi: 0.01 * tau0,
        v_s,
        ..Dissipation::default()
    };
    // the friction's viscous slope tau_f / v_s is resolved by the coarsest step
    assert!(1e-4 * dissipation.tau_f_phi / (v_s * a * b / (a + b)) < 0.1);
    let params = PlantParams {
        dissipation,
        ..*sw.plant.params()
    };
    Swing {
        plant: Plant::new(joint.clone(), params).unwrap(),
        ..sw
    }
}

/// Semi-implicit Euler books E_diss (and W_in) by the left-endpoint rule: the power at
/// the start of each step times h. Its balance E_kin + E_pot + E_diss - W_in is first-order
/// accurate: the error converges linearly in h (3e-4 of the free energy at 10 kHz here)
/// and does not drift in time (the left-endpoint quadrature error telescopes and the
/// conservative part of the method has a bounded energy error). The booked E_diss never
/// decreases (the booked power is >= 0 at every left endpoint).
#[test]
fn semi_implicit_euler_dissipation_bookkeeping_is_first_order_without_drift() {
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
        let sw = lossy_swing(&joint, ModelKind::Full, sigma);
        let mut errs = Vec::new();
        for h in [1e-4, 5e-5, 2.5e-5] {
            let cfg = SimConfig {
                physics_dt: h,
                integrator: Integrator::SemiImplicitEuler,
                ..SimConfig::with_duration(sw.duration)
            };
            let mut c = OpenLoop::new(0.0, sigma).unwrap();
            let r = simulate(&sw.plant, &mut c, &sw.scenario, &cfg).unwrap();
            assert!(r.completed() && r.end_stop_hits == 0, "{name}");
            let d = r.get(Signal::EDiss);
            assert!(
                d.windows(2).all(|w| w[1] >= w[0]),
                "{name}: E_diss decreased"
            );
            // most of the free energy is dissipated: the bookkeeping is exercised
            assert!(*d.last().unwrap() > 0.5 * sw.free_energy, "{name}");
            let e = total_energy(&r);
            let n = e.len();
            let dev = |a: usize, b: usize| {
                e[a..b].iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / sw.free_energy
            };
            let (first, second) = (dev(0, n / 2), dev(n / 2, n));
            assert!(
                second <= 1.01 * first,
                "{name} h {h}: drift {first} -> {second}"
            );
            errs.push(first.max(second));
        }
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                ratio > 1.8 && ratio < 2.2,
                "{name}: not first order {errs:?}"
            );
        }
        assert!(errs[0] < 1e-3, "{name}: {errs:?}");
    }
}
