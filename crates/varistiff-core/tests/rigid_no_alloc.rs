//! The rigid-body algorithms allocate nothing: a counting global allocator sees zero
//! allocations across many calls of aba, rnea, crba, gravity_torque, gravity_jacobian,
//! nonlinear_effects and the energies (only loading the model and the workspace allocate).

use crate::rigid_common;

use varistiff_core::rigid::*;
use varistiff_test_support::thread_allocations;

#[test]
fn algorithms_do_not_allocate() {
    for m in rigid_common::all_models() {
        let n = m.nv();
        let mut d = RigidBodyData::new(&m);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.5).collect();
        let dq: Vec<f64> = (0..n).map(|i| 0.2 - 0.1 * i as f64).collect();
        let arm = vec![0.05; n];
        let (mut out, mut mat) = (vec![0.0; n], vec![0.0; n * n]);
        let mut sink = 0.0;
        let before = thread_allocations();
        for k in 0..200 {
            let qk = &q[..];
            aba(&m, &mut d, qk, &dq, &dq, &arm, &mut out).unwrap();
            rnea(&m, &mut d, qk, &dq, &arm, &mut out).unwrap();
            crba(&m, &mut d, qk, &mut mat).unwrap();
            gravity_torque(&m, &mut d, qk, &mut out).unwrap();
            gravity_jacobian(&m, &mut d, qk, &mut mat).unwrap();
            nonlinear_effects(&m, &mut d, qk, &dq, &mut out).unwrap();
            sink += kinetic_energy(&m, &mut d, qk, &dq).unwrap();
            sink += potential_energy(&m, &mut d, qk).unwrap() * k as f64;
            // a failing call allocates nothing either
            assert!(crba(&m, &mut d, qk, &mut out).is_err() || n == 1);
        }
        let after = thread_allocations();
        assert!(sink.is_finite());
        assert_eq!(
            after - before,
            0,
            "{}: {} allocations",
            m.name(),
            after - before
        );
    }
}
