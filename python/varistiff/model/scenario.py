"""References, disturbances and plant options as data (no callbacks on the fast path).

Each class mirrors a type of the core's spec (``varistiff_core::spec``) field for field;
its defaults are the core's, its ``to_dict`` the dict the core parses. Units SI, angles in
radians.
"""

from __future__ import annotations

from typing import Any

from varistiff.model.config import check_keys, core_config


# References -------------------------------------------------------------------------------
@core_config("reference", "hold")
class Hold:
    """Hold the link at ``q`` (rad)."""

    q: float


@core_config("reference", "step")
class Step:
    """Smooth step of the link from ``q0`` to ``q1`` (rad) starting at ``t0`` (s) and taking
    ``duration`` (s, > 0): a 9th-order polynomial with zero velocity, acceleration, jerk
    and snap at both ends, so that the feed-forward's derivatives exist."""

    q0: float
    q1: float
    t0: float
    duration: float


@core_config("reference", "ramp")
class Ramp:
    """Ramp from ``q0`` (rad) at ``t0`` (s) with ``rate`` (rad/s) for ``duration`` (s, > 0),
    then hold."""

    q0: float
    rate: float
    t0: float
    duration: float


@core_config("reference", "rect_velocity")
class RectVelocity:
    """Rectangular velocity profile (paper Fig. 16): velocity ``velocity`` (rad/s) from
    ``t0`` (s) for ``duration`` (s, > 0), edges smoothed over ``edge`` (s, > 0)."""

    q0: float
    velocity: float
    t0: float
    duration: float
    edge: float


# Disturbances -----------------------------------------------------------------------------
@core_config("disturbance", "constant", required=("tau",))
class ConstantTorque:
    """A constant external torque ``tau`` (N m) on the link from ``t0`` (s) on (zero
    before)."""

    tau: float
    t0: float


@core_config("disturbance", "pulse", required=("amplitude", "t0"))
class Pulse:
    """A short external torque pulse of peak ``amplitude`` (N m) from ``t0`` (s) lasting
    ``width`` (s, > 0): a hard impact on the link. ``shape`` ``"smooth"`` (default) is the
    raised cosine amplitude (1 - cos(2 pi (t - t0) / width)) / 2, continuous with its first
    derivative, so a fixed-step integrator sees no jump; ``"rectangular"`` is constant over
    the pulse."""

    amplitude: float
    t0: float
    width: float
    shape: str


@core_config("disturbance", "wall", required=("q_wall",))
class Wall:
    """Contact with a stiff obstacle at ``q_wall`` (rad): a one-sided spring-damper of
    ``stiffness`` (N m/rad, > 0) and ``damping`` (N m s/rad, >= 0, blended in over the first
    ``blend`` rad of penetration) acting when the link passes it in the direction ``side``
    (+1: q > q_wall is inside, -1: q < q_wall)."""

    q_wall: float
    stiffness: float
    damping: float
    blend: float
    side: float


@core_config("disturbance", "sine", required=("amplitude",))
class SineTorque:
    """A slow sinusoidal load on the link, as a bench's loading device applies it (paper
    Fig. 15): tau_ext = ``amplitude`` (N m) sin(2 pi (t - t0) / ``period``) from ``t0``
    (s) on, zero before; ``period`` (s, > 0)."""

    amplitude: float
    period: float
    t0: float


# Plant options ----------------------------------------------------------------------------
@core_config("gravity", required=("mass", "com"))
class Gravity:
    """Link gravity g(q) = mass * g * com * sin(q) (q = 0 hanging down): mass (kg, >= 0),
    com: centre-of-mass distance (m, >= 0), g (m/s^2, >= 0)."""

    mass: float
    com: float
    g: float


@core_config("dissipation")
class Dissipation:
    """Damping and friction (all >= 0; see docs/dynamics.md): d_phi spring damping
    (N m s/rad), tau_f_phi compliance-mechanism friction (N m), b_theta/fc_theta motor
    viscous (N m s/rad)/Coulomb (N m), b_q/fc_q link viscous/Coulomb, b_sigma adjuster
    viscous friction, v_s Coulomb smoothing velocity (rad/s, > 0)."""

    d_phi: float
    tau_f_phi: float
    b_theta: float
    fc_theta: float
    b_q: float
    fc_q: float
    b_sigma: float
    v_s: float


@core_config("adjuster", "ideal")
class IdealAdjuster:
    """sigma jumps to its set-point at every control instant."""


@core_config("adjuster", "kinematic")
class KinematicAdjuster:
    """sigma follows its set-point by a rate-limited first-order law: ``time_constant`` (s,
    > 0), ``rate_max`` (sigma unit/s, > 0, may be inf)."""

    time_constant: float
    rate_max: float


@core_config("adjuster", "pd")
class PdServoAdjuster:
    """Position PD servo of the adjuster, full model with J_sigma > 0 only: ``kp`` (> 0,
    torque per sigma unit), ``kd`` (>= 0), torque limit ``tau_max`` (> 0, may be inf),
    ``load_compensation``: feed-forward of dV/dsigma."""

    kp: float
    kd: float
    tau_max: float
    load_compensation: bool


ADJUSTERS = {"ideal": IdealAdjuster, "kinematic": KinematicAdjuster, "pd": PdServoAdjuster}


def adjuster_from(value: Any):
    """An adjuster config from a config object or a dict with ``kind`` (None stays None)."""
    if value is None or not isinstance(value, dict):
        return value
    d = dict(value)
    kind = d.pop("kind", None)
    check_keys([kind], ADJUSTERS, "adjuster kind")
    return ADJUSTERS[kind](**d)


@core_config("noise")
class SensorNoise:
    """Gaussian measurement noise (standard deviations ``*_std``, >= 0) and quantisation
    steps (``*_quant``, >= 0; 0 disables) per channel (rad, rad/s, sigma unit). ``seed``
    makes runs reproducible."""

    theta_std: float
    q_std: float
    dtheta_std: float
    dq_std: float
    theta_quant: float
    q_quant: float
    seed: int
    sigma_std: float
    dsigma_std: float
    dtheta_quant: float
    dq_quant: float
    sigma_quant: float
    dsigma_quant: float


@core_config("initial")
class InitialState:
    """Initial positions (rad) and velocities (rad/s); ``None`` for sigma means the preset;
    ``dsigma`` (sigma unit/s) matters for a PD-servo adjuster only."""

    theta: float
    q: float
    dtheta: float
    dq: float
    sigma: float | None
    dsigma: float


# Whole sections ---------------------------------------------------------------------------
@core_config("plant")
class PlantOptions:
    """Everything about the simulated plant besides the joint: ``model`` ``"full"`` ((4),
    the default) or ``"reduced"`` ((6)-(7)); ``gravity``, ``dissipation`` and ``adjuster``
    configs (None: no gravity, no dissipation, the core's default adjuster)."""

    model: str
    gravity: Gravity | None
    dissipation: Dissipation | None
    adjuster: IdealAdjuster | KinematicAdjuster | PdServoAdjuster | None


@core_config("scenario")
class Scenario:
    """What to simulate: the link ``reference`` (None: hold 0), the external torque
    ``disturbance`` (None: none) and the ``initial`` state (None: at rest at the preset)."""

    reference: Hold | Step | Ramp | RectVelocity | None
    disturbance: ConstantTorque | Pulse | Wall | SineTorque | None
    initial: InitialState | None
