"""Shared fixtures of the Python test-suite."""

from __future__ import annotations

import subprocess
import sys

import pytest
import varistiff as vs


@pytest.fixture(params=vs.builtin_joints())
def builtin_joint(request):
    """Each built-in joint in turn."""
    return vs.joint(request.param)


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """Runs the CLI in a subprocess, as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "varistiff.cli", *args], capture_output=True, text=True, timeout=600
    )
