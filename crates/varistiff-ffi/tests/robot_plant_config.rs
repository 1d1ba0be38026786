//! The robot plant's typed configuration (issue 31): `vst_robot_plant_config_default` is
//! the core's `SimConfig`/`Tolerance` defaults; a plant created with the adaptive pair at
//! given tolerances steps as the core's `RobotStepper` with that configuration, bit for
//! bit, and the tolerances are used (another tolerance gives another run); bad fields are
//! status codes; a divergence names the state it kept.

use std::ptr::null_mut;

use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::plant::VstIntegrator;
use varistiff::robot::*;
use varistiff_core::dynamics::{ModelKind, PlantParams};
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::robot::{Robot, RobotStepper};
use varistiff_core::sim::{Integrator, SimConfig, Tolerance};

use crate::common::{last_message, PLANAR_2R as URDF};
const N: usize = 2;

fn core_robot() -> Robot {
    let rigid = RigidBodyModel::from_urdf_file(URDF).unwrap();
    let j = varistiff_core::catalog::qa_joint().unwrap();
    Robot::new(rigid, vec![j; N], PlantParams::new(ModelKind::Reduced)).unwrap()
}

/// A swing from q = (0.6, -0.4) with a torque on the second motor, sigma at the
/// element's stiffest (the start of its range).
fn initial(robot: &Robot) -> Vec<f64> {
    let mut y = vec![0.0; 6 * N];
    y[N] = 0.6;
    y[N + 1] = -0.4;
    y[0] = 0.6;
    y[1] = -0.4;
    for i in 0..N {
        y[2 * N + i] = robot.transmissions()[i].joint().element().sigma_stiffest();
    }
    y
}

/// The states after each of `periods` 1 ms periods, stepped through the ABI.
unsafe fn abi_run(
    robot: *mut VstRobot,
    y0: &[f64],
    cfg: &VstRobotPlantConfig,
    periods: usize,
) -> Vec<f64> {
    let mut plant = null_mut();
    let mut out = Vec::new();
    unsafe {
        assert_eq!(
            vst_robot_plant_create_with_config(robot, y0.as_ptr(), y0.len(), cfg, &mut plant),
            VstStatus::VST_OK,
            "{}",
            last_message()
        );
        let mut s = vec![0.0; 6 * N];
        let sigma = [y0[2 * N], y0[2 * N + 1]];
        for _ in 0..periods {
            assert_eq!(
                vst_robot_plant_advance(plant, [0.0, 2.0].as_ptr(), sigma.as_ptr(), N, 1e-3),
                VstStatus::VST_OK
            );
            vst_robot_plant_state(plant, s.as_mut_ptr(), s.len(), null_mut());
            out.extend_from_slice(&s);
        }
        vst_robot_plant_destroy(&mut plant);
    }
    out
}

#[test]
fn the_default_config_is_the_cores() {
    let mut c: VstRobotPlantConfig = unsafe { std::mem::zeroed() };
    assert_eq!(
        unsafe { vst_robot_plant_config_default(&mut c) },
        VstStatus::VST_OK
    );
    let (d, tol) = (SimConfig::default(), Tolerance::default());
    assert_eq!(c.struct_size, std::mem::size_of::<VstRobotPlantConfig>());
    assert_eq!(c.physics_dt, d.physics_dt);
    assert_eq!((c.rtol, c.atol), (tol.rtol, tol.atol));
    assert_eq!(
        (c.max_angle, c.max_rate),
        (d.bounds.max_angle, d.bounds.max_rate)
    );
    assert_eq!(c.integrator, VstIntegrator::VST_INTEGRATOR_RK4 as u32);
    assert!(matches!(d.integrator, Integrator::Rk4));
}

#[test]
fn an_adaptive_plant_at_given_tolerances_steps_as_the_cores_stepper() {
    let core = core_robot();
    let y0 = initial(&core);
    unsafe {
        let (mut joint, mut robot) = crate::common::planar_2r_qa();
        let mut cfg: VstRobotPlantConfig = std::mem::zeroed();
        vst_robot_plant_config_default(&mut cfg);
        cfg.integrator = VstIntegrator::VST_INTEGRATOR_ADAPTIVE as u32;
        cfg.rtol = 1e-9;
        cfg.atol = 1e-11;
        let abi = abi_run(robot, &y0, &cfg, 200);
        // the core's stepper with the same settings
        let tol = Tolerance {
            rtol: 1e-9,
            atol: 1e-11,
        };
        let config = SimConfig {
            integrator: Integrator::Adaptive(tol),
            ..SimConfig::default()
        };
        let mut st = RobotStepper::new(&core, &y0, &config).unwrap();
        let mut want = Vec::new();
        for _ in 0..200 {
            st.advance(&core, &[0.0, 2.0], &[y0[2 * N], y0[2 * N + 1]], 1e-3)
                .unwrap();
            want.extend_from_slice(&st.state()[..6 * N]);
        }
        assert_eq!(abi, want, "the ABI's adaptive plant is the core's stepper");
        assert!(
            abi.iter()
                .zip(&y0.repeat(200))
                .any(|(a, b)| (a - b).abs() > 1e-2),
            "it moved"
        );
        // the tolerances are used: the default ones give another (close) run
        cfg.rtol = 1e-4;
        cfg.atol = 1e-6;
        let loose = abi_run(robot, &y0, &cfg, 200);
        let gap = abi
            .iter()
            .zip(&loose)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap > 0.0 && gap < 1e-2, "gap {gap}");
        vst_robot_destroy(&mut robot);
        vst_joint_destroy(&mut joint);
    }
}

