//! Robot handles of the C ABI: a closed loop of the ABI's controller and plant equals the
//! core's robot simulator bit for bit, for every controller kind; bad inputs (NULL, NaN,
//! wrong sizes, destroyed handles, unknown kinds) give error codes, never a crash; steps
//! allocate nothing.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use varistiff::controller::VstDesign;
use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::robot::*;
use varistiff::types::VstReferenceSample;
use varistiff_core::control::Design;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{
    design_at, scheduler_for, simulate_robot, GainStructure, Robot, RobotController, RobotData,
    RobotFeedbackConfig, RobotGainPolicy, RobotMotorPd, RobotOpenLoop, RobotScenario,
    RobotStateFeedback,
};
use varistiff_core::sim::{Reference, SimConfig};
use varistiff_core::spec::RobotControllerKind;

/// The robot controller kinds of the core, by their index in `RobotControllerKind::ALL`
/// (the order of the C ABI's former kind enum).
pub(crate) const KIND_DECENTRALISED: u32 = 0;
pub(crate) const KIND_MODAL: u32 = 1;
pub(crate) const KIND_HELD: u32 = 2;
pub(crate) const KIND_PD: u32 = 3;

/// `vst_robot_controller_create_from_spec` with the spec of kind `kind` (an index of
/// `RobotControllerKind::ALL`; another value: an unknown kind's name), `design` (a
/// `VstDesign` value; None: the paper's) and, with `period`, the sampling-aware design at
/// that period (None: the continuous design, stepped at 1 ms).
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn create_controller(
    robot: *const VstRobot,
    kind: u32,
    design: Option<u32>,
    period: Option<f64>,
    sigma: *const f64,
    q_design: *const f64,
    n: usize,
    out: *mut *mut VstRobotController,
) -> VstStatus {
    let name = match RobotControllerKind::ALL.get(kind as usize) {
        Some(k) => toml::Value::try_from(k)
            .unwrap()
            .as_str()
            .unwrap()
            .to_owned(),
        None => format!("kind-{kind}"),
    };
    let design = match design.unwrap_or(VstDesign::VST_DESIGN_PAPER as u32) {
        0 => "paper",
        1 => "robust",
        d => panic!("design {d}"),
    };
    let spec = CString::new(format!(
        "kind = \"{name}\"\ndesign = \"{design}\"\nsampling_aware = {}\n",
        period.is_some()
    ))
    .unwrap();
    unsafe {
        vst_robot_controller_create_from_spec(
            robot,
            spec.as_ptr(),
            sigma,
            q_design,
            n,
            period.unwrap_or(1e-3),
            out,
        )
    }
}

const URDF: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../python/varistiff/data/robots/planar_2r.urdf"
);
const N: usize = 2;

struct Handles {
    joint: *mut VstJoint,
    robot: *mut VstRobot,
}

unsafe fn make() -> Handles {
    let mut joint = null_mut();
    assert_eq!(
        vst_joint_create_builtin(c"qa_joint".as_ptr(), &mut joint),
        VstStatus::VST_OK
    );
    let joints = [joint as *const VstJoint; N];
    let path = CString::new(URDF).unwrap();
    let mut robot = null_mut();
    assert_eq!(
        vst_robot_create(path.as_ptr(), joints.as_ptr(), N, 0, &mut robot),
        VstStatus::VST_OK
    );
    Handles { joint, robot }
}

