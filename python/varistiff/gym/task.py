"""The reaching task of the varistiff environments, as array maths over N copies (a
single environment is N = 1), so that the vector environment and N single ones compute
the same numbers.

Per joint i (n joints), each a in [-1, 1]: the action's first n entries are motor torques
tau_theta,i = a_i tau_max,i (``action="torque"``), or motor position references
theta_d,i = a_i position_range (``action="position"``, rad), which the motor PD of the
core's ``pd`` controller tracks at the control rate, tau_theta,i = clip(kp (theta_d,i -
theta_i) - kd dtheta_i, -tau_max,i, tau_max,i) on the measured motor angle and speed
(kp, kd: the core's defaults, N m/rad and N m s/rad; no gravity or load feed-forward:
the spring deflects under load, as with a position servo). The next n entries are
adjuster commands sigma_d,i = lo_i + (a_{n+i} + 1) / 2 (hi_i - lo_i). The observation is
the measurement's link angles q, motor angles theta (rad), their velocities dq, dtheta
(rad/s), deflections phi = theta - q (rad), adjusters normalised to [-1, 1] and the target
angles q* (rad): 7 n values.

Reward per step: -( sum_i (q_i - q*_i)^2 + 0.01 sum_i dq_i^2 + 0.001 sum_i a_i^2 ) with
a_i the normalised torque actions (rad^2, (rad/s)^2, dimensionless; larger is better, 0 at
rest on the target without torque); an episode that diverges (the plant leaves its
bounds, or a speed beyond ``max_speed``) ends ``terminated`` with a further
-``TERMINATION_PENALTY``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.config import defaults

#: Reward added at a terminating divergence.
TERMINATION_PENALTY = 100.0
#: Weights of the link speed and the torque actions in the reward.
W_SPEED, W_TORQUE = 0.01, 0.001
#: Motor torque scale (N m) of joints without a finite limit.
DEFAULT_TAU_MAX = 20.0
#: The action kinds: motor torques, or motor position references under the motor PD.
ACTIONS = ("torque", "position")


class Task:
    """Scales, bounds and the reward of the task for the joints ``joints`` (n)."""

    def __init__(self, joints: list[Any], *, target_range: float, preset_range: tuple,
                 tau_max: float | None, max_speed: float, action: str = "torque",
                 position_range: float | None = None):
        self.n = len(joints)
        if action not in ACTIONS:
            raise ParameterError(
                f"action = {action!r} is unknown: valid are {', '.join(ACTIONS)}", "action")
        self.action = action
        pd = defaults("controller")
        self.kp, self.kd = float(pd["kp"]), float(pd["kd"])
        lims = [j.params().get("tau_theta_max", math.inf) for j in joints]
        if tau_max is not None:
            _positive("tau_max", tau_max)
            lims = [min(float(tau_max), t) for t in lims]
        self.tau_max = np.array([t if math.isfinite(t) else DEFAULT_TAU_MAX for t in lims])
        ranges = [j.element.sigma_range for j in joints]
        self.lo = np.array([r[0] for r in ranges], float)
        self.hi = np.array([r[1] for r in ranges], float)
        self.elements = [j.element for j in joints]
        _positive("target_range", target_range)
        self.target_range = float(target_range)
        if position_range is None:
            position_range = 2.0 * self.target_range
        _positive("position_range", position_range)
        self.position_range = float(position_range)
        lo, hi = (float(x) for x in preset_range)
        if not 0.0 <= lo <= hi <= 1.0:
            raise ParameterError(
                f"preset_range = {preset_range!r} must satisfy 0 <= lo <= hi <= 1",
                "preset_range")
        self.preset_range = (lo, hi)
        _positive("max_speed", max_speed)
        self.max_speed = float(max_speed)

    # actions ---------------------------------------------------------------------------
    def check_actions(self, a: Any, rows: int | None) -> np.ndarray:
        """``a`` as an ``(rows, 2 n)`` array (or ``(2 n,)`` when ``rows`` is None); a
        wrong shape, a non-finite value or one outside [-1, 1] is a ParameterError."""
        arr = np.asarray(a, dtype=float)
        shape = (2 * self.n,) if rows is None else (rows, 2 * self.n)
        if arr.shape != shape:
            raise ParameterError(f"action has shape {arr.shape}: expected {shape}", "action")
        if not np.all(np.isfinite(arr)):
            raise ParameterError("action has a non-finite value", "action")
        if np.any(np.abs(arr) > 1.0):
            worst = float(arr.flat[np.argmax(np.abs(arr))])
            raise ParameterError(
                f"action = {worst} is outside [-1, 1]", "action", worst, -1.0, 1.0)
        return arr.reshape(-1, 2 * self.n)

    def commands(self, a: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Motor torques and adjuster set-points of the actions ``(N, 2 n)``, given the
        measurements ``(N, 5 n)`` the actions were chosen on (blocks theta, q, sigma,
        dtheta, dq; the position action's motor PD acts on them)."""
        n = self.n
        if self.action == "torque":
            tau = a[:, :n] * self.tau_max
        else:
            theta_d = a[:, :n] * self.position_range
            theta, dtheta = m[:, :n], m[:, 3 * n:4 * n]
            tau = np.clip(self.kp * (theta_d - theta) - self.kd * dtheta,
                          -self.tau_max, self.tau_max)
        sd = self.lo + (a[:, n:] + 1.0) * 0.5 * (self.hi - self.lo)
        return tau, sd

    # episodes --------------------------------------------------------------------------
    def draw(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, int]:
        """A new episode's targets (rad), adjusters and sensor seed from ``rng``."""
        target = rng.uniform(-self.target_range, self.target_range, self.n)
        presets = rng.uniform(*self.preset_range, self.n)
        sigma = np.array([e.sigma_from_fraction(float(p)) for e, p in
                          zip(self.elements, presets, strict=True)])
        seed = int(rng.integers(0, 2**63 - 1))
        return target, sigma, seed

    def initial_state(self, sigma: np.ndarray) -> np.ndarray:
        """At rest at q = 0 with zero deflection, adjusters at ``sigma``: 6 n values."""
        y = np.zeros(6 * self.n)
        y[2 * self.n:3 * self.n] = sigma
        return y

    # observations and rewards ---------------------------------------------------------
    def observe(self, m: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Observations ``(N, 7 n)`` of measurements ``(N, 5 n)`` (blocks theta, q, sigma,
        dtheta, dq) and targets ``(N, n)``."""
        n = self.n
        theta, q, sigma = m[:, :n], m[:, n:2 * n], m[:, 2 * n:3 * n]
        dtheta, dq = m[:, 3 * n:4 * n], m[:, 4 * n:5 * n]
        span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
        s = 2.0 * (sigma - self.lo) / span - 1.0
        return np.concatenate([q, theta, dq, dtheta, theta - q, s, target], axis=1)

    def reward(self, states: np.ndarray, target: np.ndarray, a: np.ndarray,
               diverged: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(reward, terminated) per copy from the true states ``(N, 6 n)``."""
        n = self.n
        q, dq, dtheta = states[:, n:2 * n], states[:, 4 * n:5 * n], states[:, 3 * n:4 * n]
        r = -(np.sum((q - target) ** 2, axis=1) + W_SPEED * np.sum(dq**2, axis=1)
              + W_TORQUE * np.sum(a[:, :n] ** 2, axis=1))
        fast = np.any(np.abs(dq) > self.max_speed, axis=1) | np.any(
            np.abs(dtheta) > self.max_speed, axis=1)
        terminated = diverged | fast
        return np.where(terminated, r - TERMINATION_PENALTY, r), terminated


def _positive(name: str, v: Any) -> None:
    if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {v!r} must be a finite number > 0", name)
