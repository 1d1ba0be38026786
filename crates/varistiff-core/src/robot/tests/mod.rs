//! Physics tests of the robot: the one-link robot is the single joint, energy is
//! conserved without losses and accounted for with them.

mod conditioning;
mod fixtures;
mod linearisation;
mod long_run;
mod modal_bounds;
mod modal_online;
mod modal_total_stiffness;
mod sampled;
mod stream;
mod total_stiffness;

use super::*;
use crate::catalog;
use crate::control::{Gravity as PdGravity, MotorPd};
use crate::dynamics::{Dissipation, Gravity, ModelKind, Plant, PlantParams, State};
use crate::joint::Joint;
use crate::rigid::RigidBodyModel;
use crate::robot::{joint_scheduler, RobotFeedbackConfig, RobotGainPolicy, RobotStateFeedback};
use crate::sim::{simulate, ExternalTorque, OpenLoop, PulseShape, Reference, Scenario, SimConfig};

/// One link about y, centre of mass `l` below the axis at q = 0, inertia `j_q` about the
/// axis: the single joint's pendulum V = m g l (1 - cos q).
pub(crate) fn one_link_urdf(m: f64, l: f64, j_q: f64) -> String {
    let i_c = j_q - m * l * l;
    format!(
        r#"<robot name="one_link">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 {z}" rpy="0 0 0"/><mass value="{m}"/>
      <inertia ixx="{i_c}" ixy="0" ixz="0" iyy="{i_c}" iyz="0" izz="{i_c}"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
</robot>"#,
        z = -l
    )
}

/// Two links in the x-z plane (axes along y), gravity on.
pub(crate) fn two_link_urdf() -> String {
    r#"<robot name="two_link">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0"/><mass value="1.2"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.012"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="elbow" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/></joint>
</robot>"#
        .to_string()
}

pub(super) fn config(duration: f64) -> SimConfig {
    SimConfig::with_duration(duration)
}

/// The single joint and the one-link robot with the same joint, gravity and scenario.
pub(super) fn pair(model: ModelKind, joint: &Joint, m: f64, l: f64) -> (Plant, Robot) {
    let j_q = joint.inertias().j_q;
    let params = PlantParams {
        dissipation: Dissipation {
            d_phi: 0.02,
            ..Dissipation::default()
        },
        ..PlantParams::new(model)
    };
    let plant = Plant::new(
        joint.clone(),
        PlantParams {
            gravity: Gravity::pendulum(m, l, 9.81).unwrap(),
            ..params
        },
    )
    .unwrap();
    let rigid = RigidBodyModel::from_urdf_str(&one_link_urdf(m, l, j_q))
        .unwrap()
        .with_gravity([0.0, 0.0, -9.81]);
    let robot = Robot::new(rigid, vec![joint.clone()], params).unwrap();
    (plant, robot)
}

pub(super) fn assert_close(name: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{name}: lengths");
    let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{name}[{k}]: {x} vs {y} (diff {})",
            (x - y).abs()
        );
    }
}

