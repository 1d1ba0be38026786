//! `vst_plant_transmission`: the reduced model's forces that the MuJoCo plugin integrates
//! equal the plant's own derivative (J_theta ddtheta = f_theta, J_q ddq = f_q without
//! gravity), in and beyond the deflection limit (end stop), and its errors.

use std::ptr;
use varistiff::joint::{
    vst_joint_create_builtin, vst_joint_destroy, vst_joint_sigma_from_fraction,
};
use varistiff::plant::{
    vst_plant_config_default, vst_plant_create, vst_plant_destroy, VstModelKind, VstPlantConfig,
};
use varistiff::transmission::{vst_plant_transmission, VstTransmission};
use varistiff::types::VstState;
use varistiff::VstStatus;
use varistiff_core::dynamics::{Inputs, ModelKind, Plant, PlantParams, State};

fn out() -> VstTransmission {
    VstTransmission {
        struct_size: std::mem::size_of::<VstTransmission>(),
        ..Default::default()
    }
}

#[test]
fn forces_are_the_reduced_plants_derivative() {
    for name in ["vs_joint\0", "qa_joint\0", "sea\0", "qbmove\0", "bavs\0"] {
        unsafe {
            let mut joint = ptr::null_mut();
            assert_eq!(
                vst_joint_create_builtin(name.as_ptr().cast(), &mut joint),
                VstStatus::VST_OK
            );
            let mut cfg: VstPlantConfig = std::mem::zeroed();
            vst_plant_config_default(&mut cfg);
            cfg.model = VstModelKind::VST_MODEL_REDUCED as u32;
            let mut plant = ptr::null_mut();
            assert_eq!(vst_plant_create(joint, &cfg, &mut plant), VstStatus::VST_OK);
            let mut sigma = 0.0;
            vst_joint_sigma_from_fraction(joint, 0.6, &mut sigma);
            let core = varistiff_core::catalog::by_name(name.trim_end_matches('\0'))
                .unwrap()
                .unwrap();
            let j_q = core.inertias().j_q;
            let j_theta = core.inertias().j_theta;
            let reference = Plant::new(core, PlantParams::new(ModelKind::Reduced)).unwrap();
            // inside the element's domain, and 0.1 rad into the end stop
            let phi_max = reference.joint().element().phi_max(sigma);
            for phi in [0.3 * phi_max, -0.8 * phi_max, phi_max + 0.1] {
                let s = State {
                    theta: 0.2 + phi,
                    q: 0.2,
                    sigma,
                    dtheta: 0.7,
                    dq: -0.4,
                    dsigma: 0.0,
                };
                let x = VstState::from(&s);
                let mut tr = out();
                assert_eq!(
                    vst_plant_transmission(plant, &x, 3.0, 0.5, &mut tr),
                    VstStatus::VST_OK
                );
                let inputs = Inputs {
                    tau_theta: 3.0,
                    sigma_d: sigma,
                    tau_ext: 0.5,
                };
                let d = reference.derivative(&s, &inputs).unwrap();
                let scale = 1.0 + d.ddtheta.abs() + d.ddq.abs();
                assert!(
                    (tr.f_theta / tr.j_theta - d.ddtheta).abs() < 1e-12 * scale,
                    "{name} {phi}"
                );
                assert!((tr.f_q / j_q - d.ddq).abs() < 1e-12 * scale, "{name} {phi}");
                assert_eq!(tr.j_theta, j_theta);
                assert_eq!(tr.potential, reference.energy(&s).potential);
            }
            vst_plant_destroy(&mut plant);
            vst_joint_destroy(&mut joint);
        }
    }
}

#[test]
fn the_full_model_and_a_wrong_size_are_refused() {
    unsafe {
        let mut joint = ptr::null_mut();
        vst_joint_create_builtin(c"vs_joint".as_ptr(), &mut joint);
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        cfg.model = VstModelKind::VST_MODEL_FULL as u32;
        let mut plant = ptr::null_mut();
        vst_plant_create(joint, &cfg, &mut plant);
        let x = VstState {
            theta: 0.0,
            q: 0.0,
            sigma: 0.03,
            dtheta: 0.0,
            dq: 0.0,
            dsigma: 0.0,
        };
        let mut tr = out();
        assert_eq!(
            vst_plant_transmission(plant, &x, 0.0, 0.0, &mut tr),
            VstStatus::VST_ERR_INVALID_ARGUMENT
        );
        tr.struct_size = 8;
        assert_eq!(
            vst_plant_transmission(plant, &x, 0.0, 0.0, &mut tr),
            VstStatus::VST_ERR_WRONG_SIZE
        );
        vst_plant_destroy(&mut plant);
        vst_joint_destroy(&mut joint);
    }
}

