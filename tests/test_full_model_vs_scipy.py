"""The full nonlinear model (4) against an independent SciPy integration of the same
equations, derived here from the Lagrangian (3) and written separately from the core."""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from scipy.integrate import solve_ivp
from varistiff.simulation import ControllerSpec

TAU_MOTOR = 2.0  # N m, constant motor torque (open loop)
ADJ_KP, ADJ_KD = 2000.0, 10.0  # adjuster PD servo, with load compensation
MASS, COM = 1.0, 0.2  # link gravity


def _vs_rhs(p: dict, sigma_d: float):
    k, rho, radius = p["k"], p["rho"], p["radius"]
    n = p["gear_ratio"]
    alpha = n / (n + 1.0)
    j_c, j_r, j_s, j_t, j_q = p["J_c"], p["J_r"], p["J_sigma"], p["J_theta"], p["J_q"]
    mgl = MASS * 9.81 * COM

    def rhs(_t, y):
        theta, q, sigma, dtheta, dq, dsigma = y
        phi, dphi = theta - q, dtheta - dq
        s = np.sqrt(rho**2 - (radius * phi) ** 2)
        f = rho - s
        f1 = radius**2 * phi / s
        f2 = radius**2 * rho**2 / s**3
        m = alpha**2 * j_c + j_r * f1**2  # circular-spline + roller inertia on phi
        dm = 2.0 * j_r * f1 * f2
        tau = k * (sigma + f) * f1
        dv_dsigma = k * (sigma + f)
        tau_sigma = dv_dsigma + ADJ_KP * (sigma_d - sigma) - ADJ_KD * dsigma
        mass = np.array([[j_t + m, -m, 0.0], [-m, j_q + m, 0.0], [0.0, 0.0, j_s]])
        c = 0.5 * dm * dphi**2
        rhs_ = np.array(
            [
                TAU_MOTOR - c - tau,
                c + tau - mgl * np.sin(q),
                tau_sigma - dv_dsigma,
            ]
        )
        acc = np.linalg.solve(mass, rhs_)
        return [dtheta, dq, dsigma, *acc]

    return rhs


def _run(physics_rate: float):
    j = vs.joint("vs_joint")
    p = j.params()
    el = j.element
    sigma_d = el.sigma_from_fraction(0.6)
    sigma0 = el.sigma_from_fraction(0.5)
    phi0 = 0.5 * el.phi_limit(sigma0)
    duration = 1.0
    ours = vs.simulate(
        j,
        ControllerSpec(kind="none", extra={"tau": TAU_MOTOR}),
        sigma=sigma_d,
        model="full",
        duration=duration,
        gravity=vs.Gravity(MASS, COM),
        adjuster={"kind": "pd", "kp": ADJ_KP, "kd": ADJ_KD, "load_compensation": True},
        initial=vs.InitialState(theta=phi0, q=0.0, dq=0.3, sigma=sigma0),
        physics_rate=physics_rate,
    )
    y0 = [phi0, 0.0, sigma0, 0.0, 0.3, 0.0]
    ref = solve_ivp(
        _vs_rhs(p, sigma_d),
        (0.0, duration),
        y0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-13,
        t_eval=ours["t"],
        dense_output=False,
    )
    assert ref.success
    return ours, ref


NAMES = ("theta", "q", "sigma", "dtheta", "dq", "dsigma")


def _errors(ours, ref) -> np.ndarray:
    return np.array(
        [
            float(np.max(np.abs(ours[n] - ref.y[i]))) / max(1.0, float(np.max(np.abs(ref.y[i]))))
            for i, n in enumerate(NAMES)
        ]
    )


@pytest.fixture(scope="module")
def runs():
    return _run(40000.0)


def test_full_model_matches_independent_scipy_integration(runs):
    err = _errors(*runs)
    assert np.all(err < 1e-7), dict(zip(NAMES, err, strict=True))


def test_the_difference_is_rk4_truncation_error_of_order_four():
    e10, e20 = _errors(*_run(10000.0)), _errors(*_run(20000.0))
    ratio = e10 / e20
    # halving the step divides a 4th-order error by ~16: the two models are the same
    assert np.all(ratio > 10.0), dict(zip(NAMES, ratio, strict=True))


def test_the_run_is_not_trivial(runs):
    ours, _ = runs
    assert np.ptp(ours["phi"]) > 0.02  # the spring swings
    assert np.ptp(ours["sigma"]) > 1e-3  # the adjuster moves to its set-point
    assert np.ptp(ours["k_phi"]) > 10.0  # the stiffness changes with it