#[test]
fn one_link_robot_is_the_single_joint() {
    for (name, joint) in [
        ("vs_joint", catalog::vs_joint().unwrap()),
        ("qa_joint", catalog::qa_joint().unwrap()),
    ] {
        for model in [ModelKind::Reduced, ModelKind::Full] {
            let (plant, robot) = pair(model, &joint, 1.5, 0.25);
            let el = joint.element();
            let sigma = el.sigma_from_fraction(0.4).unwrap();
            let reference = Reference::SmoothStep {
                q0: 0.0,
                q1: 0.4,
                t0: 0.1,
                duration: 0.3,
            };
            let pulse = ExternalTorque::Pulse {
                amplitude: 3.0,
                t0: 0.6,
                duration: 0.02,
                shape: PulseShape::Smooth,
            };
            let scen = Scenario {
                initial: State::at_rest(0.02, 0.0, sigma),
                reference,
                disturbance: pulse,
            };
            let (kp, kd) = (800.0, 20.0);
            let mut pd = MotorPd::new(
                joint.clone(),
                PdGravity::new(1.5 * 9.81 * 0.25).unwrap(),
                kp,
                kd,
                sigma,
            )
            .unwrap();
            let single = simulate(&plant, &mut pd, &scen, &config(1.0)).unwrap();
            assert!(single.completed());

            let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
            rscen.initial[0] = 0.02;
            rscen.references[0] = reference;
            rscen.disturbances[0] = pulse;
            let mut data = RobotData::new(&robot);
            let mut rpd = RobotMotorPd::new(&robot, &[kp], &[kd], &[sigma]).unwrap();
            let multi = simulate_robot(&robot, &mut data, &mut rpd, &rscen, &config(1.0)).unwrap();
            assert!(multi.completed(), "{:?}", multi.error);
            let tag = format!("{name} {model:?}");
            for (s, r) in [
                ("theta", "theta_1"),
                ("q", "q_1"),
                ("tau", "tau_1"),
                ("k_phi", "k_phi_1"),
                ("tau_m", "tau_m_1"),
                ("E_kin", "E_kin"),
                ("E_pot", "E_pot"),
                ("E_diss", "E_diss"),
                ("W_in", "W_in"),
            ] {
                assert_close(
                    &format!("{tag} {s}"),
                    single.signal(s).unwrap(),
                    multi.signal(r).unwrap(),
                    1e-12,
                );
            }
        }
    }
}

#[test]
fn open_loop_one_link_matches_single_joint_open_loop() {
    let joint = catalog::vs_joint().unwrap();
    let (plant, robot) = pair(ModelKind::Full, &joint, 2.0, 0.3);
    let sigma = joint.element().sigma_stiffest();
    let scen = Scenario {
        initial: State::at_rest(0.05, 0.0, sigma),
        ..Scenario::hold(0.0, sigma)
    };
    let mut ol = OpenLoop::new(0.0, sigma).unwrap();
    let single = simulate(&plant, &mut ol, &scen, &config(0.5)).unwrap();
    let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
    rscen.initial[0] = 0.05;
    let mut data = RobotData::new(&robot);
    let mut rol = RobotOpenLoop::new(&robot, &[sigma]).unwrap();
    let multi = simulate_robot(&robot, &mut data, &mut rol, &rscen, &config(0.5)).unwrap();
    assert_close(
        "q",
        single.signal("q").unwrap(),
        multi.signal("q_1").unwrap(),
        1e-12,
    );
    assert_close(
        "theta",
        single.signal("theta").unwrap(),
        multi.signal("theta_1").unwrap(),
        1e-12,
    );
}

pub(super) fn two_link_robot(model: ModelKind, dissipation: Dissipation) -> Robot {
    let rigid = RigidBodyModel::from_urdf_str(&two_link_urdf()).unwrap();
    let params = PlantParams {
        dissipation,
        ..PlantParams::new(model)
    };
    Robot::new(
        rigid,
        vec![catalog::vs_joint().unwrap(), catalog::qa_joint().unwrap()],
        params,
    )
    .unwrap()
}

/// The adjusters at half range and the free-motion start of a two-link arm: deflected
/// springs and moving links, so energy flows between springs, links and motors.
fn free_motion_start(robot: &Robot) -> (Vec<f64>, RobotScenario) {
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(0.5).unwrap())
        .collect();
    let mut scen = RobotScenario::hold(&[0.3, -0.4], &sigma);
    scen.initial[0] = 0.33;
    scen.initial[1] = -0.43;
    scen.initial[4 * 2] = 1.0;
    (sigma, scen)
}

