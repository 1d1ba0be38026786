"""One stack for a joint and a robot (issue 25): both robustness studies run on the sweep
engine's one code path (in this process, and on a real Dask LocalCluster on 127.0.0.1),
``varistiff robustness --out D`` writes D/cases.parquet for both, the robot's study file
runs like the joint's, the engine imports no study kind, and the metrics have one home."""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

import numpy as np
import pandas.testing as pdt
import pytest
import varistiff as vs
from varistiff.files.jsonio import dumps
from varistiff.results import metrics as M
from varistiff.studies import robot_robustness as rr
from varistiff.sweep import engine, in_process, loads_study
from varistiff.sweep import robustness_kind as RK

from .conftest import run_cli

ROOT = Path(__file__).resolve().parents[1] / "python" / "varistiff"


def _frame(path: Path):
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pandas()


def _same_stats(summary: dict, cases, name: str) -> None:
    """The summary's per-case values of controller ``name`` are cases.parquet's rows."""
    mine = cases[cases["controller"] == name].sort_values("draw")
    entry = summary["controllers"][name]
    # (summary.json writes NaN as null)
    np.testing.assert_array_equal(mine["settling_time"], np.array(entry["settling_times"], float))
    np.testing.assert_array_equal(mine["residual_rms"], np.array(entry["residual_rms"], float))
    assert entry["stable_fraction"] == pytest.approx(mine["stable"].mean())


def test_cli_robot_study_on_a_local_cluster_writes_the_cases_of_the_in_process_study(tmp_path):
    """``--robot planar_2r --cases 4 --workers 2 --out D``: D/cases.parquet holds one row
    per case and controller, and it, the summary and the printed JSON are the in-process
    run's, value for value."""
    pytest.importorskip("distributed")
    args = (
        "robustness",
        "--robot",
        "planar_2r",
        "--cases",
        "4",
        "--seed",
        "3",
        "--json",
        "--quiet",
    )
    here = run_cli(*args, "--out", str(tmp_path / "here"))
    dask = run_cli(*args, "--workers", "2", "--out", str(tmp_path / "dask"))
    assert here.returncode == 0 and dask.returncode == 0, (here.stderr, dask.stderr)
    assert dask.stdout == here.stdout
    a, b = _frame(tmp_path / "here" / "cases.parquet"), _frame(tmp_path / "dask" / "cases.parquet")
    pdt.assert_frame_equal(a, b)  # NaN (a case that never settles) equals NaN here
    n_ctrl = len(rr.CONTROLLERS)
    assert list(a["case_id"]) == list(range(4 * n_ctrl))
    assert set(a["controller"]) == set(rr.CONTROLLERS) and a["error"].isna().all()
    assert "static_error" in a.columns and np.isfinite(a["static_error"]).any()
    summary = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert summary["partial"] is False and summary["robot"] == "planar_2r"
    assert summary == json.loads((tmp_path / "here" / "summary.json").read_text())
    for name in rr.CONTROLLERS:
        _same_stats(summary, b, name)
        st = b[b["controller"] == name]["static_error"]
        assert summary["controllers"][name]["static_error_median"] == pytest.approx(
            float(np.nanmedian(st))
        )


def test_robot_study_with_workers_starts_a_local_cluster_and_equals_in_process(monkeypatch):
    """From Python, ``workers=2`` runs the robot's cases on a LocalCluster of two worker
    processes on 127.0.0.1 (the sweep engine's), with the in-process study's result."""
    pytest.importorskip("distributed")
    started = []
    real = engine.local_cluster

    def spy(workers=None):
        c = real(workers)
        started.append((len(c.workers), c.scheduler_address))
        return c

    monkeypatch.setattr(engine, "local_cluster", spy)
    kw = dict(scenario="impact", controllers={k: rr.CONTROLLERS[k] for k in ("modal", "pd")})
    here = rr.study("planar_2r", 2, 5, progress=False, **kw)
    assert started == []
    dask = rr.study("planar_2r", 2, 5, workers=2, **kw)
    assert len(started) == 1 and started[0][0] == 2
    assert started[0][1].startswith("tcp://127.0.0.1:")
    assert dumps(dask) == dumps(here)
    assert set(here["controllers"]["modal"]) >= {
        "energy_decay_median",
        "faster_than_pd_fraction",
        "static_error_median",
    }


