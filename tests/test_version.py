"""One version everywhere: the workspace ``Cargo.toml`` is the single source, and
``varistiff --version``, ``vs.__version__``, the installed distribution's metadata and the C
header's ABI version macros all show it."""

from __future__ import annotations

import re
import sys
from importlib.metadata import version as dist_version
from pathlib import Path

import varistiff as vs

from .conftest import run_cli

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def cargo_version() -> str:
    with open(ROOT / "Cargo.toml", "rb") as f:
        return tomllib.load(f)["workspace"]["package"]["version"]


def test_cli_version_matches_cargo_toml():
    r = run_cli("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"varistiff {cargo_version()}"


def test_module_and_distribution_version_match_cargo_toml():
    assert vs.__version__ == cargo_version()
    assert dist_version("varistiff") == cargo_version()


def test_c_header_abi_version_matches_cargo_toml():
    header = (ROOT / "include" / "varistiff.h").read_text()
    parts = {
        m.group(1): int(m.group(2))
        for m in re.finditer(r"#define VST_ABI_VERSION_(MAJOR|MINOR|PATCH) (\d+)", header)
    }
    major, minor, patch = (int(p) for p in cargo_version().split("."))
    assert parts == {"MAJOR": major, "MINOR": minor, "PATCH": patch}
