//! The varistiff-core integration tests.
//!
//! One binary for every integration test of the crate (`autotests = false` in Cargo.toml):
//! each file of tests/ is a module here. One link and one compilation of the shared
//! generic code instead of one per file (a cold `cargo test` build spent about a third of
//! its time on ~30 test binaries). Run one file's tests with `cargo test --test suite FILE::`.
//!
//! The allocation tests' counting allocator is the binary's global allocator: it counts
//! per thread, so the tests running beside them stay out of their counts.

#[global_allocator]
static GLOBAL: varistiff_test_support::CountingAllocator =
    varistiff_test_support::CountingAllocator;

mod elastic_common;
mod observer_common;
mod rigid_common;

mod bounded_scheduler;
mod catalog_facts;
mod control_closed_loop;
mod control_robust;
mod control_scheduler;
mod elastic_derivatives;
mod elastic_errors;
mod element_spec;
mod observer_detect;
mod observer_false_positives;
mod observer_lag;
mod observer_no_alloc;
mod observer_torque;
mod preset_roundtrip;
mod reliability_alloc;
mod reliability_limits;
mod reliability_props;
mod rigid_dynamics;
mod rigid_momentum;
mod rigid_no_alloc;
mod rigid_partial;
mod rigid_props;
mod rigid_urdf_errors;
mod robot_control_damping;
mod robot_no_alloc;
mod sim_friction_hysteresis;
mod sim_no_alloc;

#[test]
fn every_test_file_is_a_module_of_the_suite() {
    varistiff_test_support::assert_every_test_file_is_in_the_suite(env!("CARGO_MANIFEST_DIR"), &[]);
}
