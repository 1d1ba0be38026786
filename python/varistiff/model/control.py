"""The paper's controller design: linearisation (8)-(10) and gain scheduling (14).

The simulator runs the controller (12) itself (see :func:`varistiff.simulate`); this module
exposes the design step for inspection, sweeps and tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.model.config import core_config, defaults
from varistiff.model.joints import Joint
from varistiff.model.presets import deflection_for_torque

GAIN_NAMES = ("kp", "kd", "kt", "ks")


@core_config("bounds")
class GainBounds:
    """Bounds k_min <= k <= k_max on (kp, kd, kt, ks) in N m/rad, N m s/rad, 1, s.
    ``None`` keeps the core's default (kp, kd, ks >= 0, kt >= -1, no upper bounds)."""

    min: tuple[float, float, float, float] | None
    max: tuple[float, float, float, float] | None


@dataclass(frozen=True)
class LinearModel:
    """State-space model x' = A x + B u, y = C x + D u of the linearised joint (8)-(9).
    States (theta, dtheta, q, dq) are deviations from the nominal trajectory."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]

    def to_control(self):
        """A python-control ``StateSpace`` (needs the optional ``control`` package)."""
        import control

        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=self.states,
            inputs=self.inputs,
            outputs=self.outputs,
        )


def linearise(
    j_theta: float, j_q: float, k_phi: float, dg_dq: float = 0.0, damping: float = 0.0
) -> LinearModel:
    """The linearised dynamics (8)-(9): J_theta (kg m^2, > 0), J_q (kg m^2, > 0), k_phi
    (N m/rad, > 0), dg_dq (N m/rad), intrinsic spring damping (N m s/rad, >= 0)."""
    d = _core.linearise(j_theta, j_q, k_phi, dg_dq, damping)
    return LinearModel(
        np.asarray(d["A"]),
        np.asarray(d["B"]),
        np.asarray(d["C"]),
        np.asarray(d["D"]),
        list(d["states"]),
        list(d["inputs"]),
        list(d["outputs"]),
    )


@dataclass
class GainReport:
    """Outcome of one gain design: gains, closed-loop poles and damping ratios."""

    kp: float
    kd: float
    kt: float
    ks: float
    J_theta: float  # noqa: N815 - the paper's name
    J_q: float  # noqa: N815
    k_phi: float
    dg_dq: float
    poles: list[list[float]]
    damping: list[float]
    bounds_active: bool
    cost: float
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The report as a JSON-able dict: the gains, inertias (kg m^2), k_phi (N m/rad),
        dg/dq (N m/rad), poles (1/s, [re, im] pairs), damping ratios, ``bounds_active``,
        cost, then ``extra``."""
        out = {
            k: getattr(self, k)
            for k in (
                "kp",
                "kd",
                "kt",
                "ks",
                "J_theta",
                "J_q",
                "k_phi",
                "dg_dq",
                "poles",
                "damping",
                "bounds_active",
                "cost",
            )
        }
        out.update(self.extra)
        return out


class Scheduler:
    """Stateful gain scheduler of (14): keeps the warm start between calls, like the
    controller does every control step."""

    def __init__(
        self,
        bounds: GainBounds | None = None,
        xi: tuple[float, float] | None = None,
        ratios: tuple[float, float] | None = None,
        max_iter: int = defaults("controller")["max_iter"],
    ) -> None:
        b = bounds or GainBounds()
        self._core = _core.GainScheduler(
            None if b.min is None else list(b.min),
            None if b.max is None else list(b.max),
            None if xi is None else list(xi),
            None if ratios is None else list(ratios),
            max_iter,
        )

    def schedule(
        self,
        j_theta: float,
        j_q: float,
        k_phi: float,
        dg_dq: float = 0.0,
        damping: float = 0.0,
        k_tot: float | None = None,
    ) -> dict[str, Any]:
        """One design step at inertias ``j_theta``, ``j_q`` (kg m^2, > 0), stiffness
        ``k_phi`` (N m/rad, > 0), gravity gradient ``dg_dq`` (N m/rad), intrinsic damping
        ``damping`` (N m s/rad, >= 0); ``k_tot`` (N m/rad, >= 0; None: no stiffness target):
        the total-stiffness specification (15)-(16), met when below k_phi. Returns kp, kd,
        kt, ks, poles, damping, cost, bounds_active."""
        return dict(self._core.schedule(j_theta, j_q, k_phi, dg_dq, damping, k_tot))

    def cost(self, gains, j_theta, j_q, k_phi, dg_dq=0.0, damping=0.0) -> float:
        """Cost (14) of the given gains on the plant."""
        return float(self._core.cost(list(gains), j_theta, j_q, k_phi, dg_dq, damping))

    def set_warm_start(self, gains) -> None:
        """Starts the next :meth:`schedule` from ``gains`` = (kp, kd, kt, ks) (N m/rad,
        N m s/rad, 1, s; finite) instead of the last result."""
        self._core.set_warm_start(list(gains))

    def reset(self) -> None:
        """Forgets the warm start: the next :meth:`schedule` starts cold, as the first."""
        self._core.reset()


def design_gains(
    joint: Joint,
    preset: float = 1.0,
    torque: float = 0.0,
    link_inertia: float | None = None,
    dg_dq: float = 0.0,
    bounds: GainBounds | None = None,
) -> GainReport:
    """Gains of (12) for ``joint`` at a preset fraction in [0, 1] (1 = stiffest) carrying
    ``torque`` (N m, within the torque the element can give at that preset): k_phi from
    the element at the deflection that gives that torque. ``link_inertia`` (kg m^2, > 0;
    None: the joint's J_q), ``dg_dq`` (N m/rad, the gravity gradient), ``bounds``: the gain
    box (None: the core's default)."""
    el = joint.element
    sigma = el.sigma_from_fraction(preset)
    phi = deflection_for_torque(joint, torque, sigma)
    k_phi = float(el.stiffness(phi, sigma))
    j_q = joint.J_q if link_inertia is None else float(link_inertia)
    out = Scheduler(bounds).schedule(joint.J_theta, j_q, k_phi, dg_dq)
    return GainReport(
        kp=out["kp"],
        kd=out["kd"],
        kt=out["kt"],
        ks=out["ks"],
        J_theta=joint.J_theta,
        J_q=j_q,
        k_phi=k_phi,
        dg_dq=dg_dq,
        poles=out["poles"],
        damping=out["damping"],
        bounds_active=bool(out["bounds_active"]),
        cost=out["cost"],
        extra={"sigma": sigma, "phi": phi, "torque": torque, "preset": preset},
    )
