#!/usr/bin/env bash
# Fast rebuild of the extension for an editable install (developers only).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -p varistiff-python --release --quiet
cp target/release/lib_core.so python/varistiff/_core.abi3.so
