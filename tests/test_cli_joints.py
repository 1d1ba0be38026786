"""CLI: listing and showing joints, and the one-line error contract."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import varistiff as vs

from .conftest import run_cli


def test_joints_lists_every_builtin():
    out = run_cli("joints")
    assert out.returncode == 0
    for name in vs.builtin_joints():
        assert name in out.stdout


def test_joint_show_json_has_the_documented_keys():
    out = run_cli("joint", "show", "qa_joint", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("a", "b", "J_theta", "J_q", "sigma_min", "sigma_max", "phi_max"):
        assert key in data
    assert data["J_theta"] > 0 and data["a"] > 0


def test_every_builtin_shows_its_inertias_and_limits():
    for name in vs.builtin_joints():
        data = json.loads(run_cli("joint", "show", name, "--json").stdout)
        assert data["J_q"] > 0 and data["phi_max"] > 0
        assert data["sigma_min"] <= data["sigma_max"]


def test_unknown_joint_exits_2_with_one_line():
    out = run_cli("joint", "show", "no_such_joint")
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1
    assert "no_such_joint" in out.stderr
    assert "Traceback" not in out.stderr


def test_unknown_command_exits_2_with_one_line():
    out = run_cli("frobnicate")
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_reader_that_closes_the_pipe_ends_the_cli_quietly():
    """`varistiff joint curve ... | head -1`: no error line, the status of SIGPIPE (141)."""
    cmd = [sys.executable, "-m", "varistiff.cli", "joint", "curve", "vs_joint"]
    # 200,000 rows are far more than a pipe buffers: the CLI is still writing when we close
    proc = subprocess.Popen(
        [*cmd, "--sigma", "0.01", "--points", "200000"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().startswith("# vs_joint")
        proc.stdout.close()
        stderr = proc.stderr.read()
        assert proc.wait(timeout=120) == 128 + signal.SIGPIPE
    finally:
        proc.kill()
    assert stderr == ""
