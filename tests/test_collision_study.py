"""The collision study (docs/safety.md, "The study"): ``varistiff robustness ...
--scenario collision`` on the sweep engine, from Python and the CLI, for the joint (the
one-link robot) and a robot. A reduced study's figures are consistent: large impacts are
detected in every case within a bound, no false positives at the auto threshold, the
reactions change what they should; in-process equals two Dask workers; bad options exit
2 with one line; the report's plot of a detected collision and the reactions."""

from __future__ import annotations

import json

import numpy as np
import pandas.testing as pdt
import pytest
import varistiff as vs
from varistiff.errors import ParameterError
from varistiff.files.jsonio import dumps
from varistiff.model.observer import REACTIONS
from varistiff.paper import collision as report_collision
from varistiff.studies import collision as CS
from varistiff.studies import robot_robustness, robustness
from varistiff.sweep import in_process, loads_study
from varistiff.sweep import robustness_kind as RK

from .conftest import run_cli

#: A draw per amplitude of CS.AMPLITUDES: the reduced study.
DRAWS, SEED = 7, 3


def _frame(path):
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pandas()


@pytest.fixture(scope="module")
def joint_study():
    return robustness.study("vs_joint", DRAWS, SEED, scenario="collision", progress=False)


def test_the_joint_study_detects_large_impacts_fast_and_raises_no_false_alarm(joint_study):
    res = joint_study
    assert res["scenario"] == "collision" and list(res["reactions"]) == list(REACTIONS)
    assert "controllers" not in res
    c = res["collision"]
    assert c["draws"] == DRAWS and set(c["amplitudes"]) == {f"{a:g}" for a in CS.AMPLITUDES}
    for a in ("10", "20", "50"):
        v = c["amplitudes"][a]
        assert v["cases"] == 1 and v["detected_fraction"] == 1.0, (a, v)
        assert 0.0 <= v["delay_worst"] <= 0.010, (a, v)
    assert 0.0 <= c["delay_median"] <= c["delay_worst"] <= CS.WIDTH
    assert c["smallest_detected"] is not None and c["smallest_detected"] <= 10.0
    # the auto threshold: no detection in any collision-free run (one per case)
    assert c["false_positives"] == 0.0 and c["false_positives_per_hour"] == 0.0
    assert c["free_seconds"] == pytest.approx(DRAWS * 4 * CS.FREE_DURATION)
    assert 0.0 < c["free_peak_ratio_max"] < 1.0
    assert set(res["reactions"]) == set(REACTIONS)


def test_the_reactions_change_what_they_should(joint_study):
    """During a move (docs/safety.md, "The study"): retract and float leave the planned
    path, none keeps to it; the softest preset lets the link lag further behind it; float
    (motor torque at gravity only) lowers the peak spring torque after the detection."""
    r = joint_study["reactions"]
    for name in ("float", "retract"):
        assert r[name]["path_deviation_median"] > 2.0 * r["none"]["path_deviation_median"], r
    assert r["stiffness"]["path_deviation_median"] > r["none"]["path_deviation_median"], r
    assert r["none"]["peak_spring_torque_over_none_median"] == pytest.approx(1.0)
    assert r["float"]["peak_spring_torque_over_none_median"] < 1.0, r
    # the retract's reference jumps to a hold at speed: a larger peak than none's
    assert r["retract"]["peak_spring_torque_over_none_median"] > 1.0, r


def test_the_cli_study_writes_cases_parquet_behind_its_summary(tmp_path):
    out = tmp_path / "c"
    args = ("robustness", "--joint", "vs_joint", "--cases", "2", "--seed", "1")
    p = run_cli(*args, "--scenario", "collision", "--reactions", "none,float", "--json",
                "--quiet", "--out", str(out))  # fmt: skip
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is False and summary["collision"] == printed["collision"]
    cases = _frame(out / "cases.parquet")
    assert list(cases["case_id"]) == list(range(4))
    assert list(cases["controller"]) == ["none", "none", "float", "float"]
    assert set(CS.METRICS) <= set(cases.columns) and cases["error"].isna().all()
    # each draw's impact and detection are the same under every reaction
    for col in ("impact_amplitude", "impact_time", "threshold", "detected", "delay"):
        a = cases[cases["controller"] == "none"][col].to_numpy()
        b = cases[cases["controller"] == "float"][col].to_numpy()
        np.testing.assert_array_equal(a, b)
    again = CS.summarise(cases.to_dict("records"), ["none", "float"])
    assert json.loads(dumps(again)) == {k: summary[k] for k in ("collision", "reactions")}
    table = run_cli(*args, "--scenario", "collision", "--reactions", "none", "--quiet")
    assert table.returncode == 0, table.stderr
    assert "smallest impact detected" in table.stdout and "per hour" in table.stdout