fn free_motion(robot: &Robot, duration: f64) -> RobotResult {
    let (sigma, scen) = free_motion_start(robot);
    let mut data = RobotData::new(robot);
    let mut ol = RobotOpenLoop::new(robot, &sigma).unwrap();
    let r = simulate_robot(robot, &mut data, &mut ol, &scen, &config(duration)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    r
}

#[test]
fn lossless_two_link_conserves_energy() {
    for model in [ModelKind::Reduced, ModelKind::Full] {
        let robot = two_link_robot(model, Dissipation::default());
        let r = free_motion(&robot, 2.0);
        let kin = r.signal("E_kin").unwrap();
        let pot = r.signal("E_pot").unwrap();
        let e0 = kin[0] + pot[0];
        let scale = kin.iter().chain(pot).fold(0.0f64, |m, v| m.max(v.abs()));
        let drift = kin
            .iter()
            .zip(pot)
            .map(|(k, p)| (k + p - e0).abs())
            .fold(0.0, f64::max);
        assert!(
            drift <= 1e-6 * scale,
            "{model:?}: drift {drift}, scale {scale}"
        );
        // the motion is real: energy moves between kinetic and potential
        let k_range = kin.iter().cloned().fold(f64::MIN, f64::max)
            - kin.iter().cloned().fold(f64::MAX, f64::min);
        assert!(k_range > 1e-3 * scale, "{model:?}: no motion");
    }
}

#[test]
fn dissipated_energy_accounts_for_the_loss() {
    let diss = Dissipation {
        d_phi: 0.05,
        b_theta: 0.01,
        b_q: 0.02,
        ..Dissipation::default()
    };
    let robot = two_link_robot(ModelKind::Full, diss);
    let r = free_motion(&robot, 2.0);
    let (kin, pot, ed, w) = (
        r.signal("E_kin").unwrap(),
        r.signal("E_pot").unwrap(),
        r.signal("E_diss").unwrap(),
        r.signal("W_in").unwrap(),
    );
    let last = kin.len() - 1;
    assert!(ed[last] > 1e-3, "something is dissipated: {}", ed[last]);
    let balance = |k: usize| kin[k] + pot[k] + ed[k] - w[k];
    let scale = kin[0] + pot[0];
    for k in 0..=last {
        assert!((balance(k) - balance(0)).abs() <= 1e-6 * scale.abs().max(1.0));
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    let rigid = RigidBodyModel::from_urdf_str(&two_link_urdf()).unwrap();
    let one = vec![catalog::vs_joint().unwrap()];
    assert!(Robot::new(rigid.clone(), one, PlantParams::new(ModelKind::Reduced)).is_err());
    let with_gravity = PlantParams {
        gravity: Gravity::pendulum(1.0, 1.0, 9.81).unwrap(),
        ..PlantParams::new(ModelKind::Reduced)
    };
    let two = vec![catalog::vs_joint().unwrap(), catalog::qa_joint().unwrap()];
    assert!(Robot::new(rigid, two, with_gravity).is_err());
    let robot = two_link_robot(ModelKind::Reduced, Dissipation::default());
    let mut data = RobotData::new(&robot);
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_stiffest())
        .collect();
    assert!(
        RobotOpenLoop::new(&robot, &sigma[..1]).is_err(),
        "one preset per joint"
    );
    assert!(RobotMotorPd::new(&robot, &[1.0], &[1.0, 1.0], &sigma).is_err());
    assert!(RobotMotorPd::new(&robot, &[-1.0, 1.0], &[1.0, 1.0], &sigma).is_err());
    let mut ol = RobotOpenLoop::new(&robot, &sigma).unwrap();
    let good = RobotScenario::hold(&[0.0, 0.0], &sigma);
    assert!(simulate_robot(&robot, &mut data, &mut ol, &good, &config(0.01)).is_ok());
    let mut scen = good.clone();
    scen.initial[1] = f64::NAN;
    assert!(simulate_robot(&robot, &mut data, &mut ol, &scen, &config(0.01)).is_err());
    let mut scen = good.clone();
    scen.references.pop();
    assert!(simulate_robot(&robot, &mut data, &mut ol, &scen, &config(0.01)).is_err());
    let y = vec![0.0; 3];
    let mut out = vec![0.0; 3];
    assert!(dynamics::derivative(&robot, &mut data, &y, &mut out).is_err());
}

/// The one-link decentralised controller is the single joint's (12): equal to the O(eps^2)
/// of its central differences of tau_d along the reference (max difference ~1e-9 rad).
#[test]
fn decentralised_state_feedback_on_one_link_is_the_single_joint_controller() {
    use crate::control::{
        ControllerConfig, GainBounds, GainScheduler, Gravity as CtrlGravity, PoleTargets,
        StateFeedbackController,
    };
    for (name, joint) in [
        ("vs_joint", catalog::vs_joint().unwrap()),
        ("qa_joint", catalog::qa_joint().unwrap()),
    ] {
        let (m, l) = (1.5, 0.25);
        let (plant, robot) = pair(ModelKind::Reduced, &joint, m, l);
        let sigma = joint.element().sigma_from_fraction(0.3).unwrap();
        let scheduler =
            GainScheduler::new(GainBounds::default(), PoleTargets::default(), 40).unwrap();
        let reference = Reference::SmoothStep {
            q0: 0.0,
            q1: 0.4,
            t0: 0.1,
            duration: 0.4,
        };
        let scen = Scenario {
            initial: State::at_rest(0.0, 0.0, sigma),
            reference,
            disturbance: ExternalTorque::None,
        };
        let mut single_ctrl = StateFeedbackController::new(
            joint.clone(),
            CtrlGravity::new(m * 9.81 * l).unwrap(),
            scheduler.clone(),
            ControllerConfig::fixed_preset(sigma),
        )
        .unwrap();
        let single = simulate(&plant, &mut single_ctrl, &scen, &config(1.0)).unwrap();
        assert!(single.completed(), "{:?}", single.error);

        let mut ctrl = RobotStateFeedback::new(
            &robot,
            scheduler,
            RobotGainPolicy::Scheduled,
            RobotFeedbackConfig::default(),
            &[sigma],
        )
        .unwrap();
        let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
        rscen.references[0] = reference;
        let mut data = RobotData::new(&robot);
        let multi = simulate_robot(&robot, &mut data, &mut ctrl, &rscen, &config(1.0)).unwrap();
        assert!(multi.completed(), "{:?}", multi.error);
        for (s, r, tol) in [
            ("q", "q_1", 1e-8),
            ("theta", "theta_1", 1e-8),
            ("tau_m", "tau_m_1", 1e-6),
        ] {
            assert_close(
                &format!("{name} {s}"),
                single.signal(s).unwrap(),
                multi.signal(r).unwrap(),
                tol,
            );
        }
    }
}

/// A constant external torque deflects the arm by the total stiffness the design gives:
/// per joint k_tot,i = kp k_phi / (kp + (kt + 1) k_phi) (15) in series with the arm's
/// gravity stiffness, so at rest Delta q = (K_tot + dg/dq)^-1 tau_ext.
#[test]
fn constant_external_torque_deflects_the_arm_by_the_total_stiffness() {
    use crate::control::total_stiffness;
    use crate::rigid::{gravity_jacobian, RigidBodyData};
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/varistiff/data/robots/planar_2r.urdf"
    );
    let rigid = RigidBodyModel::from_urdf_file(urdf).unwrap();
    let joint = catalog::vs_joint().unwrap();
    let robot = Robot::new(
        rigid.clone(),
        vec![joint.clone(); 2],
        PlantParams::new(ModelKind::Reduced),
    )
    .unwrap();
    let sigma = vec![joint.element().sigma_from_fraction(0.5).unwrap(); 2];
    let q_d = [0.3, -0.5];
    let tau_ext = [0.0, 0.8];
    let mut scen = RobotScenario::hold(&q_d, &sigma);
    // start at the static equilibrium under gravity: theta = q + phi(g(q))
    let mut rd = RigidBodyData::new(&rigid);
    let mut g = [0.0; 2];
    crate::rigid::gravity_torque(&rigid, &mut rd, &q_d, &mut g).unwrap();
    for i in 0..2 {
        scen.initial[i] =
            q_d[i] + crate::preset::deflection_for_torque(joint.element(), g[i], sigma[i]).unwrap();
    }
    scen.disturbances[1] = ExternalTorque::Constant {
        tau: tau_ext[1],
        t0: 0.5,
    };
    let mut ctrl = RobotStateFeedback::new(
        &robot,
        joint_scheduler().unwrap(),
        RobotGainPolicy::Scheduled,
        RobotFeedbackConfig::default(),
        &sigma,
    )
    .unwrap();
    let mut data = RobotData::new(&robot);
    let r = simulate_robot(&robot, &mut data, &mut ctrl, &scen, &config(8.0)).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    let dq = [
        r.signal("q_1").unwrap().last().unwrap() - q_d[0],
        r.signal("q_2").unwrap().last().unwrap() - q_d[1],
    ];
    // the design's prediction, from the gains and stiffness at the loaded rest
    let k_tot: Vec<f64> = (0..2)
        .map(|i| {
            let k = r.signal(&format!("k_phi_{}", i + 1)).unwrap();
            total_stiffness(*k.last().unwrap(), &ctrl.gains()[i])
        })
        .collect();
    let mut gj = [0.0; 4];
    gravity_jacobian(&rigid, &mut rd, &q_d, &mut gj).unwrap();
    let a = nalgebra::Matrix2::new(k_tot[0] + gj[0], gj[1], gj[2], k_tot[1] + gj[3]);
    let predicted = a.try_inverse().unwrap() * nalgebra::Vector2::new(tau_ext[0], tau_ext[1]);
    for i in 0..2 {
        let err = (dq[i] - predicted[i]).abs();
        assert!(
            err <= 0.01 * predicted.abs().max(),
            "joint {i}: deflection {} vs predicted {}",
            dq[i],
            predicted[i]
        );
    }
    assert!(dq[1].abs() > 1e-4, "the torque deflects the arm: {dq:?}");
}