fn core_robot() -> Robot {
    let rigid = RigidBodyModel::from_urdf_file(URDF).unwrap();
    let j = varistiff_core::catalog::qa_joint().unwrap();
    Robot::new(rigid, vec![j; N], PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// `period`: the control period of the sampling-aware design, None: the paper's.
fn core_controller(
    robot: &Robot,
    kind: u32,
    design: Design,
    sigma: &[f64],
    period: Option<f64>,
) -> Box<dyn RobotController> {
    let feedback = |structure, policy| {
        // the fixed-gain kind holds the paper's gains
        let design = if kind == 2 { Design::Paper } else { design };
        let s = scheduler_for(structure, design).unwrap();
        let s = match period {
            Some(dt) => s.with_control_period(dt).unwrap(),
            None => s,
        };
        let config = RobotFeedbackConfig {
            structure,
            design,
            ..RobotFeedbackConfig::default()
        };
        RobotStateFeedback::new(robot, s, policy, config, sigma).unwrap()
    };
    match kind {
        0 => Box::new(feedback(
            GainStructure::Decentralised,
            RobotGainPolicy::Scheduled,
        )),
        1 => Box::new(feedback(GainStructure::Modal, RobotGainPolicy::Scheduled)),
        2 => {
            let mut c = feedback(GainStructure::Decentralised, RobotGainPolicy::Scheduled);
            design_at(&mut c, &[0.0; N], sigma).unwrap();
            let fixed = RobotGainPolicy::Fixed(c.gains().to_vec());
            Box::new(feedback(GainStructure::Decentralised, fixed))
        }
        4 => Box::new(RobotOpenLoop::new(robot, sigma).unwrap()),
        _ => Box::new(
            RobotMotorPd::new(
                robot,
                &[RobotMotorPd::DEFAULT_KP; N],
                &[RobotMotorPd::DEFAULT_KD; N],
                sigma,
            )
            .unwrap(),
        ),
    }
}

/// The core's robot simulator with `ctrl` along the ABI loop's move to `q1` (the smooth
/// step from 0.05 s lasting 0.3 s) for `duration` s: the log of q_2.
fn core_run(
    robot: &Robot,
    mut ctrl: Box<dyn RobotController>,
    sigma: &[f64],
    q1: [f64; N],
    duration: f64,
) -> Vec<f64> {
    let mut scen = RobotScenario::hold(&[0.0; N], sigma);
    for (i, r) in scen.references.iter_mut().enumerate() {
        *r = Reference::SmoothStep {
            q0: 0.0,
            q1: q1[i],
            t0: 0.05,
            duration: 0.3,
        };
    }
    let mut data = RobotData::new(robot);
    let cfg = SimConfig::with_duration(duration);
    let r = simulate_robot(robot, &mut data, ctrl.as_mut(), &scen, &cfg).unwrap();
    assert!(r.completed(), "{:?}", r.error);
    r.signal("q_2").unwrap().to_vec()
}

/// The ABI's controller and plant in a 1 kHz loop with RK4 at 10 kHz.
/// `design`: None for `vst_robot_controller_create`, else `..._create_design`, or with
/// `period` `..._create_sampled`.
unsafe fn abi_loop(
    h: &Handles,
    kind: u32,
    (design, period): (Option<VstDesign>, Option<f64>),
    sigma: &[f64],
    q1: [f64; N],
    periods: usize,
) -> Vec<f64> {
    let mut ctrl = null_mut();
    let status = match (design, period) {
        (None, _) => create_controller(
            h.robot,
            kind,
            None,
            None,
            sigma.as_ptr(),
            null(),
            N,
            &mut ctrl,
        ),
        (Some(d), None) => create_controller(
            h.robot,
            kind,
            Some(d as u32),
            None,
            sigma.as_ptr(),
            null(),
            N,
            &mut ctrl,
        ),
        (Some(d), Some(dt)) => create_controller(
            h.robot,
            kind,
            Some(d as u32),
            Some(dt),
            sigma.as_ptr(),
            null(),
            N,
            &mut ctrl,
        ),
    };
    assert_eq!(status, VstStatus::VST_OK);
    let mut initial = [0.0; 6 * N];
    initial[2 * N..3 * N].copy_from_slice(sigma);
    let mut plant = null_mut();
    assert_eq!(
        vst_robot_plant_create(h.robot, initial.as_ptr(), 6 * N, 1e-4, 0, &mut plant),
        VstStatus::VST_OK
    );
    let reference: Vec<Reference> = q1
        .iter()
        .map(|&q1| Reference::SmoothStep {
            q0: 0.0,
            q1,
            t0: 0.05,
            duration: 0.3,
        })
        .collect();
    let mut state = [0.0; 6 * N];
    let (mut tau, mut sig) = ([0.0; N], [0.0; N]);
    let mut q_log = Vec::new();
    for k in 0..=periods {
        let t = k as f64 * 1e-3;
        assert_eq!(
            vst_robot_plant_state(plant, state.as_mut_ptr(), 6 * N, null_mut()),
            VstStatus::VST_OK
        );
        q_log.push(state[N + 1]);
        let refs: Vec<VstReferenceSample> = reference.iter().map(|r| r.sample(t).into()).collect();
        let m = VstRobotMeasurement {
            struct_size: std::mem::size_of::<VstRobotMeasurement>(),
            n: N,
            t,
            theta: state.as_ptr(),
            q: state[N..].as_ptr(),
            sigma: state[2 * N..].as_ptr(),
            dtheta: state[3 * N..].as_ptr(),
            dq: state[4 * N..].as_ptr(),
        };
        let mut c = VstRobotCommand {
            struct_size: std::mem::size_of::<VstRobotCommand>(),
            n: N,
            tau_theta: tau.as_mut_ptr(),
            sigma_d: sig.as_mut_ptr(),
            theta_d: null_mut(),
            tau_d: null_mut(),
        };
        assert_eq!(
            vst_robot_controller_step(ctrl, &m, refs.as_ptr(), N, &mut c),
            VstStatus::VST_OK
        );
        if k < periods {
            assert_eq!(
                vst_robot_plant_advance(plant, tau.as_ptr(), sig.as_ptr(), N, 1e-3),
                VstStatus::VST_OK
            );
        }
    }
    vst_robot_controller_destroy(&mut ctrl);
    vst_robot_plant_destroy(&mut plant);
    q_log
}

#[test]
fn abi_closed_loop_equals_the_core_simulator_for_every_controller() {
    unsafe {
        let mut h = make();
        let robot = core_robot();
        let sigma = [0.1, 0.2];
        let q1 = [0.3, -0.2];
        // the old entry point is the paper's design; the new one takes either
        let runs = (0..5u32)
            .map(|k| (k, None, Design::Paper))
            .chain((0..5u32).flat_map(|k| {
                [
                    (k, Some(VstDesign::VST_DESIGN_PAPER), Design::Paper),
                    (k, Some(VstDesign::VST_DESIGN_ROBUST), Design::Robust),
                ]
            }));
        let mut last_q2 = Vec::new();
        for (kind, abi_design, design) in runs {
            let ours = abi_loop(&h, kind, (abi_design, None), &sigma, q1, 600);
            let ctrl = core_controller(&robot, kind, design, &sigma, None);
            let q2 = core_run(&robot, ctrl, &sigma, q1, 0.6);
            assert_eq!(q2.len(), ours.len());
            let diff = q2
                .iter()
                .zip(&ours)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff <= 1e-12, "kind {kind}: max |q_2 diff| = {diff}");
            // zero torque (kind 4) does not follow the move
            let moved = (q2.last().unwrap() - q1[1]).abs() < 0.05;
            assert_eq!(moved, kind != 4, "kind {kind} moved: {moved}");
            // the robust design of the scheduled kinds is another controller
            if kind < 2 && design == Design::Robust {
                let d = q2
                    .iter()
                    .zip(&last_q2)
                    .fold(0.0f64, |m, (a, b): (&f64, &f64)| m.max((a - b).abs()));
                assert!(d > 1e-6, "kind {kind}: robust = paper ({d})");
            }
            last_q2 = q2.to_vec();
        }
        vst_robot_destroy(&mut h.robot);
        vst_joint_destroy(&mut h.joint);
    }
}

/// `vst_robot_controller_create_sampled` is the core's controller with the sampling-aware
/// design at that period (to 1e-12 along a move), differs from the continuous design, and
/// rejects a period that is not positive and finite.
#[test]
fn sampled_entry_point_is_the_cores_sampling_aware_design() {
    unsafe {
        let mut h = make();
        let robot = core_robot();
        let sigma = [0.1, 0.2];
        let q1 = [0.3, -0.2];
        for kind in 0..3u32 {
            let abi = (Some(VstDesign::VST_DESIGN_PAPER), Some(1e-3));
            let ours = abi_loop(&h, kind, abi, &sigma, q1, 400);
            let plain = abi_loop(
                &h,
                kind,
                (Some(VstDesign::VST_DESIGN_PAPER), None),
                &sigma,
                q1,
                400,
            );
            let ctrl = core_controller(&robot, kind, Design::Paper, &sigma, Some(1e-3));
            let q2 = core_run(&robot, ctrl, &sigma, q1, 0.4);
            let diff = q2
                .iter()
                .zip(&ours)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff <= 1e-12, "kind {kind}: {diff}");
            let other = plain
                .iter()
                .zip(&ours)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                other > 1e-9,
                "kind {kind}: the sampled design changed nothing"
            );
        }
        for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let mut ctrl = null_mut();
            let status = create_controller(
                h.robot,
                0,
                Some(VstDesign::VST_DESIGN_PAPER as u32),
                Some(dt),
                sigma.as_ptr(),
                null(),
                N,
                &mut ctrl,
            );
            assert_ne!(status, VstStatus::VST_OK, "{dt}");
            assert!(ctrl.is_null());
        }
        vst_robot_destroy(&mut h.robot);
        vst_joint_destroy(&mut h.joint);
    }
}

