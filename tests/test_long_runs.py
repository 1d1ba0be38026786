"""Long runs (issue 18, docs/reliability.md): memory estimate and limit with no abort,
Ctrl-C with the partial result, decimated and streamed logs, bounded work."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
import varistiff as vs
from varistiff.cli.simulate_cmd import summary_metrics
from varistiff.results.joint import COLUMNS
from varistiff.sim import long_run
from varistiff.sim.stream_metrics import RunningMetrics

from tests.child_signals import default_sigint

ULIMIT_KB = 3_000_000  # 3 GB of address space: far below the 39 GB of a 2e5 s log

#: Bytes of one logged sample: every column of trajectory.csv as a float64.
ROW_BYTES = len(COLUMNS) * 8


def _python(code: str, ulimit_kb: int | None = None, **kw) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-c", textwrap.dedent(code)]
    if ulimit_kb is not None:
        cmd = ["bash", "-c", f'ulimit -v {ulimit_kb} && exec "$0" "$@"', *cmd]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, **kw)


# --- memory ---------------------------------------------------------------------------


def test_memory_estimate_is_samples_times_signals_times_8():
    r = vs.simulate("qa_joint", duration=0.5, log_every=3)
    n = long_run.log_samples(0.5, 1000.0, 3)
    assert n == r.n_samples == 167
    assert long_run.check_memory(n, None) == n * ROW_BYTES
    with pytest.raises(vs.ResourceError) as e:
        vs.simulate("qa_joint", duration=0.5, log_every=3, memory_limit=n * ROW_BYTES - 1)
    assert e.value.value == n * ROW_BYTES and e.value.valid_max == n * ROW_BYTES - 1
    vs.simulate("qa_joint", duration=0.5, log_every=3, memory_limit=n * ROW_BYTES)  # fits


def test_memory_limit_from_argument_environment_and_default(monkeypatch):
    assert long_run.parse_bytes("2G") == 2 * 2**30
    assert long_run.parse_bytes("512M") == 512 * 2**20
    assert long_run.parse_bytes("1.5e9") == 1.5e9
    assert long_run.parse_bytes("inf") == math.inf
    for bad in ("", "abc", "-1", "0", "nan", "1X"):
        with pytest.raises(vs.ParameterError):
            long_run.parse_bytes(bad)
    monkeypatch.setenv("VARISTIFF_MEMORY_LIMIT", "1K")
    with pytest.raises(vs.ResourceError, match="VARISTIFF_MEMORY_LIMIT"):
        vs.simulate("qa_joint", duration=0.1)
    vs.simulate("qa_joint", duration=0.1, memory_limit="1M")  # the argument wins
    monkeypatch.delenv("VARISTIFF_MEMORY_LIMIT")
    lim, source = long_run.memory_limit()
    assert 0 < lim <= 0.5 * long_run.available_memory() + 1 and "available" in source


def test_a_batch_checks_the_sum_of_its_cases():
    one = long_run.log_samples(1.0, 1000.0, 1) * ROW_BYTES
    cases = [dict(joint="qa_joint", duration=1.0)] * 3
    with pytest.raises(vs.ResourceError, match="simulate_batch"):
        vs.simulate_batch(cases, memory_limit=3 * one - 1)
    assert len(vs.simulate_batch(cases, memory_limit=3 * one)) == 3


def test_huge_duration_under_ulimit_is_a_typed_error_and_the_interpreter_survives():
    out = _python(
        """
        import varistiff as vs
        for limit in (None, "inf"):  # the estimate, then the core's try_reserve
            try:
                vs.simulate(vs.joint("qa_joint"), "state-feedback", duration=2e5,
                            memory_limit=limit)
            except vs.ResourceError as e:
                print("ResourceError", e.parameter, e.value)
        try:
            vs.simulate_batch([dict(joint="qa_joint", duration=2e5)] * 2, memory_limit="inf")
        except vs.ResourceError as e:
            print("ResourceError", e.parameter)
        print(vs.simulate("qa_joint", duration=0.2).completed)
        """,
        ULIMIT_KB,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")
    samples = 200_000_001  # 2e5 s at 1 kHz, both ends
    assert lines[0] == f"ResourceError memory {float(samples * ROW_BYTES)}", out.stdout
    assert lines[1].startswith("ResourceError memory"), out.stdout
    assert lines[2] == "ResourceError memory", out.stdout
    assert lines[3] == "True"
    assert "memory allocation" not in out.stderr


@pytest.mark.parametrize("extra", [[], ["--memory-limit", "inf"]])
def test_huge_duration_from_the_cli_under_ulimit_exits_2_with_one_line(tmp_path, extra):
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--joint", "qa_joint"]
    cmd += ["--duration", "2e5", "--out", str(tmp_path), "--no-plot", *extra]
    out = subprocess.run(
        ["bash", "-c", f'ulimit -v {ULIMIT_KB} && exec "$0" "$@"', *cmd],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "memory" in out.stderr and "Traceback" not in out.stderr


def test_physics_steps_are_bounded():
    with pytest.raises(vs.ParameterError, match="physics steps per control period"):
        vs.simulate("qa_joint", physics_rate=1e9, duration=1.0)
    with pytest.raises(vs.ParameterError, match="physics steps of the run"):
        vs.simulate("qa_joint", physics_rate=1e5, duration=2e5, log_rate=1.0)


# --- decimation -------------------------------------------------------------------------


def test_log_rate_decimates_exactly():
    full = vs.simulate("vs_joint", duration=1.0)
    dec = vs.simulate("vs_joint", duration=1.0, log_rate=100.0)
    assert dec.n_samples == 101
    for c in COLUMNS:
        np.testing.assert_array_equal(dec[c], full[c][::10])
    for bad in (0.0, -1.0, 300.0, 2000.0, math.nan, math.inf, "10"):
        with pytest.raises(vs.ParameterError, match="log_rate"):
            vs.simulate("vs_joint", duration=0.1, log_rate=bad)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(vs.ParameterError, match="log_every"):
            vs.simulate("vs_joint", duration=0.1, log_every=bad)


# --- streaming --------------------------------------------------------------------------


def test_streamed_run_equals_the_plain_run_bit_for_bit(tmp_path):
    kw = dict(duration=20.0, noise=vs.SensorNoise(theta_std=1e-5, dq_std=1e-3, seed=3))
    whole = vs.simulate("qa_joint", **kw)
    segs = []
    tail = vs.simulate("qa_joint", stream=segs.append, **kw)
    assert [len(s["t"]) for s in segs[:-1]] == [8192, 8192]
    assert tail.n_samples == len(segs[-1]["t"]) == 20001 - 2 * 8192
    for c in COLUMNS:
        joined = np.concatenate([s[c] for s in segs])
        assert joined.tobytes() == whole[c].tobytes(), c
    csv = vs.simulate("qa_joint", stream=tmp_path / "s.csv", **kw)
    assert csv.params["stream"]["samples"] == 20001
    whole.to_csv(tmp_path / "w.csv")
    assert (tmp_path / "s.csv").read_bytes() == (tmp_path / "w.csv").read_bytes()
    pq = pytest.importorskip("pyarrow.parquet")
    vs.simulate("qa_joint", stream=tmp_path / "s.parquet", **kw)
    table = pq.read_table(tmp_path / "s.parquet")
    for c in COLUMNS:
        assert table[c].to_numpy().tobytes() == whole[c].tobytes(), c


def test_a_failing_stream_writer_stops_the_run_with_its_error():
    calls = []

    def sink(seg):
        calls.append(len(seg["t"]))
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        vs.simulate("qa_joint", duration=100.0, stream=sink)
    assert calls == [8192]


def test_streamed_metrics_equal_the_whole_log_metrics():
    ref = vs.Step(0.0, 0.5, 0.5, 0.5)
    whole = vs.simulate("vs_joint", reference=ref, duration=20.0)
    expected = summary_metrics(whole, 1.0, 0.5)
    p = whole.params
    rm = RunningMetrics(1.0, 0.5, 0.5, whole.n_samples, p["J_theta"], p["J_q"])
    vs.simulate("vs_joint", reference=ref, duration=20.0, stream=rm.update)
    got = rm.result()
    assert got.keys() == expected.keys()
    for k, v in expected.items():
        if k == "achieved_damping":  # subsampled differently (docs/reliability.md)
            assert got[k] == pytest.approx(v, rel=1e-2)
        else:
            assert got[k] == v or (math.isnan(got[k]) and math.isnan(v)), k


@pytest.mark.slow
def test_one_streamed_hour_stays_under_300_mb_and_equals_the_plain_run(tmp_path):
    pytest.importorskip("pyarrow")
    code = f"""
