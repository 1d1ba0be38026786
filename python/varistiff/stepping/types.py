"""The values a stepped plant and controller exchange: state, measurement, command.

For a joint every field is a float; for a robot an array with one value per joint
(``state.joint(i)`` gives joint i's as a :class:`JointState`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class JointState:
    """The state of one joint at time ``t`` (s): motor angle ``theta`` and link angle
    ``q`` (rad), adjuster ``sigma`` (the element's unit), their rates (rad/s, unit/s)."""

    t: float
    theta: float
    q: float
    sigma: float
    dtheta: float
    dq: float
    dsigma: float

    @property
    def phi(self) -> float:
        """Deflection phi = theta - q (rad)."""
        return self.theta - self.q

    def to_array(self) -> np.ndarray:
        """``[theta, q, sigma, dtheta, dq, dsigma]``."""
        return np.array([self.theta, self.q, self.sigma, self.dtheta, self.dq, self.dsigma])


@dataclass(frozen=True)
class RobotState:
    """The state of an n-joint robot at time ``t`` (s): arrays of n values per field, as
    :class:`JointState`'s, and the energies since the reset (J)."""

    t: float
    theta: np.ndarray
    q: np.ndarray
    sigma: np.ndarray
    dtheta: np.ndarray
    dq: np.ndarray
    dsigma: np.ndarray
    E_diss: float
    W_in: float

    @property
    def phi(self) -> np.ndarray:
        """Deflections phi = theta - q (rad)."""
        return self.theta - self.q

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.q)

    def joint(self, i: int) -> JointState:
        """Joint ``i`` (from 0)."""
        return JointState(self.t, float(self.theta[i]), float(self.q[i]), float(self.sigma[i]),
                          float(self.dtheta[i]), float(self.dq[i]), float(self.dsigma[i]))

    def to_array(self) -> np.ndarray:
        """The blocks ``[theta, q, sigma, dtheta, dq, dsigma]`` (6 n values)."""
        return np.concatenate([self.theta, self.q, self.sigma, self.dtheta, self.dq,
                               self.dsigma])


@dataclass(frozen=True)
class Measurement:
    """What the sensors give at time ``t`` (s), noise included where set: motor and link
    angles (rad) and velocities (rad/s), adjuster ``sigma`` (and ``dsigma`` for a joint;
    None for a robot, whose sensors do not measure it). Floats for a joint, arrays for a
    robot."""

    t: float
    theta: Any
    dtheta: Any
    q: Any
    dq: Any
    sigma: Any
    dsigma: Any = None


@dataclass(frozen=True)
class Command:
    """What a controller commands for the next control period (held: zero-order hold):
    motor torque ``tau_theta`` (N m) and adjuster set-point ``sigma_d`` (the element's
    unit), floats for a joint or arrays of n for a robot. ``info``: what the controller
    logs besides (a joint's theta_d, tau_d, gains kp kd kt ks, bounds_active)."""

    tau_theta: Any
    sigma_d: Any
    info: dict[str, float] | None = None


@dataclass(frozen=True)
class Detection:
    """A collision detected by a stepped controller's observer: the time ``t`` (s) of the
    first measurement whose |r_i| (band-passed where set) exceeds its threshold, the
    ``joint`` (counted from 1, as ``simulate``'s ``params["collision"]["joint"]``) whose
    |r_i| / threshold_i is largest then, the ``sign`` (+1 or -1) of its residual and that
    ``residual`` (N m). The reaction applies from the next control step."""

    t: float
    joint: int
    sign: float
    residual: float