/// Both designs (issue 14): the one-link robot's decentralised and modal controllers under
/// design D are the single joint's "state-feedback" of design D (`ControllerSpec::build`).
/// Holding q_d = 0 under an impact the reference is constant, so the robot's central
/// differences of tau_d are exact and the runs agree to 1e-12; along a move to the
/// O(eps^2) of those differences (1e-8). The robust design must differ from the paper's.
#[test]
fn one_link_controllers_are_the_single_joint_controller_of_either_design() {
    use crate::control::Design;
    use crate::robot::{scheduler_for, GainStructure};
    use crate::spec::{ControllerSpec, DesignSpec};
    let (m, l) = (1.5, 0.25);
    let joint = catalog::qa_joint().unwrap();
    let (plant, robot) = pair(ModelKind::Reduced, &joint, m, l);
    // a soft preset: the floor is active (w_ref < w_floor)
    let sigma = joint.element().sigma_from_fraction(0.2).unwrap();
    let pulse = ExternalTorque::Pulse {
        amplitude: 5.0,
        t0: 0.1,
        duration: 0.01,
        shape: PulseShape::Smooth,
    };
    let step = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.3,
        t0: 0.1,
        duration: 0.4,
    };
    let mut q_by_design = Vec::new();
    for design in [DesignSpec::Paper, DesignSpec::Robust] {
        for (reference, disturbance, tol) in [
            (Reference::Hold { q: 0.0 }, pulse, 1e-12),
            (step, ExternalTorque::None, 1e-8),
        ] {
            let spec = ControllerSpec {
                sigma: Some(sigma),
                design,
                ..ControllerSpec::default()
            };
            let mut single_ctrl = spec.build(&joint, m * 9.81 * l).unwrap();
            let scen = Scenario {
                initial: State::at_rest(0.0, 0.0, sigma),
                reference,
                disturbance,
            };
            let single = simulate(&plant, &mut single_ctrl, &scen, &config(1.0)).unwrap();
            assert!(single.completed(), "{:?}", single.error);
            for structure in [GainStructure::Decentralised, GainStructure::Modal] {
                let mut ctrl = RobotStateFeedback::new(
                    &robot,
                    scheduler_for(structure, design.design()).unwrap(),
                    RobotGainPolicy::Scheduled,
                    RobotFeedbackConfig {
                        structure,
                        design: design.design(),
                        ..RobotFeedbackConfig::default()
                    },
                    &[sigma],
                )
                .unwrap();
                let mut rscen = RobotScenario::hold(&[0.0], &[sigma]);
                rscen.references[0] = reference;
                rscen.disturbances[0] = disturbance;
                let mut data = RobotData::new(&robot);
                let multi =
                    simulate_robot(&robot, &mut data, &mut ctrl, &rscen, &config(1.0)).unwrap();
                assert!(multi.completed(), "{:?}", multi.error);
                let tag = format!("{design:?} {structure:?} {reference:?}");
                for (s, r) in [("q", "q_1"), ("theta", "theta_1"), ("tau_m", "tau_m_1")] {
                    let t = if s == "tau_m" { 100.0 * tol } else { tol };
                    assert_close(
                        &format!("{tag} {s}"),
                        single.signal(s).unwrap(),
                        multi.signal(r).unwrap(),
                        t,
                    );
                }
                assert_eq!(design.design() == Design::Robust, ctrl.gains()[0].ks < 0.0);
            }
            if tol < 1e-9 {
                q_by_design.push(single.signal("q").unwrap().to_vec());
            }
        }
    }
    let diff = q_by_design[0]
        .iter()
        .zip(&q_by_design[1])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff > 1e-4, "the designs differ under the impact: {diff}");
}

