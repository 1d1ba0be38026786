//! "No allocation after create": a counting global allocator (varistiff-test-support, this
//! test binary only) counts the current thread's allocations while the ABI's step functions run:
//! controller steps (closed form, bound-active with the bounded scheduler, adversarial and
//! failing inputs: the error path too), plant steps and logging must make none.

use std::ptr::{null, null_mut};

use varistiff::controller::*;
use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::plant::*;
use varistiff::reference::*;

use crate::robot::{create_controller, KIND_DECENTRALISED, KIND_HELD, KIND_MODAL, KIND_PD};
use varistiff::types::*;
use varistiff_test_support::counted;

#[test]
fn steps_do_not_allocate() {
    unsafe {
        let mut joint: *mut VstJoint = null_mut();
        let name = c"vs_joint";
        assert_eq!(
            vst_joint_create_builtin(name.as_ptr(), &mut joint),
            VstStatus::VST_OK
        );
        let mut sigma = 0.0;
        assert_eq!(
            vst_joint_sigma_from_fraction(joint, 0.1, &mut sigma),
            VstStatus::VST_OK
        );
        let mut cc = std::mem::zeroed::<VstControllerConfig>();
        assert_eq!(
            // the paper's design: its kd, ks > 0, so capping them makes the bounds active
            vst_controller_config_design(joint, VstDesign::VST_DESIGN_PAPER as u32, &mut cc),
            VstStatus::VST_OK
        );
        cc.sigma = sigma;
        let mut free_ctrl: *mut VstController = null_mut();
        assert_eq!(
            vst_controller_create_state_feedback(joint, &cc, &mut free_ctrl),
            VstStatus::VST_OK
        );
        // bound-active: kd, ks capped at 30 % of the free design
        let (mut tau, mut k) = (0.0, 0.0);
        assert_eq!(
            vst_joint_spring(joint, 0.0, sigma, &mut tau, &mut k),
            VstStatus::VST_OK
        );
        let mut g = VstGains::default();
        assert_eq!(
            vst_design_gains_at(joint, &cc, k, 0.0, &mut g),
            VstStatus::VST_OK
        );
        cc.gains_max.kd = 0.3 * g.kd;
        cc.gains_max.ks = 0.3 * g.ks;
        let mut bound_ctrl: *mut VstController = null_mut();
        assert_eq!(
            vst_controller_create_state_feedback(joint, &cc, &mut bound_ctrl),
            VstStatus::VST_OK
        );
        let mut pc = std::mem::zeroed::<VstPlantConfig>();
        assert_eq!(vst_plant_config_default(&mut pc), VstStatus::VST_OK);
        let mut plant: *mut VstPlant = null_mut();
        assert_eq!(vst_plant_create(joint, &pc, &mut plant), VstStatus::VST_OK);
        let s0 = VstState {
            sigma,
            ..VstState::default()
        };
        assert_eq!(vst_plant_set_state(plant, &s0, 0.0), VstStatus::VST_OK);
        let reference = VstReference {
            kind: VstReferenceKind::VST_REFERENCE_SMOOTH_STEP as u32,
            q1: 0.3,
            t0: 0.05,
            duration: 1.0,
            ..VstReference::default()
        };
        let mut row = vec![0.0; vst_signal_count()];
        // one warm-up call per function outside the counted region (thread-local setup)
        let mut r = VstReferenceSample::default();
        let mut m = VstMeasurement::default();
        let mut cmd = VstCommand::default();
        vst_plant_measure(plant, 0.0, &mut m);
        vst_controller_step(free_ctrl, &m, &r, &mut cmd);
        let (bound_steps, n_alloc) = counted(|| {
            let mut bound_active = 0;
            for k in 0..400u32 {
                let t = f64::from(k) * 1e-3;
                vst_reference_sample(&reference, t, &mut r);
                vst_plant_measure(plant, t, &mut m);
                let mut c2 = VstCommand::default();
                assert_eq!(
                    vst_controller_step(bound_ctrl, &m, &r, &mut c2),
                    VstStatus::VST_OK
                );
                bound_active += usize::from(c2.bounds_active);
                assert_eq!(
                    vst_controller_step(free_ctrl, &m, &r, &mut cmd),
                    VstStatus::VST_OK
                );
                // failing inputs: the error message path must not allocate either
                let mut bad = m;
                bad.q = f64::NAN;
                assert_eq!(
                    vst_controller_step(free_ctrl, &bad, &r, &mut c2),
                    VstStatus::VST_ERR_NON_FINITE
                );
                let mut msg = [0 as core::ffi::c_char; 64];
                assert!(varistiff::vst_last_error_message(msg.as_mut_ptr(), msg.len()) > 0);
                assert_eq!(
                    vst_controller_step(null_mut(), &m, &r, &mut c2),
                    VstStatus::VST_ERR_NULL_POINTER
                );
                assert_eq!(vst_plant_apply_command(plant, &cmd, 0.0), VstStatus::VST_OK);
                assert_eq!(
                    vst_plant_log_row(plant, t, &cmd, r.q, row.as_mut_ptr(), row.len()),
                    VstStatus::VST_OK
                );
                assert_eq!(vst_plant_step(plant, 1e-4, 10), VstStatus::VST_OK);
            }
            bound_active
        });
        assert_eq!(n_alloc, 0, "{n_alloc} allocations in the step functions");
        assert!(bound_steps > 300, "only {bound_steps} bound-active steps");
        vst_plant_destroy(&mut plant);
        vst_controller_destroy(&mut free_ctrl);
        vst_controller_destroy(&mut bound_ctrl);
        vst_joint_destroy(&mut joint);
        assert!(plant.is_null() && joint.is_null());
    }
}

