"""The robot robustness study (issue 14.3, docs/robustness.md "The multi-joint arms"):
a seeded reduced study on planar_2r with an ordering that could fail, the drawn model
errors (scaled link masses scale M(q)), the robot run's error options, and the CLI's
``--robot`` branch (JSON keys; bad input exits 2 with one line)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import varistiff as vs
from varistiff.sim.robot import robot_gains
from varistiff.studies import robot_robustness as rr

from .conftest import run_cli

CHEAP = {k: rr.CONTROLLERS[k] for k in ("modal", "modal-paper", "pd")}


def test_reduced_impact_study_orders_modal_robust_paper_and_pd():
    """8 seeded cases, all errors on: the robust modal design decays the impact energy at
    least twice as fast as motor PD in most cases, and its residual is at most half the
    paper's modal design's (docs/robustness.md: 0.05 s against 1.3 s; 3e-6 against 6e-5)."""
    res = rr.study("planar_2r", 8, seed=1, scenario="impact", controllers=CHEAP)
    c = res["controllers"]
    assert c["modal"]["stable_fraction"] == 1.0
    assert 2.0 * c["modal"]["energy_decay_median"] <= c["pd"]["energy_decay_median"]
    assert c["modal"]["faster_than_pd_fraction"] >= 0.75
    assert c["modal"]["residual_rms_median"] <= 0.5 * c["modal-paper"]["residual_rms_median"]
    assert res["sources"] == sorted(rr.SOURCES)
    again = rr.study("planar_2r", 8, seed=1, scenario="impact", controllers=CHEAP)
    # seeded: the same numbers again (NaN for the cases that never settle, hence JSON)
    assert json.dumps(again, sort_keys=True) == json.dumps(res, sort_keys=True)


def test_cases_are_per_joint_and_inside_the_ranges():
    cases = rr.draw_cases(30, 3, 2)
    for c in cases:
        for f in (c.link_factor, c.j_theta_factor, c.stiffness_factor):
            assert len(f) == 3 and all(0.7 <= x <= 1.3 for x in f)
        assert c.delay_steps == 1
    # joints draw independently
    assert len({c.link_factor[0] for c in cases}) == 30
    assert cases[0].link_factor[0] != cases[0].link_factor[1]
    off = rr.restrict(cases[0], [])
    assert off.link_factor == (1.0,) * 3 and off.delay_steps == 0
    assert off.dissipation.fc_q == 0.0 and off.noise.q_quant == 0.0
    with pytest.raises(vs.ParameterError, match="source"):
        rr.restrict(cases[0], ["gremlins"])


def test_scaled_urdf_scales_the_mass_matrix(tmp_path):
    """Every link scaled by f: M(q) -> f M(q) (the rigid-body model reads the new URDF)."""
    arm = vs.robot("planar_2r", joints="vs_joint")
    path = rr.scaled_urdf(arm.urdf, (1.2, 1.2), tmp_path / "heavy.urdf")
    heavy = vs.Robot(path, joints="vs_joint")
    q = [0.3, -0.7]
    m0 = np.asarray(robot_gains(arm, q, 0.5, "modal")["M"])
    m1 = np.asarray(robot_gains(heavy, q, 0.5, "modal")["M"])
    np.testing.assert_allclose(m1, 1.2 * m0, rtol=1e-12)
    # one link only: the elbow's mass enters M_11 too, the shoulder's not M_22
    one = vs.Robot(rr.scaled_urdf(arm.urdf, (1.0, 1.3), tmp_path / "elbow.urdf"), "vs_joint")
    m2 = np.asarray(robot_gains(one, q, 0.5, "modal")["M"])
    assert m2[1, 1] == pytest.approx(1.3 * m0[1, 1], rel=1e-12)
    assert m0[0, 0] < m2[0, 0] < 1.3 * m0[0, 0]
    assert len(ET.parse(path).getroot().findall("link")) == len(
        ET.parse(arm.urdf).getroot().findall("link")
    )


def test_model_error_options_change_the_run_and_are_validated(tmp_path):
    arm = vs.robot("planar_2r", joints="vs_joint")
    heavy = vs.Robot(rr.scaled_urdf(arm.urdf, (1.3, 1.3), tmp_path / "h.urdf"), "vs_joint")
    kw = dict(preset=0.5, reference="hold", q0=[0.3, -0.2], duration=3.0, model="reduced")
    nominal = vs.simulate(arm, "modal", **kw)
    # the plant heavier than the controller's model: gravity is under-compensated, it sags
    wrong = vs.simulate(heavy, "modal", controller_robot=arm, **kw)
    right = vs.simulate(heavy, "modal", **kw)
    sag = lambda r: abs(np.mean(r["q_1"][-500:]) - 0.3)  # noqa: E731
    assert sag(wrong) > 10 * max(sag(right), sag(nominal), 1e-9), (sag(wrong), sag(right))
    delayed = vs.simulate(
        arm,
        "pd",
        delay_steps=1,
        impact=(1, 20.0, 0.01),
        impact_time=0.1,
        **{k: v for k, v in kw.items()},
    )
    prompt = vs.simulate(arm, "pd", impact=(1, 20.0, 0.01), impact_time=0.1, **kw)
    assert delayed.joint("tau_m")[0, 0] == 0.0 and prompt.joint("tau_m")[0, 0] != 0.0
    friction = vs.simulate(arm, "pd", dissipation=vs.Dissipation(fc_q=0.5), **kw)
    assert not np.array_equal(friction["q_1"], nominal["q_1"])
    for bad in (
        dict(delay_steps=17),
        dict(delay_steps=True),
        dict(dissipation={"b_q": 1}),
        dict(controller_robot="planar_2r"),
    ):
        with pytest.raises(vs.ParameterError):
            vs.simulate(arm, "pd", **bad, **kw)


def test_cli_robot_study_prints_the_keys_per_controller():
    p = run_cli(
        "robustness",
        "--robot",
        "planar_2r",
        "--cases",
        "2",
        "--scenario",
        "impact",
        "--design",
        "robust",
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert set(d["controllers"]) == {"state-feedback", "modal", "fixed-gain", "pd"}
    for v in d["controllers"].values():
        for key in (
            "stable_fraction",
            "settling_time_median",
            "residual_rms_median",
            "energy_decay_median",
        ):
            assert key in v


@pytest.mark.parametrize(
    "args",
    [
        ("--robot", "nowhere"),
        ("--robot", "planar_2r", "--joint", "qa_joint"),
        ("--robot", "missing.urdf"),
        ("--robot", "planar_2r", "--preset", "2"),
        ("--robot", "planar_2r", "--plot", "x.png"),
        (),
    ],
)
def test_cli_robot_study_bad_input_exits_2_with_one_line(args):
    p = run_cli("robustness", *args, "--cases", "1")
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_sigint_stops_the_robot_study_with_the_draws_every_controller_finished(tmp_path):
    """Ctrl-C (issue 18): the CLI exits 130 within 1 s, writes the partial summary and the
    finished cases (cases.parquet), each controller's finished draws (the draws run
    draw by draw, so the controllers differ by one draw at most); from Python the study
    raises SimulationInterrupted carrying that summary."""
    import subprocess
    import sys
    import textwrap

    from .test_long_runs import _interrupt

    out_dir = tmp_path / "study"
    cmd = [sys.executable, "-m", "varistiff.cli", "robustness", "--robot", "planar_2r"]
    cmd += ["--cases", "400", "--json", "--out", str(out_dir)]
    out, dt = _interrupt(cmd, lambda p: True, settle=4.0)
    assert out.returncode == 130, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "interrupted" in out.stderr
    assert dt < 1.0, f"{dt:.2f} s from SIGINT to exit"
    printed = json.loads(out.stdout)
    summary = json.loads((out_dir / "summary.json").read_text())
    assert printed["partial"] is True and summary["partial"] is True
    done = {k: v["cases_finished"] for k, v in summary["controllers"].items()}
    # draw by draw, every controller of a draw together: the counts differ by one at most
    assert 0 < min(done.values()) and max(done.values()) < 400 and summary["cases"] == 400
    assert max(done.values()) - min(done.values()) <= 1
    for name, entry in summary["controllers"].items():
        assert len(entry["settling_times"]) == len(entry["residual_rms"]) == done[name]
    import pyarrow.parquet as pq

    cases = pq.read_table(out_dir / "cases.parquet").to_pandas()
    assert cases.groupby("controller").size().to_dict() == done

    code = """
        import varistiff as vs
        from varistiff.studies.robot_robustness import study
        print("ready", flush=True)
        try:
            study("planar_2r", 400, 0)
        except vs.SimulationInterrupted as e:
            done = min(v["cases_finished"] for v in e.result["controllers"].values())
            print(isinstance(e, KeyboardInterrupt), 0 < done < 400, flush=True)
        """
    lines: list[str] = []

    def ready(p: subprocess.Popen) -> bool:
        lines.append(p.stdout.readline())
        return lines[-1].strip() == "ready"

    out, dt = _interrupt([sys.executable, "-c", textwrap.dedent(code)], ready, settle=4.0)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "True"]
    assert dt < 1.0, f"{dt:.2f} s"