/// The 2R free motion of `free_motion` integrated by `integrator` at `physics_dt`.
fn free_motion_with(
    robot: &Robot,
    duration: f64,
    integrator: crate::sim::Integrator,
    dt: f64,
) -> RobotResult {
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(0.5).unwrap())
        .collect();
    let mut scen = RobotScenario::hold(&[0.3, -0.4], &sigma);
    scen.initial[0] = 0.33;
    scen.initial[1] = -0.43;
    scen.initial[4 * 2] = 1.0;
    let mut data = RobotData::new(robot);
    let mut ol = RobotOpenLoop::new(robot, &sigma).unwrap();
    let cfg = SimConfig {
        integrator,
        physics_dt: dt,
        // the command is constant: a long period lets the adaptive step follow its error
        control_dt: 0.01,
        ..config(duration)
    };
    let r = simulate_robot(robot, &mut data, &mut ol, &scen, &cfg).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    r
}

#[test]
fn adaptive_two_link_error_shrinks_with_the_tolerance() {
    let robot = two_link_robot(ModelKind::Full, Dissipation::default());
    // the reference: RK4 at 100 kHz (its error ~1e-12 rad here)
    let reference = free_motion_with(&robot, 2.0, crate::sim::Integrator::Rk4, 1e-5);
    let mut errs = vec![];
    for rtol in [1e-5, 1e-7, 1e-9] {
        let tol = crate::sim::Tolerance { rtol, atol: rtol };
        let r = free_motion_with(&robot, 2.0, crate::sim::Integrator::Adaptive(tol), 1e-4);
        let mut err = 0.0f64;
        for name in ["q_1", "q_2"] {
            for (a, b) in r
                .signal(name)
                .unwrap()
                .iter()
                .zip(reference.signal(name).unwrap())
            {
                err = err.max((a - b).abs());
            }
        }
        // far fewer evaluations than the 10 kHz RK4 default (80,000 over 2 s)
        assert!(r.work.evaluations < 40_000, "{rtol}: {:?}", r.work);
        errs.push(err);
    }
    for w in errs.windows(2) {
        assert!(w[1] < 0.1 * w[0], "{errs:?}");
    }
    assert!(errs[2] < 1e-7, "{errs:?}");
}

