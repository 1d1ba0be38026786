"""Hypothesis: arbitrary parameter values into the Python API and the CLI give a typed
error or a correct, finite result; never a crash, a traceback or a NaN."""

from __future__ import annotations

import math

import numpy as np
import varistiff as vs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from varistiff.control import GainBounds, Scheduler
from varistiff.presets import preset, stiffness_range

from .conftest import run_cli

ANY = st.floats(allow_nan=True, allow_infinity=True)
WIDE = st.one_of(ANY, st.floats(-1e6, 1e6), st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300]))


@settings(max_examples=300, deadline=None)
@given(a=WIDE, b=WIDE, lo=WIDE, hi=WIDE, m=WIDE, phi=WIDE, sigma=WIDE)
def test_qa_element_is_a_typed_error_or_finite(a, b, lo, hi, m, phi, sigma):
    try:
        el = vs.ElasticElement.quasi_antagonistic(a, b, lo, hi, m)
        e = el.evaluate(phi, sigma)
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    assert all(np.all(np.isfinite(v)) for v in e.values())


@settings(max_examples=300, deadline=None)
@given(k=WIDE, rho=WIDE, r=WIDE, lo=WIDE, hi=WIDE, m=WIDE, phi=WIDE, sigma=WIDE)
def test_cam_element_is_a_typed_error_or_finite(k, rho, r, lo, hi, m, phi, sigma):
    try:
        el = vs.ElasticElement.cam_roller_circular(k, rho, r, lo, hi, m)
        e = el.evaluate(phi, sigma)
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    assert all(np.all(np.isfinite(v)) for v in e.values())


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(vs.builtin_joints()), tau=WIDE, k=WIDE)
def test_preset_is_a_typed_error_or_a_true_inverse(name, tau, k):
    j = vs.joint(name)
    try:
        p = preset(j, tau, k)
    except vs.VaristiffError:
        return
    el = j.element
    assert math.isfinite(p.sigma) and math.isfinite(p.phi)
    assert math.isclose(float(el.torque(p.phi, p.sigma)), tau, rel_tol=1e-6, abs_tol=1e-6)
    assert math.isclose(float(el.stiffness(p.phi, p.sigma)), k, rel_tol=1e-6)


@settings(max_examples=200, deadline=None)
@given(name=st.sampled_from(vs.builtin_joints()), tau=WIDE)
def test_stiffness_range_is_a_typed_error_or_ordered(name, tau):
    try:
        lo, hi = stiffness_range(vs.joint(name), tau)
    except vs.VaristiffError:
        return
    assert math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi


@settings(max_examples=300, deadline=None)
@given(jt=WIDE, jq=WIDE, k=WIDE, g=WIDE, hi=st.tuples(WIDE, WIDE, WIDE, WIDE))
def test_scheduler_is_a_typed_error_or_bounded_finite_gains(jt, jq, k, g, hi):
    try:
        s = Scheduler(GainBounds((0.0, 0.0, 0.0, 0.0), hi))
        out = s.schedule(jt, jq, k, g)
    except vs.VaristiffError:
        return
    gains = [out[n] for n in ("kp", "kd", "kt", "ks")]
    assert all(math.isfinite(x) for x in gains)
    assert all(0.0 <= x <= h for x, h in zip(gains, hi, strict=True))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(vs.builtin_joints()),
    controller=st.sampled_from(["state-feedback", "pd", "fixed-gain", "none"]),
    preset_=st.one_of(ANY, st.floats(0, 1)),
    q1=st.one_of(ANY, st.floats(-2, 2)),
    dur=st.one_of(ANY, st.floats(0.01, 0.3)),
    theta0=st.one_of(st.floats(-0.5, 0.5), ANY),
)
def test_simulate_is_a_typed_error_or_finite(name, controller, preset_, q1, dur, theta0):
    try:
        r = vs.simulate(
            name,
            controller,
            preset=preset_,
            reference=vs.Step(0.0, q1, 0.0, 0.1),
            duration=dur,
            initial=vs.InitialState(theta=theta0),
        )
    except vs.SimulationError as exc:
        r = exc.partial
        assert r is not None
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    for c in r:
        assert np.all(np.isfinite(r[c])), c


# Text a command line can carry: no NUL (the OS rejects it before our CLI runs), no lone
# surrogates (not encodable as an argument).
ARG_TEXT = st.text(
    alphabet=st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",)), max_size=8
)


@settings(max_examples=25, deadline=None)
@given(
    cmd=st.sampled_from(["preset", "gains"]),
    a=st.one_of(ARG_TEXT, st.floats().map(repr)),
    b=st.one_of(ARG_TEXT, st.floats().map(repr)),
)
def test_cli_never_prints_a_traceback(cmd, a, b):
    if cmd == "preset":
        args = ["preset", "--joint", "qa_joint", "--torque", a, "--stiffness", b]
    else:
        args = ["gains", "--joint", "vs_joint", "--preset", a, "--torque", b]
    out = run_cli(*args)
    assert out.returncode in (0, 2), out.stderr
    assert "Traceback" not in out.stderr
    if out.returncode == 2:
        assert len(out.stderr.strip().splitlines()) == 1, out.stderr
