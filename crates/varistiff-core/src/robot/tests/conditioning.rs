//! Issue 11's properties of the robot under bad numbers: for arbitrary configurations, an
//! ill-conditioned or near-singular M (links whose masses and inertias span many orders of
//! magnitude, or are all scaled down or up) and near-zero joint stiffness, the robot
//! controllers (decentralised and modal (12)) and the robot dynamics return either a typed
//! error or finite values, never NaN and never a panic, with the scheduled gains inside
//! the scheduler's bounds and the command inside the motor limits.

use proptest::prelude::*;

use super::*;
use crate::catalog;
use crate::controller::ReferenceSample;
use crate::dynamics::{ModelKind, PlantParams};
use crate::elastic::{ElasticElement, LinearSpring};
use crate::error::VsaError;
use crate::joint::Joint;
use crate::rigid::{crba, rnea, RigidBodyModel};
use crate::robot::dynamics::{derivative, set_inputs};

/// One link of a serial chain: mass (kg), inertia about its centre of mass (kg m^2, the
/// same about every axis), axis about y (true) or x.
#[derive(Clone, Copy, Debug)]
struct Link {
    mass: f64,
    inertia: f64,
    about_y: bool,
}

/// A serial chain of `links`, 0.3 m apart, each centre of mass 0.15 m down its link.
fn chain_urdf(links: &[Link]) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for (k, l) in links.iter().enumerate() {
        let i = k + 1;
        let axis = if l.about_y { "0 1 0" } else { "1 0 0" };
        let z = if i == 1 { 0.0 } else { -0.3 };
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 -0.15\"/><mass value=\"{m:e}\"/>\
             <inertia ixx=\"{c:e}\" ixy=\"0\" ixz=\"0\" iyy=\"{c:e}\" iyz=\"0\" izz=\"{c:e}\"/>\
             </inertial></link><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{k}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 {z}\"/><axis xyz=\"{axis}\"/></joint>",
            m = l.mass,
            c = l.inertia,
        );
    }
    s + "</robot>"
}

/// The joints of the tests: the VS-Joint, or a series elastic joint with a spring of
/// stiffness `k` (N m/rad; near zero for the near-zero-stiffness cases) and 3 rad travel.
fn joint(soft_k: Option<f64>) -> Joint {
    let vs = catalog::vs_joint().unwrap();
    match soft_k {
        None => vs,
        Some(k) => Joint::new(
            ElasticElement::Linear(LinearSpring::new(k, 3.0).unwrap()),
            *vs.inertias(),
            vs.tau_theta_max(),
        )
        .unwrap(),
    }
}

fn robot(links: &[Link], soft_k: Option<f64>, model: ModelKind) -> Robot {
    let rigid = RigidBodyModel::from_urdf_str(&chain_urdf(links)).unwrap();
    let joints = vec![joint(soft_k); links.len()];
    Robot::new(rigid, joints, PlantParams::new(model)).unwrap()
}

/// Links with masses 10^[-9, 2] kg and inertias 10^[-14, 0] kg m^2 (M ill-conditioned to
/// near-singular: condition numbers up to ~1e12), one to four of them.
fn links() -> impl Strategy<Value = Vec<Link>> {
    prop::collection::vec(
        (-9.0f64..2.0, -14.0f64..0.0, any::<bool>()).prop_map(|(m, i, y)| Link {
            mass: 10f64.powf(m),
            inertia: 10f64.powf(i),
            about_y: y,
        }),
        1..=4,
    )
}

/// The same arm (three links, all about y) with every mass and inertia scaled by
/// 10^[-8, 4].
fn scaled_links() -> impl Strategy<Value = Vec<Link>> {
    (-8.0f64..4.0).prop_map(|e| {
        let s = 10f64.powf(e);
        [(2.0, 0.03), (1.2, 0.012), (0.5, 0.002)]
            .iter()
            .map(|&(m, i)| Link {
                mass: m * s,
                inertia: i * s,
                about_y: true,
            })
            .collect()
    })
}

