#!/usr/bin/env bash
# Runs every test: Rust (core and C ABI unit, property and integration tests, the C and C++
# examples under valgrind), the wheel in a fresh venv, and Python (pytest on every core).
# Installs what it needs itself (into the active Python), so it works on a fresh clone.
#
# The Rust code is compiled once per profile: one interpreter for every build (PYO3_PYTHON:
# pyo3's build script, and so everything above it, is not rerun between the editable install
# and the wheel), core and C ABI tests in one cargo invocation, and one feature set for the
# core's dependencies in every build (crates/varistiff-core/Cargo.toml), so that the tests,
# the extension, the C ABI and the plugin link one compiled core. The integration tests are
# one binary per crate (tests/suite.rs). Work that leaves a core idle
# runs beside work that does not: pip installs the dependencies (disk, one core) while cargo
# compiles the tests; the wheel's venv and the C examples under valgrind run while cargo runs
# its tests (their long property tests use one core). Each phase prints its time, background
# jobs theirs; pytest runs last, so that its closing line ends the log.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=$(python3 -c 'import sys; print(sys.executable)')
export PYO3_PYTHON="$PY" VARISTIFF_PYTHON="$PY"
# One cargo profile for every build here (Cargo.toml: release's optimisation without its LTO
# and single codegen unit): the editable install, the tests, the C ABI, the plugin and the
# smoke wheel share one compiled core. The release wheel itself is built by maturin --release.
export VARISTIFF_PROFILE=${VARISTIFF_PROFILE:-ci-test}
export MATURIN_PEP517_ARGS="--profile $VARISTIFF_PROFILE"
# pip byte-compiles what it installs: keep it. Where PYTHONDONTWRITEBYTECODE is set (this
# machine's environment) Python never caches what it compiles, so without pip's .pyc files
# every process of the tests would compile numpy, scipy, pandas, matplotlib anew.
# Every phase keeps both cores busy with its own jobs (cargo, pytest's one worker per core):
# OpenBLAS's threads would only spin against them. Measured: identify's least squares took
# 16 s of CPU with two BLAS threads against 7 s with one, on a loaded machine.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1} OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
PIP=("$PY" -m pip install --quiet --disable-pip-version-check)
LOGS=$(mktemp -d "${TMPDIR:-/tmp}/varistiff-test.XXXXXX")
declare -A JOBS=()
kill_tree() {
    local child
    for child in $(pgrep -P "$1"); do kill_tree "$child"; done
    kill "$1" 2> /dev/null || true
}
stop_jobs() {  # on failure or Ctrl-C: no background job outlives the run
    for pid in "${JOBS[@]}"; do kill_tree "$pid"; done
    rm -rf "$LOGS"
}
trap stop_jobs EXIT
t_all=$SECONDS
t=$SECONDS
phase() { echo "=== phase $1: $((SECONDS - t)) s"; t=$SECONDS; }
# start NAME CMD...: CMD in the background, its output kept for `join NAME`
start() {
    local name=$1
    shift
    (
        s=$SECONDS
        if "$@"; then rc=0; else rc=$?; fi
        echo "=== background $name: $((SECONDS - s)) s"
        exit $rc
    ) > "$LOGS/$name.log" 2>&1 &
    JOBS[$name]=$!
}
# join NAME: waits for it and prints its output; its failure fails the run
join() {
    local name=$1 rc=0
    wait "${JOBS[$name]}" || rc=$?
    unset "JOBS[$name]"
    cat "$LOGS/$name.log"
    if [[ $rc -ne 0 ]]; then echo "test.sh: $name failed (exit $rc)" >&2; exit "$rc"; fi
}

# 1. The Python dependencies beside the Rust tests' compilation and the lints of the crates
#    that need no Python package. Without tomllib (Python 3.10) one plain install instead.
if python3 scripts/requirements.py dev > "$LOGS/requirements.txt"; then
    start dependencies "${PIP[@]}" -r "$LOGS/requirements.txt"
else
    "${PIP[@]}" -e ".[dev]"
fi
cargo fmt --all -- --check
cargo test -p varistiff-core -p varistiff-ffi --profile "$VARISTIFF_PROFILE" --no-run --quiet
cargo clippy -p varistiff-core -p varistiff-ffi -p varistiff-bench --all-targets --quiet -- -D warnings
phase "cargo test build, fmt, clippy (core, C ABI)"
if [[ -n "${JOBS[dependencies]:-}" ]]; then
    join dependencies
    phase "waiting for pip"
    # the dependencies (maturin among them) are there: no isolated build env to set up
    "${PIP[@]}" --no-deps --no-build-isolation -e .
fi
# the package's own .pyc files, once: with PYTHONDONTWRITEBYTECODE set Python would compile
# varistiff anew in each of the hundreds of processes the tests start (0.1 s of CPU each)
"$PY" -m compileall -q -j 0 python/varistiff benchmarks
phase "editable build"

# 2. What needs the Python packages: ruff, the MuJoCo plugin (the mujoco wheel's headers).
ruff check python tests benchmarks examples scripts docs/tutorials
PYTHON="$PY" bash scripts/build_mujoco_plugin.sh
MUJOCO_INCLUDE_DIR=$("$PY" -c 'import mujoco, os; print(os.path.dirname(mujoco.HEADERS_DIR))')
export MUJOCO_INCLUDE_DIR
cargo clippy -p varistiff-mujoco --all-targets --quiet -- -D warnings
cargo clippy -p varistiff-python --quiet -- -D warnings
cargo build -p varistiff-ffi --profile "$VARISTIFF_PROFILE" --quiet
phase "ruff, MuJoCo plugin, clippy (plugin, Python glue)"

# 3. The Rust tests, with the wheel's venv and the C examples beside them.
start "C ABI examples, valgrind" bash scripts/test_ffi.sh
# the wheel runs the main job; tests/test_paper.py checks that run's files (not a second run)
export VARISTIFF_WHEEL_REPRODUCE="$LOGS/wheel-reproduce"
start "wheel" bash scripts/test_wheel.sh
cargo test -p varistiff-core -p varistiff-ffi --profile "$VARISTIFF_PROFILE"
phase "cargo test (run)"
# the core's API reference: every public item documented (docs/about-docs.md)
RUSTDOCFLAGS="-D missing_docs -D warnings" cargo doc -p varistiff-core --no-deps --quiet
phase "cargo doc"
join "C ABI examples, valgrind"
# the wheel in a fresh venv without Rust (the docs site is built by tests/test_docs.py)
join "wheel"
phase "waiting for the C examples and the wheel"
echo "=== before pytest: $((SECONDS - t_all)) s"
# loadgroup: a module marked xdist_group (a costly module-scoped fixture) runs on one worker
"$PY" -m pytest tests -n "${PYTEST_WORKERS:-auto}" --dist loadgroup -p no:cacheprovider \
    --durations=30