@pytest.mark.slow
def test_two_dask_workers_give_the_in_process_cases(tmp_path):
    pytest.importorskip("distributed")
    args = ("robustness", "--joint", "vs_joint", "--cases", "2", "--seed", "5",
            "--scenario", "collision", "--json", "--quiet")  # fmt: skip
    here = run_cli(*args, "--out", str(tmp_path / "here"))
    dask = run_cli(*args, "--workers", "2", "--out", str(tmp_path / "dask"))
    assert here.returncode == 0 and dask.returncode == 0, (here.stderr, dask.stderr)
    assert dask.stdout == here.stdout
    pdt.assert_frame_equal(
        _frame(tmp_path / "here" / "cases.parquet"), _frame(tmp_path / "dask" / "cases.parquet")
    )


def test_a_robot_study_runs_on_the_same_path():
    res = robot_robustness.study(
        "planar_2r", 2, 0, scenario="collision", reactions=["none", "stiffness"], progress=False
    )
    assert res["robot"] == "planar_2r" and list(res["reactions"]) == ["none", "stiffness"]
    c = res["collision"]
    assert c["draws"] == 2 and c["false_positives"] == 0.0
    assert c["free_seconds"] == pytest.approx(2 * 2 * CS.FREE_DURATION)


def test_a_collision_study_file_reads_back_and_runs_as_the_study():
    """The other scenarios' drawn errors (``errors = "robustness"``) in a study file."""
    opts = RK.Options(scenario="collision", reactions=("none", "retract"), errors="robustness")
    study = RK.robustness_study("vs_joint", 1, 2, opts)
    assert 'errors = "robustness"' in study.text
    again = loads_study(study.text, "c.toml")
    assert again.robustness == study.robustness and again.metric == "delay"
    assert again.n_cases == 2 and again.case(1).values == {"controller": "retract", "draw": 0}
    rows, stopped = in_process.run_rows(again, progress=False)
    assert not stopped and len(rows) == 2
    got = CS.summarise(rows, again.robustness.names)
    assert RK.summary(rows, again) == got
    want = robustness.study(
        "vs_joint",
        1,
        2,
        scenario="collision",
        reactions=["none", "retract"],
        errors="robustness",
        progress=False,
    )
    assert json.dumps(got, sort_keys=True, default=str) == json.dumps(
        {k: want[k] for k in ("collision", "reactions")}, sort_keys=True, default=str
    )


def test_bad_study_files_and_options_are_parameter_errors():
    base = 'schema_version = 1\nkind = "robustness"\n[system]\njoint = "vs_joint"\n'
    base += "[random]\ndraws = 1\n[robustness]\n"
    with pytest.raises(vs.ParameterError, match="robustness.reactions"):
        loads_study(base + 'reactions = ["none"]\n', "c.toml")
    with pytest.raises(vs.ParameterError, match="robustness.reactions"):
        loads_study(base + 'scenario = "collision"\nreactions = ["panic"]\n', "c.toml")
    with pytest.raises(vs.ParameterError, match="one"):
        loads_study(
            base + 'scenario = "collision"\n[robustness.controllers]\npd = "pd"\n'
            'sf = "state-feedback"\n',
            "c.toml",
        )
    with pytest.raises(ParameterError, match="reaction"):
        RK.Options(scenario="collision", reactions=("none", "none"))
    with pytest.raises(ParameterError, match="reaction"):
        robustness.study("vs_joint", 1, scenario="collision", reactions=["wobble"])
    with pytest.raises(ParameterError, match="sources"):
        robustness.study("vs_joint", 1, scenario="collision", sources=["noise"])
    with pytest.raises(vs.ParameterError, match="robustness.errors"):
        loads_study(base + 'errors = "testbed"\n', "c.toml")


@pytest.mark.parametrize(
    ("extra", "word"),
    [
        (("--reactions", "none"), "--reactions"),
        (("--scenario", "collision", "--reactions", "none,panic"), "panic"),
        (("--scenario", "collision", "--reactions", ""), "reaction"),
        (("--errors", "robustness"), "--errors"),
        (("--scenario", "collision", "--design", "paper"), "--design"),
        (("--scenario", "collision", "--plot", "x.png"), "--plot"),
        (("--contact", "wall"), "--contact"),
        (("--scenario", "collision", "--band", "5:1"), "band"),
    ],
)
def test_bad_cli_options_exit_2_with_one_line(extra, word):
    p = run_cli("robustness", "--joint", "vs_joint", "--cases", "1", *extra)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0], p.stderr


def test_the_report_plots_a_detected_collision_and_the_reactions():
    out = report_collision.collision()
    assert out.claims and all(c.reproduced for c in out.claims), out.claims
    d = out.metrics["detection"]
    assert d["detected"] == 1.0 and 0.0 <= d["delay"] <= report_collision.DELAY_BOUND
    fig = out.figures["safety_collision"]
    axes = fig.get_axes()
    assert len(axes) == 3
    labels = [t.get_text() for t in axes[1].get_legend().get_texts()]
    assert labels == list(REACTIONS)
    assert any("detected" in t.get_text() for t in axes[0].get_legend().get_texts())


