"""The robustness study: reproducible, the documented JSON keys, typed errors."""

from __future__ import annotations

import json

import pytest
import varistiff as vs
from varistiff.robustness import draw_cases, scaled_element, study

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