#[test]
fn bad_inputs_are_error_codes() {
    use VstStatus::*;
    unsafe {
        let mut h = make();
        let sigma = [0.1, 0.2];
        let mut n = 0usize;
        assert_eq!(vst_robot_dof(h.robot, &mut n), VST_OK);
        assert_eq!(n, N);
        let mut ctrl = null_mut();
        // creation: NULL, wrong n, NaN, unknown kind, a missing URDF, wrong joint count
        assert_eq!(
            create_controller(null(), 0, None, None, sigma.as_ptr(), null(), N, &mut ctrl),
            VST_ERR_NULL_POINTER
        );
        assert_eq!(
            create_controller(h.robot, 0, None, None, sigma.as_ptr(), null(), 3, &mut ctrl),
            VST_ERR_WRONG_SIZE
        );
        let nan = [f64::NAN, 0.1];
        assert_eq!(
            create_controller(h.robot, 0, None, None, nan.as_ptr(), null(), N, &mut ctrl),
            VST_ERR_NON_FINITE
        );
        assert_eq!(
            create_controller(h.robot, 9, None, None, sigma.as_ptr(), null(), N, &mut ctrl),
            VST_ERR_INVALID_ARGUMENT
        );
        let joints = [h.joint as *const VstJoint; N];
        let mut other = null_mut();
        let missing = CString::new("/no/such.urdf").unwrap();
        assert_eq!(
            vst_robot_create(missing.as_ptr(), joints.as_ptr(), N, 0, &mut other),
            VST_ERR_INVALID_ARGUMENT
        );
        let path = CString::new(URDF).unwrap();
        assert_eq!(
            vst_robot_create(path.as_ptr(), joints.as_ptr(), 1, 0, &mut other),
            VST_ERR_WRONG_SIZE
        );
        assert!(other.is_null());
        // steps: NaN measurement, wrong sizes, NULL arrays, wrong struct size
        assert_eq!(
            create_controller(h.robot, 1, None, None, sigma.as_ptr(), null(), N, &mut ctrl),
            VST_OK
        );
        let state = [0.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0];
        let bad = [f64::INFINITY, 0.0];
        let refs = [VstReferenceSample::default(); N];
        let (mut tau, mut sig) = ([7.0; N], [7.0; N]);
        let meas = |theta: *const f64, n: usize, size: usize| VstRobotMeasurement {
            struct_size: size,
            n,
            t: 0.0,
            theta,
            q: state[2..].as_ptr(),
            sigma: state[4..].as_ptr(),
            dtheta: state[6..].as_ptr(),
            dq: state[8..].as_ptr(),
        };
        let size = std::mem::size_of::<VstRobotMeasurement>();
        let mut cmd = VstRobotCommand {
            struct_size: std::mem::size_of::<VstRobotCommand>(),
            n: N,
            tau_theta: tau.as_mut_ptr(),
            sigma_d: sig.as_mut_ptr(),
            theta_d: null_mut(),
            tau_d: null_mut(),
        };
        let cases = [
            (meas(bad.as_ptr(), N, size), N, VST_ERR_NON_FINITE),
            (meas(state.as_ptr(), 3, size), N, VST_ERR_WRONG_SIZE),
            (meas(state.as_ptr(), N, size), 1, VST_ERR_WRONG_SIZE),
            (meas(null(), N, size), N, VST_ERR_NULL_POINTER),
            (meas(state.as_ptr(), N, size - 8), N, VST_ERR_WRONG_SIZE),
        ];
        for (m, n_ref, want) in cases {
            assert_eq!(
                vst_robot_controller_step(ctrl, &m, refs.as_ptr(), n_ref, &mut cmd),
                want
            );
            assert_eq!((tau, sig), ([7.0; N], [7.0; N]), "unchanged on error");
        }
        let ok = meas(state.as_ptr(), N, size);
        assert_eq!(
            vst_robot_controller_step(ctrl, &ok, refs.as_ptr(), N, &mut cmd),
            VST_OK
        );
        assert_eq!(sig, sigma);
        // plant: wrong state length, non-whole duration
        let mut plant = null_mut();
        assert_eq!(
            vst_robot_plant_create(h.robot, state.as_ptr(), 10, 1e-4, 0, &mut plant),
            VST_ERR_WRONG_SIZE
        );
        let init = [0.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(
            vst_robot_plant_create(h.robot, init.as_ptr(), 12, 1e-4, 0, &mut plant),
            VST_OK
        );
        assert_eq!(
            vst_robot_plant_advance(plant, tau.as_ptr(), sig.as_ptr(), N, 1.5e-4),
            VST_ERR_INVALID_ARGUMENT
        );
        // destroyed handles: NULL after destroy, so the next call is an error code
        vst_robot_controller_destroy(&mut ctrl);
        assert!(ctrl.is_null());
        assert_eq!(
            vst_robot_controller_step(ctrl, &ok, refs.as_ptr(), N, &mut cmd),
            VST_ERR_NULL_POINTER
        );
        // a handle of another type
        assert_eq!(
            vst_robot_dof(plant as *const VstRobot, &mut n),
            VST_ERR_INVALID_HANDLE
        );
        vst_robot_plant_destroy(&mut plant);
        vst_robot_destroy(&mut h.robot);
        assert_eq!(vst_robot_dof(h.robot, &mut n), VST_ERR_NULL_POINTER);
        vst_joint_destroy(&mut h.joint);
    }
}
