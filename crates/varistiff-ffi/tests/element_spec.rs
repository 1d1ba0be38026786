//! `vst_joint_create_from_spec`: every element kind from its TOML spec text is the core's
//! element bit for bit, and malformed texts are typed errors naming the key.

use std::ffi::CString;
use std::ptr;
use varistiff::error::vst_last_error_message;
use varistiff::joint::{
    vst_joint_create_from_spec, vst_joint_destroy, vst_joint_spring, VstInertias, VstJoint,
};
use varistiff::VstStatus;
use varistiff_core::catalog;
use varistiff_core::elastic::{CamProfile, CamRollerSpring, ElasticElement};
use varistiff_core::spec::{CamProfileSpec, ElementSpec};

fn nums(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", s.join(", "))
}

/// The TOML text of a spec (f64 Debug is the shortest round-trip form).
fn to_toml(spec: &ElementSpec) -> String {
    let kv = |pairs: &[(&str, f64)]| -> String {
        pairs
            .iter()
            .map(|(k, v)| format!("{k} = {v:?}\n"))
            .collect()
    };
    let head = format!("kind = \"{}\"\n", spec.kind());
    match spec {
        ElementSpec::CamRoller(c) => {
            let body = kv(&[
                ("k", c.k),
                ("sigma_min", c.sigma_min),
                ("sigma_max", c.sigma_max),
                ("phi_max", c.phi_max),
            ]);
            let prof = match &c.profile {
                CamProfileSpec::CircularGroove { rho, radius } => {
                    kv(&[("rho", *rho), ("radius", *radius)])
                }
                CamProfileSpec::Polynomial { coeffs } => format!("coeffs = {}\n", nums(coeffs)),
                CamProfileSpec::Spline {
                    phi_samples,
                    f_samples,
                } => format!(
                    "phi_samples = {}\nf_samples = {}\n",
                    nums(phi_samples),
                    nums(f_samples)
                ),
            };
            format!(
                "{head}{body}[profile]\nkind = \"{}\"\n{prof}",
                c.profile.kind()
            )
        }
        ElementSpec::QuasiAntagonistic(q) => {
            head + &kv(&[
                ("a", q.a),
                ("b", q.b),
                ("sigma_min", q.sigma_min),
                ("sigma_max", q.sigma_max),
                ("phi_max", q.phi_max),
            ])
        }
        ElementSpec::Linear(l) => head + &kv(&[("k", l.k), ("phi_max", l.phi_max)]),
        ElementSpec::SinhAntagonistic(s) => {
            head + &kv(&[
                ("k", s.k),
                ("a", s.a),
                ("sigma_max", s.sigma_max),
                ("deflection_limit", s.deflection_limit),
            ])
        }
        ElementSpec::Bavs(b) => {
            head + &kv(&[
                ("ka", b.ka),
                ("kb", b.kb),
                ("ke", b.ke),
                ("sigma_max", b.sigma_max),
                ("deflection_limit", b.deflection_limit),
            ])
        }
    }
}

fn inertias() -> VstInertias {
    VstInertias {
        j_theta: 0.5,
        j_q: 0.5,
        j_c: 0.005,
        j_r: 0.005,
        j_sigma: 0.005,
        gear_ratio: 100.0,
    }
}

fn from_spec(text: &str) -> Result<*mut VstJoint, (VstStatus, String)> {
    let c = CString::new(text).unwrap();
    let mut j = ptr::null_mut();
    let s = unsafe { vst_joint_create_from_spec(c.as_ptr(), &inertias(), 50.0, &mut j) };
    if s == VstStatus::VST_OK {
        Ok(j)
    } else {
        let mut buf = [0 as std::ffi::c_char; 512];
        unsafe { vst_last_error_message(buf.as_mut_ptr(), buf.len()) };
        let msg = unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) };
        Err((s, msg.to_string_lossy().into_owned()))
    }
}

fn assert_same_spring(j: *const VstJoint, e: &ElasticElement, what: &str) {
    let (lo, hi) = e.sigma_range();
    for i in 0..=3 {
        let sigma = lo + (hi - lo) * f64::from(i) / 3.0;
        let m = e.phi_max(sigma);
        for k in -3..=3 {
            let phi = 0.9 * m * f64::from(k) / 3.0;
            let (mut tau, mut kp) = (0.0, 0.0);
            let s = unsafe { vst_joint_spring(j, phi, sigma, &mut tau, &mut kp) };
            assert_eq!(s, VstStatus::VST_OK, "{what}");
            let ev = e.eval(phi, sigma);
            assert_eq!(tau.to_bits(), ev.tau.to_bits(), "{what} tau");
            assert_eq!(kp.to_bits(), ev.k_phi.to_bits(), "{what} k_phi");
        }
    }
}

#[test]
fn every_kind_from_its_spec_text_is_the_cores_element() {
    let mut elements: Vec<(String, ElasticElement)> = catalog::JOINT_NAMES
        .iter()
        .map(|n| {
            let j = catalog::by_name(n).unwrap().unwrap();
            (n.to_string(), j.element().clone())
        })
        .collect();
    let phi: Vec<f64> = (0..9).map(|i| 0.025 * f64::from(i)).collect();
    let f: Vec<f64> = phi.iter().map(|p| 0.0333 * p * p).collect();
    for (name, profile) in [
        ("spline", CamProfile::from_samples(&phi, &f).unwrap()),
        (
            "polynomial",
            CamProfile::polynomial([0.05, 0.3, 0.0, 0.0]).unwrap(),
        ),
    ] {
        let e = CamRollerSpring::new(1e5, profile, 0.002, 0.03, 0.2).unwrap();
        elements.push((name.into(), ElasticElement::CamRoller(e)));
    }
    for (name, e) in elements {
        let text = to_toml(&e.spec());
        let mut j = from_spec(&text).unwrap_or_else(|err| panic!("{name}: {err:?}\n{text}"));
        assert_same_spring(j, &e, &name);
        unsafe { vst_joint_destroy(&mut j) };
    }
}

#[test]
fn malformed_spec_texts_are_typed_errors_naming_the_key() {
    let qa = "kind = \"quasi_antagonistic\"\na = 15.0\nb = 8.0\nsigma_min = 0.0\n\
              sigma_max = 0.3\nphi_max = 0.2\n";
    let cases = [
        (
            qa.replace("b = 8.0\n", ""),
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "`b`",
        ),
        (
            qa.to_string() + "c = 1.0\n",
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "`c`",
        ),
        (
            qa.replace("a = 15.0", "a = \"big\""),
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "line 2: a = \"big\" has the wrong type",
        ),
        (
            qa.replace("quasi_antagonistic", "rubber"),
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "rubber",
        ),
        (
            "kind = [".to_string(),
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "line 1",
        ),
        (
            qa.replace("a = 15.0", "a = -15.0"),
            VstStatus::VST_ERR_OUT_OF_RANGE,
            "a",
        ),
    ];
    for (text, status, needle) in cases {
        let (s, msg) = from_spec(&text).unwrap_err();
        assert_eq!(s, status, "{text}: {msg}");
        assert!(msg.contains(needle), "{needle} not in {msg}");
        assert!(!msg.contains('\n'), "{msg}");
    }
    let mut j = ptr::null_mut();
    let s = unsafe { vst_joint_create_from_spec(ptr::null(), &inertias(), 1.0, &mut j) };
    assert_eq!(s, VstStatus::VST_ERR_NULL_POINTER);
    assert!(j.is_null());
}
