"""Shared fixtures of the Python test-suite."""

from __future__ import annotations

import subprocess
import sys

import pytest
import varistiff as vs


def pytest_collection_modifyitems(config, items):
    """The tests marked ``slow`` (tens of seconds each) first, in their order: pytest-xdist
    then spreads them over its workers at the start instead of leaving one for the end."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(params=vs.builtin_joints())
def builtin_joint(request):
    """Each built-in joint in turn."""
    return vs.joint(request.param)


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """Runs the CLI in a subprocess, as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "varistiff.cli", *args], capture_output=True, text=True, timeout=600
    )
