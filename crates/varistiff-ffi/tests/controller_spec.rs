//! `vst_controller_create_from_spec`: every built-in controller kind of the core through one
//! C entry point. Along one measured trajectory each spec's C controller commands what the
//! core's `ControllerSpec::build_at_period` (the Python API's controller) commands, bit for
//! bit; the kinds differ from one another; bad specs and arguments are error codes naming
//! the problem, never a handle.

use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

use varistiff::controller::*;
use varistiff::error::{vst_last_error_message, VstStatus};
use varistiff::joint::*;
use varistiff::types::{VstCommand, VstReferenceSample};

use crate::design::{measurement, vst_measurement};
use varistiff_core::sim::Reference;
use varistiff_core::spec::ControllerSpec;
use varistiff_core::Controller;

const MGL: f64 = 1.5;
const DT: f64 = 1e-3;

fn last_error() -> String {
    let mut buf = [0u8; 512];
    unsafe { vst_last_error_message(buf.as_mut_ptr().cast(), buf.len()) };
    CStr::from_bytes_until_nul(&buf)
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

unsafe fn joint() -> *mut VstJoint {
    let mut joint = null_mut();
    assert_eq!(
        vst_joint_create_builtin(c"vs_joint".as_ptr(), &mut joint),
        VstStatus::VST_OK
    );
    joint
}

/// The C controller's and the core's tau_theta and sigma_d along the trajectory.
unsafe fn both(text: &str) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let mut joint = joint();
    let spec = CString::new(text).unwrap();
    let mut ctrl = null_mut();
    let st = vst_controller_create_from_spec(joint, spec.as_ptr(), MGL, DT, &mut ctrl);
    assert_eq!(st, VstStatus::VST_OK, "{text}: {}", last_error());
    let core_joint = varistiff_core::catalog::vs_joint().unwrap();
    let parsed: ControllerSpec = toml::from_str(text).unwrap();
    let mut core = parsed.build_at_period(&core_joint, MGL, DT).unwrap();
    let sigma = parsed.sigma(&core_joint);
    let reference = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.3,
        t0: 0.0,
        duration: 0.5,
    };
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for k in 0..200 {
        let t = f64::from(k) * DT;
        let m = measurement(t, sigma);
        let r = reference.sample(t);
        let vm = vst_measurement(&m);
        let vr: VstReferenceSample = r.into();
        let mut cmd = VstCommand::default();
        assert_eq!(
            vst_controller_step(ctrl, &vm, &vr, &mut cmd),
            VstStatus::VST_OK
        );
        ours.push([cmd.tau_theta, cmd.sigma_d]);
        let c = core.step(&m, &r).unwrap();
        theirs.push([c.tau_theta, c.sigma_d]);
    }
    vst_controller_destroy(&mut ctrl);
    vst_joint_destroy(&mut joint);
    (ours, theirs)
}

#[test]
fn every_kind_commands_what_the_cores_spec_commands() {
    let specs = [
        "",
        "kind = \"state-feedback\"\ndesign = \"paper\"",
        "kind = \"state-feedback\"\nsampling_aware = true\nsigma = 0.01",
        "kind = \"fixed-gain\"\ndesign_preset = 0.5",
        "kind = \"pd\"\nkp = 800.0\nkd = 20.0",
        "kind = \"none\"\ntau = 0.25",
        "kind = \"state-feedback\"\ndelay_steps = 2",
    ];
    let mut runs = Vec::new();
    for text in specs {
        let (ours, theirs) = unsafe { both(text) };
        assert_eq!(ours, theirs, "{text:?}");
        runs.push(ours);
    }
    for i in 0..runs.len() {
        for j in 0..i {
            assert_ne!(runs[i], runs[j], "specs {i} and {j} command alike");
        }
    }
}

#[test]
fn bad_specs_and_arguments_are_error_codes() {
    use VstStatus::*;
    unsafe {
        let mut joint = joint();
        let cases: [(&str, f64, f64, VstStatus, &str); 6] = [
            ("kind = \"nope\"", MGL, DT, VST_ERR_INVALID_ARGUMENT, "nope"),
            (
                "kp_typo = 1.0",
                MGL,
                DT,
                VST_ERR_INVALID_ARGUMENT,
                "kp_typo",
            ),
            ("kind = ", MGL, DT, VST_ERR_INVALID_ARGUMENT, "line 1"),
            (
                "kp = \"high\"",
                MGL,
                DT,
                VST_ERR_INVALID_ARGUMENT,
                "controller spec",
            ),
            ("", MGL, 0.0, VST_ERR_OUT_OF_RANGE, "control_dt"),
            ("", f64::NAN, DT, VST_ERR_NON_FINITE, "mgl"),
        ];
        for (text, mgl, dt, status, names) in cases {
            let spec = CString::new(text).unwrap();
            let mut ctrl = null_mut();
            let st = vst_controller_create_from_spec(joint, spec.as_ptr(), mgl, dt, &mut ctrl);
            assert_eq!(st, status, "{text:?}");
            assert!(ctrl.is_null());
            let msg = last_error();
            assert!(msg.contains(names), "{text:?}: {msg}");
        }
        let mut ctrl = null_mut();
        assert_eq!(
            vst_controller_create_from_spec(joint, null(), MGL, DT, &mut ctrl),
            VST_ERR_NULL_POINTER
        );
        assert_eq!(
            vst_controller_create_from_spec(null(), c"".as_ptr(), MGL, DT, &mut ctrl),
            VST_ERR_NULL_POINTER
        );
        // a value out of range: the core's typed error
        let spec = c"kind = \"fixed-gain\"\ndesign_preset = 2.0";
        assert_ne!(
            vst_controller_create_from_spec(joint, spec.as_ptr(), MGL, DT, &mut ctrl),
            VST_OK
        );
        let msg = last_error();
        assert!(msg.contains("preset = 2"), "{msg}");
        vst_joint_destroy(&mut joint);
    }
}
