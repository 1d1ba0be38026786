"""``varistiff robustness`` through the sweep engine (issue 13): the robustness study kind
covers every scenario, preset, design and controller set; in this process and on Dask
the study is the same JSON, and it equals the pre-engine implementation (every case in
one ``simulate_batch``, recomputed here from the cases and the metrics, not recorded)."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest
import varistiff as vs
from varistiff.files.jsonio import dumps
from varistiff.model.joints import joint
from varistiff.studies import robustness as R
from varistiff.sweep import loads_study
from varistiff.sweep import robustness_kind as RK

from .conftest import run_cli

PAPER = {"kind": "state-feedback", "design": "paper"}
#: small seeded studies: (joint, cases, seed, keyword arguments of study)
STUDIES = {
    "step": ("qa_joint", 3, 3, {}),
    "impact_both_designs": (
        "vs_joint", 2, 5,
        {"scenario": "impact", "preset": 1.0,
         "controllers": {**R.CONTROLLERS, "state-feedback-paper": PAPER}},
    ),
    "step_paper_soft": (
        "qa_joint", 2, 2, {"preset": 0.3, "controllers": {**R.CONTROLLERS, "state-feedback": PAPER}}
    ),
    "sources": ("vs_joint", 2, 1, {"sources": ["delay", "noise"]}),
}


def _one_batch(name: str, n: int, seed: int, preset=R.PRESET, scenario="step", sources=None,
               controllers=None) -> dict:
    """The study as it was computed before the engine: all cases in one batch, the
    statistics written out here."""
    nominal = joint(name)
    ctrls = dict(R.CONTROLLERS if controllers is None else controllers)
    cases = [R.restrict(c, sources) for c in R.draw_cases(n, seed)]
    batch = [
        R.case_run(nominal, c, k, preset=preset, scenario=scenario)
        for k in ctrls.values() for c in cases
    ]
    results = vs.simulate_batch(batch, progress=False)
    measure = R.impact_metrics if scenario == "impact" else R._metrics
    out = {"joint": name, "cases": n, "seed": seed, "preset": preset, "scenario": scenario}
    if sources is not None:
        out["sources"] = sorted(set(sources))

    def median(x):
        return float(np.nanmedian(x)) if np.any(np.isfinite(x)) else math.nan

    stats, decay = {}, {}
    for k, ctrl in enumerate(ctrls):
        ms = [measure(r) for r in results[k * n : (k + 1) * n]]
        ts = np.array([m["settling_time"] for m in ms])
        rr = np.array([m["residual_rms"] for m in ms])
        e = {
            "stable_fraction": float(np.mean([m["stable"] for m in ms])),
            "settling_time_median": median(ts),
            "settled_fraction": float(np.mean(np.isfinite(ts))),
            "residual_rms_median": median(rr),
            "settling_times": ts.tolist(),
            "residual_rms": rr.tolist(),
        }
        if scenario == "impact":
            decay[ctrl] = np.array([m["energy_decay"] for m in ms])
            e["energy_decay_median"] = median(decay[ctrl])
            e["energy_decays"] = decay[ctrl].tolist()
        stats[ctrl] = e
    for ctrl in decay:
        if ctrl != "pd" and "pd" in decay:
            stats[ctrl]["faster_than_pd_fraction"] = R.faster_fraction(decay[ctrl], decay["pd"])
    out["controllers"] = stats
    return out


@pytest.fixture(scope="module")
def expected():
    return {k: dumps(_one_batch(j, n, s, **kw)) for k, (j, n, s, kw) in STUDIES.items()}


@pytest.mark.parametrize("name", list(STUDIES))
def test_in_process_study_is_the_one_batch_study(name, expected):
    j, n, seed, kw = STUDIES[name]
    assert dumps(R.study(j, n, seed, progress=False, **kw)) == expected[name]


def test_chunking_does_not_change_the_study(expected, monkeypatch):
    """Any chunk size (one case per chunk, a draw split across chunks) gives the same."""
    from varistiff.sweep import in_process

    j, n, seed, kw = STUDIES["impact_both_designs"]
    monkeypatch.setattr(in_process, "chunk_size", lambda study, cores=None: 3)
    assert dumps(R.study(j, n, seed, progress=False, **kw)) == expected["impact_both_designs"]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    pytest.importorskip("distributed")
    from .sweep_cluster import DaskCluster

    c = DaskCluster(tmp_path_factory.mktemp("dask"), 2)
    yield c
    c.close()


@pytest.mark.parametrize("name", ["step", "impact_both_designs", "sources"])
def test_dask_study_is_the_in_process_study(name, expected, cluster):
    j, n, seed, kw = STUDIES[name]
    got = R.study(j, n, seed, progress=False, scheduler=cluster.address, **kw)
    assert dumps(got) == expected[name]


def test_sweep_of_the_robustness_kind_has_the_command_statistics(expected, cluster, tmp_path):
    """``varistiff sweep`` of a [robustness] study file: cases.parquet holds every case
    once, by controller name and draw, and its statistics are the command's."""
    import pyarrow.parquet as pq
    from varistiff.sweep import run_sweep

    text = """schema_version = 1
kind = "robustness"
[system]
joint = "vs_joint"
[random]
seed = 5
draws = 2
[robustness]
scenario = "impact"
preset = 1.0
[robustness.controllers]
state-feedback = "state-feedback"
pd = "pd"
fixed-gain = "fixed-gain"
state-feedback-paper = { kind = "state-feedback", design = "paper" }
[output]
metric = "energy_decay"
"""
    study = loads_study(text, "rb.toml")
    assert study.n_cases == 8 and study.metrics[-1] == "energy_decay"
    res = run_sweep(study, tmp_path / "out", scheduler=cluster.address, chunk=3)
    assert res.cases == 8 and res.failed == 0
    table = pq.read_table(tmp_path / "out" / "cases.parquet")
    assert table["case_id"].to_pylist() == list(range(8))
    assert table["controller"].to_pylist()[6:] == ["state-feedback-paper"] * 2
    want = json.loads(expected["impact_both_designs"])["controllers"]
    assert json.loads(dumps(RK.summary(table, study))) == want


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def _subsequence(part: list, full: list) -> bool:
    it = iter(full)
    return all(any(_same(x, y) for y in it) for x in part)


