"""The worked example of docs/identify.md runs end to end: CSV -> joint file -> simulation."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import varistiff as vs

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "identify_joint.py"


@pytest.mark.slow
def test_identify_joint_example(tmp_path):
    p = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    for name in ("bench.csv", "fit.png", "identified.toml", "target.csv", "designed.toml"):
        assert (tmp_path / name).exists(), name
    assert "auto: cam_roller has the smallest BIC" in p.stdout
    true_f, ident_f = map(float, re.search(r"true tau_f = (\S+) N m, identified (\S+) N m",
                                           p.stdout).groups())
    assert abs(ident_f / true_f - 1.0) < 0.10
    q = [float(x) for x in re.search(r"final q: identified plant (\S+), true plant (\S+), "
                                     r"true plant with the identified controller model (\S+)",
                                     p.stdout).groups()]
    assert max(q) - min(q) < 0.01 * 0.3
    err = float(re.search(r"max relative torque error (\S+),", p.stdout).group(1))
    assert err < 0.01
    j = vs.Joint.from_file(tmp_path / "identified.toml")
    assert j.element.kind == "cam_roller"
    assert abs(j.dissipation.tau_f_phi / ident_f - 1.0) < 1e-3  # printed to 4 digits
