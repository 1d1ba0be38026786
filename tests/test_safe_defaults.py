"""Safe defaults: under the default controller and design, every built-in joint and robot
keeps a sampled-loop damping of at least 0.3 at the default control rate, at presets 0,
0.1, 0.5 and 1, over the configurations of the built-in scenarios; a run whose sampled loop
is poorly damped or unstable warns and reports ``min_sampled_damping``."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import varistiff as vs
from varistiff.errors import InfeasibleError
from varistiff.model.config import defaults
from varistiff.model.rigid_body import builtin_robots
from varistiff.sim.robot import robot_gains
from varistiff.sim.sampled_loop import MIN_SAMPLED_DAMPING, PoorlyDampedWarning

from .conftest import run_cli

PRESETS = (0.0, 0.1, 0.5, 1.0)
RUN = defaults("robot")


def _configurations(n: int) -> list[list[float]]:
    """The built-in robot scenarios' configurations: the start at 0, the default step's
    target (every joint by the default amplitude) and the report's arm moves' targets."""
    amp = RUN["amplitude"]
    return [[0.0] * n, [amp] * n, [0.3 - 0.5 * i / max(1, n - 1) for i in range(n)]]


def _fits(arm) -> bool:
    """The joints can hold the arm at the stiffest preset in every scenario configuration
    (qbmove, a 2 N m hobby actuator, cannot hold arm7 or planar_2r: not a scenario)."""
    try:
        for q in _configurations(arm.n):
            robot_gains(arm, q, 1.0)
    except InfeasibleError:
        return False
    return True


def _arms(name: str):
    arms = [vs.robot(name, joints=j) for j in vs.builtin_joints()]
    if name == "planar_2r":  # the report's mixed arm
        arms.append(vs.robot(name, joints=["vs_joint", "qa_joint"]))
    return [a for a in arms if _fits(a)]


@pytest.mark.parametrize("name", builtin_robots())
def test_every_built_in_robot_is_well_damped_as_sampled_under_the_defaults(name):
    arms = _arms(name)
    assert "vs_joint" in {a.joints[0].name for a in arms}  # the robots' default joint
    checked = 0
    for arm in arms:
        for preset in PRESETS:
            for q in _configurations(arm.n):
                try:
                    d = robot_gains(arm, q, preset)  # the defaults: controller, design, rate
                except InfeasibleError:  # a soft preset cannot hold the arm there: no loop
                    continue
                assert d["controller"] == RUN["controller"]
                assert d["sampling_aware"] == RUN["sampling_aware"]
                xi = min(d["sampled_damping"])
                assert xi >= MIN_SAMPLED_DAMPING, (arm, preset, q, xi)
                checked += 1
    assert checked >= len(arms) * (len(PRESETS) - 1) * 3, checked


@pytest.mark.parametrize("joint", vs.builtin_joints())
def test_every_built_in_joint_is_well_damped_as_sampled_under_the_defaults(joint):
    # the robots' default move, which every element can carry at every preset
    step = vs.Step(q0=0.0, q1=RUN["amplitude"], t0=0.1, duration=RUN["move_duration"])
    for preset in PRESETS:
        for reference in (step, None):
            with warnings.catch_warnings():
                warnings.simplefilter("error", PoorlyDampedWarning)
                r = vs.simulate(joint, preset=preset, reference=reference, duration=1.2)
            xi = r.params["min_sampled_damping"]
            assert xi is not None and xi >= MIN_SAMPLED_DAMPING, (joint, preset, xi)


def test_the_continuous_design_on_arm7_warns_and_reports_its_sampled_damping():
    """arm7's light wrists at the stiffest preset, 1 kHz, the paper's continuous design:
    unstable as sampled (the default, sampling-aware modal design is not)."""
    arm = vs.robot("arm7")
    with pytest.warns(PoorlyDampedWarning, match="unstable"):
        r = vs.simulate(arm, "state-feedback", preset=1.0, sampling_aware=False,
                        duration=0.02)
    assert r.params["min_sampled_damping"] < 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", PoorlyDampedWarning)
        ok = vs.simulate(arm, preset=1.0, duration=0.02)
    assert ok.params["min_sampled_damping"] >= MIN_SAMPLED_DAMPING


def test_a_slow_control_rate_on_the_joint_warns():
    """The stiffest vs_joint with its gains designed for continuous time, run at 20 Hz:
    unstable as sampled (at 100 Hz it keeps 0.6)."""
    with pytest.warns(PoorlyDampedWarning, match="unstable"):
        r = vs.simulate("vs_joint", vs.ControllerSpec(design="paper"), preset=1.0,
                        control_rate=20.0, physics_rate=10000.0, duration=0.2,
                        raise_on_error=False)
    assert r.params["min_sampled_damping"] < 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", PoorlyDampedWarning)
        r = vs.simulate("vs_joint", vs.ControllerSpec(design="paper"), preset=1.0,
                        control_rate=100.0, physics_rate=10000.0, duration=0.2)
    assert r.params["min_sampled_damping"] > 0.5


def test_the_cli_warns_in_one_line_and_writes_min_sampled_damping(tmp_path):
    out = tmp_path / "run"
    p = run_cli("simulate", "--robot", "arm7", "--preset", "1", "--controller",
                "state-feedback", "--no-sampling-aware", "--duration", "0.02", "--no-plot",
                "--out", str(out))
    assert p.returncode == 0, p.stderr
    lines = [x for x in p.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("varistiff: warning:"), p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["min_sampled_damping"] < 0.0
    # the defaults: no warning, and the figure is there
    p = run_cli("simulate", "--robot", "arm7", "--preset", "1", "--duration", "0.02",
                "--no-plot", "--out", str(tmp_path / "default"))
    assert p.returncode == 0 and "warning" not in p.stderr, p.stderr
    summary = json.loads((tmp_path / "default" / "summary.json").read_text())
    assert summary["min_sampled_damping"] >= MIN_SAMPLED_DAMPING
    assert summary["parameters"]["controller"] == RUN["controller"]


def test_gains_report_min_sampled_damping_and_warn(tmp_path):
    p = run_cli("gains", "--robot", "arm7", "--preset", "1", "--controller", "modal",
                "--no-sampling-aware", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["min_sampled_damping"] < 0.0
    assert p.stderr.startswith("varistiff: warning:") and p.stderr.count("\n") == 1
    p = run_cli("gains", "--joint", "vs_joint", "--preset", "1", "--json")
    data = json.loads(p.stdout)
    assert np.isfinite(data["min_sampled_damping"]) and data["control_rate"] == 1000.0
