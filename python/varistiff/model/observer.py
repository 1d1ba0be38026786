"""The collision observer's settings for :func:`varistiff.simulate` on a robot
(docs/safety.md): a generalised-momentum observer on the link side fed by the spring's own
torque, a detection threshold and a reaction."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import ParameterError

#: Where the observer's tau_J comes from: the measured deflection through the model's
#: element (no torque sensor), or a joint-torque sensor (the plant's true spring torque).
TORQUE_SOURCES = ("deflection", "sensor")

#: The reactions, applied from the control step after a detection.
REACTIONS = ("none", "stiffness", "float", "retract")

#: The observer gain K_O used when none is given (1/s), the core's
#: ``ObserverSettings::DEFAULT_GAIN``.
DEFAULT_GAIN = float(_core.OBSERVER_DEFAULT_GAIN)


def _number(x: Any) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))


@dataclass(frozen=True)
class Observer:
    """gain: K_O (1/s, > 0; the residual is tau_ext through a first-order lag of this
    gain). threshold: detection threshold on |r_i| (N m, > 0): one number for every joint,
    a sequence of one per joint (stored as a tuple), or ``"auto"``: set per joint from a
    collision-free calibration run of the same scenario as max(6 rms, 1.5 peak, 0.05 N m)
    of its (band-passed) residual. band: ``(low_hz, high_hz)``, a first-order band-pass on
    the residual before the threshold (Hz; low_hz >= 0 and finite, 0: no high-pass;
    high_hz > low_hz, ``math.inf``: no low-pass), or None (the default): the raw residual.
    The high-pass takes out slow model error during fast motion (docs/safety.md).
    torque: the observer's spring torque tau_J, ``"deflection"`` (the default: the
    measured deflection and adjuster through the controller's model of the element) or
    ``"sensor"`` (a joint-torque sensor: the plant's true spring torque, element, end stop
    and spring damping at the true state; the test bed's noise has no torque channel, so
    it reads exactly). The sensor takes the element's model error out of the residual."""

    gain: float = DEFAULT_GAIN
    threshold: float | str | tuple[float, ...] = "auto"
    band: tuple[float, float] | None = None
    torque: str = "deflection"

    def __post_init__(self) -> None:
        g = self.gain
        if not _number(g) or not (g > 0 and math.isfinite(g)):
            raise ParameterError(
                f"observer gain = {g!r} 1/s must be finite and > 0", "observer.gain",
                g if isinstance(g, (int, float)) else None, 0.0, math.inf,
            )
        self._check_threshold()
        self._check_band()
        if not (isinstance(self.torque, str) and self.torque in TORQUE_SOURCES):
            raise ParameterError(
                f"observer torque = {self.torque!r} is unknown: valid are "
                + ", ".join(TORQUE_SOURCES), "observer.torque",
            )

    def _check_threshold(self) -> None:
        t = self.threshold
        if isinstance(t, str) and t == "auto":
            return
        values = list(t) if isinstance(t, (list, tuple, np.ndarray)) else [t]
        if isinstance(t, (list, tuple, np.ndarray)) and not values:
            raise ParameterError(
                "observer threshold = [] must hold one threshold (N m) per joint",
                "observer.threshold",
            )
        for v in values:
            if not _number(v) or not v > 0:
                raise ParameterError(
                    f"observer threshold = {v!r} N m must be > 0 (one, one per joint, or "
                    "'auto')", "observer.threshold",
                    v if isinstance(v, (int, float)) else None, 0.0, math.inf,
                )
        if isinstance(t, (list, tuple, np.ndarray)):
            object.__setattr__(self, "threshold", tuple(float(v) for v in values))

    def _check_band(self) -> None:
        b = self.band
        if b is None:
            return
        pair = isinstance(b, (list, tuple)) and len(b) == 2 and all(_number(v) for v in b)
        if not pair:
            raise ParameterError(
                f"observer band = {b!r} must be (low_hz, high_hz)", "observer.band"
            )
        low, high = float(b[0]), float(b[1])
        if not (low >= 0 and math.isfinite(low)):
            raise ParameterError(
                f"observer band low_hz = {low!r} Hz must be finite and >= 0",
                "observer.band", low, 0.0, math.inf,
            )
        if not high > low:
            raise ParameterError(
                f"observer band high_hz = {high!r} Hz must be > low_hz = {low!r} Hz "
                "(inf: no low-pass)", "observer.band", high, low, math.inf,
            )
        object.__setattr__(self, "band", (low, high))

    def core_threshold(self, n: int | None = None) -> float | list[float] | None:
        """The threshold for the core: None for ``"auto"``, one number, or one per joint
        (a :class:`ParameterError` unless there are ``n``, when given)."""
        t = self.threshold
        if isinstance(t, str):
            return None
        if isinstance(t, tuple):
            if n is not None and len(t) != n:
                raise ParameterError(
                    f"observer threshold has {len(t)} values: the robot has {n} joints",
                    "observer.threshold",
                )
            return list(t)
        return float(t)


def check_reaction(reaction: str) -> str:
    """``reaction`` if it is one of :data:`REACTIONS`, else a :class:`ParameterError`."""
    if reaction not in REACTIONS:
        raise ParameterError(
            f"reaction = {reaction!r} is unknown: valid are " + ", ".join(REACTIONS), "reaction"
        )
    return reaction


def require_deflection(observer: Observer | None, where: str) -> None:
    """A :class:`ParameterError` unless ``observer`` is None or takes tau_J from the
    deflection: ``where`` (a front end without the plant's true state) has no torque
    sensor to simulate."""
    if observer is not None and observer.torque != "deflection":
        raise ParameterError(
            f"observer torque = {observer.torque!r} needs the simulated plant's spring "
            f"torque: {where} supports only 'deflection'", "observer.torque",
        )