#[test]
fn adaptive_stepper_matches_a_fine_rk4_stepper() {
    // the C ABI's robot plant: periods of held inputs, adaptive against RK4 at 100 kHz
    use crate::sim::{Integrator, Tolerance};
    let robot = two_link_robot(ModelKind::Full, Dissipation::default());
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(0.5).unwrap())
        .collect();
    let mut init = RobotScenario::hold(&[0.3, -0.4], &sigma).initial;
    init[0] = 0.33;
    init[4 * 2] = 1.0;
    let mk = |integrator, physics_dt| {
        let cfg = SimConfig {
            integrator,
            physics_dt,
            ..SimConfig::default()
        };
        crate::robot::RobotStepper::new(&robot, &init, &cfg).unwrap()
    };
    let tol = Tolerance {
        rtol: 1e-9,
        atol: 1e-9,
    };
    let mut ada = mk(Integrator::Adaptive(tol), 1e-4);
    let mut fine = mk(Integrator::Rk4, 1e-5);
    let mut worst = 0.0f64;
    for k in 0..500 {
        // a torque that changes every period
        let tau = [0.2 * ((k % 7) as f64 - 3.0), -0.1 * ((k % 5) as f64 - 2.0)];
        ada.advance(&robot, &tau, &sigma, 1e-3).unwrap();
        fine.advance(&robot, &tau, &sigma, 1e-3).unwrap();
        // (the fixed stepper sums its steps: its clock carries rounding)
        assert!((ada.time() - fine.time()).abs() < 1e-12);
        for i in 0..4 {
            worst = worst.max((ada.state()[i] - fine.state()[i]).abs());
        }
    }
    assert!(worst < 1e-8, "{worst}");
}

