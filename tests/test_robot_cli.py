"""CLI contract of ``varistiff robots``, ``robot show`` and ``robot dynamics``, and the
Python API behind them (built-in robots as package data, typed errors)."""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import varistiff as vs

from .conftest import run_cli

DATA = Path(__file__).resolve().parents[1] / "crates" / "varistiff-core" / "tests" / "data"
BAD = DATA / "bad"


def one_line_exit_2(out, *needles: str) -> None:
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr
    assert out.stdout == "", "nothing half-written on stdout"
    for needle in needles:
        assert needle in out.stderr, out.stderr


# --- Python API ---------------------------------------------------------------------------


def test_builtin_robots_are_package_data():
    assert vs.builtin_robots() == ["arm7", "planar_2r"]
    root = files("varistiff").joinpath("data/robots")
    for name in vs.builtin_robots():
        assert root.joinpath(f"{name}.urdf").is_file()
        assert vs.robot_urdf(name).is_file()


def test_the_module_is_not_shadowed_by_a_function():
    from varistiff.model import rigid_body

    assert rigid_body.builtin_robots() == vs.builtin_robots()
    assert vs.RigidBody is rigid_body.RigidBody


def test_builtin_robot_shapes():
    arm = vs.load_rigid_body("arm7")
    assert arm.n == 7 and arm.joint_names == [f"a{i}" for i in range(1, 8)]
    assert arm.urdf_path == str(vs.robot_urdf("arm7"))
    two = vs.load_rigid_body("planar_2r")
    assert (two.n, two.name) == (2, "planar_2r")
    m = two.mass_matrix([0.1, 0.2])
    assert m.shape == (2, 2) and np.allclose(m, m.T)
    assert two.gravity_jacobian([0.1, 0.2]).shape == (2, 2)


def test_any_urdf_path_works_where_a_name_does():
    body = vs.load_rigid_body(DATA / "branched.urdf")
    assert body.n == 5 and body.name == "branched"
    assert vs.robot_urdf(str(DATA / "branched.urdf")) == (DATA / "branched.urdf").resolve()


def test_unknown_robot_is_a_parameter_error_listing_the_builtins():
    with pytest.raises(vs.ParameterError) as e:
        vs.robot_urdf("no_such_robot")
    assert "arm7" in str(e.value) and "planar_2r" in str(e.value)


def test_bad_urdf_is_a_typed_error_naming_the_element():
    with pytest.raises(vs.UrdfError) as e:
        vs.load_rigid_body(BAD / "missing_inertial.urdf")
    assert (e.value.element, e.value.kind) == ("fore", "missing_inertial")
    assert "inertial" in e.value.problem
    assert isinstance(e.value, vs.VaristiffError)
    with pytest.raises(vs.UrdfError) as e:
        vs.load_rigid_body(BAD / "prismatic.urdf")
    assert (e.value.element, e.value.kind) == ("slide", "unsupported_joint_type")
    with pytest.raises(vs.UrdfError) as e:
        vs.RigidBody.from_urdf(str(BAD / "nope.urdf"))
    assert e.value.kind == "file"


def test_wrong_length_or_nan_is_a_parameter_error():
    body = vs.load_rigid_body("planar_2r")
    with pytest.raises(vs.ParameterError, match="3 values"):
        body.gravity([0.0, 0.0, 0.0])
    with pytest.raises(vs.ParameterError, match="not a finite"):
        body.mass_matrix([0.0, float("nan")])
    with pytest.raises(vs.ParameterError, match="armature"):
        body.aba([0, 0], [0, 0], [0, 0], [-1.0, 0.0])


def test_single_link_is_the_pendulum():
    body = vs.RigidBody.single_link("pendulum", 1.0, 0.3, 0.5)
    for q in (-1.0, 0.0, 0.4):
        assert body.gravity([q])[0] == pytest.approx(1.0 * 9.81 * 0.3 * np.sin(q), abs=1e-14)
        assert body.mass_matrix([q])[0, 0] == pytest.approx(0.5, abs=1e-15)
    assert body.with_gravity([0.0, 0.0, 0.0]).gravity([0.4])[0] == 0.0


# --- CLI ----------------------------------------------------------------------------------


def test_robots_lists_the_builtins():
    out = run_cli("robots")
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == vs.builtin_robots()
    out = run_cli("robots", "--json")
    assert json.loads(out.stdout) == vs.builtin_robots()


@pytest.mark.parametrize("robot", ["arm7", "planar_2r", str(DATA / "branched.urdf")])
def test_robot_show_json(robot):
    out = run_cli("robot", "show", robot, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"name", "n", "joints", "urdf"}
    body = vs.load_rigid_body(robot)
    assert data["name"] == body.name and data["n"] == body.n == len(data["joints"])
    assert data["joints"] == body.joint_names
    assert Path(data["urdf"]) == vs.robot_urdf(robot) and Path(data["urdf"]).is_file()


