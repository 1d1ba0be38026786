//! `vst_robot_controller_step_dynamics`: a robot controller stepped on rigid-body terms
//! given from outside (as a physics engine gives them from its own model). Given the
//! robot's own terms (computed here with the core's rigid-body functions, tau_d's time
//! derivatives by the controller's central differences along the reference's Taylor
//! curve), a closed loop with the ABI's plant runs as the loop of
//! `vst_robot_controller_step`, for every controller kind, on planar_2r and arm7; bad
//! terms are error codes and leave the command unchanged.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::robot::*;

use crate::robot::{create_controller, KIND_DECENTRALISED, KIND_HELD, KIND_MODAL, KIND_PD};
use varistiff::types::VstReferenceSample;
use varistiff_core::rigid::RigidBodyModel;
use varistiff_core::rigid::{crba, gravity_jacobian, gravity_torque, rnea, RigidBodyData};
use varistiff_core::sim::Reference;

/// The controllers' virtual step of tau_d's central differences (s).
const EPS: f64 = 1e-4;

fn urdf(name: &str) -> String {
    format!(
        "{}/../../python/varistiff/data/robots/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The rigid-body terms of one step from the URDF model, into the buffers of `Terms`.
struct Terms {
    model: RigidBodyModel,
    data: RigidBodyData,
    n: usize,
    mass: Vec<f64>,
    gravity: Vec<f64>,
    jacobian: Vec<f64>,
    tau: [Vec<f64>; 3],
    dtau: Vec<f64>,
    ddtau: Vec<f64>,
}

impl Terms {
    fn new(name: &str) -> Self {
        let model = RigidBodyModel::from_urdf_file(urdf(name)).unwrap();
        let n = model.nv();
        let data = RigidBodyData::new(&model);
        let z = |m: usize| vec![0.0; m];
        Terms {
            model,
            data,
            n,
            mass: z(n * n),
            gravity: z(n),
            jacobian: z(n * n),
            tau: [z(n), z(n), z(n)],
            dtau: z(n),
            ddtau: z(n),
        }
    }

    fn compute(&mut self, q: &[f64], refs: &[VstReferenceSample]) {
        let n = self.n;
        let q_d: Vec<f64> = refs.iter().map(|r| r.q).collect();
        crba(&self.model, &mut self.data, q, &mut self.mass).unwrap();
        gravity_torque(&self.model, &mut self.data, &q_d, &mut self.gravity).unwrap();
        gravity_jacobian(&self.model, &mut self.data, &q_d, &mut self.jacobian).unwrap();
        for (k, s) in [-EPS, 0.0, EPS].into_iter().enumerate() {
            let (mut qs, mut vs, mut a_s) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for (i, r) in refs.iter().enumerate() {
                let (s2, s3, s4) = (s * s / 2.0, s * s * s / 6.0, s * s * s * s / 24.0);
                qs[i] = r.q + s * r.dq + s2 * r.ddq + s3 * r.d3q + s4 * r.d4q;
                vs[i] = r.dq + s * r.ddq + s2 * r.d3q + s3 * r.d4q;
                a_s[i] = r.ddq + s * r.d3q + s2 * r.d4q;
            }
            rnea(
                &self.model,
                &mut self.data,
                &qs,
                &vs,
                &a_s,
                &mut self.tau[k],
            )
            .unwrap();
        }
        for i in 0..n {
            let (m, z, p) = (self.tau[0][i], self.tau[1][i], self.tau[2][i]);
            self.dtau[i] = (p - m) / (2.0 * EPS);
            self.ddtau[i] = (p - 2.0 * z + m) / (EPS * EPS);
        }
    }

    fn view(&self) -> VstRobotDynamics {
        VstRobotDynamics {
            struct_size: std::mem::size_of::<VstRobotDynamics>(),
            n: self.n,
            mass: self.mass.as_ptr(),
            gravity: self.gravity.as_ptr(),
            gravity_jacobian: self.jacobian.as_ptr(),
            tau_d: self.tau[1].as_ptr(),
            dtau_d: self.dtau.as_ptr(),
            ddtau_d: self.ddtau.as_ptr(),
        }
    }
}

unsafe fn robot(name: &str, joint: &std::ffi::CStr) -> (*mut VstJoint, *mut VstRobot, usize) {
    let mut j = null_mut();
    assert_eq!(
        vst_joint_create_builtin(joint.as_ptr(), &mut j),
        VstStatus::VST_OK
    );
    let path = CString::new(urdf(name)).unwrap();
    let mut n = 0usize;
    assert_eq!(vst_urdf_dof(path.as_ptr(), &mut n), VstStatus::VST_OK);
    let joints = vec![j as *const VstJoint; n];
    let mut r = null_mut();
    assert_eq!(
        vst_robot_create(path.as_ptr(), joints.as_ptr(), n, 0, &mut r),
        VstStatus::VST_OK
    );
    (j, r, n)
}

/// A closed loop of the ABI's controller of `kind` (sampling-aware at 1 kHz for the
/// scheduled kinds) and plant (RK4 at 10 kHz) along a smooth step to 0.2 rad on every
/// joint; with `terms` the controller takes them from outside. The log of every q.
unsafe fn closed_loop(
    robot: *mut VstRobot,
    n: usize,
    kind: u32,
    sigma: &[f64],
    mut terms: Option<&mut Terms>,
    periods: usize,
) -> Vec<f64> {
    let mut ctrl = null_mut();
    let status = if kind == KIND_PD {
        create_controller(
            robot,
            kind,
            None,
            None,
            sigma.as_ptr(),
            null(),
            n,
            &mut ctrl,
        )
    } else {
        create_controller(
            robot,
            kind,
            Some(0),
            Some(1e-3),
            sigma.as_ptr(),
            null(),
            n,
            &mut ctrl,
        )
    };
    assert_eq!(status, VstStatus::VST_OK);
    let mut state = vec![0.0; 6 * n];
    state[2 * n..3 * n].copy_from_slice(sigma);
    let mut plant = null_mut();
    assert_eq!(
        vst_robot_plant_create(robot, state.as_ptr(), 6 * n, 1e-4, 0, &mut plant),
        VstStatus::VST_OK
    );
    let reference = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.2,
        t0: 0.05,
        duration: 0.3,
    };
    let (mut tau, mut sig) = (vec![0.0; n], vec![0.0; n]);
    let mut log = Vec::new();
    for k in 0..=periods {
        let t = k as f64 * 1e-3;
        assert_eq!(
            vst_robot_plant_state(plant, state.as_mut_ptr(), 6 * n, null_mut()),
            VstStatus::VST_OK
        );
        log.extend_from_slice(&state[n..2 * n]);
        let refs = vec![VstReferenceSample::from(reference.sample(t)); n];
        let m = VstRobotMeasurement {
            struct_size: std::mem::size_of::<VstRobotMeasurement>(),
            n,
            t,
            theta: state.as_ptr(),
            q: state[n..].as_ptr(),
            sigma: state[2 * n..].as_ptr(),
            dtheta: state[3 * n..].as_ptr(),
            dq: state[4 * n..].as_ptr(),
        };
        let mut c = VstRobotCommand {
            struct_size: std::mem::size_of::<VstRobotCommand>(),
            n,
            tau_theta: tau.as_mut_ptr(),
            sigma_d: sig.as_mut_ptr(),
            theta_d: null_mut(),
            tau_d: null_mut(),
        };
        let status = match terms.as_deref_mut() {
            None => vst_robot_controller_step(ctrl, &m, refs.as_ptr(), n, &mut c),
            Some(terms) => {
                terms.compute(&state[n..2 * n], &refs);
                let dy = terms.view();
                vst_robot_controller_step_dynamics(ctrl, &m, refs.as_ptr(), n, &dy, &mut c)
            }
        };
        assert_eq!(status, VstStatus::VST_OK, "step {k}");
        if k < periods {
            assert_eq!(
                vst_robot_plant_advance(plant, tau.as_ptr(), sig.as_ptr(), n, 1e-3),
                VstStatus::VST_OK
            );
        }
    }
    vst_robot_controller_destroy(&mut ctrl);
    vst_robot_plant_destroy(&mut plant);
    log
}

#[test]
fn given_the_robots_own_terms_the_loop_is_the_step_loop() {
    let kinds = [KIND_DECENTRALISED, KIND_MODAL, KIND_HELD, KIND_PD];
    for (name, joint) in [("planar_2r", c"qa_joint"), ("arm7", c"vs_joint")] {
        unsafe {
            let (mut j, mut r, n) = robot(name, joint);
            let mut stiff = 0.0;
            assert_eq!(
                vst_joint_sigma_from_fraction(j, 1.0, &mut stiff),
                VstStatus::VST_OK
            );
            let sigma = vec![stiff; n];
            for kind in kinds {
                let own = closed_loop(r, n, kind, &sigma, None, 400);
                let mut terms = Terms::new(name);
                let given = closed_loop(r, n, kind, &sigma, Some(&mut terms), 400);
                let moved = own.iter().fold(0.0f64, |a, q| a.max(q.abs()));
                assert!(moved > 0.15, "{name} {kind:?}: the arm moved ({moved})");
                let err = own
                    .iter()
                    .zip(&given)
                    .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                // the same arithmetic but tau_d (the own step forms tau - g + g)
                assert!(err < 1e-10, "{name} {kind:?}: |q_own - q_given| = {err:e}");
            }
            vst_robot_destroy(&mut r);
            vst_joint_destroy(&mut j);
        }
    }
}

#[test]
fn bad_terms_are_error_codes_and_write_nothing() {
    use VstStatus::*;
    unsafe {
        let (mut j, mut r, n) = robot("planar_2r", c"qa_joint");
        let sigma = vec![0.0; n];
        let mut ctrl = null_mut();
        assert_eq!(
            create_controller(r, 1, None, None, sigma.as_ptr(), null(), n, &mut ctrl),
            VST_OK
        );
        let state = vec![0.0; 6 * n];
        let refs = vec![VstReferenceSample::default(); n];
        let m = VstRobotMeasurement {
            struct_size: std::mem::size_of::<VstRobotMeasurement>(),
            n,
            t: 0.0,
            theta: state.as_ptr(),
            q: state[n..].as_ptr(),
            sigma: state[2 * n..].as_ptr(),
            dtheta: state[3 * n..].as_ptr(),
            dq: state[4 * n..].as_ptr(),
        };
        let (mut tau, mut sig) = (vec![7.0; n], vec![7.0; n]);
        let mut c = VstRobotCommand {
            struct_size: std::mem::size_of::<VstRobotCommand>(),
            n,
            tau_theta: tau.as_mut_ptr(),
            sigma_d: sig.as_mut_ptr(),
            theta_d: null_mut(),
            tau_d: null_mut(),
        };
        let mut terms = Terms::new("planar_2r");
        terms.compute(&state[n..2 * n], &refs);
        let good = terms.view();
        let nan = [f64::NAN; 4];
        let cases = [
            (
                VstRobotDynamics {
                    struct_size: 8,
                    ..good
                },
                VST_ERR_WRONG_SIZE,
            ),
            (VstRobotDynamics { n: 3, ..good }, VST_ERR_WRONG_SIZE),
            (
                VstRobotDynamics {
                    mass: null(),
                    ..good
                },
                VST_ERR_NULL_POINTER,
            ),
            (
                VstRobotDynamics {
                    ddtau_d: null(),
                    ..good
                },
                VST_ERR_NULL_POINTER,
            ),
            (
                VstRobotDynamics {
                    gravity_jacobian: nan.as_ptr(),
                    ..good
                },
                VST_ERR_NON_FINITE,
            ),
            (
                VstRobotDynamics {
                    tau_d: nan.as_ptr(),
                    ..good
                },
                VST_ERR_NON_FINITE,
            ),
        ];
        for (dy, want) in cases {
            let got = vst_robot_controller_step_dynamics(ctrl, &m, refs.as_ptr(), n, &dy, &mut c);
            assert_eq!(got, want);
            assert!(
                tau.iter().chain(&sig).all(|&v| v == 7.0),
                "unchanged on error"
            );
        }
        assert_eq!(
            vst_robot_controller_step_dynamics(ctrl, &m, refs.as_ptr(), n, null(), &mut c),
            VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_robot_controller_step_dynamics(null_mut(), &m, refs.as_ptr(), n, &good, &mut c),
            VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_robot_controller_step_dynamics(ctrl, &m, refs.as_ptr(), n, &good, &mut c),
            VST_OK
        );
        assert!(tau.iter().all(|&v| v != 7.0));
        vst_robot_controller_destroy(&mut ctrl);
        vst_robot_destroy(&mut r);
        vst_joint_destroy(&mut j);
    }
}
