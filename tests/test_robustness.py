"""The robustness study: reproducible, the documented JSON keys, typed errors."""

from __future__ import annotations

import json

import pytest
import varistiff as vs
from varistiff.studies.robustness import draw_cases, scaled_element, study

from .conftest import run_cli


def test_study_is_seeded_and_reproducible():
    a = study("qa_joint", 4, seed=3)
    b = study("qa_joint", 4, seed=3)
    assert a == b
    c = study("qa_joint", 4, seed=4)
    assert c["controllers"]["pd"]["residual_rms"] != a["controllers"]["pd"]["residual_rms"]


def test_cases_stay_inside_the_documented_error_ranges():
    for c in draw_cases(50, 1):
        assert 0.7 <= c.inertia_factor_theta <= 1.3 and 0.7 <= c.inertia_factor_q <= 1.3
        assert 0.7 <= c.stiffness_factor <= 1.3
        assert c.delay_steps == 1 and 30.0 <= c.tau_max <= 60.0


@pytest.mark.parametrize("name", vs.builtin_joints())
def test_scaled_element_scales_torque_and_stiffness(name):
    el = vs.joint(name).element
    s = el.sigma_from_fraction(0.5)
    phi = 0.5 * el.phi_limit(s)
    sc = scaled_element(el, 1.3)
    assert float(sc.torque(phi, s)) == pytest.approx(1.3 * float(el.torque(phi, s)), rel=1e-12)
    assert float(sc.stiffness(phi, s)) == pytest.approx(
        1.3 * float(el.stiffness(phi, s)), rel=1e-12
    )


def test_cli_json_has_the_documented_keys_per_controller():
    out = run_cli("robustness", "--joint", "vs_joint", "--cases", "3", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data["controllers"]) == {"state-feedback", "pd", "fixed-gain"}
    for v in data["controllers"].values():
        assert {"stable_fraction", "settling_time_median", "residual_rms_median"} <= set(v)
        assert 0.0 <= v["stable_fraction"] <= 1.0


@pytest.mark.parametrize("args", [("--joint", "nope"), ("--joint", "vs_joint", "--cases", "0")])
def test_cli_bad_input_exits_2(args):
    out = run_cli("robustness", *args)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1


# --- issue 14: presets, scenarios, error sources, the robust design ------------------------

from varistiff.studies.robustness import SOURCES, faster_fraction, restrict  # noqa: E402

_ORDER_CASES = 40


def test_restrict_switches_every_source_on_alone():
    c = draw_cases(3, 5)[2]
    none = restrict(c, [])
    assert none.stiffness_factor == 1.0 and none.inertia_factor_q == 1.0
    assert none.delay_steps == 0 and none.noise.q_std == 0.0 and none.noise.q_quant == 0.0
    d = none.dissipation
    assert d.fc_theta == d.fc_q == d.b_theta == d.b_q == d.d_phi == 0.0
    assert restrict(c, None) == c
    assert restrict(c, ["coulomb"]).dissipation.fc_q == c.dissipation.fc_q
    assert restrict(c, ["coulomb"]).dissipation.b_q == 0.0
    assert restrict(c, ["quantisation"]).noise.q_quant == c.noise.q_quant
    assert restrict(c, ["quantisation"]).noise.q_std == 0.0
    assert restrict(c, ["delay"]).delay_steps == 1
    assert restrict(c, ["stiffness"]).stiffness_factor == c.stiffness_factor
    assert set(SOURCES) >= {"coulomb", "quantisation", "noise", "delay", "inertia", "stiffness"}
    with pytest.raises(vs.ParameterError):
        restrict(c, ["gremlins"])


def test_faster_fraction_counts_per_case():
    assert faster_fraction([0.1, 0.5, float("nan")], [0.3, 0.6, 1.0]) == pytest.approx(1 / 3)
    assert faster_fraction([0.1], [float("nan")]) == 1.0


