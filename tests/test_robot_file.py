"""Robot files (TOML): round trips through ``robot show --toml``, ``Robot.from_file`` and
``--robot FILE``, and every malformed file as a typed error and one line with exit 2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from varistiff.cli import main
from varistiff.errors import ParameterError, UrdfError
from varistiff.files import robot_file, toml_file

from .conftest import run_cli

INLINE_QA = """[joints.joint2]
name = "qa_inline"
[joints.joint2.element]
kind = "quasi_antagonistic"
a = 0.5
b = 6.0
sigma_min = 0.0
sigma_max = 0.3
phi_max = 0.25
[joints.joint2.inertias]
J_theta = 0.3
J_q = 0.8
"""
GOOD = 'schema_version = 1\nurdf = "planar_2r"\n[joints]\njoint1 = "vs_joint"\n' + INLINE_QA


def _write(path, text):
    path.write_text(text)
    return path


def _same_joint(a: vs.Joint, b: vs.Joint) -> None:
    assert a.to_toml() == b.to_toml()


def _same_run(a, b) -> None:
    assert a.names == b.names
    assert a.buffer.tobytes() == b.buffer.tobytes()


RUN = dict(controller="pd", preset=0.5, duration=0.3)


@pytest.mark.parametrize("name", vs.builtin_robots())
def test_robot_show_toml_round_trips_and_runs_the_same(name, tmp_path, capsys):
    assert main(["robot", "show", name, "--toml"]) == 0
    text = capsys.readouterr().out
    path = _write(tmp_path / f"{name}.toml", text)
    assert main(["robot", "show", str(path), "--toml"]) == 0
    assert capsys.readouterr().out == text
    back = vs.Robot.from_file(path)
    ref = vs.robot(name)
    assert back.urdf == ref.urdf and back.joint_names == ref.joint_names
    for a, b in zip(back.joints, ref.joints, strict=True):
        _same_joint(a, b)
    if name == "planar_2r":
        _same_run(vs.simulate(back, **RUN), vs.simulate(ref, **RUN))


def test_per_joint_transmissions_inline_by_name_and_by_file(tmp_path):
    qa = vs.joint("qa_joint")
    (tmp_path / "j").mkdir()
    qa.save(tmp_path / "j" / "qa.toml")
    text = 'schema_version = 1\nurdf = "planar_2r"\n[joints]\njoint1 = "j/qa.toml"\n' + INLINE_QA
    arm = vs.Robot.from_file(_write(tmp_path / "arm.toml", text))
    _same_joint(arm.joints[0], qa)
    assert arm.joints[1].name == "qa_inline" and arm.joints[1].J_q == 0.8
    # the file written back reads to the same robot, and runs bit for bit the same
    again = vs.Robot.from_file(_write(tmp_path / "again.toml", arm.to_toml()))
    for a, b in zip(again.joints, arm.joints, strict=True):
        _same_joint(a, b)
    assert again.to_toml() == arm.to_toml()
    explicit = vs.robot("planar_2r", joints=[qa, arm.joints[1]])
    _same_run(vs.simulate(again, **RUN), vs.simulate(explicit, **RUN))


def test_urdf_and_joint_paths_are_relative_to_the_robot_file(tmp_path, monkeypatch):
    sub = tmp_path / "robots"
    sub.mkdir()
    shutil.copy(vs.robot_urdf("planar_2r"), sub / "my_arm.urdf")
    vs.joint("sea").save(sub / "spring.toml")
    text = 'schema_version = 1\nurdf = "my_arm.urdf"\njoints = "spring.toml"\n'
    path = _write(sub / "arm.toml", text)
    monkeypatch.chdir(tmp_path)  # elsewhere: the paths still resolve from the file
    arm = vs.robot(str(path))
    assert arm.urdf == (sub / "my_arm.urdf").resolve()
    assert [j.name for j in arm.joints] == ["sea", "sea"]
    written = robot_file.to_dict(arm)
    assert written["urdf"] == str((sub / "my_arm.urdf").resolve())  # not a built-in: absolute
    assert written["joints"] == {"joint1": "sea", "joint2": "sea"}
    out = run_cli("simulate", "--robot", str(path), "--controller", "pd", "--duration", "0.2",
                  "--no-plot", "--out", str(tmp_path / "run"))  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "run" / "trajectory.csv").read_text().startswith("t,theta_1,")


def test_joints_option_replaces_the_files_joints(tmp_path, capsys):
    path = _write(tmp_path / "arm.toml", GOOD)
    assert main(["robot", "show", str(path), "--joints", "qbmove", "--toml"]) == 0
    text = capsys.readouterr().out
    assert toml_file.parse(text, "stdout")["joints"] == {"joint1": "qbmove", "joint2": "qbmove"}
    assert main(["gains", "--robot", str(path), "--preset", "0.5", "--json"]) == 0
    assert main(["robot", "dynamics", str(path), "--q", "0.1,0.2", "--json"]) == 0


CAM = """[joints.joint2]
[joints.joint2.element]
kind = "cam_roller"
k = 1000.0
sigma_min = 0.001
sigma_max = 0.01
phi_max = 0.3
[joints.joint2.element.profile]
kind = "spline"
csv = "cam.csv"
[joints.joint2.inertias]
J_theta = 0.3
J_q = 0.8
"""
HEAD = 'schema_version = 1\nurdf = "planar_2r"\n[joints]\njoint1 = "vs_joint"\n'

# (label, text, words in the message, the line it must name)
BAD = [
    ("missing urdf", GOOD.replace('urdf = "planar_2r"\n', ""), "urdf is missing", None),
    ("missing joint", HEAD, "joints.joint2 is missing", 3),
    ("missing joint key", GOOD.replace("b = 6.0\n", ""), "joints.joint2.element.b is missing", 7),
    (
        "unknown top key",
        GOOD.replace("urdf =", "colour = 1\nurdf ="),
        "colour is an unknown key",
        2,
    ),
    (
        "unknown joint",
        GOOD.replace("joint1 =", "joint7 = 'sea'\njoint1 ="),
        "joints.joint7 is an unknown key",
        4,
    ),
    (
        "unknown joint key",
        GOOD.replace("J_q = 0.8", "J_q = 0.8\nJ_x = 1.0"),
        "joints.joint2.inertias.J_x is an unknown key",
        17,
    ),
    (
        "wrong type joints",
        GOOD.replace('joint1 = "vs_joint"', "joint1 = 3"),
        "joints.joint1 = 3 has the wrong type",
        4,
    ),
    ("wrong type urdf", GOOD.replace('"planar_2r"', "5"), "urdf = 5 has the wrong type", 2),
    (
        "wrong type value",
        GOOD.replace("a = 0.5", 'a = "big"'),
        "joints.joint2.element.a = 'big' has the wrong type",
        9,
    ),
    ("out of range", GOOD.replace("a = 0.5", "a = -0.5"), "must be > 0", 9),
    (
        "unknown joint name",
        GOOD.replace('"vs_joint"', '"rubber"'),
        "is neither a built-in joint",
        4,
    ),
    ("no urdf file", GOOD.replace('"planar_2r"', '"nowhere.urdf"'), "no such file", 2),
    (
        "schema",
        GOOD.replace("schema_version = 1", "schema_version = 3"),
        "schema_version = 3 is not supported: valid is 1",
        1,
    ),
    ("no schema", GOOD.replace("schema_version = 1\n", ""), "schema_version is missing", None),
    ("bad csv", HEAD + CAM, "line 3 is not two numbers", 14),
    ("not toml", "urdf = [planar\n", "is not a valid TOML file", None),
]


@pytest.mark.parametrize("label,text,needle,line", BAD, ids=[b[0] for b in BAD])
def test_malformed_robot_file_is_a_typed_error_and_one_line_exit_2(
    tmp_path, label, text, needle, line
):
    (tmp_path / "cam.csv").write_text("phi,f\n0,0\n0.1,zero\n")
    path = _write(tmp_path / "bad.toml", text)
    with pytest.raises((ParameterError, UrdfError)) as exc:
        vs.Robot.from_file(path)
    msg = str(exc.value)
    assert str(path) in msg and needle in msg, msg
    if line is not None:
        assert f"{path}, line {line}:" in msg, msg
    simulate = ["simulate", "--robot", str(path), "--out", str(tmp_path / "o"), "--no-plot"]
    for cmd in (["robot", "show", str(path)], simulate):
        proc = subprocess.run(
            [sys.executable, "-m", "varistiff", *cmd], capture_output=True, text=True
        )
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert needle in proc.stderr
    assert not (tmp_path / "o" / "trajectory.csv").exists()


def test_a_broken_urdf_named_by_a_robot_file_names_both(tmp_path):
    _write(tmp_path / "broken.urdf", "<robot name='x'><link name='a'/>")
    text = 'schema_version = 1\nurdf = "broken.urdf"\njoints = "sea"\n'
    path = _write(tmp_path / "arm.toml", text)
    with pytest.raises(UrdfError) as exc:
        vs.Robot.from_file(path)
    assert str(path) in str(exc.value) and "line 2" in str(exc.value)


def test_joint_file_errors_name_the_line(tmp_path):
    text = vs.joint("qa_joint").to_toml()
    lines = text.splitlines()
    n = next(i for i, ln in enumerate(lines, 1) if ln.startswith("b = "))
    bad = _write(tmp_path / "j.toml", text.replace(lines[n - 1], "b = -3.0"))
    with pytest.raises(ParameterError) as exc:
        vs.Joint.from_file(bad)
    assert f"{bad}, line {n}:" in str(exc.value) and exc.value.parameter == "element.b"


# ---------- joint curve ---------------------------------------------------------------------


@pytest.mark.parametrize("name", vs.builtin_joints())
def test_joint_curve_is_the_elements_torque_and_stiffness(name, capsys):
    j = vs.joint(name)
    sigma = j.element.sigma_from_fraction(0.6)
    assert main(["joint", "curve", name, "--sigma", repr(sigma), "--points", "31", "--json"]) == 0
    c = json.loads(capsys.readouterr().out)
    phi, tau, k = (np.array(c[key]) for key in ("phi", "tau", "k_phi"))
    limit = j.element.phi_limit(sigma)
    assert c["phi_limit"] == limit and phi[0] == -limit and phi[-1] == limit and len(phi) == 31
    assert np.array_equal(tau, j.element.torque(phi, sigma))
    # k_phi = dtau/dphi (10): central differences of the torque
    h = 1e-6 * limit
    inner = phi[1:-1]
    fd = (j.element.torque(inner + h, sigma) - j.element.torque(inner - h, sigma)) / (2 * h)
    assert np.allclose(k[1:-1], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(k)))
    assert np.all(k > 0)


def test_joint_curve_text_and_errors(tmp_path, capsys):
    path = tmp_path / "qa.toml"
    vs.joint("qa_joint").save(path)
    assert main(["joint", "curve", str(path), "--sigma", "0.1", "--points", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("# qa_joint") and len(out) == 2 + 3
    assert [float(v) for v in out[3].split()] == [0.0, 0.0, pytest.approx(107.839, rel=1e-5)]
    for args, needle in (
        (["--sigma", "1.0"], "sigma = 1 is outside the valid range [0, 0.3]"),
        (["--sigma", "nan"], "--sigma"),
        (["--sigma", "0.1", "--points", "1"], "--points = 1 is outside the valid range"),
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "varistiff", "joint", "curve", "qa_joint", *args],
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert needle in proc.stderr, proc.stderr


def test_joint_show_toml_file_simulates_bit_for_bit_like_the_name(tmp_path, capsys):
    assert main(["joint", "show", "qa_joint", "--toml"]) == 0
    path = _write(tmp_path / "my.toml", capsys.readouterr().out)
    _same_joint(vs.Joint.from_file(path), vs.joint("qa_joint"))
    args = ["--duration", "1.0", "--preset", "0.4", "--no-plot", "--quiet"]
    a = run_cli("simulate", "--joint", "qa_joint", *args, "--out", str(tmp_path / "a"))
    b = run_cli("simulate", "--joint", str(path), *args, "--out", str(tmp_path / "b"))
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    ta, tb = ((tmp_path / d / "trajectory.csv").read_bytes() for d in "ab")
    assert ta == tb
