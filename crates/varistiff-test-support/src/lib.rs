//! Test support shared by the workspace's test binaries (dev-only, never published).
//!
//! [`CountingAllocator`] is a global allocator that counts the allocations (and
//! reallocations) made by each thread; a test binary installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: varistiff_test_support::CountingAllocator =
//!     varistiff_test_support::CountingAllocator;
//! ```
//!
//! and asserts "no allocation" with [`counted`] (the allocations of one closure) or
//! [`thread_allocations`] (a running total). Counting per thread keeps the test harness's
//! other threads out of the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // const-initialised and without a destructor: reading it never allocates.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run while the thread's locals are torn down.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

/// The system allocator, counting each thread's `alloc`, `alloc_zeroed` and `realloc`.
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The number of allocations the current thread has made so far (0 unless
/// [`CountingAllocator`] is the binary's global allocator).
pub fn thread_allocations() -> usize {
    ALLOCS.with(Cell::get)
}

/// Runs `f` and returns its result and the number of allocations the current thread made
/// while it ran.
pub fn counted<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = thread_allocations();
    let r = f();
    (r, thread_allocations() - before)
}

/// Asserts that every `tests/*.rs` file of the crate at `manifest_dir` is a module of its
/// one integration-test binary, `tests/suite.rs` (`autotests = false`: cargo builds no
/// other file, so a new test file missing there would never run), except the files in
/// `own_binaries`, which Cargo.toml declares as their own `[[test]]`.
pub fn assert_every_test_file_is_in_the_suite(manifest_dir: &str, own_binaries: &[&str]) {
    let dir = std::path::Path::new(manifest_dir).join("tests");
    let suite = std::fs::read_to_string(dir.join("suite.rs")).expect("tests/suite.rs");
    let declared: Vec<&str> = suite
        .lines()
        .filter_map(|l| l.strip_prefix("mod ")?.strip_suffix(';'))
        .collect();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("tests/") {
        let path = entry.expect("a tests/ entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("rs") {
            continue;
        }
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        if stem != "suite" && !own_binaries.contains(&stem) && !declared.contains(&stem) {
            missing.push(stem.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "add `mod NAME;` to tests/suite.rs for {missing:?}"
    );
}