#[test]
fn stepper_with_a_disturbance_matches_simulate_robot() {
    // an impact on link 2 under the motor PD: the stepped plant applies the scenario's
    // external torque as the simulator does, so the runs agree to rounding
    let robot = two_link_robot(ModelKind::Reduced, Dissipation::default());
    let sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_from_fraction(0.5).unwrap())
        .collect();
    let mut scenario = RobotScenario::hold(&[0.3, -0.2], &sigma);
    scenario.disturbances[1] = ExternalTorque::Pulse {
        amplitude: 5.0,
        t0: 0.1,
        duration: 0.02,
        shape: PulseShape::Smooth,
    };
    let config = SimConfig {
        duration: 0.3,
        ..SimConfig::default()
    };
    let mk = || RobotMotorPd::new(&robot, &[200.0, 200.0], &[5.0, 5.0], &sigma).unwrap();
    let mut data = RobotData::new(&robot);
    let r = simulate_robot(&robot, &mut data, &mut mk(), &scenario, &config).unwrap();
    assert!(r.completed());
    let mut stepper = crate::robot::RobotStepper::new(&robot, &scenario.initial, &config).unwrap();
    assert!(stepper
        .set_disturbances(&robot, &[ExternalTorque::None])
        .is_err());
    stepper
        .set_disturbances(&robot, &scenario.disturbances)
        .unwrap();
    let (mut ctrl, mut cmd) = (mk(), RobotCommand::zeros(2));
    let refs: Vec<_> = scenario.references.iter().map(|r| r.sample(0.0)).collect();
    let q2 = r.signal("q_2").unwrap();
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for (k, &q) in q2.iter().enumerate() {
        worst = worst.max((stepper.state()[3] - q).abs());
        moved = moved.max((q + 0.2).abs());
        if k + 1 == q2.len() {
            break;
        }
        let m = stepper.measure(2);
        ctrl.step(&m, &refs, &mut cmd).unwrap();
        stepper
            .advance(&robot, &cmd.tau_theta, &cmd.sigma_d, config.control_dt)
            .unwrap();
    }
    assert!(worst < 1e-12, "{worst}");
    assert!(moved > 1e-3, "the impact moves the link: {moved}");
}

