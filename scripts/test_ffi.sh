#!/usr/bin/env bash
# The C ABI: builds the static/shared library with cargo, the C and C++ examples with
# -Wall -Wextra -Werror, runs the error test natively and under valgrind memcheck, and a
# short timing run (its figures are reported, never asserted: docs/embedding.md).
# Needs gcc, g++, make and valgrind.
set -euo pipefail
cd "$(dirname "$0")/.."
PROFILE=${VARISTIFF_PROFILE:-release}  # scripts/test.sh builds everything in one profile
cargo build -p varistiff-ffi --profile "$PROFILE" --quiet
test -f "target/$PROFILE/libvaristiff.a" && test -f "target/$PROFILE/libvaristiff.so"
make -C examples/c all
make -C examples/c check
./examples/c/rt_timing --steps 20000
# lockstep smoke runs: identical handles must give bit-identical commands (exit 1 otherwise)
./examples/c/rt_timing --steps 20000 --lockstep 3 --lag 100 > /dev/null
./examples/c/robot_loop python/varistiff/data/robots/arm7.urdf --duration 0.5 --repeat 0.3 \
    --lockstep 3 --lag 50 > /dev/null
# the MuJoCo plugin under valgrind memcheck, on a short model (contacts off: valgrind cannot
# decode an instruction of libmujoco's collision code)
PYTHON="${VARISTIFF_PYTHON:-python3}" bash scripts/valgrind_mujoco_plugin.sh