def test_cancel_between_chunks_keeps_a_prefix_of_the_draws(monkeypatch):
    """control.cancel() once 6 cases are done (chunks of 4): the chunk running then
    finishes, no other starts; the partial study is the full study's first draws, the same
    for every controller (draws run for all controllers together)."""
    from varistiff.sweep import in_process

    full = R.study("qa_joint", 12, 4, progress=False)
    monkeypatch.setattr(in_process, "chunk_size", lambda study, cores=None: 4)
    c = vs.RunControl()

    def progress(done, total):
        if done >= 6:
            c.cancel()

    with pytest.raises(vs.SimulationInterrupted) as e:
        R.study("qa_joint", 12, 4, progress=progress, control=c)
    part = e.value.result
    assert part["partial"] is True and isinstance(e.value, KeyboardInterrupt)
    done = [v["cases_finished"] for v in part["controllers"].values()]
    assert 2 <= min(done) and max(done) < 12 and max(done) - min(done) <= 1
    for ctrl, v in part["controllers"].items():
        want = full["controllers"][ctrl]
        k = v["cases_finished"]
        assert json.dumps(v["residual_rms"]) == json.dumps(want["residual_rms"][:k])
        assert json.dumps(v["settling_times"]) == json.dumps(want["settling_times"][:k])


def test_cancel_mid_chunk_keeps_every_finished_case():
    """control.cancel() from another thread while a chunk runs: the partial study holds
    the cases that finished (each controller's values are the full study's, in order)."""
    full = R.study("qa_joint", 12, 4, progress=False)
    c = vs.RunControl()
    timer = threading.Timer(0.8, c.cancel)
    timer.start()
    try:
        R.study("qa_joint", 12, 4, progress=False, control=c)
        pytest.skip("the study finished before the cancel (a very fast machine)")
    except vs.SimulationInterrupted as e:
        part = e.result
    finally:
        timer.cancel()
    assert part["partial"] is True
    assert sum(v["cases_finished"] for v in part["controllers"].values()) < 36
    for ctrl, v in part["controllers"].items():
        want = full["controllers"][ctrl]
        assert len(v["settling_times"]) == len(v["residual_rms"]) == v["cases_finished"]
        assert _subsequence(v["residual_rms"], want["residual_rms"])
        assert _subsequence(v["settling_times"], want["settling_times"])


def test_study_file_robustness_table_round_trips_and_its_errors_are_typed():
    from varistiff.sweep.study import StudyError
    from varistiff.sweep.study import dumps as dump_study

    text = """schema_version = 1
kind = "robustness"
[system]
joint = "qa_joint"
[random]
draws = 3
[robustness]
scenario = "impact"
preset = 0.25
sources = ["noise", "delay"]
[robustness.controllers]
sf = { kind = "state-feedback", design = "paper", xi = [0.7, 0.7] }
pd = "pd"
"""
    s = loads_study(text, "s.toml")
    o = s.robustness
    assert (o.scenario, o.preset, o.sources, o.names) == ("impact", 0.25, ("delay", "noise"),
                                                          ["sf", "pd"])
    assert s.n_cases == 6 and s.case(4).values == {"controller": "pd", "draw": 1}
    assert s.run_order(range(6)) == [0, 3, 1, 4, 2, 5]
    back = loads_study(dump_study(s), "s.toml")
    assert back.robustness == o and back.digest() == s.digest()
    bad = {
        'wobble = 1': "robustness.wobble",
        'scenario = "crash"': "robustness.scenario",
        'preset = 1.5': "robustness.preset",
        'sources = ["gremlins"]': "robustness.sources",
        'controllers = {}': "robustness.controllers",
        'controllers = { x = "modal" }': "robustness.controllers.x",
        'controllers = { x = { design = "paper" } }': "robustness.controllers.x.kind",
        'controllers = { x = { kind = "pd", design = "mine" } }': "robustness.controllers.x",
    }
    base = text.split("[robustness]")[0] + "[robustness]\n"
    for line, key in bad.items():
        with pytest.raises(StudyError) as e:
            loads_study(base + line + "\n", "s.toml")
        assert key in str(e.value) and "\n" not in str(e.value), (line, str(e.value))
    with pytest.raises(StudyError, match="robustness"):
        loads_study('schema_version = 1\n[system]\njoint = "qa_joint"\n[robustness]\n', "s.toml")


