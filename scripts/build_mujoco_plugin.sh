#!/usr/bin/env bash
# Builds the MuJoCo actuator plugin (crates/varistiff-mujoco: the C ABI and src/plugin.c,
# compiled with -Wall -Wextra -Werror against the mujoco wheel's headers) and installs it
# as python/varistiff/mujoco/libvaristiff_mujoco.so, where the wheel and an editable
# install find it (varistiff.mujoco.plugin_path()). Run it before `maturin build`.
# PYTHON: the interpreter whose mujoco package gives the headers (default python3).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [[ -z "${MUJOCO_INCLUDE_DIR:-}" ]]; then
    MUJOCO_INCLUDE_DIR=$("$PY" -c 'import mujoco, os; print(os.path.dirname(mujoco.HEADERS_DIR))')
fi
export MUJOCO_INCLUDE_DIR
PROFILE=${VARISTIFF_PROFILE:-release}  # scripts/test.sh builds everything in one profile
cargo build -p varistiff-mujoco --profile "$PROFILE" --quiet
dest=python/varistiff/mujoco/libvaristiff_mujoco.so
# copy then rename: a concurrent reader (pytest -n 2) never sees half a file
tmp=$(mktemp "$dest.XXXXXX")
cp "target/$PROFILE/libvaristiff_mujoco.so" "$tmp"
chmod 755 "$tmp"
mv -f "$tmp" "$dest"