#[test]
fn bad_fields_are_status_codes_and_a_divergence_names_the_state() {
    let core = core_robot();
    let y0 = initial(&core);
    unsafe {
        let (mut joint, mut robot) = crate::common::planar_2r_qa();
        let mut plant = null_mut();
        let mut base: VstRobotPlantConfig = std::mem::zeroed();
        vst_robot_plant_config_default(&mut base);
        let create = |c: &VstRobotPlantConfig, p: &mut *mut VstRobotPlant| {
            vst_robot_plant_create_with_config(robot, y0.as_ptr(), y0.len(), c, p)
        };
        for (c, want, word) in [
            (
                VstRobotPlantConfig {
                    struct_size: 8,
                    ..base
                },
                VstStatus::VST_ERR_WRONG_SIZE,
                "struct_size",
            ),
            (
                VstRobotPlantConfig {
                    integrator: 7,
                    ..base
                },
                VstStatus::VST_ERR_INVALID_ARGUMENT,
                "integrator",
            ),
            (
                VstRobotPlantConfig { rtol: -1.0, ..base },
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "rtol",
            ),
            (
                VstRobotPlantConfig {
                    atol: f64::NAN,
                    ..base
                },
                VstStatus::VST_ERR_NON_FINITE,
                "atol",
            ),
            (
                VstRobotPlantConfig {
                    physics_dt: 0.0,
                    ..base
                },
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "physics_dt",
            ),
            (
                VstRobotPlantConfig {
                    max_rate: 0.0,
                    ..base
                },
                VstStatus::VST_ERR_OUT_OF_RANGE,
                "max_rate",
            ),
        ] {
            assert_eq!(create(&c, &mut plant), want, "{word}: {}", last_message());
            assert!(last_message().contains(word), "{word}: {}", last_message());
            assert!(plant.is_null());
        }
        assert_eq!(
            vst_robot_plant_create_with_config(
                robot,
                y0.as_ptr(),
                y0.len(),
                std::ptr::null(),
                &mut plant
            ),
            VstStatus::VST_ERR_NULL_POINTER
        );
        // a low rate bound: the swing passes it, and the message names the state kept
        for integrator in [
            VstIntegrator::VST_INTEGRATOR_RK4,
            VstIntegrator::VST_INTEGRATOR_ADAPTIVE,
        ] {
            let c = VstRobotPlantConfig {
                max_rate: 0.5,
                integrator: integrator as u32,
                ..base
            };
            assert_eq!(create(&c, &mut plant), VstStatus::VST_OK);
            let sigma = [y0[2 * N], y0[2 * N + 1]];
            let mut status = VstStatus::VST_OK;
            let mut k = 0;
            while status == VstStatus::VST_OK && k < 5000 {
                status =
                    vst_robot_plant_advance(plant, [0.0, 2.0].as_ptr(), sigma.as_ptr(), N, 1e-3);
                k += 1;
            }
            assert_eq!(status, VstStatus::VST_ERR_DIVERGED, "{integrator:?}");
            let msg = last_message(); // before the next call, which clears it
            let (mut s, mut t) = (vec![0.0; 6 * N], 0.0);
            vst_robot_plant_state(plant, s.as_mut_ptr(), s.len(), &mut t);
            assert!(msg.contains("max_rate"), "{msg}");
            assert!(msg.contains("; state at t = "), "{msg}");
            assert!(msg.contains(" dq = ["), "{msg}");
            assert!(
                s[3 * N..5 * N].iter().all(|v| v.abs() <= 0.5),
                "kept in bounds: {s:?}"
            );
            vst_robot_plant_destroy(&mut plant);
        }
        vst_robot_destroy(&mut robot);
        vst_joint_destroy(&mut joint);
    }
}
