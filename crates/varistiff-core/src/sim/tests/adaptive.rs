//! The adaptive integrator on problems with known answers: accuracy against the
//! tolerance, exact landing, event location, a collapsing step, and on the joint:
//! energy, control ticks and end-stop contacts.

use crate::catalog;
use crate::controller::{Command, Controller, Gains, Measurement, ReferenceSample};
use crate::dynamics::{Inputs, ModelKind, Plant, PlantParams, State};
use crate::error::{Result, VsaError};
use crate::sim::adaptive::{Dopri5, System, Tolerance};
use crate::sim::adaptive_joint::JointSystem;
use crate::sim::*;

/// x'' = -x in slots 0, 1, with an event at x = 0.5 and the accepted times recorded.
struct Oscillator {
    accepted: Vec<f64>,
}

impl System for Oscillator {
    fn rhs(&mut self, _t: f64, y: &[f64], out: &mut [f64]) -> Result<()> {
        out[0] = y[1];
        out[1] = -y[0];
        Ok(())
    }
    fn n_events(&self) -> usize {
        1
    }
    fn event(&mut self, _i: usize, y: &[f64]) -> f64 {
        y[0] - 0.5
    }
    fn accepted(&mut self, t: f64, _y: &[f64]) -> Result<()> {
        self.accepted.push(t);
        Ok(())
    }
}

fn tol(rtol: f64) -> Tolerance {
    Tolerance { rtol, atol: rtol }
}

#[test]
fn oscillator_error_follows_the_tolerance_and_lands_exactly() {
    let mut errs = vec![];
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let mut dp = Dopri5::new([0.0; 2], tol(rtol));
        let mut sys = Oscillator { accepted: vec![] };
        let mut y = [1.0, 0.0];
        let mut t = 0.0;
        // 10 s in segments of 0.7 s (and a rest): every landing bit-exact
        for k in 1..=15 {
            let t_end = (k as f64 * 0.7).min(10.0);
            dp.advance(&mut sys, &mut t, t_end, &mut y).unwrap();
            assert_eq!(t, t_end);
        }
        let err = (y[0] - 10f64.cos()).abs().max((y[1] + 10f64.sin()).abs());
        assert!(err < 10.0 * rtol, "rtol {rtol}: error {err}");
        errs.push(err);
    }
    for w in errs.windows(2) {
        assert!(w[1] < 0.1 * w[0], "{errs:?}");
    }
}

#[test]
fn oscillator_event_is_located_within_1e_9_s() {
    for rtol in [1e-6, 1e-10] {
        let mut dp = Dopri5::new([0.0; 2], tol(rtol));
        let mut sys = Oscillator { accepted: vec![] };
        let mut y = [1.0, 0.0];
        let mut t = 0.0;
        dp.advance(&mut sys, &mut t, 2.0, &mut y).unwrap();
        // x = cos t crosses 0.5 at pi / 3: some accepted step ends there
        let t_star = std::f64::consts::FRAC_PI_3;
        let nearest = sys
            .accepted
            .iter()
            .map(|&s| (s - t_star).abs())
            .fold(f64::INFINITY, f64::min);
        // the located time is that of the numerical solution, whose error in x is ~rtol
        // (dx/dt = -sin(pi/3)): the bound is the location's plus that
        let bound = 1e-9 + 10.0 * rtol / (t_star.sin());
        assert!(nearest < bound, "rtol {rtol}: {nearest}");
    }
}

/// y' = y^2, y(0) = 1: y = 1 / (1 - t) blows up at t = 1.
struct BlowUp;

impl System for BlowUp {
    fn rhs(&mut self, _t: f64, y: &[f64], out: &mut [f64]) -> Result<()> {
        out[0] = y[0] * y[0];
        Ok(())
    }
}

#[test]
fn a_collapsing_step_is_a_typed_error_naming_the_time() {
    let mut dp = Dopri5::new([0.0; 1], tol(1e-8));
    let mut y = [1.0];
    let mut t = 0.0;
    let e = dp.advance(&mut BlowUp, &mut t, 2.0, &mut y).unwrap_err();
    match e {
        // the numerical solution blows up within its tolerance of t = 1
        VsaError::Diverged { time, .. } => assert!((time - 1.0).abs() < 1e-3, "{time}"),
        other => panic!("{other:?}"),
    }
    // bounded work, not a hang
    assert!(dp.work.evaluations < 1_000_000, "{:?}", dp.work);
}

