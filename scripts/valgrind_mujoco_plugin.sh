#!/usr/bin/env bash
# The MuJoCo plugin natively under valgrind memcheck: a C driver
# (crates/varistiff-mujoco/tests/run_model.c, -Wall -Wextra -Werror) loads the plugin and
# exported planar_2r MJCFs (state-feedback, 0.05 s of a 0.5 s move; and the modal controller
# on MuJoCo's own dynamics, dynamics="mujoco", with its scratch data; and state feedback with
# the collision observer, a band-pass and the float reaction, then with retract, its
# threshold low enough that it detects and reacts within the run; and the full model (4),
# act = [phi, p_theta], under state feedback), steps each, copies and
# resets the data and frees everything; any invalid access or definite leak fails. Needs gcc, valgrind and
# the mujoco package of $PYTHON (default python3); builds the plugin first.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
PYTHON=$PY scripts/build_mujoco_plugin.sh
MJ=$("$PY" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
LIB=$(ls "$MJ"/libmujoco.so.* | head -1)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/varistiff-mjvg.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
gcc -std=c11 -O1 -g -Wall -Wextra -Werror -pedantic -I "$MJ/include" \
    crates/varistiff-mujoco/tests/run_model.c "$LIB" -Wl,-rpath,"$MJ" -o "$WORK/run_model"
"$PY" - "$WORK/model.xml" "$WORK/model_mujoco.xml" "$WORK/model_observer.xml" \
    "$WORK/model_retract.xml" "$WORK/model_full.xml" <<'PYEOF'
import sys
import varistiff as vs
import varistiff.mujoco as vm
observer = vs.Observer(gain=50.0, threshold=1e-9, band=(1.0, 100.0))
for path, options in zip(
    sys.argv[1:],
    [
        {"controller": "state-feedback"},
        {"controller": "modal", "dynamics": "mujoco"},
        {"controller": "state-feedback", "observer": observer, "reaction": "float"},
        {"controller": "modal", "observer": observer, "reaction": "retract"},
        {"controller": "state-feedback", "model": "full"},
    ],
):
    xml = vm.export_mjcf("planar_2r", reference="step", q1=[0.3, -0.2], t0=0.0,
                         move_duration=0.5, **options)
    # contacts off: valgrind does not decode an instruction of libmujoco's collision code
    # (SIGILL in mj_collision), which is MuJoCo's, not the plugin's; the export disables
    # them itself (planar_2r's links cannot touch without an obstacle)
    assert 'contact="disable"' in xml, "the export no longer disables planar_2r's contacts"
    open(path, "w").write(xml)
PYEOF
for model in model.xml model_mujoco.xml model_observer.xml model_retract.xml model_full.xml; do
    valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
        "$WORK/run_model" python/varistiff/mujoco/libvaristiff_mujoco.so "$WORK/$model" 500
done