import resource, varistiff as vs
r = vs.simulate("qa_joint", duration=3600.0, stream={str(tmp_path / "h.parquet")!r})
hwm = [int(x.split()[1]) for x in open("/proc/self/status") if x.startswith("VmHWM")][0]
print(r.params["stream"]["samples"], resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, hwm)
"""
    # Linux keeps ru_maxrss across execve: a child exec'd straight from this (large) pytest
    # process would report pytest's own peak. A shell in between forks a small process first.
    out = subprocess.run(
        ["sh", "-c", '"$0" -c "$1"; exit $?', sys.executable, code],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    samples, rss_kb, hwm_kb = map(int, out.stdout.split())
    assert samples == 3_600_001
    assert rss_kb < 300 * 1024, f"peak RSS {rss_kb / 1024:.0f} MB"
    assert hwm_kb < 300 * 1024, f"VmHWM {hwm_kb / 1024:.0f} MB"
    import pyarrow.parquet as pq

    # the part they share: the first 60 s, against a plain run of 60 s
    head = pq.read_table(tmp_path / "h.parquet").slice(0, 60_001)
    plain = vs.simulate("qa_joint", duration=60.0)
    for c in COLUMNS:
        assert head[c].to_numpy().tobytes() == plain[c].tobytes(), c


def test_cli_stream_writes_the_same_file_and_metrics(tmp_path):
    from .conftest import run_cli

    args = ["simulate", "--joint", "qa_joint", "--duration", "12", "--no-plot"]
    a = run_cli(*args, "--out", str(tmp_path / "a"))
    b = run_cli(*args, "--out", str(tmp_path / "b"), "--stream", "--quiet")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    ta, tb = (tmp_path / d / "trajectory.csv" for d in "ab")
    assert ta.read_bytes() == tb.read_bytes()
    sa, sb = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "ab")
    assert sb["trajectory"] == {"path": str(tb), "streamed": True, "samples": 12001}
    for k, v in sa["metrics"].items():
        assert sb["metrics"][k] == pytest.approx(v, rel=1e-2 if k == "achieved_damping" else 0)
    assert sa["partial"] is sb["partial"] is False


# --- interruption -----------------------------------------------------------------------


def test_run_control_cancels_from_another_thread_and_keeps_the_partial_result():
    c = vs.RunControl()
    threading.Timer(0.3, c.cancel).start()
    with pytest.raises(vs.SimulationInterrupted) as e:
        vs.simulate("qa_joint", duration=1e5, log_rate=1.0, control=c)
    r = e.value.result
    assert e.value.partial_result is r and isinstance(e.value, KeyboardInterrupt)
    assert r.n_samples > 1 and not r.completed and r.params["interrupted"]
    assert c.cancelled and c.periods_done >= (r.n_samples - 1) * 1000
    full = vs.simulate("qa_joint", duration=float(r["t"][-1]), log_rate=1.0)
    for col in COLUMNS:  # the partial log is the start of the run, bit for bit
        assert r[col].tobytes() == full[col].tobytes()


_SIGINT_PY = {
    "simulate": 'vs.simulate("qa_joint", duration=1e5, log_rate=1.0)',
    "simulate_batch": 'vs.simulate_batch([dict(joint="qa_joint", duration=1e4, log_rate=1.0)]*4)',
    "robustness": 'study("qa_joint", 300, 0)',
}




def _interrupt(cmd: list[str], ready, settle: float = 0.5) -> tuple:
    """Starts ``cmd``, waits until ``ready(proc)``, sends SIGINT; returns the completed process
    and the seconds from the signal to its exit. The child never outlives the test."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=default_sigint)
    try:
        t0 = time.monotonic()
        while not ready(p):
            assert p.poll() is None, p.communicate()
            assert time.monotonic() - t0 < 120
            time.sleep(0.05)
        time.sleep(settle)  # well inside the run (a study first builds its cases)
        t = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    return subprocess.CompletedProcess(cmd, p.returncode, out, err), time.monotonic() - t


