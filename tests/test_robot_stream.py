"""Streamed robot logs (issue 18.2 for the n-joint core): ``vs.simulate(robot, ...,
stream=...)`` and ``varistiff simulate --robot ... --stream`` write the log in segments as
the run goes. A streamed file equals the non-streamed one bit for bit (CSV: byte for
byte; Parquet: float64 bits) on the samples they share, memory stays bounded for an hour,
and Ctrl-C keeps what was written."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from varistiff.results.robot import csv_columns, signal_names
from varistiff.sim import long_run

from .test_long_runs import _interrupt

ARM = "planar_2r"
# 20,001 samples: two full segments of 8192 and a remainder
RUN = dict(duration=20.0, reference="step", amplitude=0.3)


@pytest.fixture(scope="module")
def arm():
    return vs.robot(ARM)


@pytest.fixture(scope="module")
def plain(arm):
    return vs.simulate(arm, "modal", **RUN)


def test_streamed_segments_and_remainder_are_the_plain_log_bit_for_bit(arm, plain):
    segments = []
    rest = vs.simulate(arm, "modal", stream=segments.append, **RUN)
    assert len(plain["t"]) == 20_001
    assert list(plain.names) == signal_names(arm.n)  # the writer's order is the core's
    # the two full segments the core handed over, then the remainder (handed over at the
    # end, and kept in the result)
    assert [len(s["t"]) for s in segments] == [8192, 8192, 3617]
    assert len(rest["t"]) == 3617
    for name in plain.names:
        got = np.concatenate([s[name] for s in segments])
        assert got.tobytes() == plain[name].tobytes(), name
        assert rest[name].tobytes() == segments[-1][name].tobytes(), name


def test_streamed_csv_equals_the_plain_csv_byte_for_byte(arm, plain, tmp_path):
    path = tmp_path / "s.csv"
    r = vs.simulate(arm, "modal", stream=path, **RUN)
    assert r.params["stream"] == {"path": str(path), "samples": 20_001}
    plain.to_csv(tmp_path / "p.csv")
    streamed = path.read_bytes()
    assert streamed.split(b"\n", 1)[0].decode() == ",".join(csv_columns(arm.n))
    assert streamed == (tmp_path / "p.csv").read_bytes()


def test_streamed_parquet_equals_the_plain_parquet_in_float64_bits(arm, plain, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    vs.simulate(arm, "modal", stream=tmp_path / "s.parquet", **RUN)
    plain.to_parquet(tmp_path / "p.parquet")
    s, p = pq.read_table(tmp_path / "s.parquet"), pq.read_table(tmp_path / "p.parquet")
    assert s.column_names == p.column_names == list(plain.names)
    for c in p.column_names:
        assert s[c].to_numpy().tobytes() == p[c].to_numpy().tobytes(), c


def test_a_decimated_noisy_stream_of_arm7_equals_its_plain_run(tmp_path):
    # 7 joints, sensor noise and log_every = 2: the same loop runs, the same bits come out
    arm7 = vs.robot("arm7")
    kw = dict(duration=18.0, log_every=2, noise=vs.SensorNoise(q_std=1e-4, seed=3))
    plain = vs.simulate(arm7, "pd", **kw)
    vs.simulate(arm7, "pd", stream=tmp_path / "s.csv", **kw)
    plain.to_csv(tmp_path / "p.csv")
    assert (tmp_path / "s.csv").read_bytes() == (tmp_path / "p.csv").read_bytes()


def test_a_streamed_run_checks_only_three_segments_of_memory(arm):
    # a plain hour of planar_2r needs 720 MB of log; streamed it needs three segments
    with pytest.raises(vs.ResourceError):
        vs.simulate(arm, "pd", duration=3600.0, memory_limit="100M")
    need = long_run.check_memory(3 * long_run.STREAM_SEGMENT, "inf", "x", 1 + 10 * arm.n + 4)
    assert need < 5e6

    class Started(Exception):
        pass

    def sink(seg):
        raise Started  # the run got past the memory check and logged a segment

    with pytest.raises(Started):
        vs.simulate(arm, "pd", duration=3600.0, memory_limit="6M", stream=sink)


def test_a_failing_robot_writer_stops_the_run_and_its_error_propagates(arm):
    calls = []

    def sink(seg):
        calls.append(len(seg["t"]))
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        vs.simulate(arm, "pd", duration=20.0, stream=sink)
    assert calls == [8192]


@pytest.mark.slow
def test_one_streamed_hour_of_planar_2r_stays_under_300_mb(tmp_path):
    pytest.importorskip("pyarrow")
    # the memory bound is the stream's, whatever the integrator: the adaptive one simulates
    # the hour at a third of RK4's work (the plain run below uses the same)
    code = f"""
import resource, varistiff as vs
r = vs.simulate(vs.robot("{ARM}"), "state-feedback", duration=3600.0, sampling_aware=False,
                integrator="adaptive", stream={str(tmp_path / "h.parquet")!r})
