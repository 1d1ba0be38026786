//! The sampled coupled loop (`CoupledLoop::sampled_state_matrix`) against the nonlinear
//! robot advanced one control period under the controller, its continuous limit, and what
//! it says about arm7's wrist at the stiffest preset.

use super::fixtures::{arm7, arm7_q_d, hold, measurement, online_feedback_with, rest_state};
use super::*;
use crate::control::{Design, GainScheduler, DEFAULT_XI};
use crate::sim::SimConfig;

/// arm7 with VS-Joints at `preset` (fraction of the adjuster range, 1 = stiffest),
/// decentralised link-side design, online gravity, at rest at q_d = (0.3 .. -0.2):
/// the robot, the controller after one step there, the rest state, q_d.
fn arm7_at_rest(preset: f64) -> (Robot, RobotStateFeedback, Vec<f64>, Vec<f64>) {
    arm7_at_rest_with(
        preset,
        joint_scheduler().unwrap(),
        GainStructure::Decentralised,
    )
}

/// [`arm7_at_rest`] with the scheduler `scheduler` of gain structure `structure`.
fn arm7_at_rest_with(
    preset: f64,
    scheduler: GainScheduler,
    structure: GainStructure,
) -> (Robot, RobotStateFeedback, Vec<f64>, Vec<f64>) {
    let robot = arm7();
    let n = robot.n();
    let element = robot.transmissions()[0].joint().element();
    let (lo, hi) = element.sigma_range();
    let s = element.sigma_stiffest();
    let soft = if s == hi { lo } else { hi };
    let sigma = vec![soft + preset * (s - soft); n];
    let q_d = arm7_q_d(n);
    let mut ctrl = online_feedback_with(&robot, &sigma, scheduler, structure);
    let x = rest_state(&robot, &q_d, &sigma);
    let mut cmd = RobotCommand::zeros(n);
    ctrl.step(&measurement(&x, n, 0.0), &hold(&q_d), &mut cmd)
        .unwrap();
    (robot, ctrl, x, q_d)
}

fn loop_at(ctrl: &mut RobotStateFeedback, x: &[f64], q_d: &[f64]) -> CoupledLoop {
    let n = q_d.len();
    design_at(ctrl, q_d, &x[2 * n..3 * n]).unwrap()
}

/// One control period of the nonlinear robot (RK4, 10 physics steps) under a copy of the
/// controller, differentiated by central differences in z = (theta, q, dtheta, dq): the
/// sampled map `sampled_state_matrix` predicts it.
#[test]
fn sampled_matrix_is_one_period_of_the_nonlinear_loop() {
    let (robot, mut ctrl, x, q_d) = arm7_at_rest(0.6);
    let n = robot.n();
    let config = SimConfig::default();
    let f = loop_at(&mut ctrl, &x, &q_d)
        .sampled_state_matrix(config.control_dt)
        .unwrap();
    let reference = hold(&q_d);
    let period = |z: &[f64]| {
        let mut y = x.clone();
        y[..2 * n].copy_from_slice(&z[..2 * n]);
        y[3 * n..5 * n].copy_from_slice(&z[2 * n..]);
        let mut c = ctrl.clone();
        let mut cmd = RobotCommand::zeros(n);
        c.step(&measurement(&y, n, 0.0), &reference, &mut cmd)
            .unwrap();
        let mut plant = RobotStepper::new(&robot, &y, &config).unwrap();
        plant
            .advance(&robot, &cmd.tau_theta, &cmd.sigma_d, config.control_dt)
            .unwrap();
        let s = plant.state();
        [&s[..2 * n], &s[3 * n..5 * n]].concat()
    };
    let z0: Vec<f64> = [&x[..2 * n], &x[3 * n..5 * n]].concat();
    let mut worst = (0.0, 0, 0);
    for c in 0..4 * n {
        let h = 1e-7 * (1.0 + z0[c].abs());
        let (mut zp, mut zm) = (z0.clone(), z0.clone());
        zp[c] += h;
        zm[c] -= h;
        let (fp, fm) = (period(&zp), period(&zm));
        for r in 0..4 * n {
            let d = ((fp[r] - fm[r]) / (2.0 * h) - f[(r, c)]).abs() / (1.0 + f[(r, c)].abs());
            if d > worst.0 {
                worst = (d, r, c);
            }
        }
    }
    assert!(
        worst.0 < 1e-4,
        "F[{}, {}] off by {:e}",
        worst.1,
        worst.2,
        worst.0
    );
}

