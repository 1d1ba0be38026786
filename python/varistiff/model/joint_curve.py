"""The torque-deflection curve of a joint at one adjuster position: phi, tau (7) and
k_phi (10) over the whole deflection range [-phi_limit(sigma), phi_limit(sigma)]."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.joints import Joint


def curve(joint: Joint, sigma: float, points: int = 41) -> dict[str, Any]:
    """``{"joint", "kind", "sigma", "phi_limit", "phi", "tau", "k_phi"}`` at ``points``
    evenly spaced deflections (rad) from -phi_limit to +phi_limit, both included.

    sigma: adjuster position (m for a cam roller, else rad), within the element's sigma
    range; points: at least 2. Bad values raise ParameterError naming the valid range.
    """
    if isinstance(points, bool) or int(points) != points or points < 2:
        raise ParameterError(
            f"points = {points!r} is outside the valid range (an integer >= 2)", "points"
        )
    sigma = float(sigma)
    if not math.isfinite(sigma):
        raise ParameterError(f"sigma = {sigma} must be finite", "sigma", value=sigma)
    lo, hi = joint.element.sigma_range
    if not lo <= sigma <= hi:  # before any arithmetic on it (phi_limit does not check)
        raise ParameterError(
            f"sigma = {sigma:g} is outside the valid range [{lo:g}, {hi:g}]", "sigma",
            sigma, lo, hi)
    limit = joint.element.phi_limit(sigma)
    phi = np.linspace(-limit, limit, int(points))
    ev = joint.element.evaluate(phi, sigma)
    return {
        "joint": joint.name,
        "kind": joint.element.kind,
        "sigma": sigma,
        "phi_limit": float(limit),
        "phi": phi.tolist(),
        "tau": ev["tau"].tolist(),
        "k_phi": ev["k_phi"].tolist(),
    }
