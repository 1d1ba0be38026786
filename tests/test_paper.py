"""The paper's claims, asserted on our metrics (margins stated in each claim), and the
reproduce command's promised files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from varistiff.paper import scenarios, static

from .conftest import run_cli


def _claims(outcome):
    outcomes = outcome if isinstance(outcome, list) else [outcome]
    return [c for o in outcomes for c in o.claims]


@pytest.mark.parametrize(
    "make",
    [
        static.fig8_9,
        static.fig11,
        lambda: scenarios.fig12_13("vs_joint", "fig12"),
        lambda: scenarios.fig12_13("qa_joint", "fig13"),
        scenarios.fig14,
        scenarios.fig16,
        scenarios.fig17,
    ],
    ids=["fig8_9", "fig11", "fig12", "fig13", "fig14", "fig16", "fig17"],
)
def test_every_claim_of_the_figure_is_reproduced(make):
    claims = _claims(make())
    assert claims, "a figure without a checked claim"
    failed = [f"{c.figure}: {c.text} ({c.measured})" for c in claims if not c.reproduced]
    assert not failed, failed


def test_fig12_metrics_in_detail():
    out = scenarios.fig12_13("vs_joint", "fig12")
    hi, lo = out.metrics["100 % preset"], out.metrics["10 % preset"]
    assert hi["stiffness_variation"] > 2.0
    for m in (hi, lo):
        assert m["overshoot"] < 0.10
        assert abs(m["achieved_damping"] - 2**-0.5) < 1e-3
    assert lo["settling_time_initial"] > 1.5 * hi["settling_time_initial"]


def _reproduced(tmp_path: Path) -> tuple[Path, str]:
    """The main job's output directory and stdout. In scripts/test.sh the wheel smoke test
    has just run ``varistiff reproduce`` from the installed wheel and kept its output
    (``VARISTIFF_WHEEL_REPRODUCE``): that run is checked, rather than a second one of the
    same command; run alone, this runs it."""
    kept = os.environ.get("VARISTIFF_WHEEL_REPRODUCE")
    if kept and (Path(kept) / "stdout.txt").is_file():
        return Path(kept), (Path(kept) / "stdout.txt").read_text()
    out = run_cli("reproduce", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    return tmp_path, out.stdout


@pytest.mark.slow
def test_reproduce_writes_every_promised_file(tmp_path):
    tmp_path, stdout = _reproduced(tmp_path)
    for stem in (
        "fig8_vs_joint_torque_stiffness",
        "fig10_controller_structure",
        "fig15_vs_joint_compliance",
        "fig9_vs_joint_deflection_torque",
        "fig11_qa_joint_torque_stiffness",
        "fig12_vs_joint",
        "fig13_qa_joint",
        "fig14_qa_joint_pd",
        "fig16_vs_joint_velocity",
        "fig17_qa_joint_impact",
        "safety_collision",
    ):
        for suffix in (".png", ".svg"):
            assert (tmp_path / f"{stem}{suffix}").stat().st_size > 1000, stem
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {"fig12", "fig13", "fig14", "fig16", "fig17", "fig8", "fig11", "claims"} <= set(summary)
    assert {"fig10", "fig15"} <= set(summary)
    assert summary["safety"]["detection"]["detected"] == 1.0
    for fig in ("fig16", "fig17"):
        assert summary[fig]["testbed"]["seed"] == 0
    assert summary["fig16"]["testbed"]["100% preset"]["velocity_overshoot"] < 0.10
    assert summary["fig17"]["testbed"]["state feedback"]["energy_decay_time"] > 0
    assert set(summary["fig15"]["identified"]) == set(summary["fig15"]["true"]) >= {"k"}
    html = (tmp_path / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 8
    assert "NOT reproduced" not in html
    assert "report.html" in stdout
