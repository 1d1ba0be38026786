#!/usr/bin/env bash
# Runs every test: Rust (core unit + property tests) and Python (pytest).
# Installs what it needs itself, so it works on a fresh clone.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -e ".[dev]"
cargo fmt --all -- --check
cargo clippy -p varistiff-core --all-targets --quiet -- -D warnings
cargo clippy -p varistiff-python --quiet -- -D warnings
cargo clippy -p varistiff-ffi --all-targets --quiet -- -D warnings
cargo test -p varistiff-core --release
cargo test -p varistiff-ffi --release
bash scripts/test_ffi.sh
ruff check python tests benchmarks examples scripts docs/tutorials
# the core's API reference: every public item documented (docs/about-docs.md)
RUSTDOCFLAGS="-D missing_docs -D warnings" cargo doc -p varistiff-core --no-deps --quiet
# the wheel in a fresh venv without Rust (the docs site is built by tests/test_docs.py)
bash scripts/test_wheel.sh
python3 -m pytest tests
