"""`varistiff bench`: JSON structure and agreement checks (no timing asserts: the machine is
shared and timings vary)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

# one xdist worker runs this module (scripts/test.sh: --dist loadgroup), so that its
# module-scoped fixture is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("test_bench")

ROOT = Path(__file__).resolve().parents[1]

for mod in ("scipy", "control", "mujoco"):
    pytest.importorskip(mod)


@pytest.fixture(scope="module")
def quick_json() -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "varistiff.cli", "bench", "--quick", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout)


def test_json_has_every_section(quick_json):
    for key in (
        "machine",
        "settings",
        "checks",
        "ok",
        "baselines",
        "ours",
        "ratios",
        "per_control_step_s",
        "ours_closed_loop",
        "overhead",
        "batch",
        "criterion",
        "targets",
        "total_wall_s",
    ):
        assert key in quick_json, key
    m = quick_json["machine"]
    assert m["cores_logical"] >= 1 and isinstance(m["cpu"], str)
    assert quick_json["settings"]["profile"] == "step"
    assert quick_json["settings"]["quick"] is True


def test_every_agreement_check_passed(quick_json):
    checks = quick_json["checks"]
    failed = {k: v for k, v in checks.items() if not v["ok"]}
    assert not failed, failed
    assert quick_json["ok"] is True
    # ours was plugged into every slot and checked against the baselines
    for name in (
        "ours_design_vs_place_rel",
        "ours_place_vs_place_rel",
        "ours_closed_loop_vs_scipy_analytic_q",
        "ours_closed_loop_vs_scipy_slsqp_q",
        "ours_closed_loop_gains_vs_analytic_rel",
        "batch_vs_sequential_q",
    ):
        assert name in checks
        assert checks[name]["value"] <= checks[name]["tol"]


def test_timings_and_ratios_are_positive_and_paired(quick_json):
    for key in ("design_warm", "place", "closed_loop", "closed_loop[short]"):
        assert quick_json["ours"][key]["median_s"] > 0
    ratios = quick_json["ratios"]
    assert len(ratios) == 6 and all(v > 0 for v in ratios.values())
    b = quick_json["batch"]
    assert b["cases"] > 1 and b["sequential_s"] > 0 and b["batch_s"] > 0
    assert b["all_complete"] is True
    o = quick_json["overhead"]
    assert o["one_sample_ok"] is True and o["simulate_1_sample_s"] > 0
    for t in quick_json["targets"].values():
        assert set(t) == {"value", "target", "op", "met"}
        assert t["met"] in (True, False, None)


def test_missing_benchmarks_package_is_a_one_line_error(tmp_path, monkeypatch):
    from varistiff.bench import baselines as bench

    monkeypatch.setattr(bench, "_candidate_roots", lambda: [tmp_path])
    with pytest.raises(bench.BenchmarksNotFound) as err:
        bench.import_compare()
    assert "\n" not in str(err.value) and "benchmarks" in str(err.value)


def test_ours_refuses_a_reference_it_cannot_represent():
    from varistiff.bench import baselines as bench

    bench.import_compare()
    from benchmarks.baselines.model import Scenario

    with pytest.raises(ValueError, match="profile='step'"):
        bench._case(Scenario())
