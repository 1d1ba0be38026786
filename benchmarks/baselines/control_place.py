"""Baseline unconstrained pole placement with python-control.

Linear model (8)-(9) (gamma = 0), states x = (theta, theta', q, q'), input u = tau_theta:

    A = [[0, 1, 0, 0], [-K/J_theta, 0, K/J_theta, 0], [0, 0, 0, 1], [K/J_q, 0, -K/J_q, 0]]
    B = [0, 1/J_theta, 0, 0]^T

State feedback u = -F x (+ kp theta_d) and controller (12) with tau = K (theta - q),
tau' = K (theta' - q') are the same law when

    F = (kp + K kt, kd + K ks, -K kt, -K ks)
    kt = -F3 / K,  ks = -F4 / K,  kp = F1 + F3,  kd = F2 + F4.

Target poles: ``model.target_poles`` (double pole pairs by default). ``control.place`` (SciPy's
YT algorithm) rejects poles of multiplicity > rank(B) = 1, so ``method="auto"`` uses
``control.acker`` when poles repeat and ``control.place`` otherwise.
"""

from __future__ import annotations

import time

import control
import numpy as np
from scipy.optimize import linear_sum_assignment

from .model import XI_TARGET, char_poly, target_poles


def state_space(K: float, J_theta: float = 0.5, J_q: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-K / J_theta, 0.0, K / J_theta, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [K / J_q, 0.0, -K / J_q, 0.0],
        ]
    )
    B = np.array([[0.0], [1.0 / J_theta], [0.0], [0.0]])
    return A, B


def feedback_to_gains(F, K: float) -> np.ndarray:
    """State feedback F (1x4) -> (kp, kd, kt, ks)."""
    f1, f2, f3, f4 = np.asarray(F, dtype=float).ravel()
    kt, ks = -f3 / K, -f4 / K
    return np.array([f1 + f3, f2 + f4, kt, ks])


def gains_to_feedback(gains, K: float) -> np.ndarray:
    kp, kd, kt, ks = gains
    return np.array([kp + K * kt, kd + K * ks, -K * kt, -K * ks])


def place_gains(
    K: float,
    *,
    J_theta: float = 0.5,
    J_q: float = 0.5,
    r: float = 0.9,
    r2: float | None = None,
    xi: float = XI_TARGET,
    method: str = "auto",
) -> np.ndarray:
    """(kp, kd, kt, ks) placing the closed-loop poles at the target (no gain bounds)."""
    A, B = state_space(K, J_theta, J_q)
    p = target_poles(K, J_q, r, r2, xi)
    if method == "auto":
        method = "acker" if len(np.unique(np.round(p, 12))) < len(p) else "place"
    if method == "acker":
        F = control.acker(A, B, p)
    elif method == "place":
        F = control.place(A, B, p)
    else:
        raise ValueError(f"unknown method {method!r}")
    return feedback_to_gains(F, K)


def check_gains(gains, K: float, J_theta: float = 0.5, J_q: float = 0.5, **target) -> dict:
    """Relative errors of the closed loop vs the target: poles of A - B F (matched by assignment;
    ~sqrt(eps) for double poles) and normalised coefficients of char_poly."""
    A, B = state_space(K, J_theta, J_q)
    p = target_poles(K, J_q, **target)
    F = gains_to_feedback(gains, K)[None, :]
    eig = np.linalg.eigvals(A - B @ F)
    rows, cols = linear_sum_assignment(np.abs(p[:, None] - eig[None, :]))
    p, eig = p[rows], eig[cols]
    c = char_poly(K, gains, J_theta, J_q)
    a = np.poly(p).real
    scale = np.abs(p).max()
    return {
        "pole_err_rel": float(np.max(np.abs(eig - p)) / scale),
        "coeff_err_rel": float(np.max(np.abs(c / c[0] - a) / np.abs(a))),
    }


def time_per_call(K: float = 40.0, repeats: int = 500, **kw) -> dict:
    """Median wall time of one ``place_gains`` call."""
    times = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        g = place_gains(K, **kw)
        times[i] = time.perf_counter() - t0
    return {"median_s": float(np.median(times)), "min_s": float(times.min()), "gains": g}
