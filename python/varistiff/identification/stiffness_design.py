"""Cam synthesis for Fig. 8's design question: a stiffness range wanted at a nominal torque.

The question "at the torque tau_n the joint must be adjustable from k_lo to k_hi" does not fix
a lift: every cam whose presets span the range will do. We answer it within the lowest-order
even lift, the quadratic cam f = c phi^2 (a polynomial profile), and among those take the c
that needs the least spring travel (derivation in docs/elements.md, "Cam synthesis").

With f = c phi^2, (7) and (10) give tau = 2kc (sigma + c phi^2) phi and
k_phi = 2kc (sigma + 3c phi^2). Asking k_phi = K at tau = tau_n eliminates sigma,
sigma = K/(2kc) - 3c phi^2, and leaves K phi - 4 k c^2 phi^3 = tau_n, whose left side peaks at
phi* = sqrt(K / (12 k c^2)) with the value (2/3) K phi*: a solution with sigma > 0 exists iff
c <= c_max(K) = (2/3) K^{3/2} / (sqrt(12 k) tau_n), binding at K = k_lo.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from varistiff.errors import InfeasibleError, ParameterError
from varistiff.model.elements import ElasticElement

#: deflection limit as a multiple of the deflection at tau_n on the softest preset
PHI_MARGIN = 1.05


def _deflection(k: float, c: float, stiff: float, tau_n: float) -> float:
    """The smallest phi > 0 with stiff * phi - 4 k c^2 phi^3 = tau_n (on [0, phi*])."""
    top = np.sqrt(stiff / (12.0 * k * c * c))
    return float(brentq(lambda p: stiff * p - 4.0 * k * c * c * p**3 - tau_n, 0.0, top,
                        xtol=1e-15, rtol=1e-14))


def _layout(k: float, c: float, tau_n: float, k_lo: float, k_hi: float):
    phi_lo = _deflection(k, c, k_lo, tau_n)
    phi_hi = _deflection(k, c, k_hi, tau_n)
    s_lo = k_lo / (2.0 * k * c) - 3.0 * c * phi_lo**2
    s_hi = k_hi / (2.0 * k * c) - 3.0 * c * phi_hi**2
    phi_max = PHI_MARGIN * phi_lo
    return s_lo, s_hi, phi_max, s_hi + c * phi_max**2


def design_for_stiffness_range(
    tau_n: float, k_lo: float, k_hi: float, spring_rate: float, travel: float
) -> tuple[ElasticElement, dict[str, float]]:
    """A quadratic cam whose presets give stiffness k_lo .. k_hi (N m/rad) at the torque
    tau_n (N m), with the least spring travel; InfeasibleError if that exceeds ``travel``."""
    for name, v in (("tau", tau_n), ("k_min", k_lo), ("k_max", k_hi)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"target: {name} = {v} must be a finite number > 0", name, v, 0.0)
    if k_hi <= k_lo:
        raise ParameterError(f"target: k_max = {k_hi} must be > k_min = {k_lo}", "k_max",
                             k_hi, k_lo)
    k = spring_rate
    c_max = (2.0 / 3.0) * k_lo**1.5 / (np.sqrt(12.0 * k) * tau_n)
    used = lambda c: _layout(k, c, tau_n, k_lo, k_hi)[3]  # noqa: E731
    grid = c_max * np.geomspace(1e-4, 0.999, 200)
    vals = np.array([used(c) for c in grid])
    i = int(np.argmin(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = minimize_scalar(used, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12 * c_max})
    c = float(best.x) if best.fun <= vals[i] else float(grid[i])
    s_lo, s_hi, phi_max, need = _layout(k, c, tau_n, k_lo, k_hi)
    if need >= travel:
        raise InfeasibleError(
            f"travel: a stiffness range {k_lo:.4g}..{k_hi:.4g} N m/rad at {tau_n:.4g} N m needs "
            f"at least {need:.4g} m of spring travel with a quadratic cam (spring rate "
            f"{k:.4g} N/m); the travel is {travel:.4g} m (raise the spring rate or narrow the "
            "range)",
            "travel", need, 0.0, travel,
        )
    el = ElasticElement.cam_roller_polynomial(k, (c, 0.0, 0.0, 0.0), s_lo, s_hi, phi_max)
    return el, {"c2": c, "sigma_min": s_lo, "sigma_max": s_hi, "phi_max": phi_max,
                "travel_used": need, "tau": tau_n, "k_min": k_lo, "k_max": k_hi}