def test_cli_joint_study_out_writes_cases_parquet(tmp_path):
    """``--joint qa_joint --cases 3 --out D`` (the impact scenario): D/cases.parquet holds
    the 3 x 3 cases with the impact's energy decay, behind the summary."""
    out = tmp_path / "rb"
    p = run_cli(
        "robustness",
        "--joint",
        "qa_joint",
        "--cases",
        "3",
        "--seed",
        "2",
        "--scenario",
        "impact",
        "--json",
        "--quiet",
        "--out",
        str(out),
    )
    assert p.returncode == 0, p.stderr
    cases = _frame(out / "cases.parquet")
    summary = json.loads((out / "summary.json").read_text())
    assert len(cases) == 9 and list(cases["case_id"]) == list(range(9))
    assert "energy_decay" in cases.columns and "static_error" not in cases.columns
    for name in summary["controllers"]:
        _same_stats(summary, cases, name)
        mine = cases[cases["controller"] == name].sort_values("draw")
        np.testing.assert_array_equal(
            mine["energy_decay"], np.array(summary["controllers"][name]["energy_decays"], float)
        )


def test_a_robot_robustness_study_file_runs_as_the_robot_study():
    """A [robustness] study file of a robot (the kind's parser asks the robot's physics;
    ``modal = "modal"`` names the robot study's own entry) gives the statistics of
    ``robot_robustness.study`` with the same controllers."""
    text = """schema_version = 1
kind = "robustness"
[system]
robot = "planar_2r"
joints = "vs_joint"
[random]
seed = 4
draws = 2
[robustness]
sources = ["delay", "inertia"]
[robustness.controllers]
modal = "modal"
pd = { controller = "pd" }
"""
    study = loads_study(text, "robot.toml")
    assert study.system == "robot" and study.n_cases == 4
    assert study.metrics == ("stable", "settling_time", "residual_rms", "static_error")
    rows, stopped = in_process.run_rows(study, progress=False)
    assert not stopped and len(rows) == 4
    got = RK.summary(rows, study)
    want = rr.study(
        "planar_2r",
        2,
        4,
        sources=["delay", "inertia"],
        controllers={"modal": rr.CONTROLLERS["modal"], "pd": {"controller": "pd"}},
    )
    assert json.dumps(got, sort_keys=True) == json.dumps(want["controllers"], sort_keys=True)
    with pytest.raises(vs.ParameterError, match="robustness.controllers.x"):
        loads_study(text.replace('modal = "modal"', 'x = "wobble"'), "robot.toml")


_ENGINE = ("engine", "fields", "in_process", "kinds", "plot", "run", "store", "study")
_KINDS = {
    "varistiff.studies.robustness",
    "varistiff.studies.robot_robustness",
    "varistiff.sweep.robustness_kind",
    "varistiff.studies.collision",
}


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


@pytest.mark.parametrize("module", _ENGINE)
def test_the_engine_imports_no_study_kind(module):
    """The layers have a direction: kinds depend on the engine, never the reverse."""
    assert not (_imports(ROOT / "sweep" / f"{module}.py") & _KINDS)


def test_settling_and_residual_have_one_home():
    """No robustness module keeps its own settling or residual: they use results/metrics.py's."""
    for name in (
        "studies/robustness.py", "studies/robot_robustness.py", "sweep/robustness_kind.py"
    ):
        tree = ast.parse((ROOT / name).read_text())
        defs = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        assert not defs & {"_settling", "settling_time", "residual_rms"}, name
    t = np.linspace(0.0, 1.0, 11)
    err = np.array([0.0, 0.5, -0.5, 0.3, 0.05, -0.01, 0.0, 0.01, 0.0, 0.0, 0.0])
    assert M.settling_after(t, err, 0.2, 0.1) == pytest.approx(0.2)  # inside from t = 0.4
    assert M.settling_after(t, err, 0.0, 1.0) == 0.0
    assert math.isnan(M.settling_after(t, np.r_[err[:-1], 1.0], 0.0, 0.1))
    assert math.isnan(M.settling_after(t, err, 2.0, 0.1))  # no sample after t_from
    x = np.array([[1.0, 3.0], [0.0, 0.0]])
    assert M.deviation_rms(x, axis=1) == pytest.approx(math.sqrt(0.5))
    assert M.deviation_rms(x) == pytest.approx(math.sqrt(np.mean((x - 1.0) ** 2)))
