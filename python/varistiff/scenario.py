"""References, disturbances and plant options as data (no callbacks on the fast path).

Each class converts to a plain dict (``to_dict``) that the Rust core parses; units SI,
angles in radians.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


def _d(kind: str, obj: Any) -> dict[str, Any]:
    out = asdict(obj)
    out["kind"] = kind
    return out


# References -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Hold:
    """Hold the link at ``q`` (rad)."""

    q: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return _d("hold", self)


@dataclass(frozen=True)
class Step:
    """Smooth step of the link from ``q0`` to ``q1`` (rad) starting at ``t0`` (s) and taking
    ``duration`` (s, > 0): a 9th-order polynomial with zero velocity, acceleration, jerk
    and snap at both ends, so that the feed-forward's derivatives exist."""

    q0: float = 0.0
    q1: float = 0.5
    t0: float = 0.5
    duration: float = 0.3

    def to_dict(self) -> dict[str, Any]:
        return _d("step", self)


@dataclass(frozen=True)
class Ramp:
    """Ramp from ``q0`` at ``t0`` with ``rate`` (rad/s) for ``duration`` (s), then hold."""

    q0: float = 0.0
    rate: float = 1.0
    t0: float = 0.5
    duration: float = 0.5

    def to_dict(self) -> dict[str, Any]:
        return _d("ramp", self)


@dataclass(frozen=True)
class RectVelocity:
    """Rectangular velocity profile (paper Fig. 16): velocity ``velocity`` (rad/s) from
    ``t0`` for ``duration`` (s), edges smoothed over ``edge`` (s)."""

    q0: float = 0.0
    velocity: float = 1.0
    t0: float = 0.5
    duration: float = 1.0
    edge: float = 0.05

    def to_dict(self) -> dict[str, Any]:
        return _d("rect_velocity", self)


# Disturbances -----------------------------------------------------------------------------
@dataclass(frozen=True)
class ConstantTorque:
    """A constant external torque ``tau`` (N m) on the link from ``t0`` (s)."""

    tau: float
    t0: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return _d("constant", self)


@dataclass(frozen=True)
class Pulse:
    """A short external torque pulse of ``amplitude`` (N m) at ``t0`` lasting ``width`` (s)
    (a half-sine; a hard impact on the link)."""

    amplitude: float
    t0: float
    width: float = 0.01

    def to_dict(self) -> dict[str, Any]:
        return _d("pulse", self)


@dataclass(frozen=True)
class Wall:
    """Contact with a stiff obstacle at ``q_wall`` (rad): a one-sided spring-damper of
    ``stiffness`` (N m/rad) and ``damping`` (N m s/rad) acting when the link passes it in
    the direction ``side`` (+1: q > q_wall is inside)."""

    q_wall: float
    stiffness: float = 1e4
    damping: float = 5.0
    side: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        return _d("wall", self)


# Plant options ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Gravity:
    """Link gravity g(q) = mass * g * com * sin(q) (q = 0 hanging down): mass (kg, >= 0),
    com: centre-of-mass distance (m, >= 0), g (m/s^2, >= 0)."""

    mass: float
    com: float
    g: float = 9.81

    def to_dict(self) -> dict[str, Any]:
        return _d("pendulum", self)


@dataclass(frozen=True)
class Dissipation:
    """Damping and friction (all >= 0; see docs/dynamics.md): d_phi spring damping
    (N m s/rad), tau_f_phi compliance-mechanism friction (N m), b_theta/fc_theta motor
    viscous (N m s/rad)/Coulomb (N m), b_q/fc_q link viscous/Coulomb, v_s Coulomb smoothing
    velocity (rad/s, > 0)."""

    d_phi: float = 0.0
    tau_f_phi: float = 0.0
    b_theta: float = 0.0
    fc_theta: float = 0.0
    b_q: float = 0.0
    fc_q: float = 0.0
    b_sigma: float = 0.0
    v_s: float = 1e-3

    def to_dict(self) -> dict[str, Any]:
        return _d("dissipation", self)


@dataclass(frozen=True)
class SensorNoise:
    """Gaussian measurement noise (standard deviations) and quantisation steps per channel
    (rad, rad/s); 0 disables. ``seed`` makes runs reproducible."""

    theta_std: float = 0.0
    q_std: float = 0.0
    dtheta_std: float = 0.0
    dq_std: float = 0.0
    theta_quant: float = 0.0
    q_quant: float = 0.0
    seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        return _d("noise", self)


@dataclass(frozen=True)
class InitialState:
    """Initial positions (rad) and velocities (rad/s); ``None`` for sigma means the preset."""

    theta: float = 0.0
    q: float = 0.0
    dtheta: float = 0.0
    dq: float = 0.0
    sigma: float | None = None
    extra: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return _d("initial", self)
