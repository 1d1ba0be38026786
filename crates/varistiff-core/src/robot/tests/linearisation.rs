//! The linearised coupled loop (`CoupledLoop`, docs/control.md Sec. 8) against the
//! nonlinear robot under the running controller: the finite-difference Jacobian of the
//! closed-loop vector field (the controller evaluated at the state, adjusters held) must
//! be its state matrix; and the scheduled gains must not jump between design branches
//! from one step to the next at rest.

use super::fixtures::{arm7, arm7_q_d, hold, measurement, online_feedback, rest_state};
use super::total_stiffness::arm7_rest;
use super::*;
use crate::controller::ReferenceSample;
use crate::sim::SimConfig;
use nalgebra::DMatrix;

/// d/dz of (dtheta, dq, ddtheta, ddq) at z = (theta, q, dtheta, dq) of the plant state `x`
/// (sigma held at x's), the motor torque from a copy of `ctrl` at every z; central
/// differences.
fn closed_loop_jacobian(
    robot: &Robot,
    ctrl: &RobotStateFeedback,
    x: &[f64],
    reference: &[ReferenceSample],
) -> DMatrix<f64> {
    let n = robot.n();
    let field = |z: &[f64]| {
        let mut y = x.to_vec();
        y.resize(robot.state_len(), 0.0);
        y[..2 * n].copy_from_slice(&z[..2 * n]);
        y[3 * n..5 * n].copy_from_slice(&z[2 * n..]);
        let mut c = ctrl.clone();
        let mut cmd = RobotCommand::zeros(n);
        c.step(&measurement(&y, n, 0.0), reference, &mut cmd)
            .unwrap();
        let mut data = RobotData::new(robot);
        data.tau_theta.copy_from_slice(&cmd.tau_theta);
        data.sigma_d.copy_from_slice(&x[2 * n..3 * n]);
        let mut dy = vec![0.0; robot.state_len()];
        dynamics::derivative(robot, &mut data, &y, &mut dy).unwrap();
        [&dy[..2 * n], &dy[3 * n..5 * n]].concat()
    };
    let z0: Vec<f64> = [&x[..2 * n], &x[3 * n..5 * n]].concat();
    let m = 4 * n;
    let mut jac = DMatrix::<f64>::zeros(m, m);
    for c in 0..m {
        let h = 1e-6 * (1.0 + z0[c].abs());
        let (mut zp, mut zm) = (z0.clone(), z0.clone());
        zp[c] += h;
        zm[c] -= h;
        let (fp, fm) = (field(&zp), field(&zm));
        for r in 0..m {
            jac[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    jac
}

/// The entries of `jac` off `a` by more than `rel` (relative, 1 + |a| floor), among those
/// `check(row, col)` selects.
fn mismatches(
    jac: &DMatrix<f64>,
    a: &DMatrix<f64>,
    rel: f64,
    check: impl Fn(usize, usize) -> bool,
) -> Vec<String> {
    let mut bad = vec![];
    for r in 0..a.nrows() {
        for c in 0..a.ncols() {
            let (u, v) = (jac[(r, c)], a[(r, c)]);
            if check(r, c) && (u - v).abs() > rel * (1.0 + v.abs()) {
                bad.push(format!(
                    "A[{r}, {c}]: finite differences {u:e}, CoupledLoop {v:e}"
                ));
            }
        }
    }
    bad
}

/// arm7 with VS-Joints at their stiffest preset, link-side mode with online gravity, at
/// rest at q_d = (0.3 .. -0.2) under gravity: the coupled loop the design reports
/// (`design_at`) is the loop the controller runs, entry by entry.
#[test]
fn arm7_link_side_coupled_loop_is_the_jacobian_of_the_running_loop() {
    let robot = arm7();
    let n = robot.n();
    let q_d = arm7_q_d(n);
    let stiffest = robot.transmissions()[0].joint().element().sigma_stiffest();
    let sigma = vec![stiffest; n];
    let mut ctrl = online_feedback(&robot, &sigma);
    let x = rest_state(&robot, &q_d, &sigma);
    let reference = hold(&q_d);
    let jac = closed_loop_jacobian(&robot, &ctrl, &x, &reference);
    let a = design_at(&mut ctrl, &q_d, &sigma)
        .unwrap()
        .state_matrix()
        .unwrap();
    let bad = mismatches(&jac, &a, 1e-5, |_, _| true);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The same arm in total-stiffness mode (k_tot = 80 .. 40 N m/rad): every entry agrees but
/// the motor rows' q-columns of the loaded joints, where the adjuster's set-point
/// sigma_d(tau_d(q)) moves theta_d = q_d + phi(tau_d, sigma_d) beyond the K^-1 G dq that
/// `CoupledLoop` models (a few per cent, bounded here). The wrist (dg/dq = 0, a tied
/// design on its branch edge, see the scheduler's
/// `tied_design_does_not_switch_members_on_rounding_at_zero_gravity_stiffness`) agrees
/// fully: before that fix its motor row was off by 8x, the mismatch behind the two
/// lightly damped modes (60 Hz, 3.4 Hz) once found in finite differences of the sampled loop.
#[test]
fn arm7_total_stiffness_coupled_loop_is_the_jacobian_but_the_adjuster_path() {
    let (robot, mut ctrl, x, q_d, _) = arm7_rest();
    let n = robot.n();
    let reference = hold(&q_d);
    let jac = closed_loop_jacobian(&robot, &ctrl, &x, &reference);
    let a = design_at(&mut ctrl, &q_d, &x[2 * n..3 * n])
        .unwrap()
        .state_matrix()
        .unwrap();
    let adjuster_path =
        |r: usize, c: usize| (2 * n..3 * n - 1).contains(&r) && (n..2 * n).contains(&c);
    let bad = mismatches(&jac, &a, 1e-5, |r, c| !adjuster_path(r, c));
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    let bad = mismatches(&jac, &a, 0.05, adjuster_path);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The same arm from a 0.01 rad shoulder offset, 3 s under the controller at 1 kHz: the
/// wrist's scheduled gains stay on one design branch (they switched between kp 2.5e5 and
/// 2.7e4 about every third step before the fix).
#[test]
fn arm7_wrist_gains_do_not_chatter_at_rest() {
    let (robot, mut ctrl, mut x, q_d, _) = arm7_rest();
    let n = robot.n();
    let reference = hold(&q_d);
    x[n + 1] += 0.01;
    let config = SimConfig::default();
    let mut plant = RobotStepper::new(&robot, &x, &config).unwrap();
    let mut cmd = RobotCommand::zeros(n);
    let mut kp = Vec::with_capacity(3000);
    for k in 0..3000 {
        let y = plant.state()[..6 * n].to_vec();
        ctrl.step(&measurement(&y, n, k as f64 * 1e-3), &reference, &mut cmd)
            .unwrap();
        kp.push(ctrl.gains()[n - 1].kp);

        plant
            .advance(&robot, &cmd.tau_theta, &cmd.sigma_d, config.control_dt)
            .unwrap();
    }
    let (lo, hi) = kp
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(hi / lo < 1.01, "wrist kp between {lo} and {hi}");
}
