"""The linearised coupled closed loop of a VSA arm rebuilt with numpy from the matrices
``robot_gains`` prints: an independent check of the core's eigenvalues."""

from __future__ import annotations

from typing import Any

import numpy as np


def state_matrix(d: dict[str, Any], with_gains: bool = True) -> np.ndarray:
    """State matrix of x = (theta, q, dtheta, dq) under tau_m = Kp e_theta + Kd de_theta +
    Kt e_tau + Ks de_tau (e = -Delta, tau = K (theta - q)); without gains: the plant."""
    M, B, K, G = (np.asarray(d[k]) for k in ("M", "B", "K", "dg_dq"))
    n = M.shape[0]
    Kp, Kd, Kt, Ks = (
        np.asarray(d[k]) if with_gains else np.zeros((n, n)) for k in ("Kp", "Kd", "Kt", "Ks")
    )
    eye = np.eye(n)
    A = np.zeros((4 * n, 4 * n))
    A[0:n, 2 * n:3 * n] = eye
    A[n:2 * n, 3 * n:] = eye
    Bi, Mi = np.linalg.inv(B), np.linalg.inv(M)
    A[2 * n:3 * n, 0:n] = -Bi @ (Kp + (Kt + eye) @ K)
    A[2 * n:3 * n, n:2 * n] = Bi @ (Kt + eye) @ K
    A[2 * n:3 * n, 2 * n:3 * n] = -Bi @ (Kd + Ks @ K)
    A[2 * n:3 * n, 3 * n:] = Bi @ Ks @ K
    A[3 * n:, 0:n] = Mi @ K
    A[3 * n:, n:2 * n] = -Mi @ (K + G)
    return A


def damping(eigenvalues: np.ndarray) -> np.ndarray:
    """Damping ratios -Re / |.| of continuous poles, sorted."""
    return np.sort(-eigenvalues.real / np.abs(eigenvalues))