@pytest.mark.parametrize("what", list(_SIGINT_PY))
def test_sigint_stops_python_runs_within_1s_with_the_partial_result(what):
    code = f"""
        import sys, varistiff as vs
        from varistiff.studies.robustness import study
        print("ready", flush=True)
        try:
            {_SIGINT_PY[what]}
        except vs.SimulationInterrupted as e:
            r = e.result
            print(type(r).__name__, isinstance(e, KeyboardInterrupt), flush=True)
            if isinstance(r, list):
                print(sum(x.n_samples for x in r), sum(x.completed for x in r))
            elif isinstance(r, dict):
                print(r["partial"], min(v["cases_finished"] for v in r["controllers"].values()))
            else:
                print(r.n_samples, r.completed)
        """
    lines = []

    def ready(p):
        lines.append(p.stdout.readline())
        return lines[-1].strip() == "ready"

    settle = 2.0 if what == "robustness" else 0.5
    out, dt = _interrupt([sys.executable, "-c", textwrap.dedent(code)], ready, settle)
    assert out.returncode == 0, out.stderr
    kind, is_kbi = out.stdout.split("\n")[0].split()
    assert is_kbi == "True"
    a, b = out.stdout.split("\n")[1].split()
    if what == "simulate":
        assert kind == "SimulationResult" and int(a) > 1 and b == "False"
    elif what == "simulate_batch":
        assert kind == "list" and int(a) > 1 and int(b) == 0
    else:
        assert kind == "dict" and a == "True" and 0 <= int(b) < 300
    assert dt < 1.0, f"{dt:.2f} s from SIGINT to exit"


