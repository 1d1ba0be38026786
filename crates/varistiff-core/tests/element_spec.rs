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