/// A non-finite state is refused naming the first non-finite field, in the state's order
/// (the one-pass check of the hot path looks at the names only after a failure).
#[test]
fn a_non_finite_state_is_named() {
    use std::ffi::CStr;
    use varistiff::error::vst_last_error_message;
    unsafe {
        let mut joint = ptr::null_mut();
        vst_joint_create_builtin(c"qa_joint".as_ptr(), &mut joint);
        let mut cfg: VstPlantConfig = std::mem::zeroed();
        vst_plant_config_default(&mut cfg);
        cfg.model = VstModelKind::VST_MODEL_REDUCED as u32;
        let mut plant = ptr::null_mut();
        vst_plant_create(joint, &cfg, &mut plant);
        let mut sigma = 0.0;
        vst_joint_sigma_from_fraction(joint, 0.5, &mut sigma);
        let ok = VstState {
            theta: 0.01,
            q: 0.0,
            sigma,
            dtheta: 0.1,
            dq: 0.2,
            dsigma: 0.0,
        };
        let mut tr = out();
        assert_eq!(
            vst_plant_transmission(plant, &ok, 1.0, 0.0, &mut tr),
            VstStatus::VST_OK
        );
        // (the name reported, theta, dtheta, dq)
        let nan = f64::NAN;
        for (name, theta, dtheta, dq) in [
            ("dq", ok.theta, ok.dtheta, nan),
            ("dtheta", ok.theta, f64::INFINITY, nan),
            ("theta", nan, ok.dtheta, nan),
        ] {
            let x = VstState {
                theta,
                dtheta,
                dq,
                ..ok
            };
            assert_eq!(
                vst_plant_transmission(plant, &x, 1.0, 0.0, &mut tr),
                VstStatus::VST_ERR_NON_FINITE
            );
            let mut buf = [0 as core::ffi::c_char; 256];
            vst_last_error_message(buf.as_mut_ptr(), buf.len());
            let msg = CStr::from_ptr(buf.as_ptr()).to_string_lossy().into_owned();
            assert!(msg.starts_with(&format!("{name} = ")), "{msg}");
        }
        vst_plant_destroy(&mut plant);
        vst_joint_destroy(&mut joint);
    }
}

/// The momentum form over the C ABI is the core's (`Plant::momentum_form`, whose physics
/// test is in the core), for both models; `vst_plant_motor_momentum` is its inverse.
#[test]
fn momentum_form_is_the_cores_for_both_models() {
    use varistiff::transmission::{
        vst_plant_momentum_form, vst_plant_motor_momentum, vst_plant_motor_velocity,
        VstMomentumForm,
    };
    for (model, kind) in [
        (VstModelKind::VST_MODEL_FULL, ModelKind::Full),
        (VstModelKind::VST_MODEL_REDUCED, ModelKind::Reduced),
    ] {
        unsafe {
            let mut joint = ptr::null_mut();
            vst_joint_create_builtin(c"vs_joint".as_ptr(), &mut joint);
            let mut cfg: VstPlantConfig = std::mem::zeroed();
            vst_plant_config_default(&mut cfg);
            cfg.model = model as u32;
            let mut plant = ptr::null_mut();
            assert_eq!(vst_plant_create(joint, &cfg, &mut plant), VstStatus::VST_OK);
            let core = varistiff_core::catalog::by_name("vs_joint")
                .unwrap()
                .unwrap();
            let reference = Plant::new(core, PlantParams::new(kind)).unwrap();
            let s = State {
                theta: 0.31,
                q: 0.2,
                sigma: 0.02,
                dtheta: 0.7,
                dq: -0.4,
                dsigma: 0.0,
            };
            let x = VstState::from(&s);
            let mut p = 0.0;
            assert_eq!(
                vst_plant_motor_momentum(plant, &x, &mut p),
                VstStatus::VST_OK
            );
            assert_eq!(p, reference.motor_momentum(&s));
            let mut m = VstMomentumForm {
                struct_size: std::mem::size_of::<VstMomentumForm>(),
                ..Default::default()
            };
            assert_eq!(
                vst_plant_momentum_form(plant, &x, p, 3.0, 0.5, &mut m),
                VstStatus::VST_OK
            );
            let inputs = Inputs {
                tau_theta: 3.0,
                sigma_d: s.sigma,
                tau_ext: 0.5,
            };
            let want = reference.momentum_form(&s, p, &inputs).unwrap();
            assert_eq!(
                (m.dtheta, m.dp_theta, m.link_force, m.armature),
                (want.dtheta, want.dp_theta, want.link_force, want.armature)
            );
            assert!((m.dtheta - s.dtheta).abs() < 1e-14);
            assert_eq!(m.potential, reference.energy(&s).potential);
            // the motor velocity alone: the momentum form's dtheta, without the forces
            let mut v = f64::NAN;
            assert_eq!(
                vst_plant_motor_velocity(plant, &x, p, &mut v),
                VstStatus::VST_OK
            );
            assert_eq!(v.to_bits(), m.dtheta.to_bits());
            assert_eq!(
                vst_plant_motor_velocity(plant, &x, f64::INFINITY, &mut v),
                VstStatus::VST_ERR_NON_FINITE
            );
            assert_eq!(
                vst_plant_motor_velocity(plant, &x, p, ptr::null_mut()),
                VstStatus::VST_ERR_NULL_POINTER
            );
            m.struct_size = 8;
            assert_eq!(
                vst_plant_momentum_form(plant, &x, p, 3.0, 0.5, &mut m),
                VstStatus::VST_ERR_WRONG_SIZE
            );
            m.struct_size = std::mem::size_of::<VstMomentumForm>();
            assert_eq!(
                vst_plant_momentum_form(plant, &x, f64::NAN, 3.0, 0.5, &mut m),
                VstStatus::VST_ERR_NON_FINITE
            );
            vst_plant_destroy(&mut plant);
            vst_joint_destroy(&mut joint);
        }
    }
}
