"""``varistiff sweep`` on real Dask clusters on 127.0.0.1 (docs/sweeps.md): a LocalCluster
and a scheduler + workers started here give the same cases.parquet byte for byte; nothing
is lost when the sweep process is killed (``--resume`` completes it) or a worker dies; a
failing case records its typed error; the robustness study run by the engine equals
``varistiff.studies.robustness.study``. Every cluster is ended by its test or fixture."""

from __future__ import annotations

import json
import math
import os
import signal

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import varistiff as vs
from varistiff.studies import robustness
from varistiff.sweep import loads_study, run_sweep
from varistiff.sweep import robustness_kind as RK

from .sweep_cluster import DaskCluster, kill_group, sweep_process, wait_for_parts

# one xdist worker runs this module (scripts/test.sh: --dist loadgroup), so that its
# module-scoped fixture is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("test_sweep_cluster")

pytest.importorskip("distributed")

# 36 cases of 12 s each (~1 s of simulation on one core in all): long enough to be
# interrupted mid-run in chunks of 2, short enough for CI.
STUDY = """\
schema_version = 1
name = "cluster_test"

[system]
joint = "qa_joint"

[scenario]
duration = 12.0
model = "reduced"
amplitude = 0.3

[grid]
"scenario.preset" = [0.4, 0.7, 1.0]
"controller.kind" = ["state-feedback", "pd"]

[random]
seed = 11
draws = 6

[random.params]
"joint.inertias.J_q" = { uniform = [0.4, 0.6] }
"controller.damping" = { uniform = [0.0, 0.05] }
"""
N_CASES = 36


@pytest.fixture(scope="module")
def study_path(tmp_path_factory):
    p = tmp_path_factory.mktemp("study") / "study.toml"
    p.write_text(STUDY)
    return p


@pytest.fixture(scope="module")
def reference(study_path, tmp_path_factory):
    """An uninterrupted local sweep (LocalCluster of 2 workers) through the CLI."""
    out = tmp_path_factory.mktemp("ref") / "out"
    p = sweep_process(str(study_path), "--out", str(out), "--workers", "2", "--quiet")
    try:
        stdout, stderr = p.communicate(timeout=300)
    finally:
        kill_group(p)
    assert p.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["cases"] == N_CASES and summary["ran"] == N_CASES
    return out


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = DaskCluster(tmp_path_factory.mktemp("dask"), 2)
    yield c
    c.close()


def _table(out):
    return pq.read_table(out / "cases.parquet")


def _assert_same(out, ref):
    t = _table(out)
    assert t.column("case_id").to_pylist() == list(range(N_CASES))  # each case once
    pd.testing.assert_frame_equal(t.to_pandas(), _table(ref).to_pandas())  # NaN == NaN here
    assert (out / "cases.parquet").read_bytes() == (ref / "cases.parquet").read_bytes()


def test_local_sweep_outputs(reference):
    t = _table(reference).to_pandas()
    assert list(t["case_id"]) == list(range(N_CASES))
    assert t["error"].isna().all() and t["completed"].all()
    # the values are the study's cases, and the physics ran: the stiffest preset settles
    s = loads_study(STUDY, "s.toml")
    for i in (0, 17, 35):
        for k, v in s.case(i).values.items():
            assert t.loc[i, k] == v
        assert t.loc[i, "seed"] == s.case(i).seed
    assert np.isfinite(t["stiffness_variation"]).all()
    assert (t["stiffness_variation"] >= 1.0).all()
    sf = t[t["controller.kind"] == "state-feedback"]
    assert (sf["achieved_damping"] > 0.5).all()  # the scheduled (12) keeps its damping
    assert (reference / "summary.png").stat().st_size > 10_000
    assert not list(reference.glob("trajectories"))


def test_scheduler_sweep_equals_local(reference, study_path, cluster, tmp_path):
    out = tmp_path / "out"
    p = sweep_process(
        str(study_path), "--out", str(out), "--scheduler", cluster.address, "--chunk-size", "5",
        "--quiet",
    )
    try:
        stdout, stderr = p.communicate(timeout=300)
    finally:
        kill_group(p)
    assert p.returncode == 0, stderr
    res = json.loads(stdout)
    assert res["workers"] == 2 and res["chunks"] == math.ceil(N_CASES / 5)
    _assert_same(out, reference)