#[test]
fn an_adaptive_divergence_names_the_time_and_every_joints_state() {
    let robot = two_link_robot(ModelKind::Full, Dissipation::default());
    let tol = crate::sim::Tolerance {
        rtol: 1e-10,
        atol: 1e-10,
    };
    let free = free_motion_with(&robot, 1.0, crate::sim::Integrator::Adaptive(tol), 1e-4);
    // a bound below the free motion's fastest logged rate: the run must stop on it
    let mut fastest = 0.0f64;
    for name in ["dtheta_1", "dtheta_2", "dq_1", "dq_2"] {
        for v in free.signal(name).unwrap() {
            fastest = fastest.max(v.abs());
        }
    }
    let bound = 0.9 * fastest;
    let (sigma, scen) = free_motion_start(&robot);
    let mut data = RobotData::new(&robot);
    let mut ol = RobotOpenLoop::new(&robot, &sigma).unwrap();
    let mut cfg = SimConfig {
        integrator: crate::sim::Integrator::Adaptive(tol),
        control_dt: 0.01,
        ..config(1.0)
    };
    cfg.bounds.max_rate = bound;
    let r = simulate_robot(&robot, &mut data, &mut ol, &scen, &cfg).unwrap();
    let time = match r.error {
        Some(crate::error::VsaError::Diverged { time, .. }) => time,
        other => panic!("{other:?}"),
    };
    assert!(time > 0.0 && time < 1.0, "{time}");
    // the state at the stop is the last good step: within the bound, and on the lossless
    // trajectory (its energy is the start's)
    let y = &r.final_state;
    for v in &y[3 * 2..5 * 2] {
        assert!(v.abs() <= bound, "{v} > {bound}");
    }
    let (kin0, pot0) = dynamics::energy(&robot, &mut data, &scen_initial(&scen)).unwrap();
    let (kin, pot) = dynamics::energy(&robot, &mut data, y).unwrap();
    let scale = kin0.abs() + pot0.abs();
    assert!(
        (kin + pot - kin0 - pot0).abs() < 1e-6 * scale,
        "{kin} + {pot} vs {kin0} + {pot0}"
    );
    assert!(
        r.final_time > 0.0 && r.final_time < time,
        "{} {time}",
        r.final_time
    );
    let msg = r.failure_message().unwrap();
    assert!(msg.contains(&format!("stopped at t = {time} s")), "{msg}");
    assert!(
        msg.contains(&format!("state at t = {} s:", r.final_time)),
        "{msg}"
    );
    for (name, block, unit) in [
        ("theta", 0, "rad"),
        ("q", 1, "rad"),
        ("dtheta", 3, "rad/s"),
        ("dq", 4, "rad/s"),
    ] {
        let values: Vec<String> = y[block * 2..(block + 1) * 2]
            .iter()
            .map(|v| crate::error::Short(*v).to_string())
            .collect();
        let part = format!("{name} = [{}] {unit}", values.join(", "));
        assert!(msg.contains(&part), "{part:?} not in {msg}");
    }
}

/// The stacked state (with E_diss = W_in = 0) a scenario starts from.
fn scen_initial(scen: &RobotScenario) -> Vec<f64> {
    let mut y = scen.initial.clone();
    y.extend([0.0, 0.0]);
    y
}

/// A robot joint's default end stop is critically damped for its own link (M_ii at q = 0,
/// with its motor): the contact mode's damping ratio d / (2 sqrt(k j_red)) is 1 there, not
/// the single joint's J_q's (arm7's wrist: about 1/32 of that inertia).
#[test]
fn default_end_stops_are_critically_damped_for_each_link() {
    use crate::rigid::{crba_diagonal, RigidBodyData};
    let arm = fixtures::arm7();
    let n = arm.n();
    let mut data = RigidBodyData::new(arm.rigid());
    let mut m_ii = vec![0.0; n];
    crba_diagonal(arm.rigid(), &mut data, &vec![0.0; n], &mut m_ii).unwrap();
    for (i, p) in arm.transmissions().iter().enumerate() {
        let j_theta = p.joint().inertias().j_theta;
        let j_red = j_theta * m_ii[i] / (j_theta + m_ii[i]);
        let s = p.end_stop();
        let zeta = s.damping / (2.0 * (s.stiffness * j_red).sqrt());
        assert!(
            (zeta - 1.0).abs() < 1e-12,
            "joint {i}: damping ratio {zeta}"
        );
        // the joint's own J_q would have given another stop where the link differs
        let own = p.joint().inertias();
        let j_own = j_theta * own.j_q / (j_theta + own.j_q);
        if (j_own / j_red - 1.0).abs() > 0.1 {
            let zeta_own = s.damping / (2.0 * (s.stiffness * j_own).sqrt());
            assert!((zeta_own - 1.0).abs() > 0.05, "joint {i}");
        }
    }
    // a stop given by the caller is kept as it is
    let given = crate::dynamics::EndStop::new(1e4, 3.0, 1e-3).unwrap();
    let mut params = PlantParams::new(ModelKind::Reduced);
    params.end_stop = Some(given);
    let joints = arm
        .transmissions()
        .iter()
        .map(|p| (p.joint().clone(), params))
        .collect();
    let custom = Robot::with_params(arm.rigid().clone(), joints).unwrap();
    assert!(custom
        .transmissions()
        .iter()
        .all(|p| *p.end_stop() == given));
}
