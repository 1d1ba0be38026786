#!/usr/bin/env bash
# Wheel smoke test (called by scripts/test.sh): builds the abi3 wheel and the sdist, checks the
# wheel with auditwheel, installs it into a fresh venv (no system site-packages) with no
# cargo or rustc on PATH, and there runs `varistiff --version`, `varistiff reproduce`, the
# one-line error of `varistiff bench` outside a checkout, and a smoke subset of the tests.
# This proves the wheel is complete: nothing is compiled or read from the source tree.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=$(python3 -c 'import sys; print(sys.executable)')
WORK=$(mktemp -d "${TMPDIR:-/tmp}/varistiff-wheel.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
t0=$SECONDS

# 1. Build (maturin: a dev dependency). The wheel reuses target/ (the editable install
#    compiled the core already); the sdist only packs the sources.
# the editable build's interpreter and profile (VARISTIFF_PROFILE, scripts/test.sh): no rebuild
maturin build --profile "${VARISTIFF_PROFILE:-release}" --quiet -i "$PY" -o "$WORK/dist"
maturin sdist -o "$WORK/dist" > "$WORK/sdist.log" 2>&1 || { cat "$WORK/sdist.log"; exit 1; }
WHEEL=$(ls "$WORK"/dist/varistiff-*-cp310-abi3-manylinux_*.whl)
# the MuJoCo plugin (scripts/build_mujoco_plugin.sh, run by scripts/test.sh) is in the wheel
"$PY" -m zipfile -l "$WHEEL" > "$WORK/wheel.txt"
grep -q "varistiff/mujoco/libvaristiff_mujoco.so" "$WORK/wheel.txt" \
    || { echo "the wheel has no MuJoCo plugin (run scripts/build_mujoco_plugin.sh)" >&2; exit 1; }
ls "$WORK"/dist/varistiff-*.tar.gz > /dev/null
echo "wheel: $(basename "$WHEEL") (built in $((SECONDS - t0)) s)"

# 2. auditwheel: a manylinux platform tag, and no external shared library to graft.
python3 -m auditwheel show "$WHEEL" | tr -s '\n ' '  ' > "$WORK/auditwheel.txt"  # one line
grep -q 'consistent with the following platform tag: "manylinux_' "$WORK/auditwheel.txt" \
    || { cat "$WORK/auditwheel.txt"; echo "auditwheel: not a manylinux wheel" >&2; exit 1; }
if grep -q 'external shared libraries are required' "$WORK/auditwheel.txt"; then
    cat "$WORK/auditwheel.txt"; echo "auditwheel: the wheel needs libraries it does not ship" >&2
    exit 1
fi

# 3. A fresh venv, PATH without any directory that holds cargo or rustc.
"$PY" -m venv "$WORK/venv"
CLEAN_PATH="$WORK/venv/bin"
IFS=: read -r -a dirs <<< "$PATH"
for d in "${dirs[@]}"; do
    [[ -z "$d" || -e "$d/cargo" || -e "$d/rustc" ]] && continue
    CLEAN_PATH="$CLEAN_PATH:$d"
done
# PYTHONDONTWRITEBYTECODE unset (some machines set it): pip installs without compiling every
# module of the dependencies (18 s of CPU), and Python caches only what the runs import
run() {
    env -u CARGO_HOME -u RUSTUP_HOME -u VIRTUAL_ENV -u PYTHONPATH -u PYTHONDONTWRITEBYTECODE \
        PATH="$CLEAN_PATH" "$@"
}
if run bash -c 'command -v cargo || command -v rustc'; then
    echo "cargo or rustc still on PATH" >&2; exit 1
fi
VPY="$WORK/venv/bin/python"
run "$VPY" -m pip install --quiet --no-compile --disable-pip-version-check "$WHEEL" "pytest>=8"
run "$VPY" - <<'EOF'
import sys, varistiff
assert varistiff.__file__.startswith(sys.prefix), varistiff.__file__  # the wheel, not the tree
print("installed", varistiff.__version__, "at", varistiff.__file__)
EOF
echo "venv with the wheel and its dependencies: $((SECONDS - t0)) s"

# 4. The main job, from a directory outside the checkout.
cd "$WORK"
run varistiff --version
# scripts/test.sh keeps the output (VARISTIFF_WHEEL_REPRODUCE): tests/test_paper.py then checks
# this run's files instead of running the main job a second time
OUT=${VARISTIFF_WHEEL_REPRODUCE:-$WORK/reproduce}
COLUMNS=200 run varistiff reproduce --out "$OUT" > "$WORK/reproduce.log" 2>&1 \
    || { cat "$WORK/reproduce.log"; exit 1; }
cp "$WORK/reproduce.log" "$OUT/stdout.txt"
grep -o '[0-9]*/[0-9]* claims reproduced' "$WORK/reproduce.log"
test -s "$OUT/report.html" && test -s "$OUT/summary.json"
# bench needs the baselines of a source checkout: outside one, exit 2 and one line.
set +e
run varistiff bench --quick > "$WORK/bench.out" 2> "$WORK/bench.err"
status=$?
set -e
if [[ $status -ne 2 || $(wc -l < "$WORK/bench.err") -ne 1 ]] \
    || ! grep -q "source checkout" "$WORK/bench.err"; then
    echo "varistiff bench outside a checkout: status $status, stderr:" >&2
    cat "$WORK/bench.err" >&2; exit 1
fi
echo "bench outside a checkout: $(cat "$WORK/bench.err")"
echo "main job: $((SECONDS - t0)) s"

# 5. A smoke subset of the tests (only the wheel's dependencies and pytest installed).
MPLBACKEND=Agg run "$VPY" -m pytest -p no:cacheprovider --rootdir "$ROOT" \
    "$ROOT/tests/test_version.py" "$ROOT/tests/test_simulate.py" \
    "$ROOT/tests/test_cli_joints.py" "$ROOT/tests/test_joint_file.py" \
    "$ROOT/tests/test_examples.py"
echo "wheel smoke test: $((SECONDS - t0)) s"
