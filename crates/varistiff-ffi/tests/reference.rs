//! `vst_reference_default` and `vst_sim_defaults`: the core's default references and rates,
//! read through the C ABI, so that a C loop and the CLI run alike without writing them twice.

use varistiff::error::VstStatus;
use varistiff::reference::*;
use varistiff::types::VstReferenceSample;
use varistiff_core::sim::Reference;
use varistiff_core::spec::ReferenceSpec;

fn sample(r: &VstReference, t: f64) -> VstReferenceSample {
    let mut s = VstReferenceSample::default();
    assert_eq!(
        unsafe { vst_reference_sample(r, t, &mut s) },
        VstStatus::VST_OK
    );
    s
}

#[test]
fn every_default_samples_as_the_cores_reference() {
    for (kind, spec) in ReferenceSpec::defaults().iter().enumerate() {
        let mut r = VstReference::default();
        let st = unsafe { vst_reference_default(kind as u32, &mut r) };
        assert_eq!(st, VstStatus::VST_OK, "kind {kind}");
        assert_eq!(r.kind, kind as u32);
        let core: Reference = spec.to_reference().unwrap();
        for i in 0..=400 {
            let t = i as f64 * 0.01;
            let (a, b) = (sample(&r, t), core.sample(t));
            assert_eq!(
                [a.q, a.dq, a.ddq],
                [b.q, b.dq, b.ddq],
                "kind {kind} at t = {t}"
            );
        }
    }
}

#[test]
fn the_default_step_is_the_clis_move() {
    let mut r = VstReference::default();
    unsafe { vst_reference_default(VstReferenceKind::VST_REFERENCE_SMOOTH_STEP as u32, &mut r) };
    // moves: not at rest at the middle of the move, at rest before and after
    let mid = r.t0 + 0.5 * r.duration;
    assert!(sample(&r, mid).dq > 0.0);
    assert_eq!(sample(&r, r.t0 - 1e-3).q, r.q0);
    assert_eq!(sample(&r, r.t0 + r.duration + 1e-3).q, r.q1);
}

#[test]
fn a_bad_kind_or_null_is_an_error() {
    let mut r = VstReference::default();
    assert_eq!(
        unsafe { vst_reference_default(4, &mut r) },
        VstStatus::VST_ERR_INVALID_ARGUMENT
    );
    assert_eq!(r, VstReference::default(), "unchanged on error");
    assert_eq!(
        unsafe { vst_reference_default(0, core::ptr::null_mut()) },
        VstStatus::VST_ERR_NULL_POINTER
    );
}

#[test]
fn the_default_rates_are_the_cores() {
    use varistiff::plant::vst_sim_defaults;
    let (mut c, mut p) = (0.0, 0.0);
    assert_eq!(
        unsafe { vst_sim_defaults(&mut c, &mut p) },
        VstStatus::VST_OK
    );
    let d = varistiff_core::sim::SimConfig::default();
    assert_eq!((c, p), (d.control_dt, d.physics_dt));
    assert!(c > 0.0 && p > 0.0 && c >= p);
    // NULL: that one is not wanted
    assert_eq!(
        unsafe { vst_sim_defaults(core::ptr::null_mut(), &mut p) },
        VstStatus::VST_OK
    );
}
