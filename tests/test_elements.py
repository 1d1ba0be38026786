"""Elastic elements through the Python API: derivatives against finite differences of the
potential, energy as the integral of torque, and typed errors for bad input."""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from hypothesis import given, settings
from hypothesis import strategies as st


def _grid(joint, n=9):
    el = joint.element
    lo, hi = el.sigma_range
    sigmas = np.linspace(lo, hi, 5) if hi > lo else np.array([lo])
    out = []
    for s in sigmas:
        m = el.phi_limit(s)
        for p in np.linspace(-0.9 * m, 0.9 * m, n):
            out.append((p, s))
    return np.array(out)


def test_torque_and_stiffness_are_derivatives_of_the_potential(builtin_joint):
    el = builtin_joint.element
    pts = _grid(builtin_joint)
    phi, sigma = pts[:, 0], pts[:, 1]
    h = 1e-6
    e = el.evaluate(phi, sigma)
    v_plus, v_minus = el.potential(phi + h, sigma), el.potential(phi - h, sigma)
    tau_fd = (v_plus - v_minus) / (2 * h)
    k_fd = (el.torque(phi + h, sigma) - el.torque(phi - h, sigma)) / (2 * h)
    scale_tau = np.max(np.abs(e["tau"])) + 1e-12
    scale_k = np.max(np.abs(e["k_phi"])) + 1e-12
    np.testing.assert_allclose(e["tau"], tau_fd, atol=1e-6 * scale_tau, rtol=1e-6)
    np.testing.assert_allclose(e["k_phi"], k_fd, atol=1e-6 * scale_k, rtol=1e-6)


def test_potential_difference_is_the_integral_of_torque(builtin_joint):
    el = builtin_joint.element
    lo, hi = el.sigma_range
    sigma = 0.5 * (lo + hi)
    phi_end = 0.8 * el.phi_limit(sigma)
    phi = np.linspace(0.0, phi_end, 2001)
    tau = el.torque(phi, sigma)
    work = np.sum((tau[1:] + tau[:-1]) * np.diff(phi)) / 2  # trapezoid
    dv = el.potential(phi_end, sigma) - el.potential(0.0, sigma)
    assert work == pytest.approx(float(dv), rel=1e-5)


def test_out_of_range_deflection_raises_parameter_error(builtin_joint):
    el = builtin_joint.element
    lo, _ = el.sigma_range
    with pytest.raises(vs.ParameterError) as info:
        el.torque(2.0 * el.phi_limit(lo) + 1.0, lo)
    assert info.value.parameter == "phi"


def test_non_finite_sigma_raises_parameter_error(builtin_joint):
    with pytest.raises(vs.ParameterError) as info:
        builtin_joint.element.torque(0.0, float("nan"))
    assert info.value.parameter == "sigma"


_QA_RANGE = dict(sigma_min=0, sigma_max=1, phi_max=0.2)


@pytest.mark.parametrize(
    "ctor, kwargs, bad",
    [
        (vs.ElasticElement.quasi_antagonistic, dict(a=-1, b=1, **_QA_RANGE), "a"),
        (vs.ElasticElement.quasi_antagonistic, dict(a=1, b=0, **_QA_RANGE), "b"),
        (vs.ElasticElement.linear, dict(k=0.0, phi_max=0.2), "k"),
        (vs.ElasticElement.linear, dict(k=float("inf"), phi_max=0.2), "k"),
        (
            vs.ElasticElement.cam_roller_circular,
            dict(k=1e4, rho=0.006, radius=0.02, sigma_min=0.0, sigma_max=0.01, phi_max=0.5),
            "phi_max",
        ),
    ],
)
def test_bad_constructor_arguments_name_the_parameter(ctor, kwargs, bad):
    with pytest.raises(vs.ParameterError) as info:
        ctor(**kwargs)
    assert info.value.parameter == bad
    assert bad in str(info.value)


@settings(max_examples=200, deadline=None)
@given(
    phi=st.floats(-0.2, 0.2),
    frac=st.floats(0.0, 1.0),
)
def test_qa_identity_k2_minus_b2_tau2_is_independent_of_phi(phi, frac):
    el = vs.joint("qa_joint").element
    b = el.params()["b"]
    sigma = el.sigma_from_fraction(frac)
    e0 = el.evaluate(0.0, sigma)
    e = el.evaluate(phi, sigma)
    lhs = e["k_phi"] ** 2 - (b * e["tau"]) ** 2
    assert lhs == pytest.approx(float(e0["k_phi"] ** 2), rel=1e-9)


def test_cam_from_a_python_function_equals_the_spline_through_its_samples():
    import numpy as np

    lift = lambda x: 0.02 * x**2 + 0.3 * x**4  # noqa: E731
    a = vs.ElasticElement.cam_roller_from_function(5e4, lift, 0.002, 0.03, 0.25, n_samples=33)
    phi = np.linspace(0.0, 0.25, 33)
    b = vs.ElasticElement.cam_roller_spline(5e4, phi, lift(phi), 0.002, 0.03, 0.25)
    x = np.linspace(-0.24, 0.24, 49)
    np.testing.assert_array_equal(a.torque(x, 0.01), b.torque(x, 0.01))
    # the spline reproduces the polynomial cam it samples, to interpolation accuracy
    poly = vs.ElasticElement.cam_roller_polynomial(5e4, (0.02, 0.3, 0.0, 0.0), 0.002, 0.03, 0.25)
    np.testing.assert_allclose(a.torque(x, 0.01), poly.torque(x, 0.01), rtol=1e-3, atol=1e-3)


def test_spline_with_too_few_samples_is_a_typed_error():
    with pytest.raises(vs.ParameterError):
        vs.ElasticElement.cam_roller_spline(5e4, [0.0, 0.1, 0.2], [0.0, 1e-4, 4e-4], 0.0, 0.01, 0.2)
