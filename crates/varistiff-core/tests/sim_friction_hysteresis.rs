//! A simulated Fig. 15-type experiment: friction in the compliance mechanism makes the
//! torque-vs-deflection curve a hysteresis loop of width 2 tau_f.
//!
//! Set-up (everything from the joint's own data): the link rests against a stiff,
//! critically damped wall (a torque sensor on a fixed link), the motor is moved slowly and
//! sinusoidally so that the deflection sweeps phi_c +- A with phi_c = phi_max / 2,
//! A = 0.35 phi_max, at 2 % of the motor/spring natural frequency. The torque the wall
//! measures is the torque transmitted to the link, tau(phi) + tau_f tanh(phidot / v_s)
//! (quasi-static: the link inertia and the deflection inertia J_phi phiddot are
//! negligible), so on the loading branch it is tau(phi) + tau_f and on the unloading
//! branch tau(phi) - tau_f: at equal deflection the two branches are 2 tau_f apart, and a
//! torque estimate from the deflection (tau(phi)) is off by the dead band +-tau_f.

use varistiff_core::catalog;
use varistiff_core::dynamics::{Dissipation, ModelKind, Plant, PlantParams, State};
use varistiff_core::sim::{simulate, ExternalTorque, Reference, Scenario, Signal, SimConfig};
use varistiff_core::{Command, Controller, Joint, Measurement, ReferenceSample, Result};

/// Motor position control along theta_d(t) = q_wall + phi_c - A cos(w t), with the
/// spring torque at the desired deflection as feed-forward.
struct SlowSine {
    joint: Joint,
    sigma: f64,
    phi_c: f64,
    amp: f64,
    w: f64,
    kp: f64,
    kd: f64,
}

impl Controller for SlowSine {
    fn step(&mut self, m: &Measurement, _r: &ReferenceSample) -> Result<Command> {
        let (s, c) = (self.w * m.t).sin_cos();
        let phi_d = self.phi_c - self.amp * c;
        let theta_d = m.q + phi_d;
        let dtheta_d = self.amp * self.w * s;
        let ff = self.joint.element().eval(phi_d, self.sigma).tau;
        Ok(Command {
            tau_theta: ff + self.kp * (theta_d - m.theta) + self.kd * (dtheta_d - m.dtheta),
            sigma_d: self.sigma,
            theta_d,
            ..Command::default()
        })
    }
}

/// Outcome of one experiment: per analysed sample (deflection, rate, transmitted torque,
/// element torque at that deflection), and the band's deflection window.
struct Loop {
    samples: Vec<(f64, f64, f64, f64)>,
    window: (f64, f64),
}