def test_robot_show_table():
    out = run_cli("robot", "show", "planar_2r")
    assert out.returncode == 0, out.stderr
    assert "planar_2r" in out.stdout and "joint1" in out.stdout and "joint2" in out.stdout


def test_robot_dynamics_json_matches_the_api():
    q, dq = [0.3, -0.2], [0.5, 1.0]
    out = run_cli("robot", "dynamics", "planar_2r", "--q", "0.3,-0.2", "--dq", "0.5,1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"M", "h", "g", "dg_dq"}
    body = vs.load_rigid_body("planar_2r")
    assert np.allclose(data["M"], body.mass_matrix(q), rtol=1e-15, atol=0)
    assert np.allclose(data["h"], body.nonlinear_effects(q, dq), rtol=1e-15, atol=0)
    assert np.allclose(data["g"], body.gravity(q), rtol=1e-15, atol=0)
    assert np.allclose(data["dg_dq"], body.gravity_jacobian(q), rtol=1e-15, atol=0)
    assert np.array(data["M"]).shape == (2, 2) and np.array(data["dg_dq"]).shape == (2, 2)


def test_robot_dynamics_default_dq_is_zero_so_h_is_g():
    out = run_cli("robot", "dynamics", "arm7", "--q=-0.1,0.5,0.2,-1.0,0.3,0.7,0.0", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert np.allclose(data["h"], data["g"], rtol=1e-14, atol=1e-14)
    assert np.array(data["M"]).shape == (7, 7)


def test_robot_dynamics_table():
    out = run_cli("robot", "dynamics", "planar_2r", "--q", "0.3,0.1")
    assert out.returncode == 0, out.stderr
    assert "joint1" in out.stdout and "dg_dq" in out.stdout


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--q", "0.1,0.2,0.3"], "3 values"),
        (["--q", "0.1"], "1 values"),
        (["--q", "0.1,nan"], "not finite"),
        (["--q", "0.1,abc"], "not a number"),
        (["--q", "0.1,0.2", "--dq", "1,2,3"], "--dq"),
    ],
)
def test_robot_dynamics_bad_values_exit_2(args, needle):
    one_line_exit_2(run_cli("robot", "dynamics", "planar_2r", *args, "--json"), needle)


@pytest.mark.parametrize(
    "file, needle",
    [
        ("missing_inertial", "fore"),
        ("zero_mass", "fore"),
        ("negative_mass", "fore"),
        ("non_pd_inertia", "positive definite"),
        ("prismatic", "unsupported joint type"),
        ("loop", "loop"),
        ("not_xml", "URDF"),
    ],
)
def test_bad_urdf_exits_2_with_one_line(file, needle):
    path = str(BAD / f"{file}.urdf")
    one_line_exit_2(run_cli("robot", "show", path, "--json"), needle)
    one_line_exit_2(run_cli("robot", "dynamics", path, "--q", "0,0", "--json"), needle)


def test_missing_file_and_unknown_name_exit_2():
    one_line_exit_2(run_cli("robot", "show", str(BAD / "nope.urdf")), "nope.urdf")
    one_line_exit_2(run_cli("robot", "show", "no_such_robot"), "arm7")


def test_robot_summary_has_the_joint_runs_metric_keys(tmp_path):
    """``simulate --robot`` writes settling_time, overshoot and residual_rms as a joint run
    does (the arm's worst joint), with every joint's value beside them."""
    keys = {"settling_time", "overshoot", "residual_rms"}
    joint = run_cli("simulate", "--joint", "vs_joint", "--preset", "0.5", "--duration", "2.5",
                    "--no-plot", "--out", str(tmp_path / "j"))
    assert joint.returncode == 0, joint.stderr
    j_summary = json.loads((tmp_path / "j" / "summary.json").read_text())
    j = j_summary["metrics"]
    p = run_cli("simulate", "--robot", "planar_2r", "--preset", "0.5", "--duration", "2.5",
                "--no-plot", "--out", str(tmp_path / "r"))
    assert p.returncode == 0, p.stderr
    r_summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    m = r_summary["metrics"]
    assert keys <= set(j) and keys <= set(m), (sorted(j), sorted(m))
    # one path (cli/simulate_run.py): the same summary and stdout keys for both
    assert set(j_summary) == set(r_summary), sorted(set(j_summary) ^ set(r_summary))
    assert set(j_summary["trajectory"]) == set(r_summary["trajectory"])
    assert j_summary["samples"] == r_summary["samples"] == 2501
    for out, metric_keys in ((joint.stdout, j), (p.stdout, m)):
        assert set(json.loads(out)) == {"out", "completed", *metric_keys}
    for k in keys:
        assert len(m[f"{k}_per_joint"]) == 2
        assert m[k] == max(m[f"{k}_per_joint"])
    # the default, modal arm tracks its smooth move: settled and within 2 % when it ends
    assert m["settling_time"] == 0.0 and m["overshoot"] < 0.02, m
