//! The modal design under online gravity compensation (docs/control.md, Sec. 8): with g(q)
//! measured in tau_d, theta_d and tau_ff the loop gets + (I + Kt + Kp K^-1) G dq, and the
//! matrix-form map (`modal_online`) makes the online loop equal to the designed one.

use super::fixtures::{arm7_q_d, full, hold, lcg, rest_state, robot};
use super::*;
use crate::control::GravityCompensation;
use crate::VsaError;

/// The modal controller with `gravity` designed at rest at `q` (None where the springs
/// cannot hold the arm at this preset).
pub(super) fn modal_at(
    robot: &Robot,
    gravity: GravityCompensation,
    q: &[f64],
    preset: f64,
) -> Option<(RobotStateFeedback, CoupledLoop)> {
    let n = robot.n();
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(preset).unwrap())
        .collect();
    let config = RobotFeedbackConfig {
        structure: GainStructure::Modal,
        gravity,
        ..RobotFeedbackConfig::default()
    };
    let mut c = RobotStateFeedback::new(
        robot,
        modal_scheduler().unwrap(),
        RobotGainPolicy::Scheduled,
        config,
        &sigma,
    )
    .unwrap();
    match design_at(&mut c, &q[..n], &sigma) {
        Ok(lin) => Some((c, lin)),
        Err(VsaError::InfeasibleTorque { .. }) => None,
        Err(e) => panic!("{e}"),
    }
}