@pytest.mark.slow
def test_varistiff_sweep_runs_a_collision_study_file(tmp_path):
    """``varistiff sweep`` (a LocalCluster) runs a study file of the collision scenario:
    its cases.parquet is the study's, and summary.png plots the delay per reaction."""
    pytest.importorskip("distributed")
    study = tmp_path / "collision.toml"
    study.write_text(
        'schema_version = 1\nkind = "robustness"\n[system]\njoint = "vs_joint"\n'
        '[random]\nseed = 1\ndraws = 2\n[robustness]\nscenario = "collision"\n'
        'reactions = ["none", "float"]\n'
    )
    p = run_cli("sweep", str(study), "--out", str(tmp_path / "out"))
    assert p.returncode == 0, p.stderr
    cases = _frame(tmp_path / "out" / "cases.parquet")
    assert list(cases["controller"]) == ["none", "none", "float", "float"]
    assert (tmp_path / "out" / "summary.png").stat().st_size > 1000
    want = robustness.study(
        "vs_joint", 2, 1, scenario="collision", reactions=["none", "float"], progress=False
    )
    got = CS.summarise(cases.to_dict("records"), ["none", "float"])
    assert json.loads(dumps(got)) == json.loads(dumps({k: want[k] for k in got}))


def test_a_cancelled_study_keeps_the_draws_every_reaction_finished():
    """``control.cancel()`` mid-study raises SimulationInterrupted with the partial figures:
    the draws run draw by draw, so every reaction has the same finished draws (+-1)."""
    import threading

    from varistiff.sim.long_run import RunControl

    control = RunControl()
    threading.Timer(3.0, control.cancel).start()
    with pytest.raises(vs.SimulationInterrupted) as info:
        robustness.study("vs_joint", 400, 0, scenario="collision", progress=False,
                         control=control)  # fmt: skip
    res = info.value.result
    done = [v["cases_finished"] for v in res["reactions"].values()]
    assert res["partial"] is True and 0 < min(done) and max(done) - min(done) <= 1
    assert max(done) < 400 and res["collision"]["draws"] == max(done)


def test_a_wall_study_detects_the_clamping_contact_and_float_releases_it():
    """``contact = "wall"``: a wall across the move (one draw per stiffness of
    CS.WALL_STIFFNESS) is detected soon after the contact starts, pushing back (sign -1);
    float (motor torque at gravity only) lets the spring relax, none keeps pressing."""
    n = len(CS.WALL_STIFFNESS)
    res = robustness.study("vs_joint", n, SEED, scenario="collision", contact="wall",
                           reactions=["none", "float"], progress=False)  # fmt: skip
    c = res["collision"]
    assert c["contact"] == "wall" and set(c["amplitudes"]) == {f"{k:g}" for k in CS.WALL_STIFFNESS}
    for v in c["amplitudes"].values():
        assert v["detected_fraction"] == 1.0 and 0.0 <= v["delay_worst"] <= 0.010, v
    assert c["false_positives"] == 0.0
    r = res["reactions"]
    assert r["none"]["clamp_torque_median"] > 5.0, r
    assert r["float"]["clamp_torque_over_none_median"] < 0.5, r
    # the contact starts during the move, where the drawn wall is
    for draw in range(n):
        wall = CS.draw_wall(SEED, draw, [0.0])
        assert wall.amplitude == -CS.WALL_STIFFNESS[draw] and wall.joint == 1
        assert CS.WALL_AT[0] * CS.MOVE <= wall.wall <= CS.WALL_AT[1] * CS.MOVE


def test_contact_and_band_options_read_back_and_reach_the_observer():
    opts = RK.Options(scenario="collision", reactions=("none",), contact="wall",
                      band=(5.0, float("inf")))  # fmt: skip
    study = RK.robustness_study("vs_joint", 1, 2, opts)
    assert 'contact = "wall"' in study.text and "band" in study.text
    again = loads_study(study.text, "c.toml")
    assert again.robustness == study.robustness
    # the defaults stay out of the file (the digests of earlier studies are kept)
    plain = RK.robustness_study("vs_joint", 1, 2, RK.Options(scenario="collision"))
    assert "contact" not in plain.text and "band" not in plain.text
    banded = robustness.study("vs_joint", 1, 2, scenario="collision", reactions=["none"],
                              band=(5.0, float("inf")), progress=False)  # fmt: skip
    raw = robustness.study("vs_joint", 1, 2, scenario="collision", reactions=["none"],
                           progress=False)  # fmt: skip
    assert banded["collision"]["band"] == [5.0, float("inf")] and raw["collision"]["band"] is None
    assert banded["collision"]["threshold_median"] != raw["collision"]["threshold_median"]
    with pytest.raises(ParameterError, match="contact"):
        RK.Options(scenario="collision", contact="bump")
    with pytest.raises(ParameterError, match="band"):
        RK.Options(scenario="collision", band=(5.0, 1.0))
    with pytest.raises(ParameterError, match="collision"):
        RK.Options(scenario="step", contact="wall")
    base = 'schema_version = 1\nkind = "robustness"\n[system]\njoint = "vs_joint"\n'
    base += '[random]\ndraws = 1\n[robustness]\nscenario = "collision"\n'
    with pytest.raises(vs.ParameterError, match="robustness.band"):
        loads_study(base + "band = [5.0]\n", "c.toml")
    with pytest.raises(vs.ParameterError, match="robustness.contact"):
        loads_study(base + 'contact = "bump"\n', "c.toml")