/// For a short period the sampled loop is the continuous one: z = exp(lambda T).
#[test]
fn sampled_damping_tends_to_the_continuous_damping() {
    let (_, mut ctrl, x, q_d) = arm7_at_rest(0.6);
    let lin = loop_at(&mut ctrl, &x, &q_d);
    let cont = lin.damping().unwrap();
    let sampled = lin.sampled_damping(1e-6).unwrap();
    for (a, b) in cont.iter().zip(&sampled) {
        assert!((a - b).abs() < 1e-3, "continuous {a}, sampled {b}");
    }
    assert!(lin.sampled_damping(0.0).is_err());
}

/// The largest |z| of the sampled loop at `control_dt`.
fn spectral_radius(lin: &CoupledLoop, control_dt: f64) -> f64 {
    lin.sampled_eigenvalues(control_dt)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Largest |q - q_d| over the last 0.2 s of 6 s from rest with the shoulder 1e-3 rad off,
/// at `control_dt` (physics 10x faster), and whether a motor saturated in that window.
fn residual_after_6_s(
    robot: &Robot,
    ctrl: &RobotStateFeedback,
    x: &[f64],
    q_d: &[f64],
    control_dt: f64,
) -> (f64, bool) {
    let n = robot.n();
    let mut ctrl = ctrl.clone();
    let mut y0 = x.to_vec();
    y0[n + 1] += 1e-3;
    let config = SimConfig {
        control_dt,
        physics_dt: control_dt / 10.0,
        ..SimConfig::default()
    };
    let mut plant = RobotStepper::new(robot, &y0, &config).unwrap();
    let reference = hold(q_d);
    let mut cmd = RobotCommand::zeros(n);
    let steps = (6.0 / control_dt).round() as usize;
    let (mut err, mut saturated) = (0.0f64, false);
    for k in 0..steps {
        let y = plant.state()[..6 * n].to_vec();
        ctrl.step(&measurement(&y, n, 0.0), &reference, &mut cmd)
            .unwrap();
        if k as f64 * control_dt >= 5.8 {
            for i in 0..n {
                err = err.max((y[n + i] - q_d[i]).abs());
                let limit = robot.transmissions()[i].joint().tau_theta_max();
                saturated |= cmd.tau_theta[i].abs() >= limit;
            }
        }
        plant
            .advance(robot, &cmd.tau_theta, &cmd.sigma_d, control_dt)
            .unwrap();
    }
    (err, saturated)
}

/// arm7 with VS-Joints on the reduced model at the 60 % and the stiffest preset: the
/// continuous design is stable, but its fastest poles (|s| ~1,000-1,250 rad/s, the light
/// wrists: M_77 = 2.4e-4 kg m^2) are about one radian per 1 kHz period, and the sampled
/// loop is unstable there (|z| up to 2.6); at 2 kHz it is stable. The nonlinear runs agree:
/// at 1 kHz a motor saturates in a limit cycle and the arm stays off q_d, at 2 kHz it rests.
#[test]
fn arm7_sampled_stability_at_1_and_2_khz_predicts_the_runs() {
    for preset in [0.6, 1.0] {
        let (robot, mut ctrl, x, q_d) = arm7_at_rest(preset);
        let lin = loop_at(&mut ctrl, &x, &q_d);
        assert!(lin.eigenvalues().unwrap().iter().all(|s| s.re < 0.0));
        let (r_1k, r_2k) = (spectral_radius(&lin, 1e-3), spectral_radius(&lin, 5e-4));
        assert!(
            r_1k > 1.0 && r_2k < 1.0,
            "preset {preset}: |z| {r_1k}, {r_2k}"
        );
        assert!(lin.sampled_damping(1e-3).unwrap()[0] < 0.0);
        let (err_1k, sat_1k) = residual_after_6_s(&robot, &ctrl, &x, &q_d, 1e-3);
        let (err_2k, sat_2k) = residual_after_6_s(&robot, &ctrl, &x, &q_d, 5e-4);
        assert!(
            sat_1k && err_1k > 1e-6,
            "preset {preset}, 1 kHz: {err_1k}, {sat_1k}"
        );
        assert!(
            !sat_2k && err_2k < 1e-6,
            "preset {preset}, 2 kHz: {err_2k}, {sat_2k}"
        );
    }
}

/// The sampling-aware design (`GainScheduler::with_control_period`) on the same arm at
/// 1 kHz: each joint's own sampled loop is placed at the targets, and the coupled sampled
/// loop, unstable under the continuous design at the 60 % and the stiffest preset, is
/// stable with the damping the continuous design has in continuous time (its slowest
/// coupled mode, 0.15 here); the nonlinear run rests at q_d without saturating.
#[test]
fn arm7_sampling_aware_design_is_stable_and_rests_at_1_khz() {
    for preset in [0.6, 1.0] {
        let scheduler = joint_scheduler()
            .unwrap()
            .with_control_period(1e-3)
            .unwrap();
        let (robot, mut ctrl, x, q_d) =
            arm7_at_rest_with(preset, scheduler, GainStructure::Decentralised);
        let lin = loop_at(&mut ctrl, &x, &q_d);
        let xi = lin.sampled_damping(1e-3).unwrap();
        let continuous = loop_at(&mut arm7_at_rest(preset).1, &x, &q_d)
            .damping()
            .unwrap();
        assert!(spectral_radius(&lin, 1e-3) < 1.0, "preset {preset}");
        assert!(
            xi[0] >= 0.95 * continuous[0],
            "preset {preset}: sampled {xi:?}, continuous design in continuous time {continuous:?}"
        );
        let (err, sat) = residual_after_6_s(&robot, &ctrl, &x, &q_d, 1e-3);
        assert!(!sat && err < 1e-6, "preset {preset}: {err}, {sat}");
    }
}

/// The modal design made sampling-aware per mode: at 1 kHz every eigenvalue of the coupled
/// sampled loop is at the target damping 1/sqrt(2) (to 1e-4; the modes decouple here, B is
/// the same on every joint) at the 60 % and the stiffest preset, where the continuous
/// modal design's sampled loop is unstable.
#[test]
fn arm7_modal_sampling_aware_design_keeps_its_damping_at_1_khz() {
    for preset in [0.6, 1.0] {
        let modal = |dt: Option<f64>| {
            let s = scheduler_for(GainStructure::Modal, Design::Paper).unwrap();
            let s = match dt {
                Some(dt) => s.with_control_period(dt).unwrap(),
                None => s,
            };
            arm7_at_rest_with(preset, s, GainStructure::Modal)
        };
        let (_, mut cont, x, q_d) = modal(None);
        let r_cont = spectral_radius(&loop_at(&mut cont, &x, &q_d), 1e-3);
        let (robot, mut ctrl, x, q_d) = modal(Some(1e-3));
        let lin = loop_at(&mut ctrl, &x, &q_d);
        let xi = lin.sampled_damping(1e-3).unwrap();
        assert!(r_cont > 1.0, "preset {preset}: {r_cont}");
        let worst = xi
            .iter()
            .map(|x| (x - DEFAULT_XI).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-4, "preset {preset}: {xi:?}");
        let (err, sat) = residual_after_6_s(&robot, &ctrl, &x, &q_d, 1e-3);
        assert!(!sat && err < 1e-6, "preset {preset}: {err}, {sat}");
    }
}
