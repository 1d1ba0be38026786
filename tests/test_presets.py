"""Presets through the Python API and CLI: round trips over the feasible envelope,
infeasible requests, tau_d = 0."""

from __future__ import annotations

import json

import pytest
import varistiff as vs
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from varistiff.model.presets import deflection_for_torque, envelope, preset, stiffness_range

from .conftest import run_cli

ADJUSTABLE = [n for n in vs.builtin_joints() if n != "sea"]


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(ADJUSTABLE),
    frac_sigma=st.floats(0.0, 1.0),
    frac_phi=st.floats(-0.95, 0.95),
)
def test_round_trip_torque_stiffness_to_preset_and_back(name, frac_sigma, frac_phi):
    el = vs.joint(name).element
    sigma = el.sigma_from_fraction(frac_sigma)
    phi = frac_phi * el.phi_limit(sigma)
    tau = float(el.torque(phi, sigma))
    k = float(el.stiffness(phi, sigma))
    assume(k > 0)
    p = preset(el, tau, k)
    assert float(el.torque(p.phi, p.sigma)) == pytest.approx(tau, rel=1e-9, abs=1e-9 * abs(k))
    assert float(el.stiffness(p.phi, p.sigma)) == pytest.approx(k, rel=1e-9)


def test_zero_torque_preset_has_zero_deflection(builtin_joint):
    el = builtin_joint.element
    k_lo, k_hi = stiffness_range(el, 0.0)
    p = preset(el, 0.0, 0.5 * (k_lo + k_hi))
    assert p.phi == pytest.approx(0.0, abs=1e-12)


def test_infeasible_request_states_the_feasible_interval():
    j = vs.joint("qa_joint")
    k_lo, k_hi = stiffness_range(j, 5.0)
    with pytest.raises(vs.InfeasibleError) as info:
        preset(j, 5.0, 10 * k_hi)
    assert info.value.valid_min == pytest.approx(k_lo)
    assert info.value.valid_max == pytest.approx(k_hi)
    assert "feasible" in str(info.value)


def test_qa_stiffness_below_b_tau_is_infeasible():
    j = vs.joint("qa_joint")
    b = j.element.params()["b"]
    k_lo, _ = stiffness_range(j, 5.0)
    assert k_lo > b * 5.0


def test_deflection_for_torque_inverts_the_torque(builtin_joint):
    el = builtin_joint.element
    sigma = el.sigma_stiffest
    phi = 0.5 * el.phi_limit(sigma)
    tau = float(el.torque(phi, sigma))
    assert deflection_for_torque(el, tau, sigma) == pytest.approx(phi, rel=1e-9)


def test_envelope_is_nan_where_torque_is_unreachable():
    j = vs.joint("vs_joint")
    env = envelope(j, [0.0, 1e6])
    assert env["k_min"][0] > 0
    assert env["k_min"][1] != env["k_min"][1]  # NaN


def test_cli_preset_json():
    out = run_cli("preset", "--joint", "qa_joint", "--torque", "5", "--stiffness", "150", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    el = vs.joint("qa_joint").element
    assert float(el.torque(data["phi"], data["sigma"])) == pytest.approx(5.0, rel=1e-9)


@pytest.mark.parametrize(
    "args",
    [
        ("--torque", "5", "--stiffness", "100000"),
        ("--torque", "nan", "--stiffness", "100"),
        ("--torque", "5", "--stiffness", "-3"),
        ("--torque", "1e9", "--stiffness", "100"),
    ],
)
def test_cli_preset_bad_input_exits_2_with_one_line(args):
    out = run_cli("preset", "--joint", "qa_joint", *args)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr
