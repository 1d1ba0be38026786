//! Total-stiffness mode on a robot, (15)-(17) per joint with online gravity compensation:
//! the arm rests at q_d, a constant external torque deflects each joint by
//! tau_ext,i / k_tot,i (gravity compensated at the measured q), and sigma_d follows the load.

use super::config;
use super::fixtures::{
    arm7, arm7_k_tot, arm7_q_d, hold, measurement, online_feedback, rest_state, robot,
};
use super::*;
use crate::catalog;
use crate::joint::Joint;
use crate::sim::ExternalTorque;

/// The controller in total-stiffness mode and a scenario starting at the loaded rest.
fn setup(
    joint: &Joint,
    robot: &Robot,
    q_d: [f64; 2],
    k_tot: [f64; 2],
) -> (RobotStateFeedback, RobotScenario) {
    let sigma = vec![joint.element().sigma_from_fraction(0.5).unwrap(); 2];
    let ctrl = online_feedback(robot, &sigma)
        .with_total_stiffness(&k_tot, 3.0)
        .unwrap();
    let mut scen = RobotScenario::hold(&q_d, &sigma);
    scen.initial = rest_state(robot, &q_d, &sigma);
    (ctrl, scen)
}

#[test]
fn total_stiffness_mode_rests_at_q_d_and_deflects_by_k_tot() {
    let joint = catalog::vs_joint().unwrap();
    let robot = robot("planar_2r", false, 1.0);
    let q_d = [0.4, -0.6];
    let k_tot = [60.0, 35.0];
    // at rest: the arm holds q_d under gravity
    let (mut ctrl, mut scen) = setup(&joint, &robot, q_d, k_tot);
    scen.references[0] = crate::sim::Reference::SmoothStep {
        q0: q_d[0] - 0.2,
        q1: q_d[0],
        t0: 0.1,
        duration: 0.5,
    };
    scen.initial[0] -= 0.2;
    scen.initial[2] -= 0.2; // q_1 (theta_1 above): the move starts at rest, 0.2 rad back
    let mut data = RobotData::new(&robot);
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(6.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    for (i, &qd) in q_d.iter().enumerate() {
        let q = *r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
        assert!((q - qd).abs() < 1e-6, "joint {i}: rests at {q}, q_d = {qd}");
    }
    // sigma_d follows tau_d: the stiffness presets are not the fixed ones
    let fixed = joint.element().sigma_from_fraction(0.5).unwrap();
    assert!(ctrl.sigma_d().iter().all(|s| (s - fixed).abs() > 1e-6));

    // a constant torque on joint 2: Delta q_i = tau_ext,i / k_tot,i (gravity online)
    let tau_ext = 0.6;
    let (mut ctrl, mut scen) = setup(&joint, &robot, q_d, k_tot);
    scen.disturbances[1] = ExternalTorque::Constant {
        tau: tau_ext,
        t0: 0.3,
    };
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(8.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    let dq: Vec<f64> = (0..2)
        .map(|i| r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap() - q_d[i])
        .collect();
    let predicted = tau_ext / k_tot[1];
    assert!(
        (dq[1] - predicted).abs() <= 0.02 * predicted.abs(),
        "joint 2: {} vs {predicted}",
        dq[1]
    );
    assert!(
        dq[0].abs() <= 0.02 * predicted.abs(),
        "joint 1 moved {}",
        dq[0]
    );
}

#[test]
fn total_stiffness_inputs_are_checked() {
    let joint = catalog::qa_joint().unwrap();
    let robot = robot("planar_2r", true, 1.0);
    let sigma = vec![joint.element().sigma_stiffest(); 2];
    let make = |structure| {
        RobotStateFeedback::new(
            &robot,
            joint_scheduler().unwrap(),
            RobotGainPolicy::Scheduled,
            RobotFeedbackConfig {
                structure,
                ..RobotFeedbackConfig::default()
            },
            &sigma,
        )
        .unwrap()
    };
    let d = GainStructure::Decentralised;
    assert!(make(d).with_total_stiffness(&[50.0], 3.0).is_err());
    assert!(make(d).with_total_stiffness(&[50.0, 0.0], 3.0).is_err());
    assert!(make(d)
        .with_total_stiffness(&[50.0, f64::NAN], 3.0)
        .is_err());
    assert!(make(d).with_total_stiffness(&[50.0, 40.0], 1.0).is_err());
    // the modal design ties each mode (modal_total_stiffness_tests)
    assert!(make(GainStructure::Modal)
        .with_total_stiffness(&[50.0, 40.0], 3.0)
        .is_ok());
    assert!(make(d).with_total_stiffness(&[50.0, 40.0], 3.0).is_ok());
}

/// arm7 with VS-Joints in total-stiffness mode, gravity online, at q_d = (0.3 .. -0.2),
/// k_tot = (80 .. 40) N m/rad (as `tests/test_robot_control.py`), and its rest point:
/// x = (theta, q, sigma, 0, 0, 0) with sigma = sigma_d(g(q_d)).
pub(super) fn arm7_rest() -> (Robot, RobotStateFeedback, Vec<f64>, Vec<f64>, Vec<f64>) {
    let robot = arm7();
    let n = robot.n();
    let q_d = arm7_q_d(n);
    let k_tot = arm7_k_tot(n);
    let mut sigma = vec![robot.transmissions()[0].joint().element().sigma_stiffest(); n];
    let mut ctrl = online_feedback(&robot, &sigma)
        .with_total_stiffness(&k_tot, 3.0)
        .unwrap();
    let reference = hold(&q_d);
    let mut x = vec![];
    let mut cmd = RobotCommand::zeros(n);
    // sigma_d depends on tau_d = g(q_d) only: two passes reach the fixed point
    for _ in 0..2 {
        x = rest_state(&robot, &q_d, &sigma);
        ctrl.reset();
        ctrl.step(&measurement(&x, n, 0.0), &reference, &mut cmd)
            .unwrap();
        sigma = cmd.sigma_d.clone();
    }
    (robot, ctrl, x, q_d, k_tot)
}

/// The linearised coupled loop at arm7's rest, with the online gravity term: every
/// eigenvalue is stable; each joint alone (M, dg/dq diagonal) has exactly the target
/// damping 1/sqrt(2) (the online-gravity gain map is exact); the coupling left by the
/// decentralised design costs damping down to ~0.21 (a 0.52 Hz shoulder-elbow mode; before
/// the map 0.099 at 0.68 Hz, docs/control.md Sec. 8).
#[test]
fn arm7_online_total_stiffness_loop_is_stable_and_each_joint_at_target_damping() {
    let (_, mut ctrl, x, q_d, _) = arm7_rest();
    let sigma = x[14..21].to_vec();
    let lin = design_at(&mut ctrl, &q_d, &sigma).unwrap();
    assert!(lin.online_gravity);
    let ev = lin.eigenvalues().unwrap();
    assert!(ev.iter().all(|z| z.re < 0.0), "{ev:?}");
    let xi = lin.damping().unwrap();
    assert!(xi[0] >= 0.2, "min damping {}", xi[0]);
    let mut alone = lin.clone();
    alone.mass = Matrix::from_diagonal(&lin.mass.diagonal());
    alone.dg_dq = Matrix::from_diagonal(&lin.dg_dq.diagonal());
    // Each joint's quartic is (s^2 + sqrt2 w1 s + w1^2)(s^2 + sqrt2 w2 s + w2^2), i.e.
    // c2 = c3^2 / 2 and c1 = c3 sqrt(c0) with real w1, w2: checked on the coefficients, as
    // the wrist's design is a double pole pair, whose eigenvalues (and so their damping)
    // are accurate only to ~sqrt(rounding).
    let a = alone.state_matrix().unwrap();
    let n = lin.mass.nrows();
    for i in 0..n {
        let idx = [i, n + i, 2 * n + i, 3 * n + i];
        let block = Matrix::from_fn(4, 4, |r, c| a[(idx[r], idx[c])]);
        let [c0, c1, c2, c3] = characteristic_quartic(&block);
        assert!(
            (c2 - c3 * c3 / 2.0).abs() <= 1e-9 * c2,
            "joint {i}: {c3} {c2}"
        );
        assert!(
            (c1 - c3 * c0.sqrt()).abs() <= 1e-9 * c1,
            "joint {i}: {c3} {c1} {c0}"
        );
        let (u, v) = (c3 / std::f64::consts::SQRT_2, c0.sqrt());
        assert!(u * u >= 4.0 * v * (1.0 - 1e-9), "joint {i}: complex w");
    }
    // without the map (the design on g at q_d taken as is) the same loop is less damped
    let mut no_online = lin.clone();
    no_online.online_gravity = false;
    assert!(no_online.damping().unwrap()[0] > 0.0);
}

/// The monic characteristic polynomial `[c0, c1, c2, c3]` of a 4 x 4 matrix
/// (Faddeev-LeVerrier).
fn characteristic_quartic(a: &Matrix) -> [f64; 4] {
    let id = Matrix::identity(4, 4);
    let (mut m, mut c) = (Matrix::zeros(4, 4), [0.0; 5]);
    c[4] = 1.0;
    for k in 1..=4 {
        m = a * &m + &id * c[5 - k];
        c[4 - k] = -(a * &m).trace() / k as f64;
    }
    [c[0], c[1], c[2], c[3]]
}

/// arm7 in total-stiffness mode with online gravity comes to rest at q_d within 1e-6 rad
/// from a 0.01 rad shoulder offset (20 s: the slowest mode decays as exp(-0.53 t)), and a
/// constant elbow torque deflects it by K_tot^-1 tau_ext (online gravity: no dg/dq).
#[test]
fn arm7_online_total_stiffness_rests_at_q_d_and_deflects_by_k_tot() {
    let (robot, mut ctrl, x, q_d, k_tot) = arm7_rest();
    let n = 7;
    let sigma = x[14..21].to_vec();
    let mut scen = RobotScenario::hold(&q_d, &sigma);
    scen.initial = x.clone();
    scen.initial[1] -= 0.01;
    scen.initial[n + 1] -= 0.01;
    let mut data = RobotData::new(&robot);
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(20.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    for (i, &qd) in q_d.iter().enumerate() {
        let q = *r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
        assert!((q - qd).abs() < 1e-6, "joint {i}: rests at {q}, q_d = {qd}");
    }
    let tau_ext = 1.5;
    let mut scen = RobotScenario::hold(&q_d, &sigma);
    scen.initial = x;
    scen.disturbances[3] = ExternalTorque::Constant {
        tau: tau_ext,
        t0: 0.1,
    };
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(12.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    let predicted = tau_ext / k_tot[3];
    for (i, &qd) in q_d.iter().enumerate() {
        let dq = r.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap() - qd;
        let want = if i == 3 { predicted } else { 0.0 };
        assert!(
            (dq - want).abs() <= 0.02 * predicted,
            "joint {i}: deflection {dq} vs {want}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// The online-gravity gain map is exact: for any one-joint plant and gains, the loop
    /// with online gravity compensation under the mapped gains has the eigenvalues of the
    /// loop with gravity at q_d under the original gains, and the static stiffness of the
    /// online loop kp K / (kp + (1 + kt) K) is k_tot when the gains were tied (16) to
    /// k_tot - gamma.
    #[test]
    fn online_gravity_gain_map_keeps_the_closed_loop(
        jt in 0.05f64..2.0, jq in 0.05f64..5.0, k in 20.0f64..500.0,
        gamma_frac in -0.4f64..0.4, kp in 0.0f64..500.0, kd in 0.0f64..30.0,
        kt in -0.9f64..5.0, ks in 0.0f64..0.2,
    ) {
        use crate::control::design::stiffness_link;
        let gamma = gamma_frac * k;
        let one = |v: f64| Matrix::from_element(1, 1, v);
        let designed = crate::Gains { kp, kd, kt, ks };
        let mapped = crate::control::robot::state_feedback::online_gravity_gains(&designed, k, gamma);
        let at = |g: &crate::Gains, online: bool| CoupledLoop {
            mass: one(jq), motor: one(jt), stiffness: one(k), dg_dq: one(gamma),
            kp: one(g.kp), kd: one(g.kd), kt: one(g.kt), ks: one(g.ks),
            online_gravity: online,
        };
        let mut a = at(&designed, false).eigenvalues().unwrap();
        let mut b = at(&mapped, true).eigenvalues().unwrap();
        let key = |z: &nalgebra::Complex<f64>| (z.re, z.im);
        a.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        b.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        let scale = a.iter().fold(1.0f64, |m, z| m.max(z.norm()));
        for (x, y) in a.iter().zip(&b) {
            proptest::prop_assert!((x - y).norm() <= 1e-7 * scale, "{x} vs {y}");
        }
        // tied to k_tot - gamma, the online loop's static stiffness is k_tot
        let k_tot = 0.3 * k;
        let kp_tied = stiffness_link(k, k_tot - gamma) * (1.0 + kt);
        let tied = crate::control::robot::state_feedback::online_gravity_gains(
            &crate::Gains { kp: kp_tied, ..designed }, k, gamma);
        let stat = tied.kp * k / (tied.kp + (1.0 + tied.kt) * k);
        proptest::prop_assert!((stat - k_tot).abs() <= 1e-9 * k_tot, "{stat} vs {k_tot}");
    }
}
