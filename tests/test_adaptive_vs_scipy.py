"""The adaptive integrator (Dormand-Prince 5(4)) against independent SciPy integrations
(DOP853 at rtol = atol = 1e-13) of equations written here: a SEA pendulum (one joint) and a
free swing of the planar 2R arm on SEA joints (rigid body from Pinocchio). The error over
10 s shrinks with the tolerance and stays within 10x of it; a rectangular disturbance
pulse (edges off the control ticks) is integrated as accurately; bad tolerances exit 2."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import varistiff as vs
from scipy.integrate import solve_ivp
from varistiff.model.scenario import Gravity, InitialState, Pulse

K, J_THETA, J_Q = 300.0, 0.5, 0.5  # the catalog's "sea" joint (checked below)
MASS, COM = 1.0, 0.2
MGL = MASS * 9.81 * COM
Y0 = [0.45, 0.3, 0.0, 2.0]  # theta, q, dtheta, dq: |phi| = 0.15 < phi_max = 0.3
T = 10.0


def _pendulum(tau_ext=lambda t: 0.0):
    def rhs(t, y):
        theta, q, dtheta, dq = y
        tau = K * (theta - q)
        return [dtheta, dq, -tau / J_THETA, (tau + tau_ext(t) - MGL * np.sin(q)) / J_Q]

    return rhs


def _reference(rhs, t_eval, breaks=()):
    """DOP853 at 1e-13, restarted at each break (a discontinuity of the right-hand side)."""
    edges = [0.0, *breaks, T]
    y, out = list(Y0), []
    for a, b in zip(edges, edges[1:], strict=False):
        ts = t_eval[(t_eval >= a) & (t_eval < b)] if b < T else t_eval[t_eval >= a]
        s = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-13, atol=1e-13, dense_output=True)
        out.append(s.sol(ts))
        y = s.y[:, -1]
    return np.concatenate(out, axis=1)


def _ours(tol, disturbance=None):
    return vs.simulate(
        "sea", controller="none", model="reduced", gravity=Gravity(MASS, COM), duration=T,
        initial=InitialState(theta=Y0[0], q=Y0[1], dtheta=Y0[2], dq=Y0[3]),
        # the command is constant: a slow control rate lets the tolerance set the step
        control_rate=10.0, integrator="adaptive", rtol=tol, atol=tol, disturbance=disturbance,
    )


def test_the_sea_joint_is_the_reference_joint():
    p = vs.joint("sea").params()
    assert (p["kind"], p["k"], p["J_theta"], p["J_q"]) == ("linear", K, J_THETA, J_Q)


def test_single_joint_error_follows_the_tolerance_over_10_s():
    errs = []
    for tol in (1e-5, 1e-7, 1e-9):
        r = _ours(tol)
        ref = _reference(_pendulum(), r["t"])
        err = max(np.abs(r["theta"] - ref[0]).max(), np.abs(r["q"] - ref[1]).max())
        assert err < 10.0 * tol, (tol, err)  # measured 1.9x to 2.5x
        w = r.params["work"]
        assert w["accepted"] > 0 and w["evaluations"] >= 6 * w["accepted"]
        errs.append(err)
    assert errs[1] < 0.05 * errs[0] and errs[2] < 0.05 * errs[1], errs


def test_disturbance_edges_off_the_ticks_keep_the_accuracy():
    t0, width, amp = 1.2345, 0.4321, 3.0  # edges between the 0.1 s control ticks
    tau = lambda t: amp if t0 <= t < t0 + width else 0.0  # noqa: E731
    tol = 1e-8
    r = _ours(tol, Pulse(amp, t0, width, shape="rectangular"))
    ref = _reference(_pendulum(tau), r["t"], breaks=(t0, t0 + width))
    err = max(np.abs(r["theta"] - ref[0]).max(), np.abs(r["q"] - ref[1]).max())
    assert err < 10.0 * tol, err


pin = pytest.importorskip("pinocchio")


def test_two_link_free_swing_error_follows_the_tolerance_over_10_s():
    robot = vs.robot("planar_2r", joints="sea")
    model = pin.buildModelFromUrdf(str(robot.urdf))
    data = model.createData()
    assert [model.names[i] for i in range(1, model.njoints)] == robot.joint_names

    def rhs(_t, y):  # reduced model (6)-(7): B theta'' = -tau, M q'' + h = tau
        theta, q, dtheta, dq = y[:2], y[2:4], y[4:6], y[6:8]
        tau = K * (theta - q)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        ddq = np.linalg.solve(m, tau - pin.nonLinearEffects(model, data, q, dq))
        return np.concatenate([dtheta, dq, -tau / J_THETA, ddq])

    q0 = np.array([0.8, -0.5])  # released at rest, springs relaxed: it falls and swings
    y0 = np.concatenate([q0, q0, np.zeros(4)])
    ref = solve_ivp(rhs, (0, T), y0, method="DOP853", rtol=1e-13, atol=1e-13, dense_output=True)
    errs = []
    for tol in (1e-5, 1e-7, 1e-9):
        r = vs.simulate(robot, controller="none", reference="hold", q0=q0, duration=T,
                        model="reduced", control_rate=10.0, integrator="adaptive", rtol=tol,
                        atol=tol)
        assert r.error is None
        y = ref.sol(r["t"])
        err = max(np.abs(r["q_1"] - y[2]).max(), np.abs(r["q_2"] - y[3]).max())
        assert err < 10.0 * tol, (tol, err)  # measured 3.7x to 5.9x
        errs.append(err)
    assert errs[1] < 0.05 * errs[0] and errs[2] < 0.05 * errs[1], errs
    # the motion is real (the test is not vacuous)
    assert np.ptp(r["q_1"]) > 0.5


def _cli(*args, tmp_path):
    return subprocess.run(
        [sys.executable, "-m", "varistiff", "simulate", *args, "--out", str(tmp_path / "o"),
         "--no-plot", "--quiet"],
        capture_output=True, text=True, timeout=120,
    )


@pytest.mark.parametrize(
    "bad", [["--rtol", "0"], ["--rtol", "-1e-6"], ["--rtol", "nan"], ["--rtol", "1e-20"],
            ["--rtol", "5"], ["--atol", "0"], ["--atol", "1e3"]]
)
@pytest.mark.parametrize("target", [["--joint", "sea"], ["--robot", "planar_2r"]])
def test_bad_tolerances_exit_2_with_one_line(bad, target, tmp_path):
    p = _cli(*target, "--integrator", "adaptive", "--duration", "0.1", *bad, tmp_path=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert ("rtol" in lines[0]) or ("atol" in lines[0]), lines[0]


@pytest.mark.parametrize("target", [["--joint", "vs_joint"], ["--robot", "planar_2r"]])
def test_summary_reports_the_work(target, tmp_path):
    p = _cli(*target, "--integrator", "adaptive", "--rtol", "1e-7", "--atol", "1e-9",
             "--duration", "0.2", tmp_path=tmp_path)
    assert p.returncode == 0, p.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    work = summary["parameters"]["work"]
    assert work["accepted"] >= 200  # one step per control period at least
    assert work["evaluations"] >= 6 * work["accepted"]
    # the largest step is at least the mean one and at most the control period (steps
    # land on every tick)
    assert 0.2 / work["accepted"] <= work["h_max"] <= 1e-3 * (1 + 1e-12), work
    assert summary["parameters"]["integrator"] == "adaptive"