/// The robot handles' step functions (every controller kind: decentralised, modal,
/// fixed-gain, PD; with the rigid-body terms given too; reset; the plant's advance and state; the error path) make no
/// allocation, on a 2-link and the 7-link arm.
#[test]
fn robot_steps_do_not_allocate() {
    for (urdf_name, n) in [("planar_2r", 2), ("arm7", 7)] {
        robot_steps_of(urdf_name, n);
    }
}

fn robot_steps_of(urdf_name: &str, n: usize) {
    use std::ffi::CString;
    use varistiff::robot::*;
    unsafe {
        let mut joint: *mut VstJoint = null_mut();
        assert_eq!(
            vst_joint_create_builtin(c"vs_joint".as_ptr(), &mut joint),
            VstStatus::VST_OK
        );
        let urdf = CString::new(format!(
            "{}/../../python/varistiff/data/robots/{urdf_name}.urdf",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let joints = vec![joint as *const VstJoint; n];
        let mut robot = null_mut();
        assert_eq!(
            vst_robot_create(urdf.as_ptr(), joints.as_ptr(), n, 1, &mut robot),
            VstStatus::VST_OK
        );
        let sigma: Vec<f64> = (0..n).map(|i| 0.01 + 0.01 * (i % 2) as f64).collect();
        let kinds = [KIND_DECENTRALISED, KIND_MODAL, KIND_HELD, KIND_PD];
        let mut ctrls = [null_mut(); 4];
        for (kind, c) in kinds.iter().zip(ctrls.iter_mut()) {
            assert_eq!(
                create_controller(robot, *kind, None, None, sigma.as_ptr(), null(), n, c),
                VstStatus::VST_OK
            );
        }
        let mut state = vec![0.0; 6 * n];
        state[2 * n..3 * n].copy_from_slice(&sigma);
        let mut plant = null_mut();
        assert_eq!(
            vst_robot_plant_create(robot, state.as_ptr(), 6 * n, 1e-4, 0, &mut plant),
            VstStatus::VST_OK
        );
        let (mut tau, mut sig, mut th, mut td) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (tau_p, sig_p) = (tau.as_mut_ptr(), sig.as_mut_ptr());
        let (th_p, td_p) = (th.as_mut_ptr(), td.as_mut_ptr());
        let mut refs = vec![VstReferenceSample::default(); n];
        let mut step = |c: *mut VstRobotController, t: f64, st: &[f64], q_d: f64| {
            for r in refs.iter_mut() {
                r.q = q_d;
            }
            let m = VstRobotMeasurement {
                struct_size: std::mem::size_of::<VstRobotMeasurement>(),
                n,
                t,
                theta: st.as_ptr(),
                q: st[n..].as_ptr(),
                sigma: st[2 * n..].as_ptr(),
                dtheta: st[3 * n..].as_ptr(),
                dq: st[4 * n..].as_ptr(),
            };
            let mut cmd = VstRobotCommand {
                struct_size: std::mem::size_of::<VstRobotCommand>(),
                n,
                tau_theta: tau_p,
                sigma_d: sig_p,
                theta_d: th_p,
                tau_d: td_p,
            };
            vst_robot_controller_step(c, &m, refs.as_ptr(), n, &mut cmd)
        };
        // rigid-body terms given from outside (vst_robot_controller_step_dynamics): the
        // URDF's at rest, held (their values do not matter here)
        let model =
            varistiff_core::rigid::RigidBodyModel::from_urdf_file(urdf.to_str().unwrap()).unwrap();
        let mut rb = varistiff_core::rigid::RigidBodyData::new(&model);
        let (mut mass, mut grav) = (vec![0.0; n * n], vec![0.0; n]);
        let zeros = vec![0.0; n];
        varistiff_core::rigid::crba(&model, &mut rb, &zeros, &mut mass).unwrap();
        varistiff_core::rigid::gravity_torque(&model, &mut rb, &zeros, &mut grav).unwrap();
        let jac = vec![0.0; n * n];
        let dynamics = VstRobotDynamics {
            struct_size: std::mem::size_of::<VstRobotDynamics>(),
            n,
            mass: mass.as_ptr(),
            gravity: grav.as_ptr(),
            gravity_jacobian: jac.as_ptr(),
            tau_d: grav.as_ptr(),
            dtau_d: zeros.as_ptr(),
            ddtau_d: zeros.as_ptr(),
        };
        let step_dynamics = |c: *mut VstRobotController, t: f64, st: &[f64]| {
            let m = VstRobotMeasurement {
                struct_size: std::mem::size_of::<VstRobotMeasurement>(),
                n,
                t,
                theta: st.as_ptr(),
                q: st[n..].as_ptr(),
                sigma: st[2 * n..].as_ptr(),
                dtheta: st[3 * n..].as_ptr(),
                dq: st[4 * n..].as_ptr(),
            };
            let refs = [VstReferenceSample::default(); 8];
            let (mut tau, mut sig) = ([0.0; 8], [0.0; 8]);
            let mut cmd = VstRobotCommand {
                struct_size: std::mem::size_of::<VstRobotCommand>(),
                n,
                tau_theta: tau.as_mut_ptr(),
                sigma_d: sig.as_mut_ptr(),
                theta_d: null_mut(),
                tau_d: null_mut(),
            };
            vst_robot_controller_step_dynamics(c, &m, refs.as_ptr(), n, &dynamics, &mut cmd)
        };
        // the observer, tau_J from the deflection and measured (vst_observer_step_torque)
        let (gain, thr) = (vec![50.0; n], vec![f64::INFINITY; n]);
        let (mut obs, mut obs_tau) = (null_mut(), null_mut());
        for o in [&mut obs, &mut obs_tau] {
            assert_eq!(
                varistiff::observer::vst_observer_create(robot, gain.as_ptr(), thr.as_ptr(), n, o),
                VstStatus::VST_OK
            );
        }
        let tau_meas = vec![1.0; n];
        let mut resid = vec![0.0; n];
        let mut observe = |t: f64, st: &[f64]| {
            let m = VstRobotMeasurement {
                struct_size: std::mem::size_of::<VstRobotMeasurement>(),
                n,
                t,
                theta: st.as_ptr(),
                q: st[n..].as_ptr(),
                sigma: st[2 * n..].as_ptr(),
                dtheta: st[3 * n..].as_ptr(),
                dq: st[4 * n..].as_ptr(),
            };
            let r = resid.as_mut_ptr();
            let a = varistiff::observer::vst_observer_step(obs, &m, r, n, null_mut());
            let b = varistiff::observer::vst_observer_step_torque(
                obs_tau,
                &m,
                tau_meas.as_ptr(),
                n,
                r,
                n,
                null_mut(),
            );
            (a, b)
        };
        // warm-up outside the counted region (thread-local error buffer)
        step(ctrls[0], 0.0, &state, 0.0);
        let mut bad = state.clone();
        let (_, n_alloc) = counted(|| {
            for &c in &ctrls {
                assert_eq!(vst_robot_controller_reset(c), VstStatus::VST_OK);
            }
            for k in 0..200u32 {
                let t = f64::from(k) * 1e-3;
                let q_d = 0.2 * (t / 0.2).min(1.0);
                // every kind steps; the PD (last) drives the plant
                for &c in &ctrls {
                    assert_eq!(step(c, t, &state, q_d), VstStatus::VST_OK);
                }
                assert_eq!(observe(t, &state), (VstStatus::VST_OK, VstStatus::VST_OK));
                bad.copy_from_slice(&state);
                bad[n] = f64::NAN;
                for &c in &ctrls {
                    assert_eq!(step(c, t, &bad, q_d), VstStatus::VST_ERR_NON_FINITE);
                    assert_eq!(step_dynamics(c, t, &state), VstStatus::VST_OK);
                    assert_eq!(step_dynamics(c, t, &bad), VstStatus::VST_ERR_NON_FINITE);
                }
                assert_eq!(
                    vst_robot_plant_advance(plant, tau_p, sig_p, n, 1e-3),
                    VstStatus::VST_OK
                );
                assert_eq!(
                    vst_robot_plant_state(plant, state.as_mut_ptr(), 6 * n, null_mut()),
                    VstStatus::VST_OK
                );
            }
        });
        assert_eq!(
            n_alloc, 0,
            "{urdf_name}: {n_alloc} allocations in the robot step functions"
        );
        assert!(
            state[n..2 * n].iter().any(|q| q.abs() > 1e-3),
            "{urdf_name}: the arm moved: q = {:?}",
            &state[n..2 * n]
        );
        for c in ctrls.iter_mut() {
            vst_robot_controller_destroy(c);
        }
        vst_robot_plant_destroy(&mut plant);
        varistiff::observer::vst_observer_destroy(&mut obs);
        varistiff::observer::vst_observer_destroy(&mut obs_tau);
        vst_robot_destroy(&mut robot);
        vst_joint_destroy(&mut joint);
    }
}
