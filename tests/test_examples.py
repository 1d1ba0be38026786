"""Every script in ``examples/`` runs (so that none can rot): each in a fresh directory, with
the Agg backend, and its printed result checked. Examples with a test of their own are named
in ``OWN_TEST``; a new example must be added to one of the two."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: Examples run by another test (file in tests/).
OWN_TEST = {"identify_joint.py": "test_example_identify.py"}


def _final(pattern: str, out: str) -> float:
    m = re.search(pattern, out)
    assert m, f"no match for {pattern!r} in:\n{out}"
    return float(m.group(1))


def _check_quickstart(out: str, cwd: Path) -> None:
    assert "preset for 20 N m at 250 N m/rad:" in out
    assert (cwd / "quickstart.png").stat().st_size > 10_000


def _check_custom_cam(out: str, cwd: Path) -> None:
    # the step to 0.3 rad ends at 1 s; the scheduled controller settles within the run
    assert abs(_final(r"final link angle: (\S+)", out) - 0.3) < 1e-3


def _check_python_controller(out: str, cwd: Path) -> None:
    # motor PD with gravity compensation: near 0.4 rad, short of it by the spring's sag
    assert abs(_final(r"link angle at the end: (\S+)", out) - 0.4) < 0.02


def _check_gym_random_policy(out: str, cwd: Path) -> None:
    # a random policy: the episode runs to its length, the 64 arms stay finite
    assert "Joint-v0: 500 steps" in out
    assert "all finite: True" in out


CHECKS = {
    "quickstart.py": _check_quickstart,
    "custom_cam.py": _check_custom_cam,
    "python_controller.py": _check_python_controller,
    "gym_random_policy.py": _check_gym_random_policy,
}


def test_every_example_is_run_by_a_test():
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    assert scripts == set(CHECKS) | set(OWN_TEST), "add the new example to CHECKS or OWN_TEST"
    tests = Path(__file__).resolve().parent
    assert all((tests / t).is_file() for t in OWN_TEST.values())

#: Examples of an optional extra: skipped where it is not installed (the wheel's smoke test
#: installs the wheel's own dependencies only).
NEEDS = {"gym_random_policy.py": "gymnasium"}


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_runs(name, tmp_path):
    if name in NEEDS:
        pytest.importorskip(NEEDS[name])
    env = {**os.environ, "MPLBACKEND": "Agg"}
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / name)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    CHECKS[name](p.stdout, tmp_path)
