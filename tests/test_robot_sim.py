"""Robots with a VSA per joint, from Python and the CLI: energy, the one-link robot against
the single joint, our rollout against an independent NumPy + Pinocchio loop, the result
object and the CLI contract of ``simulate --robot``."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import varistiff as vs
from varistiff.results.robot import csv_columns

from .conftest import run_cli


def _free_motion(robot: vs.Robot, duration: float, **kw) -> vs.RobotResult:
    """Zero motor torque from a deflected, moving start: energy flows between springs,
    links and motors."""
    n = robot.n
    q0 = np.linspace(0.2, -0.3, n)
    r = vs.simulate(robot, "none", preset=0.5, reference="hold", q0=list(q0), duration=duration,
                    **kw)
    assert r.completed, r.error
    return r


def _initially_deflected(robot: vs.Robot, duration: float, **kw) -> vs.RobotResult:
    # an impact sets the arm in motion; afterwards no input acts
    return vs.simulate(robot, "none", preset=0.5, reference="hold", duration=duration,
                       impact=(robot.n // 2 + 1, 20.0, 0.02), impact_time=0.0, **kw)


@pytest.mark.parametrize("model", ["full", "reduced"])
def test_arm7_lossless_energy_drift_below_1e_minus_6(model):
    arm = vs.robot("arm7", joints="vs_joint")
    r = _initially_deflected(arm, 2.0, model=model)
    assert r.completed, r.error
    t = r["t"]
    after = t > 0.03  # the pulse is over: no input acts any more
    e = (r["E_kin"] + r["E_pot"])[after]
    scale = np.max(np.abs(r["E_kin"][after])) + np.max(np.abs(r["E_pot"][after]))
    assert np.ptp(r["E_kin"][after]) > 0.1 * np.max(r["E_kin"][after]), "the arm moves"
    assert np.max(np.abs(e - e[0])) <= 1e-6 * scale
    # and the work of the pulse is what the arm received
    np.testing.assert_allclose(e[0] - (r["E_kin"][0] + r["E_pot"][0]), r["W_in"][after][0],
                               rtol=1e-6)


def test_dissipation_is_accounted_for_in_e_diss():
    arm = vs.robot("planar_2r", joints=["vs_joint", "qa_joint"])
    r = _initially_deflected(arm, 1.5, spring_damping=0.2)
    balance = r["E_kin"] + r["E_pot"] + r["E_diss"] - r["W_in"]
    assert r["E_diss"][-1] > 0.01 * np.max(r["E_kin"])
    assert np.max(np.abs(balance - balance[0])) <= 1e-6 * np.max(np.abs(r["E_pot"]) + r["E_kin"])


def _one_link_urdf(tmp_path, m: float, com: float, j_q: float):
    i_c = j_q - m * com * com
    path = tmp_path / "one_link.urdf"
    path.write_text(f"""<robot name="one_link"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 {-com}"/><mass value="{m}"/>
    <inertia ixx="{i_c}" ixy="0" ixz="0" iyy="{i_c}" iyz="0" izz="{i_c}"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/></joint></robot>""")
    return path


@pytest.mark.parametrize("joint_name", ["vs_joint", "qa_joint"])
@pytest.mark.parametrize("model", ["reduced", "full"])
def test_one_link_robot_from_urdf_equals_the_single_joint(tmp_path, joint_name, model):
    j = vs.joint(joint_name)
    m, com = 1.5, 0.25
    arm = vs.Robot.from_urdf(_one_link_urdf(tmp_path, m, com, j.J_q), joints=j)
    kw = dict(duration=1.5, model=model)
    single = vs.simulate(j, vs.ControllerSpec(kind="pd", kp=2000.0, kd=50.0), preset=0.4,
                         reference=vs.Step(0.0, 0.3, 0.2, 0.5),
                         gravity=vs.Gravity(mass=m, com=com, g=9.81), **kw)
    robot = vs.simulate(arm, "pd", preset=0.4, reference="step", q1=[0.3], t0=0.2,
                        move_duration=0.5, kp=2000.0, kd=50.0, **kw)
    for a, b in [("q", "q_1"), ("theta", "theta_1"), ("tau", "tau_1"), ("E_pot", "E_pot")]:
        scale = max(1.0, float(np.max(np.abs(single[a]))))
        assert np.max(np.abs(single[a] - robot[b])) <= 1e-12 * scale, a
    # the one naming rule: the joint's result read as a robot's (x_1, joint(x))
    assert single.n == robot.n == 1
    for x in ("q", "theta", "phi", "dq", "tau", "k_phi", "q_d"):
        assert single[f"{x}_1"] is single[x] is getattr(single, f"{x}_1")
        scale = max(1.0, float(np.max(np.abs(single[x]))))
        assert single.joint(x).shape == robot.joint(x).shape == (1, single.n_samples)
        assert np.max(np.abs(single.joint(x) - robot.joint(x))) <= 1e-12 * scale, x
    assert set(robot.per_joint_signals) <= set(single.per_joint_signals)
    with pytest.raises(KeyError, match="not a per-joint signal"):
        single.joint("E_kin")


@pytest.mark.parametrize("name", ["planar_2r", "arm7"])
def test_rollout_matches_an_independent_numpy_pinocchio_loop(name):
    pytest.importorskip("pinocchio")
    from varistiff.bench.arm import Case, pinocchio_loop

    case = Case(name, preset=0.5, amplitude=0.2)
    ours = case.ours(0.8).joint("q")
    theirs = pinocchio_loop(case, 0.8)
    assert np.ptp(ours) > 0.1, "the arm moves"
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)


def test_result_object_exports_and_plots(tmp_path):
    arm = vs.robot("planar_2r")
    r = vs.simulate(arm, "pd", preset=1.0, reference="step", amplitude=0.1, duration=0.3)
    assert isinstance(r, vs.RobotResult) and r.n == 2 and r.completed
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == len(r["t"]) == 301
    assert r.joint("q").shape == (2, 301)
    np.testing.assert_allclose(r["phi_2"], r["theta_2"] - r["q_2"], atol=1e-15)
    path = r.to_csv(tmp_path / "t.csv")
    back = pd.read_csv(path)
    assert list(back.columns) == csv_columns(2)
    np.testing.assert_array_equal(back["q_1"].to_numpy(), r["q_1"])
    fig = r.plot(path=tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000 and fig is not None


def test_robot_inputs_are_checked():
    arm = vs.robot("planar_2r")
    with pytest.raises(vs.ParameterError):
        vs.robot("planar_2r", joints=["vs_joint"] * 3)
    with pytest.raises(vs.ParameterError):
        vs.simulate(arm, "pd", q1=[0.1, 0.2, 0.3])
    with pytest.raises(vs.ParameterError):
        vs.simulate(arm, "pd", q0=[float("nan"), 0.0])
    with pytest.raises(vs.ParameterError):
        vs.simulate(arm, "bogus")
    with pytest.raises(vs.ParameterError):
        vs.simulate(arm, "pd", preset=1.5)
    with pytest.raises(vs.ParameterError):
        vs.simulate(arm, "pd", impact=(3, 1.0, 0.01))
    with pytest.raises(vs.ParameterError):
        vs.robot("no_such_robot")


def test_cli_simulate_robot_writes_the_contract(tmp_path):
    out = tmp_path / "run"
    p = run_cli("simulate", "--robot", "planar_2r", "--joints", "vs_joint,qa_joint",
                "--preset", "0.5", "--reference", "step", "--amplitude", "0.2",
                "--duration", "1.2", "--controller", "pd", "--out", str(out))
    assert p.returncode == 0, p.stderr
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    expected = ["t"]
    for i in (1, 2):
        expected += [f"{s}_{i}" for s in
                     ("theta", "q", "sigma", "phi", "dtheta", "dq", "tau", "k_phi", "tau_m", "q_d")]
    assert header == expected + ["E_kin", "E_pot", "E_diss"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is True
    assert summary["parameters"]["joints"] == ["vs_joint", "qa_joint"]
    assert summary["parameters"]["n"] == 2
    df = pd.read_csv(out / "trajectory.csv")
    assert abs(df["q_d_1"].iloc[-1] - 0.2) < 1e-12


@pytest.mark.parametrize(
    "args",
    [
        ("--robot", "no_such_robot"),
        ("--robot", "planar_2r", "--joints", "vs_joint,vs_joint,vs_joint"),
        ("--robot", "planar_2r", "--q1", "0.1,x"),
        ("--robot", "planar_2r", "--impact", "9:10:0.01"),
        ("--robot", "planar_2r", "--reference", "ramp"),
        ("--robot", "planar_2r", "--joints", "no_such_joint"),
        ("--robot", "MISSING.urdf"),
    ],
)
def test_cli_simulate_robot_bad_input_exits_2_and_writes_nothing(tmp_path, args):
    out = tmp_path / "run"
    p = run_cli("simulate", *args, "--duration", "0.1", "--controller", "pd", "--out", str(out))
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert not out.exists()