/// The measurement that motivates the map (docs/control.md, Sec. 8): the modal gains
/// designed for gravity at q_d, run with online compensation unmapped (the loop of the
/// gains the step ran before the map), give damping far below 0.6, even unstable modes.
/// With the map every case is at the target 1/sqrt(2) to 1e-6: the online loop is the
/// designed loop.
#[test]
fn online_modal_loop_is_the_designed_loop_at_random_configurations() {
    let mut rnd = lcg(5);
    for name in ["planar_2r", "arm7"] {
        let (mut cases, mut below, mut worst) = (0, 0, f64::INFINITY);
        for _ in 0..100 {
            let (qa, load, preset) = (rnd() < 0.5, 2.0 * rnd(), 0.1 + 0.9 * rnd());
            let q: Vec<f64> = (0..7).map(|_| 3.0 * rnd() - 1.5).collect();
            let r = robot(name, qa, load);
            let Some((_, lin)) = modal_at(&r, GravityCompensation::Online, &q, preset) else {
                continue;
            };
            let Some((_, at_q_d)) = modal_at(&r, GravityCompensation::Desired, &q, preset) else {
                panic!("the design at q_d exists where the online one does");
            };
            cases += 1;
            // mapped: the online loop's eigenvalues are the designed ones
            let xi = lin.damping().unwrap();
            assert!(
                (xi[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6,
                "{name} q {q:?} preset {preset} load {load}: {xi:?}"
            );
            let key = |z: &nalgebra::Complex<f64>| (z.re, z.im);
            let mut a = lin.eigenvalues().unwrap();
            let mut b = at_q_d.eigenvalues().unwrap();
            a.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
            b.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
            let scale = b.iter().fold(1.0f64, |m, z| m.max(z.norm()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).norm() < 1e-7 * scale, "{name}: {x} vs {y}");
            }
            // unmapped: the q_d design's matrices in the online loop
            let mut unmapped = at_q_d.clone();
            unmapped.online_gravity = true;
            let xi = unmapped.damping().unwrap()[0];
            if xi < 0.6 {
                below += 1;
            }
            worst = worst.min(xi);
        }
        eprintln!(
            "{name}: unmapped online modal gains below 0.6 in {below} of {cases}, worst {worst:.3}"
        );
        assert!(cases > 40, "{name}: {cases}");
        assert!(below > 0, "{name}: the map would not be needed");
    }
}

/// The motor torque of the modal step, differentiated by central differences about a
/// static equilibrium, is the motor row of its `coupled_loop()` (the matrices the eigenvalue
/// tests check), online gravity term included: the step runs the analysed law.
#[test]
fn modal_step_linearises_to_its_coupled_loop() {
    for (name, qa, load, preset) in [("planar_2r", false, 1.0, 0.4), ("arm7", true, 1.3, 0.7)] {
        let r = robot(name, qa, load);
        let n = r.n();
        let q_d: Vec<f64> = (0..n).map(|i| 0.5 - 0.17 * i as f64).collect();
        for gravity in [GravityCompensation::Online, GravityCompensation::Desired] {
            let (mut c, lin) = modal_at(&r, gravity, &q_d, preset).unwrap();
            let sigma = c.sigma().to_vec();
            // (theta, q) at rest, then (dtheta, dq) = 0: the loop's state order
            let mut x0 = rest_state(&r, &q_d, &sigma);
            x0.truncate(2 * n);
            x0.resize(4 * n, 0.0);
            let refs = hold(&q_d);
            let mut tau = |x: &[f64]| {
                let meas = RobotMeasurement {
                    t: 0.0,
                    theta: &x[..n],
                    q: &x[n..2 * n],
                    dtheta: &x[2 * n..3 * n],
                    dq: &x[3 * n..],
                    sigma: &sigma,
                };
                let mut cmd = RobotCommand::zeros(n);
                c.reset();
                c.step(&meas, &refs, &mut cmd).unwrap();
                cmd.tau_theta
            };
            // the loop's motor torque: B (A x)_motor + K (theta - q)
            let a = lin.state_matrix().unwrap();
            let h = 1e-6;
            for col in 0..4 * n {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[col] += h;
                xm[col] -= h;
                let (tp, tm) = (tau(&xp), tau(&xm));
                for row in 0..n {
                    let fd = (tp[row] - tm[row]) / (2.0 * h);
                    let mut want = lin.motor[(row, row)] * a[(2 * n + row, col)];
                    if col == row {
                        want += lin.stiffness[(row, row)];
                    } else if col == n + row {
                        want -= lin.stiffness[(row, row)];
                    }
                    let scale = lin.stiffness[(row, row)].max(1.0);
                    assert!(
                        (fd - want).abs() < 2e-5 * scale,
                        "{name} {gravity:?} d tau_{row} / d x_{col}: step {fd}, loop {want}"
                    );
                }
            }
        }
    }
}

/// With gravity on and compensated online, the modal controller brings `planar_2r` and
/// `arm7` (VS-Joints, 60 % preset, full model) to rest at q_d within 1e-6 rad after a smooth
/// 0.6 s move from q = 0 (the move of `tests/test_robot_control.py`).
#[test]
fn online_modal_controller_rests_at_q_d() {
    use crate::sim::Reference;
    for name in ["planar_2r", "arm7"] {
        let r = robot(name, false, 1.0);
        let n = r.n();
        let q_d = arm7_q_d(n);
        let q0 = vec![0.0; n];
        let (mut c, _) = modal_at(&r, GravityCompensation::Online, &q0, 0.6).unwrap();
        // the plant: the full model (4), the default of `vs.simulate`
        let r = full(&r);
        let sigma = c.sigma().to_vec();
        let mut scen = RobotScenario::hold(&q0, &sigma);
        scen.initial = rest_state(&r, &q0, &sigma);
        for i in 0..n {
            scen.references[i] = Reference::SmoothStep {
                q0: q0[i],
                q1: q_d[i],
                t0: 0.1,
                duration: 0.6,
            };
        }
        c.reset();
        let mut data = RobotData::new(&r);
        let res = simulate_robot(&r, &mut data, &mut c, &scen, &super::config(6.0)).unwrap();
        assert!(res.completed(), "{name}: {:?}", res.error);
        for (i, &qd) in q_d.iter().enumerate() {
            let q = *res.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
            assert!(
                (q - qd).abs() < 1e-6,
                "{name} joint {i}: rests at {q}, q_d = {qd}"
            );
        }
    }
}
