//! Fixed-work runs of the rigid-body algorithms on `arm7`, for instruction counters
//! (callgrind) and whole-process timers, like `benches/profile.rs`:
//!
//!     cargo bench -p varistiff-bench --bench rigid_profile            # all, 100,000 calls each
//!     valgrind --tool=callgrind target/release/deps/rigid_profile-<hash> aba 10000
//!
//! Workloads: `none` (start-up only, to subtract), `aba`, `rnea`, `crba`,
//! `gravity_jacobian`. Prints the wall time per call.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use varistiff_core::rigid::{aba, crba, gravity_jacobian, rnea, RigidBodyData, RigidBodyModel};

const WORKLOADS: [&str; 5] = ["none", "aba", "rnea", "crba", "gravity_jacobian"];

fn run(which: &str, reps: usize) -> f64 {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../python/varistiff/data/robots/arm7.urdf");
    let m = RigidBodyModel::from_urdf_file(path).expect("arm7.urdf");
    let mut d = RigidBodyData::new(&m);
    let q = [0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2];
    let dq = [0.5, -0.3, 0.8, -1.1, 0.6, 0.4, -0.9];
    let tau = [3.0, -10.0, 2.0, 5.0, -1.0, 0.5, 0.1];
    let (mut out, mut mat) = ([0.0; 7], [0.0; 49]);
    let t0 = Instant::now();
    for _ in 0..reps {
        match which {
            "aba" => aba(&m, &mut d, black_box(&q), &dq, &tau, &[], &mut out).unwrap(),
            "rnea" => rnea(&m, &mut d, black_box(&q), &dq, &tau, &mut out).unwrap(),
            "crba" => crba(&m, &mut d, black_box(&q), &mut mat).unwrap(),
            "gravity_jacobian" => gravity_jacobian(&m, &mut d, black_box(&q), &mut mat).unwrap(),
            _ => {}
        }
        black_box((&out, &mat));
    }
    t0.elapsed().as_secs_f64() / reps as f64
}

fn main() {
    // `cargo bench` passes `--bench`; positional arguments select one workload.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let reps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let chosen: Vec<&str> = match args.first() {
        Some(w) if WORKLOADS.contains(&w.as_str()) => vec![w.as_str()],
        _ => WORKLOADS[1..].to_vec(),
    };
    for w in chosen {
        println!("{w:18} {:8.1} ns/call", run(w, reps) * 1e9);
    }
}
