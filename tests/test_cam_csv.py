"""Cam profiles given as a CSV of samples (``csv = "cam.csv"`` in a joint file): the good
file equals the samples inline, every bad file is one line naming file, key and problem."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import ParameterError

HEAD = """schema_version = 1
[element]
kind = "cam_roller"
k = 2000.0
sigma_min = 0.001
sigma_max = 0.01
phi_max = 0.3
[element.profile]
kind = "spline"
csv = "cam.csv"
[inertias]
J_theta = 0.2
J_q = 0.5
"""
PHI = np.linspace(0.0, 0.3, 7)
F = 0.02 * PHI**2 + 0.1 * PHI**4


def test_csv_samples_equal_inline_samples_bit_for_bit(tmp_path):
    (tmp_path / "cam.csv").write_text(
        "phi,f\n" + "".join(f"{float(p)!r},{float(f)!r}\n" for p, f in zip(PHI, F, strict=True))
    )
    (tmp_path / "j.toml").write_text(HEAD)
    from_csv = vs.Joint.from_file(tmp_path / "j.toml")
    el = vs.ElasticElement.cam_roller_spline(2000.0, PHI, F, 0.001, 0.01, 0.3)
    phi = np.linspace(-0.25, 0.25, 11)
    assert np.array_equal(from_csv.element.torque(phi, 0.005), el.torque(phi, 0.005))
    back = vs.Joint.from_file(_w(tmp_path / "k.toml", from_csv.to_toml()))  # inline now
    assert back.to_toml() == from_csv.to_toml()


def _w(path, text):
    path.write_text(text)
    return path


CSV_BAD = [
    ("missing file", None, "cannot read the cam samples"),
    ("empty", "", "the CSV header must be exactly 'phi,f'"),
    ("bad header", "x,y\n0,0\n", "the CSV header must be exactly 'phi,f'"),
    ("not numbers", "phi,f\n0,0\n0.1,zero\n", "line 3 is not two numbers"),
    ("three columns", "phi,f\n0,0,0\n", "line 2 is not two numbers"),
    ("non-finite", "phi,f\n0,0\n0.1,inf\n", "line 3 holds a non-finite number"),
    ("decreasing phi", "phi,f\n0,0\n0.2,0.01\n0.1,0.02\n0.3,0.03\n", "element"),
]


@pytest.mark.parametrize("label,csv,needle", CSV_BAD, ids=[c[0] for c in CSV_BAD])
def test_a_bad_cam_csv_is_one_line_exit_2(tmp_path, label, csv, needle):
    if csv is not None:
        (tmp_path / "cam.csv").write_text(csv)
    path = _w(tmp_path / "j.toml", HEAD)
    with pytest.raises(ParameterError) as exc:
        vs.Joint.from_file(path)
    msg = str(exc.value)
    assert str(path) in msg and needle in msg, msg
    assert exc.value.parameter.startswith("element"), exc.value.parameter
    proc = subprocess.run(
        [sys.executable, "-m", "varistiff", "joint", "curve", str(path), "--sigma", "0.005"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert needle in proc.stderr
