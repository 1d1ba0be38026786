//! The element spec: a lossless round trip for every element kind and profile, and
//! bit-identical torque and stiffness of `build(spec())`.

use crate::elastic_common::all_elements;
use varistiff_core::spec::{ElementSpec, ELEMENT_KINDS};

#[test]
fn every_element_round_trips_through_its_spec_bit_for_bit() {
    let elements = all_elements();
    for info in ELEMENT_KINDS {
        assert!(
            elements.iter().any(|(_, e)| e.kind() == info.kind),
            "no test element of kind {}",
            info.kind
        );
    }
    for (name, e) in elements {
        let spec = e.spec();
        assert_eq!(spec.kind(), e.kind(), "{name}");
        let back = spec.build().unwrap();
        assert_eq!(back, e, "{name}");
        assert_eq!(back.spec(), spec, "{name}");
        let (lo, hi) = e.sigma_range();
        for i in 0..=4 {
            let sigma = lo + (hi - lo) * f64::from(i) / 4.0;
            let m = e.phi_max(sigma);
            for j in -5..=5 {
                let phi = m * f64::from(j) / 5.0;
                let (a, b) = (e.eval(phi, sigma), back.eval(phi, sigma));
                assert_eq!(a.tau.to_bits(), b.tau.to_bits(), "{name} tau");
                assert_eq!(a.k_phi.to_bits(), b.k_phi.to_bits(), "{name} k_phi");
                assert_eq!(a.potential.to_bits(), b.potential.to_bits(), "{name} V");
            }
        }
    }
}

#[test]
fn a_spec_survives_serialisation_and_rejects_a_perturbed_parameter() {
    for (name, e) in all_elements() {
        let json = serde_json::to_value(e.spec()).unwrap();
        let spec: ElementSpec = serde_json::from_value(json.clone()).unwrap();
        // same kind, same keys; a value far outside its range is a typed error naming it
        assert_eq!(spec.kind(), e.kind(), "{name}");
        let first = ELEMENT_KINDS
            .iter()
            .find(|k| k.kind == e.kind())
            .unwrap()
            .params[0]
            .name;
        let mut bad = json.clone();
        bad[first] = serde_json::json!(-1.0);
        let bad: ElementSpec = serde_json::from_value(bad).unwrap();
        let err = bad.build().unwrap_err();
        assert_eq!(err.parameter(), first, "{name}: {err}");
    }
}

#[test]
fn the_torque_scales_scale_torque_stiffness_and_potential() {
    for (name, e) in all_elements() {
        let info = ELEMENT_KINDS.iter().find(|k| k.kind == e.kind()).unwrap();
        let mut json = serde_json::to_value(e.spec()).unwrap();
        let mut n = 0;
        for p in info.params.iter().filter(|p| p.torque_scale) {
            json[p.name] = serde_json::json!(json[p.name].as_f64().unwrap() * 2.0);
            n += 1;
        }
        assert!(n > 0, "{name}: no torque scale");
        let scaled: ElementSpec = serde_json::from_value(json).unwrap();
        let scaled = scaled.build().unwrap();
        let (lo, hi) = e.sigma_range();
        let sigma = 0.5 * (lo + hi);
        for f in [-0.8, 0.3, 0.9] {
            let phi = f * e.phi_max(sigma);
            let (a, b) = (e.eval(phi, sigma), scaled.eval(phi, sigma));
            for (x, y) in [
                (a.tau, b.tau),
                (a.k_phi, b.k_phi),
                (a.potential, b.potential),
            ] {
                assert!(
                    (y - 2.0 * x).abs() <= 1e-12 * x.abs().max(1e-300),
                    "{name}: {x} {y}"
                );
            }
        }
    }
}