def test_a_study_without_errors_has_no_residual_beyond_the_nominal():
    r = study("vs_joint", 2, 0, preset=1.0, sources=[])
    for v in r["controllers"].values():
        assert v["stable_fraction"] == 1.0
    sf = r["controllers"]["state-feedback"]
    assert sf["residual_rms_median"] < 1e-6 and sf["settled_fraction"] == 1.0


@pytest.mark.parametrize("joint", ["vs_joint", "qa_joint"])
def test_reduced_study_robust_design_beats_fixed_gains_at_the_soft_preset(joint):
    """Issue 14's ordering at 10 % preset (seeded, 40 cases): the default scheduled
    controller is always stable, settles in every case, and its residual is well below
    the fixed gains' (margin: below 0.7x; 0.40x and 0.47x measured with 200 cases,
    docs/robustness.md); the paper's design is the worse one (the issue's finding)."""
    ctrls = {
        "state-feedback": "state-feedback",
        "paper": {"kind": "state-feedback", "design": "paper"},
        "fixed-gain": "fixed-gain",
    }
    r = study(joint, _ORDER_CASES, 0, preset=0.1, controllers=ctrls)["controllers"]
    sf, fixed, paper = r["state-feedback"], r["fixed-gain"], r["paper"]
    assert sf["stable_fraction"] == 1.0 and sf["settled_fraction"] == 1.0
    assert sf["residual_rms_median"] < 0.7 * fixed["residual_rms_median"]
    assert sf["settling_time_median"] <= fixed["settling_time_median"]
    assert paper["residual_rms_median"] > 2.0 * sf["residual_rms_median"]


@pytest.mark.parametrize("joint", ["vs_joint", "qa_joint"])
def test_reduced_impact_study_robust_design_decays_faster_than_motor_pd(joint):
    """The impact scenario at 50 % preset: the energy of the default scheduled controller
    decays at least twice as fast as motor PD's in at least 95 % of the cases (measured:
    100 %) and its median is below a third of PD's."""
    r = study(joint, _ORDER_CASES, 1, preset=0.5, scenario="impact")
    sf, pd = r["controllers"]["state-feedback"], r["controllers"]["pd"]
    assert r["scenario"] == "impact"
    assert sf["stable_fraction"] == 1.0
    assert sf["faster_than_pd_fraction"] >= 0.95
    assert sf["energy_decay_median"] < pd["energy_decay_median"] / 3.0
    assert len(sf["energy_decays"]) == _ORDER_CASES


