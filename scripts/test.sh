#!/usr/bin/env bash
# Runs every test: Rust (core and C ABI unit, property and integration tests, the C and C++
# examples under valgrind), the wheel in a fresh venv, and Python (pytest on every core).
# Installs what it needs itself (into the active Python), so it works on a fresh clone.
#
# The Rust code is compiled once per profile: one interpreter for every build (PYO3_PYTHON:
# pyo3's build script, and so everything above it, is not rerun between the editable install
# and the wheel), core and C ABI tests in one cargo invocation. Each phase prints its time;
# pytest runs last, so that its closing line ends the log.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=$(python3 -c 'import sys; print(sys.executable)')
export PYO3_PYTHON="$PY" VARISTIFF_PYTHON="$PY"
# One cargo profile for every build here (Cargo.toml: release's optimisation without its LTO
# and single codegen unit): the editable install, the tests, the C ABI, the plugin and the
# smoke wheel share one compiled core. The release wheel itself is built by maturin --release.
export VARISTIFF_PROFILE=${VARISTIFF_PROFILE:-ci-test}
export MATURIN_PEP517_ARGS="--profile $VARISTIFF_PROFILE"
t_all=$SECONDS
t=$SECONDS
phase() { echo "=== phase $1: $((SECONDS - t)) s"; t=$SECONDS; }

"$PY" -m pip install --quiet --disable-pip-version-check -e ".[dev]"
phase "install (editable build)"
# the MuJoCo actuator plugin, against the installed mujoco wheel's headers (the wheel ships it)
PYTHON="$PY" bash scripts/build_mujoco_plugin.sh
MUJOCO_INCLUDE_DIR=$("$PY" -c 'import mujoco, os; print(os.path.dirname(mujoco.HEADERS_DIR))')
export MUJOCO_INCLUDE_DIR
phase "MuJoCo plugin"
cargo fmt --all -- --check
ruff check python tests benchmarks examples scripts docs/tutorials
cargo clippy -p varistiff-core -p varistiff-ffi -p varistiff-mujoco --all-targets --quiet -- -D warnings
cargo clippy -p varistiff-python --quiet -- -D warnings
phase "fmt, ruff, clippy"
cargo test -p varistiff-core -p varistiff-ffi --profile "$VARISTIFF_PROFILE"
phase "cargo test"
bash scripts/test_ffi.sh
phase "C ABI examples, valgrind"
# the core's API reference: every public item documented (docs/about-docs.md)
RUSTDOCFLAGS="-D missing_docs -D warnings" cargo doc -p varistiff-core --no-deps --quiet
phase "cargo doc"
# the wheel in a fresh venv without Rust (the docs site is built by tests/test_docs.py)
bash scripts/test_wheel.sh
phase "wheel"
echo "=== before pytest: $((SECONDS - t_all)) s"
"$PY" -m pytest tests -n "${PYTEST_WORKERS:-auto}" -p no:cacheprovider --durations=30