def test_sigint_in_cli_simulate_writes_partial_outputs_and_exits_130(tmp_path):
    out_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--joint", "qa_joint"]
    cmd += ["--duration", "1e5", "--log-rate", "10", "--out", str(out_dir), "--no-plot"]
    out, dt = _interrupt(cmd, lambda p: out_dir.exists())
    assert out.returncode == 130, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "interrupted" in out.stderr
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is True and summary["completed"] is False
    rows = (out_dir / "trajectory.csv").read_text().splitlines()
    assert rows[0] == ",".join(COLUMNS) and len(rows) > 2
    assert dt < 1.0, f"{dt:.2f} s"


def test_sigint_in_cli_streamed_simulate_keeps_every_written_sample(tmp_path):
    out_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--joint", "qa_joint"]
    cmd += ["--duration", "1e5", "--out", str(out_dir), "--stream", "--no-plot"]
    out, dt = _interrupt(cmd, lambda p: out_dir.exists())
    assert out.returncode == 130, out.stderr
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is True
    n = summary["trajectory"]["samples"]
    rows = (out_dir / "trajectory.csv").read_text().splitlines()
    assert n > 0 and len(rows) == n + 1
    assert dt < 1.0, f"{dt:.2f} s"


def test_sigint_in_cli_robustness_writes_the_partial_study_and_exits_130(tmp_path):
    out_dir = tmp_path / "rb"
    cmd = [sys.executable, "-m", "varistiff.cli", "robustness", "--joint", "qa_joint"]
    cmd += ["--cases", "300", "--json", "--out", str(out_dir)]
    out, dt = _interrupt(cmd, lambda p: out_dir.exists(), settle=2.0)
    assert out.returncode == 130, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "interrupted" in out.stderr
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is True
    printed = json.loads(out.stdout)
    assert printed["partial"] is True
    import pyarrow.parquet as pq

    cases = pq.read_table(out_dir / "cases.parquet").to_pandas()
    done = {k: v["cases_finished"] for k, v in summary["controllers"].items()}
    assert cases.groupby("controller").size().to_dict() == {k: n for k, n in done.items() if n}
    assert dt < 1.0, f"{dt:.2f} s"


def test_progress_bar_only_on_a_terminal_and_not_with_quiet():
    from varistiff.sim.progress import SimulationProgress

    c = vs.RunControl()
    assert not SimulationProgress(c, 100, 1000.0, enabled=None).enabled or os.isatty(2)
    assert not SimulationProgress(c, 100, 1000.0, enabled=False).enabled
    p = SimulationProgress(c, 1000, 1000.0, enabled=True)
    assert p.predicted_seconds(1.0, 100) == pytest.approx(10.0)
    assert p.predicted_seconds(1.0, 0) == math.inf


def test_progress_bar_is_drawn_on_a_pseudo_terminal():
    import pty

    code = 'import varistiff as vs; vs.simulate("qa_joint", duration=1500.0, log_rate=1.0)'
    pid, fd = pty.fork()
    if pid == 0:  # child: stderr is the pty
        os.execv(sys.executable, [sys.executable, "-c", code])
    buf = b""
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:
            break
        if not chunk:
            break
        buf += chunk
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, buf[-2000:]
    text = buf.decode(errors="replace")
    assert "simulating qa_joint" in text and "s simulated" in text and "s/s" in text


# --- the new keyword arguments under arbitrary values -----------------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_ANY_NUMBER = st.one_of(
    st.none(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**15), 10**15),
    st.sampled_from([0, 1, 3, 10, 1000, 1e-300, 1e300, True, "10", "1G", "x"]),
)


@settings(max_examples=150, deadline=None)
@given(log_rate=_ANY_NUMBER, log_every=_ANY_NUMBER, memory_limit=_ANY_NUMBER, dur=_ANY_NUMBER)
def test_long_run_arguments_are_typed_errors_or_a_correct_run(
    log_rate, log_every, memory_limit, dur
):
    kw = dict(log_rate=log_rate, memory_limit=memory_limit, duration=dur)
    if log_every is not None:
        kw["log_every"] = log_every
    if isinstance(dur, (int, float)) and not isinstance(dur, bool) and abs(dur) < 1e9:
        kw["duration"] = min(abs(float(dur)), 0.2) if dur == dur else dur
    try:
        r = vs.simulate("qa_joint", "pd", **kw)
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    if kw["duration"] is None:  # the spec's default duration (not this test's business)
        return
    k = long_run.log_every_for(log_rate, 1000.0, kw.get("log_every", 1))
    assert r.n_samples == long_run.log_samples(kw["duration"], 1000.0, k)
    assert np.all(np.diff(r["t"]) > 0)
