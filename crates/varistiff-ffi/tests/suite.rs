//! The C ABI's integration tests (the header's freshness check is its own binary, `--test header`).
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

mod common;
mod controller_spec;
mod design;
mod element_spec;
mod no_alloc;
mod observer;
mod plant_integrator;
mod reference;
mod robot;
mod robot_dynamics;
mod robot_plant_config;
mod signals;
mod transmission;

#[test]
fn every_test_file_is_a_module_of_the_suite() {
    varistiff_test_support::assert_every_test_file_is_in_the_suite(
        env!("CARGO_MANIFEST_DIR"),
        &["header"],
    );
}