fn run(joint: &Joint, tau_f_fraction: f64) -> (Loop, f64) {
    let el = joint.element();
    let sigma = el.sigma_from_fraction(0.5).unwrap();
    let m = el.phi_max(sigma);
    let (phi_c, amp) = (0.5 * m, 0.35 * m);
    let tau_lo = el.eval(phi_c - amp, sigma).tau;
    let k_max = el
        .eval(phi_c + amp, sigma)
        .k_phi
        .max(el.eval(0.0, sigma).k_phi);
    // friction: a fraction of the smallest torque of the sweep, so that the link stays
    // pressed against the wall on both branches
    let tau_f = tau_f_fraction * tau_lo;
    let inr = *joint.inertias();
    // wall: 50x the spring's stiffness, critically damped on the link, damping fully
    // blended in at a tenth of the smallest penetration
    let k_w = 50.0 * k_max;
    let wall = ExternalTorque::Wall {
        q_wall: 0.0,
        stiffness: k_w,
        damping: 2.0 * (k_w * inr.j_q).sqrt(),
        blend: 0.1 * tau_lo / k_w,
        side: 1.0,
    };
    // slow: 2 % of the motor-against-spring frequency at the sweep's softest point
    let k_lo = el.eval(phi_c - amp, sigma).k_phi;
    let w = 0.02 * (k_lo / inr.j_theta).sqrt();
    let period = std::f64::consts::TAU / w;
    // smoothing velocity 2 % of the peak deflection rate: the band is read where
    // |phidot| >= 0.7 A w, i.e. tanh(phidot / v_s) >= tanh(35) = 1 to rounding; the
    // friction's viscous slope tau_f / v_s is resolved by the step (h tau_f / (v_s J) << 1)
    let v_s = 0.02 * amp * w;
    let h = SimConfig::default().physics_dt;
    assert!(h * tau_f / (v_s * inr.j_theta) < 0.5);
    let params = PlantParams {
        dissipation: Dissipation {
            tau_f_phi: tau_f,
            v_s,
            ..Dissipation::default()
        },
        ..PlantParams::new(ModelKind::Full)
    };
    let plant = Plant::new(joint.clone(), params).unwrap();
    let kp = 10.0 * k_max;
    let mut c = SlowSine {
        joint: joint.clone(),
        sigma,
        phi_c,
        amp,
        w,
        kp,
        kd: 2.0 * (kp * inr.j_theta).sqrt(),
    };
    // start in static equilibrium at the lowest deflection, pressed into the wall
    let q0 = tau_lo / k_w;
    let scen = Scenario {
        initial: State::at_rest(q0 + phi_c - amp, q0, sigma),
        reference: Reference::Hold { q: 0.0 },
        disturbance: wall,
    };
    let duration = (2.0 * period * 1e3).ceil() * 1e-3;
    let r = simulate(&plant, &mut c, &scen, &SimConfig::with_duration(duration)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    assert_eq!(r.end_stop_hits, 0);
    let (t, phi, dth, dq, text, tau) = (
        r.get(Signal::T),
        r.get(Signal::Phi),
        r.get(Signal::Dtheta),
        r.get(Signal::Dq),
        r.get(Signal::TauExt),
        r.get(Signal::Tau),
    );
    // the link never leaves the wall: the wall always pushes back
    assert!(text.iter().all(|&x| x < 0.0));
    // second cycle only (the first has the start transient)
    let window = (phi_c - 0.5 * amp, phi_c + 0.5 * amp);
    let samples = (0..r.len())
        .filter(|&i| t[i] >= period && phi[i] > window.0 && phi[i] < window.1)
        .map(|i| (phi[i], dth[i] - dq[i], -text[i], tau[i]))
        .collect();
    (Loop { samples, window }, tau_f)
}

/// Transmitted torque of one branch at deflection `x`, by linear interpolation between
/// the two samples of the branch that bracket it.
fn branch_at(samples: &[(f64, f64, f64, f64)], rising: bool, x: f64) -> f64 {
    let br: Vec<&(f64, f64, f64, f64)> = samples.iter().filter(|s| (s.1 > 0.0) == rising).collect();
    for w in br.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a.0 - x) * (b.0 - x) <= 0.0 && a.0 != b.0 {
            return a.2 + (b.2 - a.2) * (x - a.0) / (b.0 - a.0);
        }
    }
    panic!("deflection {x} not on the branch");
}

#[test]
fn compliance_friction_gives_a_hysteresis_band_of_width_two_tau_f() {
    for name in ["vs_joint", "qa_joint"] {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let (lp, tau_f) = run(&joint, 0.2);
        assert!(lp.samples.len() > 100);
        // each sample: transmitted torque = element torque +- tau_f (the dead band of a
        // deflection-based torque estimate)
        for &(phi, dphi, tr, tau) in &lp.samples {
            let expect = tau + tau_f * dphi.signum();
            assert!(
                (tr - expect).abs() < 1e-3 * tau_f,
                "{name} phi {phi}: transmitted {tr}, tau {tau}, tau_f {tau_f}"
            );
        }
        // the loop: at equal deflection the loading and unloading branches are 2 tau_f
        // apart over the whole window
        let (a, b) = lp.window;
        for i in 1..10 {
            let x = a + (b - a) * i as f64 / 10.0;
            let width = branch_at(&lp.samples, true, x) - branch_at(&lp.samples, false, x);
            assert!(
                (width - 2.0 * tau_f).abs() < 1e-3 * tau_f,
                "{name} phi {x}: band {width} vs 2 tau_f = {}",
                2.0 * tau_f
            );
        }
        // without friction the same experiment shows no band (the band is the friction's)
        let (lp0, _) = run(&joint, 0.0);
        for i in 1..10 {
            let x = a + (b - a) * i as f64 / 10.0;
            let width = branch_at(&lp0.samples, true, x) - branch_at(&lp0.samples, false, x);
            assert!(width.abs() < 1e-3 * tau_f, "{name} phi {x}: band {width}");
        }
    }
}