hwm = [int(x.split()[1]) for x in open("/proc/self/status") if x.startswith("VmHWM")][0]
print(r.params["stream"]["samples"], resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, hwm)
"""
    # Linux keeps ru_maxrss across execve: a shell in between forks a small process first
    # (see test_long_runs.test_one_streamed_hour_stays_under_300_mb_and_equals_the_plain_run)
    out = subprocess.run(
        ["sh", "-c", '"$0" -c "$1"; exit $?', sys.executable, code],
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert out.returncode == 0, out.stderr
    samples, rss_kb, hwm_kb = map(int, out.stdout.split())
    assert samples == 3_600_001
    assert rss_kb < 300 * 1024, f"peak RSS {rss_kb / 1024:.0f} MB"
    assert hwm_kb < 300 * 1024, f"VmHWM {hwm_kb / 1024:.0f} MB"
    import pyarrow.parquet as pq

    # the part they share: the first 30 s, against a plain run of 30 s
    head = pq.read_table(tmp_path / "h.parquet").slice(0, 30_001)
    plain = vs.simulate(
        vs.robot(ARM), "state-feedback", duration=30.0, sampling_aware=False, integrator="adaptive"
    )
    for c in plain.names:
        assert head[c].to_numpy().tobytes() == plain[c].tobytes(), c


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_cli_robot_stream_writes_the_plain_file(tmp_path, fmt):
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    from .conftest import run_cli

    args = ["simulate", "--robot", ARM, "--controller", "modal", "--duration", "12"]
    args += ["--format", fmt, "--no-plot"]
    a = run_cli(*args, "--out", str(tmp_path / "a"))
    b = run_cli(*args, "--stream", "--out", str(tmp_path / "b"))
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    name = f"trajectory.{fmt}"
    if fmt == "csv":
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    else:
        import pyarrow.parquet as pq

        ta, tb = pq.read_table(tmp_path / "a" / name), pq.read_table(tmp_path / "b" / name)
        assert ta.column_names == tb.column_names
        for c in ta.column_names:
            assert ta[c].to_numpy().tobytes() == tb[c].to_numpy().tobytes(), c
    sa = json.loads((tmp_path / "a" / "summary.json").read_text())
    sb = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert sa["samples"] == sb["samples"] == 12_001
    assert sb["trajectory"] == {
        "path": str(tmp_path / "b" / name),
        "streamed": True,
        "samples": 12_001,
    }
    assert sa["completed"] and sb["completed"] and not sb["partial"]


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_sigint_in_a_streamed_cli_robot_run_exits_130_with_the_partial_file(tmp_path, fmt):
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    out_dir = tmp_path / "run"
    traj = out_dir / f"trajectory.{fmt}"
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", ARM, "--stream"]
    cmd += ["--duration", "1e5", "--format", fmt, "--out", str(out_dir), "--no-plot"]
    # interrupted once the first segments are written (a few seconds of simulated time)
    out, dt = _interrupt(cmd, lambda p: traj.exists(), settle=1.5)
    assert out.returncode == 130, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "interrupted" in out.stderr
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is True and summary["completed"] is False
    samples = summary["trajectory"]["samples"]
    assert summary["trajectory"]["streamed"] is True and samples > 8192
    if fmt == "csv":
        rows = np.loadtxt(traj, delimiter=",", skiprows=1)
        header = traj.read_text().split("\n", 1)[0].split(",")
        assert header == csv_columns(2)
    else:
        import pyarrow.parquet as pq

        table = pq.read_table(traj)  # closed properly: the footer is there
        rows = np.column_stack([table[c].to_numpy() for c in table.column_names])
    assert rows.shape[0] == samples
    t = rows[:, 0]
    assert np.all(np.diff(t) > 0) and np.all(np.isfinite(rows))
    # it stopped (communicate's timeout is 30 s); the time to exit is measured, not asserted
    # here (docs/reliability.md): the 1 s bound of the plain run is
    # test_robot_long_runs.test_sigint_in_cli_robot_simulate_writes_partial_outputs_and_exits_130
    print(f"SIGINT -> exit {dt:.2f} s")


def test_a_cancelled_streamed_run_raises_with_its_last_segment(arm):
    control = vs.RunControl()
    got = []

    def sink(seg):
        got.append(seg["t"].copy())
        control.cancel()  # as Ctrl-C does: the core stops at its next look

    with pytest.raises(vs.SimulationInterrupted) as info:
        vs.simulate(arm, "pd", duration=3600.0, stream=sink, control=control)
    r = info.value.result
    assert r.params["interrupted"] is True and not r.completed
    # stopped within the next segment: the first one, then the remainder (empty when the
    # core saw the flag right as it handed the first one over: a race, either is right)
    assert len(got) == 2 and len(got[0]) == 8192 and len(got[1]) < 8192
    t = np.concatenate(got)
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-6)  # contiguous from t = 0
    assert t[0] == 0.0 and r["t"].tobytes() == got[1].tobytes()
