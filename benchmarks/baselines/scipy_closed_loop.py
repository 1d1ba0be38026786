"""Baseline closed loop: ``solve_ivp`` between 1 kHz control steps, gains re-designed every step.

At each control instant t_k = k dt (dt = 1 ms) the state (theta, q, theta', q') is sampled and

    K        = k_phi(phi),  tau = tau(phi),  tau' = K (theta' - q'),  phi = theta - q
    (kp, kd, kt, ks) = designer(K)                       # SLSQP (14), warm-started
    tau_theta = kp (q_d(t_k) - theta) - kd theta' + kt (0 - tau) - ks tau'

(theta_d = q_d + phi_d with phi_d = 0 because tau_d = 0), held constant (ZOH) while
``solve_ivp`` integrates the nonlinear plant (6)-(7) over [t_k, t_k + dt].
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from .model import Scenario, analytic_gains, spring
from .scipy_slsqp import SlsqpScheduler

SIGNALS = ("t", "theta", "q", "dtheta", "dq", "tau", "k_phi", "u", "kp", "kd", "kt", "ks")


def make_designer(scenario: Scenario, designer: str | Callable = "slsqp") -> Callable:
    """A gain designer ``K -> (kp, kd, kt, ks)`` for the scenario.

    "slsqp": ``SlsqpScheduler`` with the benchmark cost (default); "slsqp_coeff": the same with
    the smooth coefficient cost; "analytic": exact coefficient matching (no bounds, no solve);
    a callable is returned unchanged.
    """
    j = scenario.joint
    kw = dict(J_theta=j.J_theta, J_q=j.J_q, r=scenario.r, r2=scenario.r2, xi=scenario.xi)
    if callable(designer):
        return designer
    if designer == "slsqp":
        return SlsqpScheduler(bounds=scenario.bounds, **kw)
    if designer == "slsqp_coeff":
        return SlsqpScheduler(bounds=scenario.bounds, cost="coeff", **kw)
    if designer == "analytic":
        return lambda K: analytic_gains(K, **kw)
    raise ValueError(f"unknown designer {designer!r}")


def control_law(state, t: float, scenario: Scenario, design: Callable) -> tuple:
    """(u, tau, K, gains) of controller (12) at sampled ``state`` = (theta, q, dtheta, dq)."""
    j = scenario.joint
    theta, q, dtheta, dq = state
    tau, K = spring(theta - q, j.sigma, j.k_s, j.rho, j.R)
    g = design(K)
    kp, kd, kt, ks = g
    u = kp * (scenario.q_ref(t) - theta) - kd * dtheta - kt * tau - ks * K * (dtheta - dq)
    return u, tau, K, g


def simulate(
    scenario: Scenario | None = None,
    *,
    designer: str | Callable = "slsqp",
    method: str = "RK45",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    x0=(0.0, 0.0, 0.0, 0.0),
) -> dict:
    """Run the closed loop over ``scenario.duration``.

    Returns a dict of arrays sampled at the control instants t_k, k = 0..N (N = duration/dt):
    t, theta, q, dtheta, dq, tau, k_phi, u, kp, kd, kt, ks (the input/gains at t_k are those
    applied on [t_k, t_k + dt); at t_N they are computed but not applied), plus ``wall_s``
    (wall time of the whole run), ``wall_per_sim_s`` and ``designer`` statistics.
    """
    sc = scenario or Scenario()
    j = sc.joint
    design = make_designer(sc, designer)
    n = int(round(sc.duration / sc.dt_control))
    out = {k: np.empty(n + 1) for k in SIGNALS}
    Jt, Jq, sig, ks_, rho, R = j.J_theta, j.J_q, j.sigma, j.k_s, j.rho, j.R

    def rhs(_t, x, u):
        tau = spring(x[0] - x[1], sig, ks_, rho, R)[0]
        return [x[2], x[3], (u - tau) / Jt, tau / Jq]

    x = np.array(x0, dtype=float)  # (theta, q, dtheta, dq)
    nfev = 0
    t_wall = time.perf_counter()
    for k in range(n + 1):
        t = k * sc.dt_control
        u, tau, K, g = control_law(x, t, sc, design)
        out["t"][k] = t
        out["theta"][k], out["q"][k], out["dtheta"][k], out["dq"][k] = x
        out["tau"][k], out["k_phi"][k], out["u"][k] = tau, K, u
        out["kp"][k], out["kd"][k], out["kt"][k], out["ks"][k] = g
        if k == n:
            break
        sol = solve_ivp(
            rhs, (t, t + sc.dt_control), x, method=method, rtol=rtol, atol=atol, args=(u,)
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at t={t}: {sol.message}")
        nfev += sol.nfev
        x = sol.y[:, -1]
    wall = time.perf_counter() - t_wall
    out["wall_s"] = wall
    out["wall_per_sim_s"] = wall / sc.duration
    out["rhs_evals"] = nfev
    if isinstance(design, SlsqpScheduler):
        out["designer"] = {
            "calls": design.calls,
            "nit_per_call": design.nit / max(design.calls, 1),
            "nfev_per_call": design.nfev / max(design.calls, 1),
            "fails": design.fails,
            "max_cost": design.max_cost,
        }
    return out


def simulate_pd(
    scenario: Scenario | None = None,
    *,
    kp: float | None = None,
    kd: float | None = None,
    method: str = "RK45",
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> dict:
    """Reference for ``mujoco_joint.simulate_pd``: continuous motor PD, one ``solve_ivp`` run
    (split at the reference step), sampled every ``dt_control``. Same kp, kd defaults."""
    sc = scenario or Scenario()
    j = sc.joint
    if kp is None or kd is None:
        g0 = analytic_gains(j.k_phi(0.0), j.J_theta, j.J_q, sc.r, sc.r2, sc.xi)
        kp = g0[0] if kp is None else kp
        kd = g0[1] if kd is None else kd
    Jt, Jq, sig, ks_, rho, R = j.J_theta, j.J_q, j.sigma, j.k_s, j.rho, j.R

    def rhs(t, x):
        tau = spring(x[0] - x[1], sig, ks_, rho, R)[0]
        u = kp * (sc.q_ref(t) - x[0]) - kd * x[2]
        return [x[2], x[3], (u - tau) / Jt, tau / Jq]

    n = int(round(sc.duration / sc.dt_control))
    t_all = np.arange(n + 1) * sc.dt_control
    x = np.zeros(4)
    ts, ys = [], []
    t_wall = time.perf_counter()
    edges = [0.0, sc.t_step, sc.duration] if 0.0 < sc.t_step < sc.duration else [0.0, sc.duration]
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        te = np.union1d(t_all[(t_all >= a) & (t_all <= b)], [a, b])
        sol = solve_ivp(rhs, (a, b), x, method=method, rtol=rtol, atol=atol, t_eval=te)
        x = sol.y[:, -1]
        ts.append(sol.t[:-1])
        ys.append(sol.y[:, :-1])
    ts.append(sol.t[-1:])
    ys.append(sol.y[:, -1:])
    t_cat, y_cat = np.concatenate(ts), np.concatenate(ys, axis=1)
    keep = np.isin(t_cat, t_all)
    y = y_cat[:, keep]
    wall = time.perf_counter() - t_wall
    tau = np.array([spring(a - b, sig, ks_, rho, R)[0] for a, b in zip(y[0], y[1], strict=True)])
    return {
        "t": t_all,
        "theta": y[0],
        "q": y[1],
        "dtheta": y[2],
        "dq": y[3],
        "tau": tau,
        "kp": kp,
        "kd": kd,
        "wall_s": wall,
        "wall_per_sim_s": wall / sc.duration,
    }
