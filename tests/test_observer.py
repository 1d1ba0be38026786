"""The collision observer from Python and the CLI (docs/safety.md): the residual is the
applied external torque through the first-order lag of gain K_O on the exact (reduced,
noise-free) model, a 20 N m, 20 ms impact on planar_2r at 1 kHz is detected within 10 ms,
the CSV gains r_i and tau_ext_i and summary.json ``collision``; bad settings exit 2 with
one line."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import ParameterError

IMPACT_T, WIDTH = 0.3, 0.02


def _run(**kw):
    arm = vs.robot("planar_2r")
    return vs.simulate(
        arm,
        "pd",
        reference="hold",
        q0=[0.3, -0.2],
        impact=(2, 20.0, WIDTH),
        impact_time=IMPACT_T,
        duration=0.5,
        model="reduced",
        **kw,
    )


def _lag(t, u, k):
    """dr/dt = k (u - r), r(0) = 0, exactly for u linear between samples."""
    r = np.zeros_like(u)
    for i in range(1, len(t)):
        h = t[i] - t[i - 1]
        a = np.exp(-k * h)
        slope = (u[i] - u[i - 1]) / h
        # exact response to the ramp u(t_{i-1} + s) = u_{i-1} + slope s
        r[i] = a * r[i - 1] + u[i] - a * u[i - 1] - slope * (1 - a) / k
    return r


def test_residual_is_the_lagged_external_torque_and_the_impact_is_detected():
    res = _run(observer=vs.Observer(gain=50.0, threshold="auto"))
    t = np.asarray(res["t"])
    for i in (1, 2):
        r, ext = np.asarray(res[f"r_{i}"]), np.asarray(res[f"tau_ext_{i}"])
        err = np.max(np.abs(r - _lag(t, ext, 50.0)))
        assert err < 0.01 * 20.0, (i, err)
    assert np.max(np.abs(res["tau_ext_2"])) == pytest.approx(20.0, rel=1e-3)
    assert np.max(np.abs(res["r_2"])) > 5.0
    c = res.params["collision"]
    assert c["detected"] and c["joint"] == 2 and c["sign"] == 1.0
    assert 0.0 <= c["delay"] <= 0.010, c
    assert c["t_detect"] == pytest.approx(IMPACT_T + c["delay"])
    assert c["gain"] == [50.0, 50.0] and all(x >= 0.05 for x in c["threshold"])


def test_without_an_observer_the_run_is_unchanged():
    plain = _run()
    watched = _run(observer=vs.Observer(threshold=1e9))
    assert "r_1" not in plain and plain.params["collision"] is None
    for name in plain.names:
        assert np.array_equal(plain[name], watched[name]), name


def test_bad_observer_settings_are_parameter_errors():
    with pytest.raises(ParameterError, match="gain"):
        vs.Observer(gain=0.0)
    with pytest.raises(ParameterError, match="threshold"):
        vs.Observer(threshold=float("nan"))
    with pytest.raises(ParameterError, match="reaction"):
        _run(observer=vs.Observer(), reaction="panic")
    with pytest.raises(ParameterError, match="needs an observer"):
        _run(reaction="float")


def _cli(tmp_path, *extra):
    cmd = [
        sys.executable,
        "-m",
        "varistiff.cli",
        "simulate",
        "--robot",
        "planar_2r",
        "--controller",
        "pd",
        "--reference",
        "hold",
        "--duration",
        "0.8",
        "--out",
        str(tmp_path / "o"),
        "--no-plot",
        *extra,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_cli_observer_writes_residual_columns_and_the_collision(tmp_path):
    out = _cli(tmp_path, "--impact", "2:20:0.02", "--observer", "--reaction", "stiffness")
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "o" / "trajectory.csv") as f:
        header = next(csv.reader(f))
    for c in ("r_1", "tau_ext_1", "r_2", "tau_ext_2"):
        assert c in header
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    c = summary["collision"]
    assert c["detected"] and c["joint"] == 2 and 0.0 <= c["delay"] <= 0.01
    assert summary["parameters"]["reaction"] == "stiffness"


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--observer", "--observer-gain", "0"], "gain"),
        (["--observer", "--observer-gain", "-3"], "gain"),
        (["--observer", "--threshold", "nan"], "threshold"),
        (["--observer", "--threshold", "lots"], "--threshold"),
        (["--threshold", "2"], "--observer"),
        (["--observer", "--band", "5:1"], "band"),
        (["--wall", "1:0.2:5e3:2"], "--wall"),
    ],
)
def test_cli_bad_observer_settings_exit_2_with_one_line(tmp_path, extra, word):
    out = _cli(tmp_path, *extra)
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and word in out.stderr, out.stderr


def _joint_cli(tmp_path, *extra):
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--joint", "qa_joint",
           "--reference", "hold", "--duration", "0.8", "--out", str(tmp_path / "j"),
           "--no-plot", "--observer", *extra]  # fmt: skip
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_cli_joint_observer_runs_the_one_link_robot_and_detects_the_impact(tmp_path):
    # the joint as the one-link robot: a hit at 0.4 s is found within 10 ms, on joint 1
    out = _joint_cli(tmp_path, "--impact", "1:2:0.02")
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "j" / "summary.json").read_text())
    assert summary["parameters"]["joints"] == ["qa_joint"]
    assert summary["parameters"]["urdf"].endswith("one_link.urdf")
    c = summary["collision"]
    assert c["detected"] and c["joint"] == 1 and 0.0 <= c["delay"] <= 0.01
    # no hit, nothing detected
    quiet = _joint_cli(tmp_path)
    assert quiet.returncode == 0, quiet.stderr
    assert not json.loads((tmp_path / "j" / "summary.json").read_text())["collision"]["detected"]


def test_the_one_link_robot_has_the_joints_link_inertia(tmp_path):
    j = vs.joint("vs_joint")
    arm = vs.one_link_robot(j, tmp_path / "one.urdf")
    assert arm.n == 1
    m = np.asarray(arm.rigid_body.mass_matrix([0.3]))
    assert m.shape == (1, 1) and abs(m[0, 0] - j.J_q) <= 1e-12 * j.J_q
    with pytest.raises(ParameterError, match="com"):
        vs.one_link_robot(j, tmp_path / "bad.urdf", mass=1.0, com=10.0)
    with pytest.raises(ParameterError, match="mass"):
        vs.one_link_robot(j, tmp_path / "bad.urdf", mass=0.0)