/// A measurement and a reference for `n` joints from the unit-interval draws `u` (at
/// least 8 n values): q, q_d in (-pi, pi), velocities in (-5, 5) rad/s, deflections
/// within 90 % of the travel, sigma at the preset.
fn inputs(robot: &Robot, sigma: &[f64], u: &[f64]) -> (Vec<f64>, Vec<ReferenceSample>) {
    let n = robot.n();
    let sym = |x: f64, a: f64| a * (2.0 * x - 1.0);
    let mut state = vec![0.0; 5 * n];
    let mut refs = vec![ReferenceSample::default(); n];
    for i in 0..n {
        let u = &u[8 * i..8 * i + 8];
        let el = robot.transmissions()[i].joint().element();
        let q = sym(u[0], 3.1);
        let phi = sym(u[1], 0.9 * el.phi_max(sigma[i]));
        state[i] = q + phi; // theta
        state[n + i] = sym(u[2], 5.0); // dtheta
        state[2 * n + i] = q;
        state[3 * n + i] = sym(u[3], 5.0); // dq
        state[4 * n + i] = sigma[i];
        refs[i] = ReferenceSample {
            q: sym(u[4], 3.1),
            dq: sym(u[5], 2.0),
            ddq: sym(u[6], 10.0),
            d3q: sym(u[7], 50.0),
            d4q: 0.0,
        };
    }
    (state, refs)
}

