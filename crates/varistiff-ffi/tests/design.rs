//! The design choice of the C ABI (issue 14): for each design, the ABI's scheduled
//! controller made from `vst_controller_config_design` commands what the core's
//! `ControllerSpec { design, .. }` (the Python API's controller) commands, bit for bit,
//! along one measured trajectory at a soft preset (with the unbounded optimiser of the
//! Python API), and the two designs differ there.

use std::ptr::null_mut;

use varistiff::controller::*;
use varistiff::error::VstStatus;
use varistiff::joint::*;
use varistiff::types::{VstCommand, VstMeasurement, VstReferenceSample};
use varistiff_core::sim::Reference;
use varistiff_core::spec::{ControllerSpec, DesignSpec};
use varistiff_core::{Controller, Measurement};

/// A smooth made-up trajectory around a 0.3 rad step (the controller only sees it).
pub(crate) fn measurement(t: f64, sigma: f64) -> Measurement {
    let q = 0.3 * (1.0 - (-4.0 * t).exp()) + 0.01 * (7.0 * t).sin();
    let dq = 1.2 * (-4.0 * t).exp() + 0.07 * (7.0 * t).cos();
    Measurement {
        t,
        theta: q + 0.02 + 0.003 * (5.0 * t).cos(),
        dtheta: dq - 0.015 * (5.0 * t).sin(),
        q,
        dq,
        sigma,
        dsigma: 0.0,
    }
}

/// `m` in the C layout.
pub(crate) fn vst_measurement(m: &Measurement) -> VstMeasurement {
    VstMeasurement {
        t: m.t,
        theta: m.theta,
        dtheta: m.dtheta,
        q: m.q,
        dq: m.dq,
        sigma: m.sigma,
        dsigma: m.dsigma,
    }
}

/// The ABI's tau_theta along the trajectory, and the core's.
unsafe fn both(design: VstDesign, spec: DesignSpec) -> (Vec<f64>, Vec<f64>, f64) {
    let mut joint = null_mut();
    assert_eq!(
        vst_joint_create_builtin(c"qa_joint".as_ptr(), &mut joint),
        VstStatus::VST_OK
    );
    let mut sigma = 0.0;
    assert_eq!(
        vst_joint_sigma_from_fraction(joint, 0.1, &mut sigma),
        VstStatus::VST_OK
    );
    let mut cc = std::mem::zeroed::<VstControllerConfig>();
    assert_eq!(
        vst_controller_config_design(joint, design as u32, &mut cc),
        VstStatus::VST_OK
    );
    cc.sigma = sigma;
    // the Python API's unbounded optimiser: at this soft preset the robust design runs with
    // a gain bound active, where the real-time budget (48 evaluations) stops earlier
    cc.eval_budget = 0;
    let mut ctrl = null_mut();
    assert_eq!(
        vst_controller_create_state_feedback(joint, &cc, &mut ctrl),
        VstStatus::VST_OK
    );
    let core_joint = varistiff_core::catalog::qa_joint().unwrap();
    let mut core = ControllerSpec {
        sigma: Some(sigma),
        design: spec,
        ..ControllerSpec::default()
    }
    .build(&core_joint, 0.0)
    .unwrap();
    let reference = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.3,
        t0: 0.0,
        duration: 0.5,
    };
    let (mut ours, mut theirs, mut ks) = (Vec::new(), Vec::new(), 0.0);
    for k in 0..300 {
        let t = f64::from(k) * 1e-3;
        let m = measurement(t, sigma);
        let r = reference.sample(t);
        let vm = vst_measurement(&m);
        let vr: VstReferenceSample = r.into();
        let mut cmd = VstCommand::default();
        assert_eq!(
            vst_controller_step(ctrl, &vm, &vr, &mut cmd),
            VstStatus::VST_OK
        );
        ours.push(cmd.tau_theta);
        ks = cmd.gains.ks;
        theirs.push(core.step(&m, &r).unwrap().tau_theta);
    }
    vst_controller_destroy(&mut ctrl);
    vst_joint_destroy(&mut joint);
    (ours, theirs, ks)
}

#[test]
fn paper_design_equals_the_cores_paper_design() {
    let (ours, theirs, ks) = unsafe { both(VstDesign::VST_DESIGN_PAPER, DesignSpec::Paper) };
    for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "step {k}: {a} vs {b}");
    }
    assert!(ks >= 0.0, "the paper's bounds keep ks >= 0: {ks}");
}

#[test]
fn robust_design_equals_the_cores_robust_design_and_differs_from_the_papers() {
    let (ours, theirs, ks) = unsafe { both(VstDesign::VST_DESIGN_ROBUST, DesignSpec::Robust) };
    for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "step {k}: {a} vs {b}");
    }
    // the floor at this soft preset needs ks < 0 (docs/control.md Sec. 9)
    assert!(ks < 0.0, "{ks}");
    let (paper, _, _) = unsafe { both(VstDesign::VST_DESIGN_PAPER, DesignSpec::Paper) };
    let diff = ours
        .iter()
        .zip(&paper)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff > 1e-3, "the designs command different torques: {diff}");
}

#[test]
fn bad_design_values_are_error_codes() {
    unsafe {
        let mut joint = null_mut();
        assert_eq!(
            vst_joint_create_builtin(c"qa_joint".as_ptr(), &mut joint),
            VstStatus::VST_OK
        );
        let mut cc = std::mem::zeroed::<VstControllerConfig>();
        assert_eq!(
            vst_controller_config_design(joint, 7, &mut cc),
            VstStatus::VST_ERR_INVALID_ARGUMENT
        );
        assert_eq!(
            vst_controller_config_default(joint, &mut cc),
            VstStatus::VST_OK
        );
        // the core's default design, the Python API's and the CLI's (since ABI 0.2)
        assert_eq!(cc.design, VstDesign::VST_DESIGN_ROBUST as u32);
        cc.design = 2;
        let mut ctrl = null_mut();
        assert_eq!(
            vst_controller_create_state_feedback(joint, &cc, &mut ctrl),
            VstStatus::VST_ERR_INVALID_ARGUMENT
        );
        cc.design = VstDesign::VST_DESIGN_PAPER as u32;
        cc.integral_ratio = 0.25;
        assert_eq!(
            vst_controller_create_state_feedback(joint, &cc, &mut ctrl),
            VstStatus::VST_ERR_INVALID_ARGUMENT
        );
        assert!(ctrl.is_null());
        vst_joint_destroy(&mut joint);
    }
}