#[test]
fn tolerances_are_validated() {
    for (rtol, atol) in [
        (0.0, 1e-8),
        (-1e-6, 1e-8),
        (f64::NAN, 1e-8),
        (1e-6, f64::INFINITY),
        (1e-20, 1e-8),
        (0.5, 1e-8),
        (1e-6, 0.0),
        (1e-6, 10.0),
    ] {
        let cfg = SimConfig {
            integrator: Integrator::Adaptive(Tolerance { rtol, atol }),
            ..SimConfig::default()
        };
        assert!(cfg.validate().is_err(), "{rtol} {atol}");
    }
    let cfg = SimConfig {
        integrator: Integrator::Adaptive(Tolerance::default()),
        ..SimConfig::default()
    };
    cfg.validate().unwrap();
}

/// A controller whose torque flips sign at every control tick: any step that crossed a
/// tick would integrate the wrong torque over part of it (an O(h) error).
struct BangBang {
    k: u64,
    sigma: f64,
}

impl Controller for BangBang {
    fn step(&mut self, _m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
        self.k += 1;
        let tau = if self.k & 1 == 0 { 0.5 } else { -0.5 };
        Ok(Command {
            tau_theta: tau,
            sigma_d: self.sigma,
            theta_d: 0.0,
            tau_d: 0.0,
            gains: Gains::default(),
            bounds_active: false,
        })
    }
    fn reset(&mut self) {
        self.k = 0;
    }
}

fn vs_joint_plant() -> (Plant, f64) {
    let joint = catalog::by_name("vs_joint").unwrap().unwrap();
    let sigma = joint.element().sigma_from_fraction(0.5).unwrap();
    let plant = Plant::new(joint, PlantParams::new(ModelKind::Full)).unwrap();
    (plant, sigma)
}

#[test]
fn control_ticks_are_hit_exactly() {
    let (plant, sigma) = vs_joint_plant();
    let scenario = Scenario::hold(0.0, sigma);
    let run = |integrator, physics_dt| {
        let cfg = SimConfig {
            integrator,
            physics_dt,
            duration: 0.5,
            ..SimConfig::default()
        };
        let mut c = BangBang { k: 0, sigma };
        let r = simulate(&plant, &mut c, &scenario, &cfg).unwrap();
        assert!(r.completed(), "{:?}", r.error);
        r
    };
    // the reference: RK4 at 1 MHz, also landing on every tick
    let reference = run(Integrator::Rk4, 1e-6);
    let r = run(Integrator::Adaptive(tol(1e-10)), 1e-4);
    let mut worst = 0.0f64;
    for s in [Signal::Theta, Signal::Q] {
        for (a, b) in r.get(s).iter().zip(reference.get(s)) {
            worst = worst.max((a - b).abs());
        }
    }
    // a tick missed by a step of ~1e-4 s would show as ~1e-6 rad or more
    assert!(worst < 1e-9, "{worst}");
    assert!(r.work.accepted >= 500, "{:?}", r.work);
}

/// The joint's system with its accepted steps' end states recorded.
struct Recorded<'a> {
    inner: JointSystem<'a>,
    ends: Vec<(f64, [f64; 8])>,
}

impl System for Recorded<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<()> {
        self.inner.rhs(t, y, out)
    }
    fn n_events(&self) -> usize {
        self.inner.n_events()
    }
    fn event(&mut self, i: usize, y: &[f64]) -> f64 {
        self.inner.event(i, y)
    }
    fn accepted(&mut self, t: f64, y: &[f64]) -> Result<()> {
        let mut a = [0.0; 8];
        a.copy_from_slice(y);
        self.ends.push((t, a));
        self.inner.accepted(t, y)
    }
}

