"""Long runs of robots (issue 18 for the n-joint core): the memory estimate before the run,
decimated logs, Ctrl-C and cancel() with the partial result, and seeded sensor noise."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest
import varistiff as vs
from varistiff.sim import long_run

from .test_long_runs import ULIMIT_KB, _interrupt, _python

ARM = "planar_2r"
N_SIGNALS_2R = 1 + 10 * 2 + 4


def test_memory_estimate_counts_the_robot_signals():
    arm = vs.robot(ARM)
    r = vs.simulate(arm, "pd", duration=0.5, log_every=5)
    n = long_run.log_samples(0.5, 1000.0, 5)
    assert len(r["t"]) == n == 101 and len(r.names) == N_SIGNALS_2R
    need = n * N_SIGNALS_2R * 8
    with pytest.raises(vs.ResourceError) as e:
        vs.simulate(arm, "pd", duration=0.5, log_every=5, memory_limit=need - 1)
    assert e.value.value == need and "robot" in str(e.value)
    vs.simulate(arm, "pd", duration=0.5, log_every=5, memory_limit=need)  # fits


def test_log_rate_decimates_a_robot_log_exactly():
    arm = vs.robot(ARM)
    full = vs.simulate(arm, "state-feedback", duration=0.6)
    dec = vs.simulate(arm, "state-feedback", duration=0.6, log_rate=50.0)
    assert len(dec["t"]) == 31 and dec.params["log_every"] == 20
    for name in full.names:
        np.testing.assert_array_equal(dec[name], full[name][::20])
    with pytest.raises(vs.ParameterError, match="log_rate"):
        vs.simulate(arm, "pd", duration=0.1, log_rate=300.0)  # does not divide 1 kHz


def test_huge_robot_duration_under_ulimit_is_a_typed_error_and_the_interpreter_survives():
    out = _python(
        f"""
        import varistiff as vs
        arm = vs.robot("{ARM}")
        for limit in (None, "inf"):  # the estimate, then the core's try_reserve
            try:
                vs.simulate(arm, "pd", duration=2e5, memory_limit=limit)
            except vs.ResourceError as e:
                print("ResourceError", e.parameter)
            except vs.ParameterError as e:
                print("ParameterError", e.parameter)
        print(vs.simulate(arm, "pd", duration=0.1).completed)
        """,
        ULIMIT_KB,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")
    assert lines[0] == "ResourceError memory", out.stdout
    # past the estimate, the core's reservation fails: a typed error, never an abort
    assert lines[1].split()[0] in ("ResourceError", "ParameterError"), out.stdout
    assert lines[2] == "True"
    assert "memory allocation" not in out.stderr


def test_cancel_from_another_thread_returns_the_partial_robot_run():
    arm = vs.robot(ARM)
    control = long_run.RunControl()
    timer = threading.Timer(0.3, control.cancel)
    timer.start()
    with pytest.raises(vs.SimulationInterrupted) as e:
        vs.simulate(arm, "state-feedback", duration=1e4, log_rate=100.0, control=control)
    timer.cancel()
    partial = e.value.result
    assert isinstance(e.value, KeyboardInterrupt)
    assert 1 < len(partial["t"]) < 1e6 and not partial.completed
    assert partial.params["interrupted"] is True
    assert control.periods_done >= 1000 * partial["t"][-1] - 1
    # the partial log is the start of the run, bit for bit
    t_end = float(partial["t"][-1])
    again = vs.simulate(arm, "state-feedback", duration=t_end, log_rate=100.0)
    for name in ("q_1", "theta_2", "tau_m_1", "E_pot"):
        assert partial[name].tobytes() == again[name].tobytes()


def test_robot_sensor_noise_is_seeded_and_really_there():
    arm = vs.robot(ARM)
    noise = vs.SensorNoise(theta_std=2e-4, q_std=1e-4, theta_quant=1e-4, seed=5)
    a = vs.simulate(arm, "state-feedback", duration=0.4, noise=noise)
    b = vs.simulate(arm, "state-feedback", duration=0.4, noise=noise)
    clean = vs.simulate(arm, "state-feedback", duration=0.4)
    other = vs.simulate(
        arm, "state-feedback", duration=0.4, noise=vs.SensorNoise(theta_std=2e-4, seed=6)
    )
    assert a.completed and a["tau_m_1"].tobytes() == b["tau_m_1"].tobytes()
    assert np.abs(a["tau_m_1"] - clean["tau_m_1"]).max() > 1e-3
    assert np.abs(a["tau_m_2"] - other["tau_m_2"]).max() > 1e-3
    assert a.params["noise"]["seed"] == 5
    with pytest.raises(vs.ParameterError, match="noise"):
        vs.simulate(arm, "pd", duration=0.1, noise={"q_std": 1e-3})


def test_sigint_stops_a_python_robot_run_within_1s_with_the_partial_result():
    code = f"""
        import varistiff as vs
        arm = vs.robot("{ARM}")
        print("ready", flush=True)
        try:
            vs.simulate(arm, "modal", duration=1e5, log_rate=10.0)
        except vs.SimulationInterrupted as e:
            r = e.result
            print(isinstance(r, vs.RobotResult), r.n, isinstance(e, KeyboardInterrupt), flush=True)
            print(len(e.result["t"]), e.result.completed)
        """
    lines = []

    def ready(p):
        lines.append(p.stdout.readline())
        return lines[-1].strip() == "ready"

    out, dt = _interrupt([sys.executable, "-c", textwrap.dedent(code)], ready)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[0] == "True 2 True"  # planar_2r's two joints
    samples, completed = out.stdout.split("\n")[1].split()
    assert int(samples) > 1 and completed == "False"
    assert dt < 1.0, f"{dt:.2f} s from SIGINT to exit"


def test_sigint_in_cli_robot_simulate_writes_partial_outputs_and_exits_130(tmp_path):
    out_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", ARM]
    cmd += ["--duration", "1e5", "--log-rate", "10", "--out", str(out_dir), "--no-plot"]
    out, dt = _interrupt(cmd, lambda p: out_dir.exists())
    assert out.returncode == 130, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "interrupted" in out.stderr
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["partial"] is True and summary["completed"] is False
    rows = (out_dir / "trajectory.csv").read_text().splitlines()
    assert len(rows) > 2 and rows[0].startswith("t,")
    assert dt < 1.0, f"{dt:.2f} s"


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--duration", "2e5", "--memory-limit", "1M"], "memory"),
        (["--memory-limit", "lots"], "--memory-limit"),
    ],
)
def test_robot_cli_long_run_options_fail_with_one_line(tmp_path, extra, word):
    cmd = [sys.executable, "-m", "varistiff.cli", "simulate", "--robot", ARM]
    cmd += ["--out", str(tmp_path / "o"), "--no-plot", *extra]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and word in out.stderr
