//! Criterion benchmarks of the rigid-body algorithms on the built-in `arm7` (7 revolute
//! joints): aba (without and with armature), rnea, crba, gravity_torque, gravity_jacobian.
//! Target (issue 10): aba at most 1 us. Compared with Pinocchio from Python in
//! `benchmarks/rigid_vs_pinocchio.py`; numbers in docs/performance.md.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use varistiff_core::rigid::{
    aba, crba, gravity_jacobian, gravity_torque, rnea, RigidBodyData, RigidBodyModel,
};

fn arm7() -> RigidBodyModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../python/varistiff/data/robots/arm7.urdf");
    RigidBodyModel::from_urdf_file(path).expect("arm7.urdf")
}

fn rigid(c: &mut Criterion) {
    let m = arm7();
    let mut d = RigidBodyData::new(&m);
    let q = [0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2];
    let dq = [0.5, -0.3, 0.8, -1.1, 0.6, 0.4, -0.9];
    let tau = [3.0, -10.0, 2.0, 5.0, -1.0, 0.5, 0.1];
    let arm = [0.2, 0.2, 0.1, 0.1, 0.05, 0.05, 0.02];
    let (mut out, mut mat) = ([0.0; 7], [0.0; 49]);
    let mut g = c.benchmark_group("rigid_arm7");
    g.measurement_time(Duration::from_secs(3));
    g.warm_up_time(Duration::from_secs(1));
    g.bench_function("aba", |b| {
        b.iter(|| aba(&m, &mut d, black_box(&q), &dq, &tau, &[], &mut out).unwrap())
    });
    g.bench_function("aba_armature", |b| {
        b.iter(|| aba(&m, &mut d, black_box(&q), &dq, &tau, &arm, &mut out).unwrap())
    });
    g.bench_function("rnea", |b| {
        b.iter(|| rnea(&m, &mut d, black_box(&q), &dq, &tau, &mut out).unwrap())
    });
    g.bench_function("crba", |b| {
        b.iter(|| crba(&m, &mut d, black_box(&q), &mut mat).unwrap())
    });
    g.bench_function("gravity_torque", |b| {
        b.iter(|| gravity_torque(&m, &mut d, black_box(&q), &mut out).unwrap())
    });
    g.bench_function("gravity_jacobian", |b| {
        b.iter(|| gravity_jacobian(&m, &mut d, black_box(&q), &mut mat).unwrap())
    });
    g.finish();
}

criterion_group!(benches, rigid);
criterion_main!(benches);