def test_resume_after_sigkill(reference, study_path, tmp_path):
    out = tmp_path / "out"
    p = sweep_process(str(study_path), "--out", str(out), "--workers", "2", "--chunk-size", "2",
                      "--quiet")
    try:
        parts = wait_for_parts(out, 1, p)
        os.kill(p.pid, signal.SIGKILL)
    finally:
        kill_group(p)  # and its LocalCluster's workers
    assert p.returncode == -signal.SIGKILL
    assert not (out / "cases.parquet").exists()
    kept = pq.read_table(out / "parts").num_rows if parts else 0
    assert 0 < kept < N_CASES, "the sweep finished before it could be killed"
    r = sweep_process(str(study_path), "--out", str(out), "--workers", "2", "--resume",
                      "--quiet")
    try:
        stdout, stderr = r.communicate(timeout=300)
    finally:
        kill_group(r)
    assert r.returncode == 0, stderr
    res = json.loads(stdout)
    done_before = N_CASES - res["ran"]
    assert done_before >= kept and res["cases"] == N_CASES
    _assert_same(out, reference)


def test_sigint_keeps_the_done_cases(tmp_path):
    # 120 cases: seconds of work left when the first part appears, so SIGINT lands mid-run
    study = tmp_path / "long.toml"
    study.write_text(STUDY.replace("draws = 6", "draws = 20"))
    out = tmp_path / "out"
    p = sweep_process(str(study), "--out", str(out), "--workers", "2", "--chunk-size", "2",
                      "--quiet")
    try:
        wait_for_parts(out, 1, p)
        os.kill(p.pid, signal.SIGINT)
        _, stderr = p.communicate(timeout=120)
    finally:
        kill_group(p)
    assert p.returncode == 130, stderr
    assert stderr.count("\n") == 1 and "--resume" in stderr and "interrupted" in stderr, stderr
    t = _table(out)  # the cases done so far, merged
    assert 0 < t.num_rows < 120
    assert len(set(t.column("case_id").to_pylist())) == t.num_rows
    assert not list((out / "parts").glob(".*.tmp"))


def test_killed_worker_loses_no_case(reference, study_path, tmp_path):
    c = DaskCluster(tmp_path / "dask", 2)
    victim = c.workers[0]
    try:

        def kill_once(done: int) -> None:
            if victim.poll() is None:
                victim.send_signal(signal.SIGKILL)
                victim.wait()

        s = loads_study(STUDY, "study.toml")
        res = run_sweep(s, tmp_path / "out", scheduler=c.address, chunk=2, on_chunk=kill_once,
                        plot=False)
        assert victim.returncode == -signal.SIGKILL
        assert res.cases == N_CASES and res.ran == N_CASES and res.failed == 0
    finally:
        c.close()
    t, ref = _table(tmp_path / "out"), _table(reference)
    assert t.column("case_id").to_pylist() == list(range(N_CASES))
    pd.testing.assert_frame_equal(t.to_pandas(), ref.to_pandas())


def test_failing_case_is_recorded(cluster, tmp_path):
    j_q = vs.joint("qa_joint").J_q
    s = loads_study(
        'schema_version = 1\n[system]\njoint = "qa_joint"\n[scenario]\nduration = 1.0\n'
        f'[grid]\n"controller.k_tot" = [50.0, 1e6]\n"joint.inertias.J_q" = [{j_q}, -1.0]\n'
        "[output]\ntrajectories = true\n",
        "fail.toml",
    )
    res = run_sweep(s, tmp_path / "out", scheduler=cluster.address, chunk=4)
    t = _table(tmp_path / "out").to_pandas().set_index("case_id")
    assert res.cases == 4 and res.failed == 3
    ok = t.loc[0]
    assert ok["completed"] and pd.isna(ok["error"]) and np.isfinite(ok["stiffness_variation"])
    # an infeasible stiffness request fails in the run: SimulationError, as simulate raises
    assert t.loc[2, "error_class"] == "SimulationError" and "infeasible" in t.loc[2, "error"]
    # a joint its constructor rejects: ParameterError naming the parameter
    for i in (1, 3):
        assert t.loc[i, "error_class"] == "ParameterError" and "J_q" in t.loc[i, "error"]
        assert not t.loc[i, "completed"] and np.isnan(t.loc[i, "settling_time"])
    # the trajectory of the case that ran, and none of the others
    files = sorted(p.name for p in (tmp_path / "out" / "trajectories").iterdir())
    assert files == ["case-00000000.parquet"]
    traj = pq.read_table(tmp_path / "out" / "trajectories" / files[0])
    direct = vs.simulate_batch(
        [dict(joint="qa_joint", controller=vs.ControllerSpec(kind="state-feedback", k_tot=50.0),
              preset=1.0, reference=vs.Step(0.0, 0.3, 0.5, 0.5), duration=1.0)]
    )[0]
    for col in ("t", "q", "theta", "k_phi"):
        assert np.array_equal(traj[col].to_numpy(), direct[col])