def test_cli_impact_scenario_reports_energy_decay():
    out = run_cli(
        "robustness", "--joint", "qa_joint", "--cases", "2", "--preset", "1.0",
        "--scenario", "impact", "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["scenario"] == "impact" and data["preset"] == 1.0
    for v in data["controllers"].values():
        assert {"stable_fraction", "settling_time_median", "residual_rms_median"} <= set(v)
        assert "energy_decay_median" in v
    assert "faster_than_pd_fraction" in data["controllers"]["state-feedback"]


@pytest.mark.parametrize(
    "args", [("--preset", "1.5"), ("--scenario", "wobble"), ("--design", "magic")]
)
def test_cli_bad_study_options_exit_2(args):
    out = run_cli("robustness", "--joint", "vs_joint", "--cases", "2", *args)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1


def test_study_rejects_bad_options_with_typed_errors():
    with pytest.raises(vs.ParameterError):
        study("vs_joint", 1, 0, preset=2.0)
    with pytest.raises(vs.ParameterError):
        study("vs_joint", 1, 0, scenario="crash")


def test_paper_design_is_bit_identical_to_the_default_before_issue_14():
    """design="paper" reproduces the default controller of the commit before issue 14 bit
    for bit: a hash of trajectories recorded with that build (x86_64 Linux, this project's
    toolchain; the Rust test paper_design_is_the_controller_without_the_additions_bit_for_bit
    checks the same without a platform assumption)."""
    import hashlib
    import platform

    import numpy as np
    from varistiff.model.scenario import Dissipation, SensorNoise, Step

    if platform.machine() != "x86_64" or platform.system() != "Linux":
        pytest.skip("hash recorded on x86_64 Linux")
    h = hashlib.sha256()
    for name in ("vs_joint", "qa_joint"):
        for preset in (0.1, 1.0):
            r = vs.simulate(
                name,
                vs.ControllerSpec(kind="state-feedback", design="paper"),
                preset=preset,
                reference=Step(0.0, 0.3, 0.5, 1.0),
                duration=2.0,
                dissipation=Dissipation(fc_theta=0.3, b_q=0.1),
                noise=SensorNoise(q_std=1e-5, theta_quant=1e-5, seed=3),
            )
            for c in ("q", "theta", "tau_m", "kp", "ks"):
                h.update(np.ascontiguousarray(r[c], dtype=np.float64).tobytes())
    assert h.hexdigest() == "c2639c63725052892bbb5601096dcde33533e293044842725412cb5d7ac99900"


def test_error_source_table_in_the_docs_is_the_scripts(tmp_path):
    """docs/robustness.md's per-source table is written by benchmarks/robustness_sources.py
    (its rows and header), and the script regenerates a table between the markers."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location(
        "robustness_sources", root / "benchmarks" / "robustness_sources.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    doc = (root / "docs" / "robustness.md").read_text()
    body = doc[doc.index(mod.BEGIN) : doc.index(mod.END)]
    for joint in mod.JOINTS:
        assert f"**{joint}**" in body
    for row in mod.ROWS:
        assert body.count(f"| {row} |") == len(mod.JOINTS), row
    text = mod.table(1, 0, joints=("qa_joint",), presets=(1.0,), rows=("none", "delay"))
    assert "| none |" in text and "| delay |" in text and "**qa_joint**" in text
    copy = tmp_path / "robustness.md"
    copy.write_text(f"a\n{mod.BEGIN}\nold\n{mod.END}\nb\n")
    mod.write(copy, text)
    new = copy.read_text()
    assert "old" not in new and text in new and new.startswith("a\n") and new.endswith("b\n")


def test_integral_action_removes_the_static_error_the_compliance_leaves():
    """A constant link torque: (12) without integral leaves the link off by
    tau_ext / k_tot (15) (+ gravity); the robust design's optional integral action brings it
    back to q_d; the bandwidth floor alone makes the error smaller than the paper's (stiffer
    controller at the soft preset)."""
    from varistiff.model.scenario import ConstantTorque

    def final_error(**kw):
        r = vs.simulate(
            "qa_joint",
            vs.ControllerSpec(kind="state-feedback", **kw),
            preset=0.1,
            disturbance=ConstantTorque(tau=1.0, t0=0.2),
            duration=6.0,
            model="reduced",
        )
        return abs(float(r["q"][-1] - r["q_d"][-1]))

    paper = final_error(design="paper")
    robust = final_error()
    integral = final_error(integral_ratio=0.25)
    assert paper > 0.02  # 1 N m on k_tot of about 7.6 N m/rad (+ gravity)
    assert robust < 0.5 * paper
    assert integral < 1e-4 < robust


def test_report_shows_both_designs_and_the_robust_one_is_no_worse_nominally():
    """varistiff reproduce's comparison of the designs (python/varistiff/paper/designs.py):
    every claim holds, and the paper's figures themselves still use design="paper"."""
    from varistiff.paper import designs, scenarios

    out = designs.compare()
    assert "designs_paper_vs_robust" in out.figures
    failed = [f"{c.text} ({c.measured})" for c in out.claims if not c.reproduced]
    assert not failed, failed
    lo = out.metrics["qa_joint 10%"]
    assert lo["robust"]["settling_time_initial"] < lo["paper"]["settling_time_initial"]
    assert scenarios.DESIGN == "paper"
