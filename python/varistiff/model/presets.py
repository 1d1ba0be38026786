"""Presets: from a desired torque and stiffness to the adjuster position and deflection
(the inverse of the elastic element; paper Figs. 8, 9, 11 and eqs. (19)-(23)), and the
feasible stiffness envelope."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import InfeasibleError
from varistiff.model.elements import ElasticElement
from varistiff.model.joints import Joint


def _element(obj: Joint | ElasticElement) -> Any:
    return obj.element._core if isinstance(obj, Joint) else obj._core


@dataclass(frozen=True)
class Preset:
    """sigma: adjuster position (element unit); phi: deflection (rad); the torque (N m) and
    stiffness (N m/rad) they realise."""

    sigma: float
    phi: float
    torque: float
    stiffness: float


def preset(obj: Joint | ElasticElement, torque: float, stiffness: float) -> Preset:
    """The (sigma_d, phi_d) at which the element gives ``torque`` (N m) with instantaneous
    stiffness ``stiffness`` (N m/rad). Raises InfeasibleError naming the feasible stiffness
    interval at that torque when the request is outside the envelope."""
    sigma, phi = _core.solve_preset(_element(obj), float(torque), float(stiffness))
    return Preset(float(sigma), float(phi), float(torque), float(stiffness))


def stiffness_range(obj: Joint | ElasticElement, torque: float) -> tuple[float, float]:
    """Feasible stiffness interval (k_min, k_max) (N m/rad) at ``torque`` (N m)."""
    lo, hi = _core.stiffness_range_at_torque(_element(obj), float(torque))
    return float(lo), float(hi)


def deflection_for_torque(obj: Joint | ElasticElement, torque: float, sigma: float) -> float:
    """Deflection phi (rad) at which the element gives ``torque`` (N m) at preset sigma."""
    return float(_core.deflection_for_torque(_element(obj), float(torque), float(sigma)))


def envelope(obj: Joint | ElasticElement, torques: Any) -> dict[str, np.ndarray]:
    """Feasible stiffness band over an array of torques: keys tau, k_min, k_max (NaN where
    the torque cannot be produced at all)."""
    taus = np.asarray(torques, dtype=float).ravel()
    lo = np.full_like(taus, np.nan)
    hi = np.full_like(taus, np.nan)
    for i, t in enumerate(taus):
        try:
            lo[i], hi[i] = stiffness_range(obj, t)
        except InfeasibleError:
            pass
    return {"tau": taus, "k_min": lo, "k_max": hi}
