//! Property tests: the algorithms never panic, for any finite or non-finite q, dq, tau;
//! finite inputs give finite outputs, and non-finite ones propagate (no hidden clamping).

use crate::rigid_common;

use proptest::prelude::*;
use varistiff_core::rigid::*;

fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn no_panic_for_any_numbers(
        which in 0usize..4,
        vals in proptest::collection::vec(any_number(), 28),
    ) {
        let m = &rigid_common::all_models()[which];
        let n = m.nv();
        let (q, dq, tau, arm) = (&vals[0..n], &vals[7..7 + n], &vals[14..14 + n], &vals[21..21 + n]);
        let mut d = RigidBodyData::new(m);
        let (mut out, mut mat) = (vec![0.0; n], vec![0.0; n * n]);
        aba(m, &mut d, q, dq, tau, arm, &mut out).unwrap();
        rnea(m, &mut d, q, dq, tau, &mut out).unwrap();
        nonlinear_effects(m, &mut d, q, dq, &mut out).unwrap();
        crba(m, &mut d, q, &mut mat).unwrap();
        gravity_torque(m, &mut d, q, &mut out).unwrap();
        gravity_jacobian(m, &mut d, q, &mut mat).unwrap();
        let _ = kinetic_energy(m, &mut d, q, dq).unwrap();
        let _ = potential_energy(m, &mut d, q).unwrap();
    }

    #[test]
    fn finite_in_finite_out(
        which in 0usize..4,
        vals in proptest::collection::vec(-10.0..10.0f64, 21),
    ) {
        let m = &rigid_common::all_models()[which];
        let n = m.nv();
        let (q, dq, tau) = (&vals[0..n], &vals[7..7 + n], &vals[14..14 + n]);
        let mut d = RigidBodyData::new(m);
        let (mut out, mut mat) = (vec![0.0; n], vec![0.0; n * n]);
        aba(m, &mut d, q, dq, tau, &[], &mut out).unwrap();
        prop_assert!(out.iter().all(|v| v.is_finite()));
        crba(m, &mut d, q, &mut mat).unwrap();
        prop_assert!(mat.iter().all(|v| v.is_finite()));
        gravity_jacobian(m, &mut d, q, &mut mat).unwrap();
        prop_assert!(mat.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn nan_in_q_propagates(which in 0usize..4, k in 0usize..7) {
        let m = &rigid_common::all_models()[which];
        let n = m.nv();
        let mut q = vec![0.1; n];
        q[k % n] = f64::NAN;
        let mut d = RigidBodyData::new(m);
        let mut out = vec![0.0; n];
        aba(m, &mut d, &q, &vec![0.0; n], &vec![0.0; n], &[], &mut out).unwrap();
        prop_assert!(out.iter().any(|v| v.is_nan()));
    }
}
