"""The collision observer's settings for :func:`varistiff.simulate` on a robot
(docs/safety.md): a generalised-momentum observer on the link side fed by the spring's own
torque, a detection threshold and a reaction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from varistiff.errors import ParameterError

#: The reactions, applied from the control step after a detection.
REACTIONS = ("none", "stiffness", "float", "retract")

#: The observer gain K_O used when none is given (1/s), the core's
#: ``ObserverSettings::DEFAULT_GAIN``.
DEFAULT_GAIN = 50.0


@dataclass(frozen=True)
class Observer:
    """gain: K_O (1/s, > 0; the residual is tau_ext through a first-order lag of this
    gain). threshold: detection threshold on |r_i| (N m, > 0), or ``"auto"``: set per joint
    from a collision-free calibration run of the same scenario as
    max(6 rms, 1.5 peak, 0.05 N m) of its residual."""

    gain: float = DEFAULT_GAIN
    threshold: float | str = "auto"

    def __post_init__(self) -> None:
        g = self.gain
        number = isinstance(g, (int, float)) and not isinstance(g, bool)
        if not number or not (g > 0 and math.isfinite(g)):
            raise ParameterError(
                f"observer gain = {g!r} 1/s must be finite and > 0", "observer.gain",
                g if isinstance(g, (int, float)) else None, 0.0, math.inf,
            )
        t = self.threshold
        if t == "auto":
            return
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not t > 0:
            raise ParameterError(
                f"observer threshold = {t!r} N m must be > 0 or 'auto'", "observer.threshold",
                t if isinstance(t, (int, float)) else None, 0.0, math.inf,
            )

    def core_threshold(self) -> float | None:
        """The threshold for the core: None for ``"auto"``."""
        return None if self.threshold == "auto" else float(self.threshold)


def check_reaction(reaction: str) -> str:
    """``reaction`` if it is one of :data:`REACTIONS`, else a :class:`ParameterError`."""
    if reaction not in REACTIONS:
        raise ParameterError(
            f"reaction = {reaction!r} is unknown: valid are " + ", ".join(REACTIONS), "reaction"
        )
    return reaction
