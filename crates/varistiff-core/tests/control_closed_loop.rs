//! Closed-loop tests of controller (12) on the reduced nonlinear model (6):
//!   J_theta thetaddot + tau(phi, sigma) = tau_theta,   J_q qddot + g(q) = tau + tau_ext,
//! integrated by RK4 at the control period (zero-order hold, motor torque saturated at the
//! joint's limit, ideal adjuster sigma = sigma_d).

use varistiff_core::catalog;
use varistiff_core::control::{
    gains_at, ControllerConfig, FeedForward, GainPolicy, GainScheduler, Gravity,
    GravityCompensation, MotorPd, PoleTargets, ScheduleOn, StateFeedbackController, StiffnessMode,
};
use varistiff_core::{Command, Controller, Joint, Measurement, ReferenceSample};

const DT: f64 = 1e-3;

struct Trace {
    t: Vec<f64>,
    q: Vec<f64>,
    theta: Vec<f64>,
    bounds_active: usize,
    theta_d_last: f64,
    last: Command,
}

fn simulate(
    ctrl: &mut dyn Controller,
    joint: &Joint,
    grav: Gravity,
    x0: [f64; 4],
    reference: impl Fn(f64) -> ReferenceSample,
    tau_ext: impl Fn(f64) -> f64,
    t_end: f64,
) -> Trace {
    let (jt, jq) = (joint.inertias().j_theta, joint.inertias().j_q);
    let el = joint.element();
    let mut x = x0;
    let mut sigma = el.sigma_from_fraction(1.0).unwrap();
    let n = (t_end / DT).round() as usize;
    let mut tr = Trace {
        t: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        theta: Vec::with_capacity(n),
        bounds_active: 0,
        theta_d_last: 0.0,
        last: Command::default(),
    };
    // First command fixes the adjuster set-point before the loop starts.
    for i in 0..n {
        let t = i as f64 * DT;
        let meas = Measurement {
            t,
            theta: x[0],
            dtheta: x[1],
            q: x[2],
            dq: x[3],
            sigma,
            dsigma: 0.0,
        };
        let cmd = ctrl.step(&meas, &reference(t)).expect("controller step");
        if i == 0 {
            sigma = cmd.sigma_d;
            let meas = Measurement { sigma, ..meas };
            let _ = ctrl.step(&meas, &reference(t)).expect("controller step");
        }
        sigma = cmd.sigma_d;
        tr.bounds_active += cmd.bounds_active as usize;
        tr.theta_d_last = cmd.theta_d;
        tr.last = cmd;
        let u = cmd
            .tau_theta
            .clamp(-joint.tau_theta_max(), joint.tau_theta_max());
        let te = tau_ext(t);
        let f = |x: [f64; 4]| -> [f64; 4] {
            let tau = el.eval(x[0] - x[2], sigma).tau;
            [
                x[1],
                (u - tau) / jt,
                x[3],
                (tau + te - grav.torque(x[2])) / jq,
            ]
        };
        let add = |a: [f64; 4], b: [f64; 4], h: f64| {
            [
                a[0] + h * b[0],
                a[1] + h * b[1],
                a[2] + h * b[2],
                a[3] + h * b[3],
            ]
        };
        let k1 = f(x);
        let k2 = f(add(x, k1, 0.5 * DT));
        let k3 = f(add(x, k2, 0.5 * DT));
        let k4 = f(add(x, k3, DT));
        for j in 0..4 {
            x[j] += DT / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        assert!(x.iter().all(|v| v.is_finite()), "diverged at t = {t}");
        tr.t.push(t + DT);
        tr.q.push(x[2]);
        tr.theta.push(x[0]);
    }
    tr
}

fn hold(q: f64) -> impl Fn(f64) -> ReferenceSample {
    move |_| ReferenceSample {
        q,
        ..Default::default()
    }
}

fn step_to(q1: f64, t_step: f64) -> impl Fn(f64) -> ReferenceSample {
    move |t| ReferenceSample {
        q: if t >= t_step { q1 } else { 0.0 },
        ..Default::default()
    }
}

/// Rest state of the joint at link angle q under gravity at preset sigma.
fn rest_at(joint: &Joint, grav: Gravity, q: f64, sigma: f64) -> [f64; 4] {
    let phi = varistiff_core::preset::deflection_for_torque(joint.element(), grav.torque(q), sigma)
        .unwrap();
    [q + phi, 0.0, q, 0.0]
}

fn scheduled(joint: &Joint, grav: Gravity, config: ControllerConfig) -> StateFeedbackController {
    StateFeedbackController::new(joint.clone(), grav, GainScheduler::default(), config).unwrap()
}

/// Max of |q - mean| over the samples with t in [t0, t1] (half peak-to-peak residual).
fn ripple(tr: &Trace, t0: f64, t1: f64) -> f64 {
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for (t, q) in tr.t.iter().zip(&tr.q) {
        if *t >= t0 && *t <= t1 {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
    }
    0.5 * (hi - lo)
}

fn value_at(tr: &Trace, t: f64) -> f64 {
    let i = ((t / DT).round() as usize).min(tr.q.len()) - 1;
    tr.q[i]
}

/// Overshoot (fraction of the step), 2 % settling time after t_step (s).
fn step_metrics(tr: &Trace, q1: f64, t_step: f64) -> (f64, f64) {
    let mut peak: f64 = 0.0;
    let mut settle = t_step;
    for (t, q) in tr.t.iter().zip(&tr.q) {
        if *t >= t_step {
            peak = peak.max(*q);
            if (q - q1).abs() > 0.02 * q1.abs() {
                settle = *t;
            }
        }
    }
    ((peak - q1) / q1, settle - t_step)
}

#[test]
fn static_stiffness_matches_15() {
    // Total-stiffness mode, no gravity, small external torque applied at t = 1 s.
    for (joint, k_tot, tau_ext) in [
        (catalog::sea().unwrap(), 100.0, 2.0),
        (catalog::vs_joint().unwrap(), 20.0, 0.1),
        (catalog::qa_joint().unwrap(), 15.0, 0.1),
    ] {
        let grav = Gravity::none();
        let mut cfg = ControllerConfig::fixed_preset(joint.element().sigma_range().0);
        cfg.stiffness = StiffnessMode::TotalStiffness {
            k_tot,
            mech_ratio: 2.0,
        };
        let mut c = scheduled(&joint, grav, cfg);
        let tr = simulate(
            &mut c,
            &joint,
            grav,
            [0.0; 4],
            hold(0.0),
            |t| if t >= 1.0 { tau_ext } else { 0.0 },
            8.0,
        );
        let dq = value_at(&tr, 8.0) - value_at(&tr, 1.0);
        let want = tau_ext / k_tot;
        assert!(
            (dq / want - 1.0).abs() < 0.01,
            "{}: deflection {dq} vs tau_ext/k_tot {want}",
            joint.element().kind()
        );
        assert!(ripple(&tr, 7.0, 8.0) < 1e-3 * want);
    }
}

#[test]
fn link_reaches_q_d_with_motor_and_torque_feedback_only_18() {
    // FeedForward::None: no tau_ff, no desired torque; gravity on. theta_d from (18).
    let joint = catalog::vs_joint().unwrap();
    let grav = Gravity::new(2.0).unwrap();
    for preset in [0.3, 1.0] {
        let sigma = joint.element().sigma_from_fraction(preset).unwrap();
        let mut cfg = ControllerConfig::fixed_preset(sigma);
        cfg.feed_forward = FeedForward::None;
        let mut c = scheduled(&joint, grav, cfg);
        let q_d = 0.4;
        let tr = simulate(&mut c, &joint, grav, [0.0; 4], hold(q_d), |_| 0.0, 10.0);
        let q_end = value_at(&tr, 10.0);
        assert!((q_end - q_d).abs() < 1e-4, "preset {preset}: q = {q_end}");
        // The motor settles at q_d + phi_d while its reference carries the (18) offset
        // tau_d (kt + 1) / kp, without which the link would sag.
        let phi_d =
            varistiff_core::preset::deflection_for_torque(joint.element(), grav.torque(q_d), sigma)
                .unwrap();
        let theta_end = *tr.theta.last().unwrap();
        assert!((theta_end - (q_d + phi_d)).abs() < 1e-4);
        let g = tr.last.gains;
        let offset = tr.last.tau_d * (g.kt + 1.0) / g.kp;
        println!("preset {preset}: (18) offset {offset:.3e} rad");
        assert!(
            (tr.theta_d_last - (q_d + phi_d + offset)).abs() < 1e-9,
            "theta_d {} vs q_d + phi_d + offset {}",
            tr.theta_d_last,
            q_d + phi_d + offset
        );
        // Dropping the offset would leave a link error far above the regulation tolerance.
        assert!(offset.abs() > 10.0 * 1e-4, "offset {offset}");
    }
    // The same in total-stiffness mode.
    let mut cfg = ControllerConfig::fixed_preset(0.0);
    cfg.stiffness = StiffnessMode::TotalStiffness {
        k_tot: 15.0,
        mech_ratio: 2.0,
    };
    cfg.feed_forward = FeedForward::None;
    let mut c = scheduled(&joint, grav, cfg);
    let tr = simulate(&mut c, &joint, grav, [0.0; 4], hold(0.4), |_| 0.0, 10.0);
    assert!((value_at(&tr, 10.0) - 0.4).abs() < 1e-4);
}

#[test]
fn full_feed_forward_mode_reaches_q_d_with_theta_d_without_offset() {
    let joint = catalog::vs_joint().unwrap();
    let grav = Gravity::new(2.0).unwrap();
    for gc in [GravityCompensation::Desired, GravityCompensation::Online] {
        let mut cfg = ControllerConfig::fixed_preset(0.0);
        cfg.stiffness = StiffnessMode::TotalStiffness {
            k_tot: 10.0,
            mech_ratio: 2.0,
        };
        cfg.gravity = gc;
        let mut c = scheduled(&joint, grav, cfg);
        let tr = simulate(&mut c, &joint, grav, [0.0; 4], hold(0.4), |_| 0.0, 10.0);
        assert!((value_at(&tr, 10.0) - 0.4).abs() < 1e-4, "{gc:?}");
    }
}

#[test]
fn tracks_a_smooth_trajectory_with_feed_forward() {
    // q_d = a sin(w t): the feed-forward (11) with theta_d derivatives keeps the error small.
    let joint = catalog::vs_joint().unwrap();
    let grav = Gravity::new(1.0).unwrap();
    let sigma = joint.element().sigma_from_fraction(1.0).unwrap();
    let (a, w) = (0.3, 1.5);
    let r = move |t: f64| ReferenceSample {
        q: a * (w * t).sin(),
        dq: a * w * (w * t).cos(),
        ddq: -a * w * w * (w * t).sin(),
        d3q: -a * w.powi(3) * (w * t).cos(),
        d4q: a * w.powi(4) * (w * t).sin(),
    };
    let x0 = rest_at(&joint, grav, 0.0, sigma);
    let x0 = [x0[0], a * w, 0.0, a * w];
    let mut c = scheduled(&joint, grav, ControllerConfig::fixed_preset(sigma));
    let tr = simulate(&mut c, &joint, grav, x0, r, |_| 0.0, 6.0);
    let mut err: f64 = 0.0;
    for (t, q) in tr.t.iter().zip(&tr.q) {
        if *t > 2.0 {
            err = err.max((q - a * (w * t).sin()).abs());
        }
    }
    assert!(err < 0.01 * a, "tracking error {err}");
}

#[test]
fn vs_joint_step_is_damped_while_motor_pd_rings() {
    let joint = catalog::vs_joint().unwrap();
    let grav = Gravity::new(1.0).unwrap();
    let (q1, t_step, t_end) = (0.3, 0.5, 6.0);
    let mut settle = [0.0; 2];
    for (i, preset) in [0.1, 1.0].into_iter().enumerate() {
        let sigma = joint.element().sigma_from_fraction(preset).unwrap();
        let x0 = rest_at(&joint, grav, 0.0, sigma);
        let mut c = scheduled(&joint, grav, ControllerConfig::fixed_preset(sigma));
        let tr = simulate(
            &mut c,
            &joint,
            grav,
            x0,
            step_to(q1, t_step),
            |_| 0.0,
            t_end,
        );
        let (overshoot, ts) = step_metrics(&tr, q1, t_step);
        let residual = ripple(&tr, t_end - 1.0, t_end) / q1;
        println!(
            "state feedback, preset {preset}: overshoot {:.2} %, 2 % settling {ts:.3} s, residual {:.2e} of the step",
            100.0 * overshoot,
            residual
        );
        assert!(overshoot < 0.10, "overshoot {overshoot}");
        assert!(residual < 1e-3, "residual {residual}");
        assert!((value_at(&tr, t_end) - q1).abs() < 1e-3 * q1);
        settle[i] = ts;

        // Motor PD only (Fig. 14): a stiff motor loop, the link rings on the spring.
        let mut pd = MotorPd::new(joint.clone(), grav, 2000.0, 50.0, sigma).unwrap();
        let tr = simulate(
            &mut pd,
            &joint,
            grav,
            x0,
            step_to(q1, t_step),
            |_| 0.0,
            t_end,
        );
        let residual_pd = ripple(&tr, t_end - 1.0, t_end) / q1;
        let (overshoot_pd, _) = step_metrics(&tr, q1, t_step);
        println!(
            "motor PD, preset {preset}: overshoot {:.1} %, residual {:.2} of the step",
            100.0 * overshoot_pd,
            residual_pd
        );
        // Still ringing outside the 2 % settling band 5 s after the step (the state
        // feedback settles into it within about 1 s), and far above its residual.
        assert!(residual_pd > 0.02, "motor PD residual {residual_pd}");
        assert!(residual_pd > 100.0 * residual);
    }
    // Lower stiffness settles more slowly.
    assert!(settle[0] > settle[1], "settling {settle:?}");
}

#[test]
fn constant_gains_designed_at_high_stiffness_damp_worse_at_low_stiffness() {
    let joint = catalog::vs_joint().unwrap();
    let grav = Gravity::none();
    let el = joint.element();
    let stiff = el.sigma_from_fraction(1.0).unwrap();
    let soft = el.sigma_from_fraction(0.1).unwrap();
    let k_high = el.eval(0.0, stiff).k_phi;
    let fixed = gains_at(&joint, k_high, 0.0, &PoleTargets::default()).unwrap();
    let (q1, t_step, t_end) = (0.3, 0.5, 4.0);
    let x0 = rest_at(&joint, grav, 0.0, soft);
    let mut cfg = ControllerConfig::fixed_preset(soft);
    cfg.gains = GainPolicy::Fixed(fixed);
    let mut c = scheduled(&joint, grav, cfg);
    let tr_fixed = simulate(
        &mut c,
        &joint,
        grav,
        x0,
        step_to(q1, t_step),
        |_| 0.0,
        t_end,
    );
    let mut c = scheduled(&joint, grav, ControllerConfig::fixed_preset(soft));
    let tr_sched = simulate(
        &mut c,
        &joint,
        grav,
        x0,
        step_to(q1, t_step),
        |_| 0.0,
        t_end,
    );
    let (os_fixed, _) = step_metrics(&tr_fixed, q1, t_step);
    let (os_sched, _) = step_metrics(&tr_sched, q1, t_step);
    println!("soft preset: overshoot fixed gains {os_fixed:.3}, scheduled {os_sched:.3}");
    assert!(os_fixed > os_sched + 0.05);
}

#[test]
fn nominal_scheduling_option_also_damps() {
    let joint = catalog::qa_joint().unwrap();
    let grav = Gravity::new(1.0).unwrap();
    let sigma = joint.element().sigma_from_fraction(1.0).unwrap();
    let mut cfg = ControllerConfig::fixed_preset(sigma);
    cfg.schedule_on = ScheduleOn::Nominal;
    let x0 = rest_at(&joint, grav, 0.0, sigma);
    let mut c = scheduled(&joint, grav, cfg);
    let tr = simulate(&mut c, &joint, grav, x0, step_to(0.3, 0.5), |_| 0.0, 5.0);
    let (os, _) = step_metrics(&tr, 0.3, 0.5);
    assert!(
        os < 0.1 && ripple(&tr, 4.0, 5.0) < 1e-3 * 0.3,
        "overshoot {os}"
    );
}

#[test]
fn bad_configuration_and_measurements_are_typed_errors() {
    use varistiff_core::VsaError;
    let joint = catalog::vs_joint().unwrap();
    let g = Gravity::none();
    let s = GainScheduler::default();
    let bad = |cfg| StateFeedbackController::new(joint.clone(), g, s.clone(), cfg).unwrap_err();
    assert_eq!(
        bad(ControllerConfig::fixed_preset(1.0)).parameter(),
        "sigma"
    );
    let mut cfg = ControllerConfig::fixed_preset(0.01);
    cfg.stiffness = StiffnessMode::TotalStiffness {
        k_tot: -1.0,
        mech_ratio: 2.0,
    };
    assert_eq!(bad(cfg).parameter(), "k_tot");
    cfg.stiffness = StiffnessMode::TotalStiffness {
        k_tot: 1.0,
        mech_ratio: 0.5,
    };
    assert_eq!(bad(cfg).parameter(), "mech_ratio");
    let mut cfg = ControllerConfig::fixed_preset(0.01);
    cfg.damping = -1.0;
    assert_eq!(bad(cfg).parameter(), "damping");
    assert!(MotorPd::new(joint.clone(), g, -1.0, 0.0, 0.01).is_err());

    let mut c = scheduled(&joint, g, ControllerConfig::fixed_preset(0.01));
    let m = Measurement {
        theta: f64::NAN,
        sigma: 0.01,
        ..Default::default()
    };
    assert!(matches!(
        c.step(&m, &ReferenceSample::default()),
        Err(VsaError::NonFinite { name: "theta", .. })
    ));
    let m = Measurement {
        sigma: 0.01,
        ..Default::default()
    };
    let r = ReferenceSample {
        d4q: f64::INFINITY,
        ..Default::default()
    };
    assert!(matches!(
        c.step(&m, &r),
        Err(VsaError::NonFinite { name: "d4q_d", .. })
    ));
    // A desired torque the spring cannot carry at this preset.
    let r = ReferenceSample {
        ddq: 1e4,
        ..Default::default()
    };
    assert!(matches!(
        c.step(&m, &r),
        Err(VsaError::InfeasibleTorque { .. })
    ));
    // A total stiffness beyond the mechanical range.
    let mut cfg = ControllerConfig::fixed_preset(0.01);
    cfg.stiffness = StiffnessMode::TotalStiffness {
        k_tot: 1e4,
        mech_ratio: 2.0,
    };
    let mut c = scheduled(&joint, g, cfg);
    assert!(matches!(
        c.step(&m, &ReferenceSample::default()),
        Err(VsaError::InfeasibleStiffness { .. })
    ));
}
