"""The full nonlinear model (4) against an independent SciPy integration of the same
equations, derived here from the Lagrangian (3) and written separately from the core."""

from __future__ import annotations

import numpy as np
import pytest
import varistiff as vs
from scipy.integrate import solve_ivp
from varistiff.sim.joint import ControllerSpec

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


def _reference(t_eval: np.ndarray, rtol: float) -> np.ndarray:
    j = vs.joint("vs_joint")
    el = j.element
    sigma0 = el.sigma_from_fraction(0.5)
    y0 = [0.5 * el.phi_limit(sigma0), 0.0, sigma0, 0.0, 0.3, 0.0]
    rhs = _vs_rhs(j.params(), el.sigma_from_fraction(0.6))
    ref = solve_ivp(rhs, (0.0, 1.0), y0, method="DOP853", rtol=rtol, atol=rtol * 1e-2,
                    t_eval=t_eval)
    assert ref.success
    return ref.y


def test_the_difference_is_rk4_truncation_error_of_order_four():
    """Halving the step divides a 4th-order error by ~16: the two models are the same.

    The order is measured only where it can be: on every state whose error at the finer
    step is 100x above the reference's own floor, estimated as the difference of two
    DOP853 references (rtol 1e-12 and 1e-13). At 10 and 20 kHz theta and q are at that
    floor (~1e-13 .. 1e-12): the ratio would measure SciPy's tolerance, not our order."""
    coarse, fine = _run(4000.0)[0], _run(8000.0)[0]
    t = coarse["t"]
    assert np.array_equal(fine["t"], t)  # the same control-rate samples
    tight, loose = _reference(t, 1e-13), _reference(t, 1e-12)
    scale = np.maximum(1.0, np.max(np.abs(tight), axis=1))
    floor = np.max(np.abs(tight - loose), axis=1) / scale

    def err(r):
        return np.array([np.max(np.abs(r[n] - tight[i])) for i, n in enumerate(NAMES)]) / scale

    e_coarse, e_fine = err(coarse), err(fine)
    measurable = [n for i, n in enumerate(NAMES) if e_fine[i] > 100.0 * floor[i]]
    # the adjuster and the velocities must be measurable, or the test measures nothing
    assert {"sigma", "dtheta", "dq", "dsigma"} <= set(measurable), (measurable, floor, e_fine)
    ratio = {n: e_coarse[i] / e_fine[i] for i, n in enumerate(NAMES) if n in measurable}
    # order 4: 16 asymptotically (19 at this step); order 3 gives 8, order 5 gives 32
    assert all(12.0 < r < 24.0 for r in ratio.values()), ratio


def test_the_run_is_not_trivial(runs):
    ours, _ = runs
    assert np.ptp(ours["phi"]) > 0.02  # the spring swings
    assert np.ptp(ours["sigma"]) > 1e-3  # the adjuster moves to its set-point
    assert np.ptp(ours["k_phi"]) > 10.0  # the stiffness changes with it
