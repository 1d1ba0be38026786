//! Shared helpers of the rigid-body tests: the built-in and test URDFs, random states.
#![allow(dead_code)]

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use varistiff_core::rigid::RigidBodyModel;

pub fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/varistiff/data/robots")
}

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

pub fn builtin(name: &str) -> RigidBodyModel {
    RigidBodyModel::from_urdf_file(robots_dir().join(format!("{name}.urdf"))).unwrap()
}

pub fn test_model(name: &str) -> RigidBodyModel {
    RigidBodyModel::from_urdf_file(data_dir().join(format!("{name}.urdf"))).unwrap()
}

/// Every model the algorithm tests run on.
pub fn all_models() -> Vec<RigidBodyModel> {
    vec![
        builtin("planar_2r"),
        builtin("arm7"),
        test_model("branched"),
        test_model("one_link"),
    ]
}

pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

pub fn uniform(r: &mut Pcg64, n: usize, half_width: f64) -> Vec<f64> {
    (0..n)
        .map(|_| r.gen_range(-half_width..half_width))
        .collect()
}

/// max |a - b| / max(1, max |b|).
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}