def test_robustness_study_equals_robustness_command(cluster, tmp_path):
    n, seed = 5, 3
    s = RK.robustness_study("qa_joint", n, seed)
    res = run_sweep(s, tmp_path / "out", scheduler=cluster.address, chunk=4)
    assert res.cases == 3 * n
    t = _table(tmp_path / "out")
    got = RK.summary(t)
    want = robustness.study("qa_joint", n, seed, progress=False)["controllers"]
    df = t.to_pandas()
    for ctrl, w in want.items():
        for m in ("stable_fraction", "settling_time_median", "settled_fraction",
                  "residual_rms_median"):
            assert got[ctrl][m] == w[m] or (math.isnan(got[ctrl][m]) and math.isnan(w[m]))
        d = df[df["controller"] == ctrl].sort_values("draw")
        np.testing.assert_array_equal(d["settling_time"].to_numpy(), w["settling_times"])
        np.testing.assert_array_equal(d["residual_rms"].to_numpy(), w["residual_rms"])


def test_robot_sweep_equals_direct_runs(cluster, tmp_path):
    from varistiff.sim.robot import robot, simulate_robot
    from varistiff.sweep.run import _robot_metrics

    s = loads_study(
        'schema_version = 1\n[system]\nrobot = "planar_2r"\njoints = "qa_joint"\n'
        '[scenario]\nduration = 1.5\nmodel = "reduced"\namplitude = 0.2\n'
        '[controller]\nkind = "pd"\n[grid]\n"controller.kp" = [300.0, 600.0]\n'
        '[output]\nmetric = "tracking_rms_max"\n',
        "arm.toml",
    )
    res = run_sweep(s, tmp_path / "out", scheduler=cluster.address)
    assert res.cases == 2 and res.failed == 0
    t = _table(tmp_path / "out").to_pandas()
    arm = robot("planar_2r", joints="qa_joint")
    for i, kp in enumerate((300.0, 600.0)):
        r = simulate_robot(arm, "pd", preset=1.0, reference="step", amplitude=0.2, t0=0.5,
                           move_duration=0.5, duration=1.5, model="reduced", kp=kp)
        want = _robot_metrics(r, s.base["scenario"])
        assert t.loc[i, "controller.kp"] == kp
        for m, v in want.items():
            assert t.loc[i, m] == v or (math.isnan(v) and math.isnan(t.loc[i, m])), m
    # the swept gain reaches the run: the two cases differ
    assert np.isfinite(t["tracking_rms_max"]).all()
    assert t.loc[1, "tracking_rms_max"] != t.loc[0, "tracking_rms_max"]
    assert (tmp_path / "out" / "summary.png").exists()


def _chunk_failing_on_case_3(study, ids):
    from varistiff.sweep.run import run_chunk

    if 3 in ids:
        raise RuntimeError("a bug hit case 3")
    return run_chunk(study, ids)


def test_a_task_that_raises_fails_only_its_case(tmp_path, monkeypatch):
    from distributed import LocalCluster
    from varistiff.sweep import engine

    monkeypatch.setattr(engine, "run_chunk", _chunk_failing_on_case_3)
    s = loads_study(
        'schema_version = 1\n[system]\njoint = "sea"\n[scenario]\nduration = 0.5\n'
        '[grid]\n"scenario.preset" = [0.2, 0.4, 0.6, 0.8, 1.0, 0.5]\n',
        "bug.toml",
    )
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None,
                      scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                      ) as c:
        res = run_sweep(s, tmp_path / "out", scheduler=c.scheduler_address, chunk=3,
                        plot=False)
    t = _table(tmp_path / "out").to_pandas()
    assert list(t["case_id"]) == list(range(6)) and res.failed == 1
    assert t.loc[3, "error_class"] == "RuntimeError" and "case 3" in t.loc[3, "error"]
    others = t.drop(index=3)
    assert others["error"].isna().all() and others["completed"].all()