/// Runs `steps` control steps of `ctrl` and checks every outcome: a typed error, or a
/// finite command inside the limits with the gains inside `bounds`.
fn check_controller(
    robot: &Robot,
    ctrl: &mut RobotStateFeedback,
    state: &[f64],
    refs: &[ReferenceSample],
    bounds: &crate::control::GainBounds,
) -> std::result::Result<bool, TestCaseError> {
    let n = robot.n();
    let meas = RobotMeasurement {
        t: 0.0,
        theta: &state[..n],
        dtheta: &state[n..2 * n],
        q: &state[2 * n..3 * n],
        dq: &state[3 * n..4 * n],
        sigma: &state[4 * n..5 * n],
    };
    let mut cmd = RobotCommand::zeros(n);
    let mut ok = false;
    for _ in 0..3 {
        match ctrl.step(&meas, refs, &mut cmd) {
            Ok(()) => {
                ok = true;
                for i in 0..n {
                    let joint = robot.transmissions()[i].joint();
                    let tmax = joint.tau_theta_max();
                    let t = cmd.tau_theta[i];
                    prop_assert!(t.is_finite() && t.abs() <= tmax, "tau_theta[{i}] = {t}");
                    prop_assert!(cmd.theta_d[i].is_finite() && cmd.tau_d[i].is_finite());
                    let (lo, hi) = joint.element().sigma_range();
                    let s = cmd.sigma_d[i];
                    prop_assert!((lo..=hi).contains(&s), "sigma_d[{i}] = {s}");
                }
                let (lo, hi) = (bounds.min(), bounds.max());
                for g in ctrl.gains() {
                    for (v, a, b) in [
                        (g.kp, lo.kp, hi.kp),
                        (g.kd, lo.kd, hi.kd),
                        (g.kt, lo.kt, hi.kt),
                        (g.ks, lo.ks, hi.ks),
                    ] {
                        prop_assert!(
                            v.is_finite() && a <= v && v <= b,
                            "gain {v} outside [{a}, {b}]: {g:?}"
                        );
                    }
                }
            }
            // A typed error: it names what failed (its message is built without panicking).
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
    Ok(ok)
}

fn controllers(
    robot: &Robot,
    sigma: &[f64],
) -> Vec<(RobotStateFeedback, crate::control::GainBounds)> {
    let make = |structure| {
        let scheduler = match structure {
            GainStructure::Modal => modal_scheduler().unwrap(),
            GainStructure::Decentralised => joint_scheduler().unwrap(),
        };
        let bounds = *scheduler.bounds();
        let config = RobotFeedbackConfig {
            structure,
            ..RobotFeedbackConfig::default()
        };
        let c =
            RobotStateFeedback::new(robot, scheduler, RobotGainPolicy::Scheduled, config, sigma)
                .unwrap();
        (c, bounds)
    };
    vec![
        make(GainStructure::Decentralised),
        make(GainStructure::Modal),
    ]
}

/// The derivative at `y` (6 n + 2) under the inputs: typed error, or finite and solving the
/// link equation (M + diag(armature)) ddq + h = tau_link (RNEA residual).
fn check_derivative(
    robot: &Robot,
    y: &[f64],
    tau: &[f64],
) -> std::result::Result<bool, TestCaseError> {
    let n = robot.n();
    let mut data = RobotData::new(robot);
    let sigma_d = &y[2 * n..3 * n];
    set_inputs(&mut data, tau, sigma_d, &vec![0.0; n]).unwrap();
    let mut out = vec![0.0; robot.state_len()];
    match derivative(robot, &mut data, y, &mut out) {
        Err(e) => {
            prop_assert!(
                matches!(e, VsaError::NonFinite { .. }),
                "unexpected error {e}"
            );
            Ok(false)
        }
        Ok(()) => {
            prop_assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
            let (q, dq, ddq) = (&y[n..2 * n], &y[4 * n..5 * n], &out[4 * n..5 * n]);
            let mut rd = crate::rigid::RigidBodyData::new(robot.rigid());
            let mut h = vec![0.0; n];
            rnea(robot.rigid(), &mut rd, q, dq, ddq, &mut h).unwrap();
            let mut m = vec![0.0; n * n];
            crba(robot.rigid(), &mut rd, q, &mut m).unwrap();
            // the bias forces (Coriolis, gravity) h(q, dq, 0) cancel too
            let mut bias = vec![0.0; n];
            rnea(robot.rigid(), &mut rd, q, dq, &vec![0.0; n], &mut bias).unwrap();
            for i in 0..n {
                let lhs = h[i] + data.armature[i] * ddq[i];
                // the scale of the terms that cancel: |M_i.| |ddq|, the bias and the forces
                let mddq: f64 = (0..n).map(|j| (m[i * n + j] * ddq[j]).abs()).sum();
                let scale = mddq
                    + bias[i].abs()
                    + data.tau_link[i].abs()
                    + (data.armature[i] * ddq[i]).abs();
                let res = (lhs - data.tau_link[i]).abs();
                prop_assert!(
                    res <= 1e-8 * scale.max(1e-300),
                    "joint {i}: residual {res:e} of scale {scale:e}"
                );
            }
            Ok(true)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Ill-conditioned and near-singular M (masses and inertias over many decades), VS-Joints
    /// anywhere in their preset range: typed errors or finite commands with gains in bounds.
    #[test]
    fn controllers_on_ill_conditioned_mass_matrices(
        links in links(),
        preset in 0.0f64..=1.0,
        u in prop::collection::vec(0.0f64..1.0, 32),
    ) {
        let r = robot(&links, None, ModelKind::Full);
        let (lo, hi) = r.transmissions()[0].joint().element().sigma_range();
        let sigma = vec![lo + preset * (hi - lo); r.n()];
        let (state, refs) = inputs(&r, &sigma, &u);
        for (mut c, bounds) in controllers(&r, &sigma) {
            check_controller(&r, &mut c, &state, &refs, &bounds)?;
        }
    }

    /// The same arm with every mass and inertia scaled by 1e-8 to 1e4.
    #[test]
    fn controllers_on_scaled_masses(
        links in scaled_links(),
        preset in 0.0f64..=1.0,
        u in prop::collection::vec(0.0f64..1.0, 24),
    ) {
        let r = robot(&links, None, ModelKind::Reduced);
        let (lo, hi) = r.transmissions()[0].joint().element().sigma_range();
        let sigma = vec![lo + preset * (hi - lo); r.n()];
        let (state, refs) = inputs(&r, &sigma, &u);
        for (mut c, bounds) in controllers(&r, &sigma) {
            check_controller(&r, &mut c, &state, &refs, &bounds)?;
        }
    }

    /// Near-zero joint stiffness (linear springs of 1e-9 to 1 N m/rad) on arbitrary arms.
    #[test]
    fn controllers_with_near_zero_stiffness(
        links in links(),
        log_k in -9.0f64..0.0,
        u in prop::collection::vec(0.0f64..1.0, 32),
    ) {
        let r = robot(&links, Some(10f64.powf(log_k)), ModelKind::Full);
        let sigma = vec![0.0; r.n()];
        let (state, refs) = inputs(&r, &sigma, &u);
        for (mut c, bounds) in controllers(&r, &sigma) {
            check_controller(&r, &mut c, &state, &refs, &bounds)?;
        }
    }

    /// The dynamics on the same robots, stiff or near-zero-stiffness joints, full and
    /// reduced models, arbitrary states and motor torques: finite derivatives that solve
    /// the link equation, or a typed non-finite error.
    #[test]
    fn dynamics_on_ill_conditioned_robots(
        links in links(),
        soft in prop::option::of(-9.0f64..0.0),
        full in any::<bool>(),
        preset in 0.0f64..=1.0,
        u in prop::collection::vec(0.0f64..1.0, 32),
        tau in prop::collection::vec(-100.0f64..100.0, 4),
    ) {
        let model = if full { ModelKind::Full } else { ModelKind::Reduced };
        let r = robot(&links, soft.map(|e| 10f64.powf(e)), model);
        let n = r.n();
        let (lo, hi) = r.transmissions()[0].joint().element().sigma_range();
        let sigma = vec![lo + preset * (hi - lo); n];
        let (s, _) = inputs(&r, &sigma, &u);
        // [theta, q, sigma, dtheta, dq, dsigma, E_diss, W_in]
        let mut y = vec![0.0; r.state_len()];
        y[..n].copy_from_slice(&s[..n]);
        y[n..2 * n].copy_from_slice(&s[2 * n..3 * n]);
        y[2 * n..3 * n].copy_from_slice(&s[4 * n..5 * n]);
        y[3 * n..4 * n].copy_from_slice(&s[n..2 * n]);
        y[4 * n..5 * n].copy_from_slice(&s[3 * n..4 * n]);
        check_derivative(&r, &y, &tau[..n])?;
    }
}

/// The properties above are not vacuous: a near-singular arm (a last link of 1e-8 kg and
/// 1e-14 kg m^2, M's condition number above 1e9) and an arm of near-zero stiffness get
/// finite commands from both controllers at rest, and finite dynamics.
#[test]
fn near_singular_and_soft_arms_are_handled_at_rest() {
    let heavy = |y| Link {
        mass: 2.0,
        inertia: 0.03,
        about_y: y,
    };
    let tiny = Link {
        mass: 1e-8,
        inertia: 1e-14,
        about_y: true,
    };
    let links = [heavy(true), heavy(false), tiny];
    for soft in [None, Some(1e-6)] {
        let r = robot(&links, soft, ModelKind::Full);
        let n = r.n();
        let mut m = vec![0.0; n * n];
        let mut rd = crate::rigid::RigidBodyData::new(r.rigid());
        crba(r.rigid(), &mut rd, &[0.0; 3], &mut m).unwrap();
        let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
        let sv = mm.singular_values();
        assert!(
            sv.max() / sv.min() > 1e9,
            "cond(M) = {}",
            sv.max() / sv.min()
        );
        let sigma = vec![r.transmissions()[0].joint().element().sigma_range().0; n];
        // at rest, hanging: theta = q = 0 and q_d = 0 (no gravity torque at the joints)
        let mut state = vec![0.0; 5 * n];
        state[4 * n..].copy_from_slice(&sigma);
        let refs = vec![ReferenceSample::default(); n];
        for (mut c, bounds) in controllers(&r, &sigma) {
            let ok = check_controller(&r, &mut c, &state, &refs, &bounds).unwrap();
            assert!(ok, "soft = {soft:?}: the controller failed at rest");
        }
        let mut y = vec![0.0; r.state_len()];
        y[2 * n..3 * n].copy_from_slice(&sigma);
        assert!(check_derivative(&r, &y, &[0.0; 3]).unwrap());
    }
}
