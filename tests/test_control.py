"""Gain scheduling (14) through the Python API: closed-loop eigenvalues computed here,
independently of the core, against a SciPy SLSQP reference; the CLI's JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest
import varistiff as vs
from hypothesis import given, settings
from hypothesis import strategies as st
from varistiff.model.control import GainBounds, Scheduler, design_gains, linearise
from varistiff.results.metrics import closed_loop_damping

from .conftest import run_cli


@settings(max_examples=100, deadline=None)
@given(
    j_theta=st.floats(0.05, 5.0),
    j_q=st.floats(0.05, 5.0),
    k_phi=st.floats(1.0, 5000.0),
)
def test_unconstrained_gains_give_the_target_damping(j_theta, j_q, k_phi):
    out = Scheduler().schedule(j_theta, j_q, k_phi)
    zeta, _ = closed_loop_damping(j_theta, j_q, k_phi, (out["kp"], out["kd"], out["kt"], out["ks"]))
    np.testing.assert_allclose(zeta, 1 / np.sqrt(2), atol=1e-6)


def test_linearised_model_converts_to_python_control():
    control = pytest.importorskip("control")
    m = linearise(0.5, 0.5, 200.0)
    sys = m.to_control()
    assert isinstance(sys, control.StateSpace)
    assert m.states[0].startswith("theta")
    poles = np.sort_complex(np.linalg.eigvals(m.A))
    np.testing.assert_allclose(np.abs(poles[np.abs(poles) > 1e-3]), np.sqrt(200 / 0.5 * 2))


def _scipy_reference(j_theta, j_q, k_phi, lo, hi, x0):
    """SLSQP on cost (14) with box bounds from x0 (a reader's implementation)."""
    from scipy.optimize import minimize

    scale = np.array([k_phi, np.sqrt(k_phi * j_theta), 1.0, np.sqrt(j_theta / k_phi)])

    def cost(z):
        z_ = np.asarray(z) * scale
        zeta, _ = closed_loop_damping(j_theta, j_q, k_phi, z_)
        return float(np.sum((zeta - 1 / np.sqrt(2)) ** 2))

    res = minimize(
        cost,
        np.asarray(x0) / scale,
        method="SLSQP",
        bounds=list(zip(np.asarray(lo) / scale, np.asarray(hi) / scale, strict=True)),
        options={"maxiter": 200, "ftol": 1e-12},
    )
    return res.x * scale, res.fun


@pytest.mark.parametrize("k_phi", [20.0, 200.0, 1500.0])
def test_constrained_gains_stay_inside_bounds_and_beat_scipy(k_phi):
    j_theta, j_q = 0.5, 0.5
    lo = (0.0, 0.0, 0.0, 0.0)
    hi = (0.3 * k_phi, 5.0, 0.5, 0.01)  # tight: excludes the unconstrained design
    sched = Scheduler(GainBounds(lo, hi))
    x0 = np.array(hi) * 0.5
    sched.set_warm_start(x0)
    out = sched.schedule(j_theta, j_q, k_phi)
    g = np.array([out["kp"], out["kd"], out["kt"], out["ks"]])
    assert np.all(g >= np.array(lo)) and np.all(g <= np.array(hi))
    assert out["bounds_active"]
    _, ref_cost = _scipy_reference(j_theta, j_q, k_phi, lo, hi, x0)
    ours = sched.cost(g, j_theta, j_q, k_phi)
    assert ours == pytest.approx(out["cost"], rel=1e-9, abs=1e-12)
    assert ours <= ref_cost + 1e-9


@settings(max_examples=100, deadline=None)
@given(
    k_phi=st.floats(1e-3, 1e6),
    hi=st.tuples(*[st.floats(1e-6, 1e4)] * 4),
)
def test_gains_never_leave_the_bounds(k_phi, hi):
    out = Scheduler(GainBounds((0.0, 0.0, 0.0, 0.0), hi)).schedule(0.5, 0.5, k_phi)
    g = [out[k] for k in ("kp", "kd", "kt", "ks")]
    assert all(np.isfinite(g))
    assert all(0.0 <= gi <= h for gi, h in zip(g, hi, strict=True))


def test_inverted_bounds_are_a_typed_error():
    with pytest.raises(vs.ParameterError):
        Scheduler(GainBounds((10.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0)))


def test_non_positive_inertia_is_a_typed_error():
    with pytest.raises(vs.ParameterError) as info:
        Scheduler().schedule(0.0, 0.5, 100.0)
    assert info.value.parameter == "J_theta"


def test_lower_stiffness_gives_slower_poles():
    j = vs.joint("vs_joint")
    soft = design_gains(j, preset=0.1)
    stiff = design_gains(j, preset=1.0)
    assert soft.k_phi < stiff.k_phi
    slow = min(abs(complex(*p)) for p in soft.poles)
    fast = min(abs(complex(*p)) for p in stiff.poles)
    assert slow < fast


def test_cli_gains_json_keys():
    out = run_cli("gains", "--joint", "vs_joint", "--preset", "0.1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in (
        "kp",
        "kd",
        "kt",
        "ks",
        "J_theta",
        "J_q",
        "k_phi",
        "dg_dq",
        "poles",
        "damping",
        "bounds_active",
    ):
        assert key in data
    assert len(data["poles"]) == 4 and all(len(p) == 2 for p in data["poles"])
    np.testing.assert_allclose(data["damping"], 1 / np.sqrt(2), atol=1e-6)


def test_cli_gains_bad_preset_exits_2():
    out = run_cli("gains", "--joint", "vs_joint", "--preset", "2")
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
