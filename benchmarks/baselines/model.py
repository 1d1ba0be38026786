"""Shared plain-float model of the benchmark joint and scenario.

Reduced VS-Joint model (6)-(7) with constant preload sigma, no gravity:

    J_theta * theta'' + tau(phi) = tau_theta
    J_q     * q''     = tau(phi) + tau_ext,        phi = theta - q

Cam-roller element with a circular groove:

    f(phi)  = rho - sqrt(rho^2 - (R phi)^2)
    tau     = k_s (sigma + f) f'
    k_phi   = k_s (f'^2 + (sigma + f) f'')

Linearised closed loop of controller (12) on (8)-(9) (gamma = dg/dq = 0, K = k_phi):

    J_theta J_q s^4 + J_q (kd + K ks) s^3 + [J_q (kp + K (1 + kt)) + J_theta K] s^2
        + K kd s + K kp

Target poles (shared by every design here): two pole pairs with damping ``xi`` at the natural
frequencies w1 = r1 sqrt(K/J_q) and w2 = r2 sqrt(K/J_q) (default r1 = r2 = r = 0.9).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

XI_TARGET = 0.707


@dataclass(frozen=True)
class Joint:
    """Benchmark joint parameters (SI units). Defaults are the benchmark values."""

    J_theta: float = 0.5  # motor inertia (kg m^2), link side of the gear
    J_q: float = 0.5  # link inertia (kg m^2)
    k_s: float = 60000.0  # spring rate (N/m)
    rho: float = 0.006  # groove radius (m)
    R: float = 0.02  # cam contact radius (m)
    sigma: float = 0.01  # spring preload (m), in [0.001, 0.02]

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    @property
    def phi_max(self) -> float:
        """Geometric deflection limit |phi| < rho / R (rad)."""
        return self.rho / self.R

    def tau(self, phi: float) -> float:
        """Spring torque tau(phi) (N m). Raises ValueError beyond the groove."""
        return spring(phi, self.sigma, self.k_s, self.rho, self.R)[0]

    def k_phi(self, phi: float) -> float:
        """Instantaneous stiffness k_phi(phi) (N m/rad)."""
        return spring(phi, self.sigma, self.k_s, self.rho, self.R)[1]


def spring(phi: float, sigma: float, k_s: float, rho: float, R: float) -> tuple[float, float]:
    """(tau, k_phi) of the circular-groove cam-roller at deflection ``phi`` (scalar, fast)."""
    x = R * phi
    d2 = rho * rho - x * x
    if d2 <= 0.0:
        raise ValueError(f"deflection phi={phi:.6g} rad beyond the groove limit {rho / R:.6g} rad")
    d = math.sqrt(d2)
    f = rho - d
    df = R * x / d
    ddf = R * R * rho * rho / (d2 * d)
    s = sigma + f
    return k_s * s * df, k_s * (df * df + s * ddf)


@dataclass(frozen=True)
class Bounds:
    """Box bounds on the gains (kp, kd, kt, ks)."""

    kp: tuple[float, float] = (0.0, 5000.0)
    kd: tuple[float, float] = (0.0, 200.0)
    kt: tuple[float, float] = (-0.9, 20.0)
    ks: tuple[float, float] = (0.0, 2.0)

    def lower(self) -> np.ndarray:
        return np.array([self.kp[0], self.kd[0], self.kt[0], self.ks[0]])

    def upper(self) -> np.ndarray:
        return np.array([self.kp[1], self.kd[1], self.kt[1], self.ks[1]])


@dataclass(frozen=True)
class Scenario:
    """The benchmark scenario: link step q_d 0 -> q1 at t0, 1 kHz ZOH control, tau_d = 0."""

    joint: Joint = field(default_factory=Joint)
    duration: float = 3.0  # s
    dt_control: float = 1e-3  # s (1 kHz zero-order hold)
    q0: float = 0.0  # rad
    q1: float = 0.5  # rad
    t_step: float = 0.5  # s
    t_rise: float = 0.3  # s (quintic only)
    profile: str = "quintic"  # "quintic" or "step"
    r: float = 0.9  # target pole frequency ratio w = r sqrt(K/J_q)
    r2: float | None = None  # second pair ratio (None: same as r)
    xi: float = XI_TARGET
    bounds: Bounds = field(default_factory=Bounds)

    def q_ref(self, t: float) -> float:
        return q_ref(t, self.q0, self.q1, self.t_step, self.t_rise, self.profile)


def q_ref(
    t: float,
    q0: float = 0.0,
    q1: float = 0.5,
    t_step: float = 0.5,
    t_rise: float = 0.3,
    profile: str = "quintic",
) -> float:
    """Link reference q_d(t): a plain step at ``t_step`` or a quintic 0 -> 1 over ``t_rise``."""
    if t < t_step:
        return q0
    if profile == "step":
        return q1
    if profile != "quintic":
        raise ValueError(f"unknown profile {profile!r} (use 'quintic' or 'step')")
    s = min((t - t_step) / t_rise, 1.0)
    return q0 + (q1 - q0) * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def char_poly(K: float, gains, J_theta: float = 0.5, J_q: float = 0.5) -> np.ndarray:
    """Closed-loop characteristic polynomial coefficients (highest power first)."""
    kp, kd, kt, ks = gains
    return np.array(
        [
            J_theta * J_q,
            J_q * (kd + K * ks),
            J_q * (kp + K * (1.0 + kt)) + J_theta * K,
            K * kd,
            K * kp,
        ]
    )


def target_frequencies(
    K: float, J_q: float = 0.5, r: float = 0.9, r2: float | None = None
) -> tuple[float, float]:
    w0 = math.sqrt(K / J_q)
    return r * w0, (r if r2 is None else r2) * w0


def target_poles(
    K: float, J_q: float = 0.5, r: float = 0.9, r2: float | None = None, xi: float = XI_TARGET
) -> np.ndarray:
    """The four target poles -xi w +- j w sqrt(1 - xi^2) for w in (w1, w2)."""
    out = []
    for w in target_frequencies(K, J_q, r, r2):
        re, im = -xi * w, w * math.sqrt(1.0 - xi * xi)
        out += [complex(re, im), complex(re, -im)]
    return np.array(out)


def analytic_gains(
    K: float,
    J_theta: float = 0.5,
    J_q: float = 0.5,
    r: float = 0.9,
    r2: float | None = None,
    xi: float = XI_TARGET,
) -> np.ndarray:
    """Exact coefficient matching of ``char_poly`` to the target polynomial (unconstrained).

    Target: (s^2 + 2 xi w1 s + w1^2)(s^2 + 2 xi w2 s + w2^2) = s^4 + a3 s^3 + a2 s^2 + a1 s + a0.
    """
    w1, w2 = target_frequencies(K, J_q, r, r2)
    p1 = np.array([1.0, 2 * xi * w1, w1 * w1])
    p2 = np.array([1.0, 2 * xi * w2, w2 * w2])
    _, a3, a2, a1, a0 = np.polymul(p1, p2)
    m = J_theta * J_q
    kp = m * a0 / K
    kd = m * a1 / K
    ks = (J_theta * a3 - kd) / K
    kt = (m * a2 - J_theta * K - J_q * kp) / (J_q * K) - 1.0
    return np.array([kp, kd, kt, ks])


def damping_and_freq(coeffs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roots, damping ratios xi_j = -Re(l)/|l| (= 1 for a stable real root) and |l_j|."""
    lam = np.roots(coeffs)
    mag = np.abs(lam)
    xi = -lam.real / np.maximum(mag, 1e-300)
    return lam, xi, mag
