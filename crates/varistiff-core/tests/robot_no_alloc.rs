//! The robot step loop allocates nothing for any n: a run of 10x the length makes exactly
//! as many heap allocations as a short one (the result buffers, reserved up front), for a
//! one-link and a three-link robot, reduced and full models, open loop, motor PD and the
//! decentralised and modal state feedback; and the same with the log streamed in segments.

use varistiff_core::catalog;
use varistiff_core::dynamics::{Dissipation, ModelKind, PlantParams};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    joint_scheduler, modal_scheduler, simulate_robot, simulate_robot_streamed, GainStructure,
    Robot, RobotController, RobotData, RobotFeedbackConfig, RobotGainPolicy, RobotMotorPd,
    RobotOpenLoop, RobotScenario, RobotStateFeedback,
};
use varistiff_core::sim::{ExternalTorque, LogStream, PulseShape, Reference, RunHooks, SimConfig};
use varistiff_test_support::thread_allocations;

/// A serial chain of `n` links about alternating y and x axes, 0.3 m apart.
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for i in 1..=n {
        let axis = if i % 2 == 1 { "0 1 0" } else { "1 0 0" };
        let z = if i == 1 { 0.0 } else { -0.3 };
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 -0.15\"/><mass value=\"1.0\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.004\"/>\
             </inertial></link><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{p}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 {z}\"/><axis xyz=\"{axis}\"/></joint>",
            p = i - 1
        );
    }
    s + "</robot>"
}

#[derive(Clone, Copy, Debug)]
enum Ctrl {
    Open,
    Pd,
    Decentralised,
    Modal,
    /// Modal, gravity online, total-stiffness mode.
    ModalTotal,
}

fn allocations_of_a_run(n: usize, model: ModelKind, which: Ctrl, duration: f64) -> usize {
    allocations_of_a_streamed_run(n, model, which, duration, None)
}

/// The allocations of a run whose log is streamed in segments of `segment` samples to a
/// sink that only counts them (None: not streamed).
fn allocations_of_a_streamed_run(
    n: usize,
    model: ModelKind,
    which: Ctrl,
    duration: f64,
    segment: Option<usize>,
) -> usize {
    let rigid = RigidBodyModel::from_urdf_str(&chain_urdf(n)).unwrap();
    let joint = catalog::vs_joint().unwrap();
    let params = PlantParams {
        dissipation: Dissipation {
            d_phi: 0.05,
            fc_q: 0.05,
            ..Dissipation::default()
        },
        ..PlantParams::new(model)
    };
    let robot = Robot::new(rigid, vec![joint.clone(); n], params).unwrap();
    let sigma = vec![joint.element().sigma_from_fraction(0.5).unwrap(); n];
    let mut scen = RobotScenario::hold(&vec![0.1; n], &sigma);
    for r in scen.references.iter_mut() {
        *r = Reference::SmoothStep {
            q0: 0.1,
            q1: 0.2,
            t0: 0.0,
            duration: 0.3,
        };
    }
    scen.disturbances[0] = ExternalTorque::Pulse {
        amplitude: 5.0,
        t0: 0.02,
        duration: 0.01,
        shape: PulseShape::Smooth,
    };
    let feedback = |structure, scheduler| {
        let config = RobotFeedbackConfig {
            structure,
            ..RobotFeedbackConfig::default()
        };
        RobotStateFeedback::new(
            &robot,
            scheduler,
            RobotGainPolicy::Scheduled,
            config,
            &sigma,
        )
        .unwrap()
    };
    let mut ctrl: Box<dyn RobotController> = match which {
        Ctrl::Pd => {
            Box::new(RobotMotorPd::new(&robot, &vec![800.0; n], &vec![20.0; n], &sigma).unwrap())
        }
        Ctrl::Open => Box::new(RobotOpenLoop::new(&robot, &sigma).unwrap()),
        Ctrl::Decentralised => Box::new(feedback(
            GainStructure::Decentralised,
            joint_scheduler().unwrap(),
        )),
        Ctrl::Modal => Box::new(feedback(GainStructure::Modal, modal_scheduler().unwrap())),
        Ctrl::ModalTotal => {
            let config = RobotFeedbackConfig {
                structure: GainStructure::Modal,
                gravity: varistiff_core::control::GravityCompensation::Online,
                ..RobotFeedbackConfig::default()
            };
            let c = RobotStateFeedback::new(
                &robot,
                modal_scheduler().unwrap(),
                RobotGainPolicy::Scheduled,
                config,
                &sigma,
            )
            .unwrap();
            Box::new(c.with_total_stiffness(&vec![40.0; n], 3.0).unwrap())
        }
    };
    let mut data = RobotData::new(&robot);
    let cfg = SimConfig::with_duration(duration);
    let mut segments = 0usize;
    let mut sink = |_: &varistiff_core::robot::RobotResult| {
        segments += 1;
        true
    };
    let hooks = RunHooks::default();
    let before = thread_allocations();
    let r = match segment {
        None => simulate_robot(&robot, &mut data, ctrl.as_mut(), &scen, &cfg).unwrap(),
        Some(len) => {
            let stream = LogStream {
                segment_len: len,
                sink: &mut sink,
            };
            let c = ctrl.as_mut();
            simulate_robot_streamed(&robot, &mut data, c, &scen, &cfg, &hooks, Some(stream))
                .unwrap()
        }
    };
    let after = thread_allocations();
    if let Some(len) = segment {
        assert_eq!(
            segments,
            (cfg.validate().unwrap().1 + 1) / len,
            "every full segment"
        );
    }
    assert!(r.completed(), "{:?}", r.error);
    drop(r);
    after - before
}

#[test]
fn streamed_robot_step_loop_does_not_allocate() {
    // 51 vs 501 samples in segments of 16: 3 vs 31 hand-overs, the same allocations
    for which in [Ctrl::Pd, Ctrl::Modal] {
        let short = allocations_of_a_streamed_run(2, ModelKind::Full, which, 0.05, Some(16));
        let long = allocations_of_a_streamed_run(2, ModelKind::Full, which, 0.5, Some(16));
        assert!(short > 0, "the segment buffers are allocated");
        assert_eq!(short, long, "{which:?}");
    }
}

#[test]
fn robot_step_loop_does_not_allocate() {
    for n in [1, 3] {
        for model in [ModelKind::Reduced, ModelKind::Full] {
            for which in [
                Ctrl::Open,
                Ctrl::Pd,
                Ctrl::Decentralised,
                Ctrl::Modal,
                Ctrl::ModalTotal,
            ] {
                let short = allocations_of_a_run(n, model, which, 0.05);
                let long = allocations_of_a_run(n, model, which, 0.5);
                assert!(short > 0, "the result buffers are allocated");
                assert_eq!(short, long, "n = {n}, {model:?}, {which:?}");
            }
        }
    }
}