def test_cli_in_process_and_workers_print_the_same_json():
    pytest.importorskip("distributed")
    args = ("robustness", "--joint", "qa_joint", "--cases", "2", "--seed", "7", "--preset",
            "0.7", "--scenario", "impact", "--design", "both", "--json", "--quiet")
    here = run_cli(*args)
    dask = run_cli(*args, "--workers", "1")
    assert here.returncode == 0 and dask.returncode == 0, (here.stderr, dask.stderr)
    assert dask.stdout == here.stdout
    assert set(json.loads(here.stdout)["controllers"]) == {
        "state-feedback", "pd", "fixed-gain", "state-feedback-paper"}


def test_cli_out_writes_the_cases_behind_the_summary(tmp_path):
    """``robustness --out DIR``: DIR/cases.parquet holds one row per case and controller,
    and its medians are the printed summary's."""
    import pyarrow.parquet as pq

    out_dir = tmp_path / "rb"
    p = run_cli("robustness", "--joint", "qa_joint", "--cases", "3", "--seed", "4",
                "--json", "--quiet", "--out", str(out_dir))
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is False and summary["controllers"].keys() == printed[
        "controllers"].keys()
    cases = pq.read_table(out_dir / "cases.parquet").to_pandas()
    assert len(cases) == 3 * len(printed["controllers"])
    assert list(cases["case_id"]) == sorted(cases["case_id"])
    for name, stats in summary["controllers"].items():
        for key, value in printed["controllers"][name].items():
            assert stats[key] == value or (math.isnan(stats[key]) and math.isnan(value))
        mine = cases[cases["controller"] == name].sort_values("draw")
        assert list(mine["draw"]) == [0, 1, 2]
        assert stats["stable_fraction"] == pytest.approx(mine["stable"].mean())
        np.testing.assert_array_equal(mine["settling_time"], stats["settling_times"])
        np.testing.assert_array_equal(mine["residual_rms"], stats["residual_rms"])


@pytest.mark.parametrize(
    "args",
    [("--workers", "0"), ("--workers", "x"), ("--workers", "1e3"), ("--scheduler", " "),
     ("--scheduler", "garbage"), ("--scheduler", "x://y:1"),
     ("--workers", "1", "--scheduler", "tcp://127.0.0.1:1")],
)
def test_cli_bad_dask_options_exit_2(args):
    out = run_cli("robustness", "--joint", "vs_joint", "--cases", "2", *args)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_sigint_stops_a_study_on_dask_within_1s_with_the_partial_study():
    """SIGINT while the study runs on a LocalCluster (once its first chunk is done):
    SimulationInterrupted carries the partial study within the issue's 1 s (measured
    ~40-170 ms, docs/reliability.md); the cluster's processes are ended."""
    import signal
    import subprocess
    import sys
    import textwrap
    import time

    pytest.importorskip("distributed")
    code = textwrap.dedent("""
        import time, varistiff as vs
        from varistiff.studies.robustness import study
        said = []
        def ready(done, total):
            if done and not said:
                said.append(1)
                print("ready", flush=True)
        try:
            study("qa_joint", 300, 0, progress=ready, workers=1)
        except vs.SimulationInterrupted as e:
            r = e.result
            print("raised", time.monotonic(), r["partial"],
                  min(v["cases_finished"] for v in r["controllers"].values()), flush=True)
        """)
    p = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        assert p.stdout.readline().strip() == "ready", p.stderr.read()
        time.sleep(0.3)
        t = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, err
    word, when, partial, done = out.split()
    assert word == "raised" and partial == "True" and 0 <= int(done) < 300
    assert float(when) - t < 1.0, f"{float(when) - t:.2f} s from SIGINT to the partial study"


def test_sweep_with_a_scheduler_that_is_no_address_exits_2(tmp_path):
    pytest.importorskip("distributed")
    study = tmp_path / "s.toml"
    study.write_text('schema_version = 1\n[system]\njoint = "qa_joint"\n')
    out = run_cli("sweep", str(study), "--out", str(tmp_path / "o"), "--scheduler", "garbage")
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "scheduler" in out.stderr