#[test]
fn end_stop_contacts_are_located_within_1e_9_s() {
    let (plant, sigma) = vs_joint_plant();
    let m = plant.joint().element().phi_max(sigma);
    // released at 0.9 phi_max with the motor moving away from the link: it hits the stop
    let s0 = State {
        theta: 0.9 * m,
        q: 0.0,
        sigma,
        dtheta: 5.0,
        dq: 0.0,
        dsigma: 0.0,
    };
    let config = SimConfig::default();
    let mut sys = Recorded {
        inner: JointSystem {
            plant: &plant,
            inputs: Inputs {
                tau_theta: 0.0,
                sigma_d: sigma,
                tau_ext: 0.0,
            },
            dist: ExternalTorque::None,
            config: &config,
            in_stop: false,
            end_stop_hits: 0,
        },
        ends: vec![],
    };
    let mut dp = Dopri5::new([0.0; 8], tol(1e-8));
    let mut y = [0.0; 8];
    y[..6].copy_from_slice(&s0.to_array());
    let mut t = 0.0;
    dp.advance(&mut sys, &mut t, 0.2, &mut y).unwrap();
    assert!(sys.inner.end_stop_hits >= 1);
    let mut checked = 0;
    let mut prev_engaged = false;
    for (t, y) in &sys.ends {
        let s = State::from_array(&[y[0], y[1], y[2], y[3], y[4], y[5]]);
        let engaged = plant.end_stop_engaged(&s);
        if engaged != prev_engaged {
            // the step ends just past the crossing: penetration over its rate is the time
            // since the crossing (to first order)
            let p = plant.end_stop_penetration(&s).abs();
            let rate = (s.dtheta - s.dq).abs();
            assert!(rate > 0.1, "grazing contact at {t}: {rate}");
            assert!(p / rate < 1e-9, "t {t}: {} s", p / rate);
            checked += 1;
        }
        prev_engaged = engaged;
    }
    assert!(checked >= 2, "{checked}");
}

#[test]
fn a_divergence_names_the_time_and_the_state_at_the_last_good_step() {
    // the lossless joint released from a 0.1 rad deflection, motor torque off; a rate
    // bound below the free oscillation's peak stops it mid-swing
    let joint = catalog::by_name("vs_joint").unwrap().unwrap();
    let sigma = joint.element().sigma_from_fraction(1.0).unwrap();
    let plant = Plant::new(joint, PlantParams::new(ModelKind::Full)).unwrap();
    let mut scenario = Scenario::hold(0.0, sigma);
    scenario.initial.theta = 0.1;
    let run = |max_rate: f64| {
        let mut cfg = SimConfig {
            integrator: Integrator::Adaptive(tol(1e-10)),
            duration: 0.5,
            // nothing changes at a tick: the step follows its error, not the ticks
            control_dt: 0.05,
            ..SimConfig::default()
        };
        cfg.bounds.max_rate = max_rate;
        let mut c = OpenLoop::new(0.0, sigma).unwrap();
        simulate(&plant, &mut c, &scenario, &cfg).unwrap()
    };
    let free = run(1e4);
    assert!(free.completed(), "{:?}", free.error);
    let peak = free
        .get(Signal::Dtheta)
        .iter()
        .chain(free.get(Signal::Dq))
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let bound = 0.9 * peak;
    let r = run(bound);
    let time = match r.error {
        Some(VsaError::Diverged { time, .. }) => time,
        other => panic!("{other:?}"),
    };
    // found at the end of the step that crossed the bound, after the last good one
    let (s, t_good) = (r.final_state, r.final_time);
    assert!(
        t_good > 0.0 && t_good < time && time < 0.5,
        "{t_good} {time}"
    );
    // the last good step: within the bound, moving, and on the lossless trajectory
    assert!(s.dtheta.abs().max(s.dq.abs()) <= bound, "{s:?}");
    assert!(s.dtheta.abs().max(s.dq.abs()) > 0.5 * bound, "{s:?}");
    let e0 = plant.energy(&scenario.initial);
    let e = plant.energy(&s);
    let (total0, total) = (e0.kinetic + e0.potential, e.kinetic + e.potential);
    assert!(
        (total - total0).abs() < 1e-6 * total0,
        "{total} vs {total0}"
    );
    let msg = r.failure_message().unwrap();
    assert!(msg.contains(&format!("stopped at t = {time} s")), "{msg}");
    assert!(msg.contains(&format!("state at t = {t_good} s:")), "{msg}");
    for (name, v, unit) in [
        ("theta", s.theta, "rad"),
        ("q", s.q, "rad"),
        ("dtheta", s.dtheta, "rad/s"),
        ("dq", s.dq, "rad/s"),
    ] {
        let part = format!(" {name} = {} {unit}", crate::error::Short(v));
        assert!(msg.contains(&part), "{part:?} not in {msg}");
    }
}
