"""Baseline gain design (14) by ``scipy.optimize.minimize(method="SLSQP")``.

Per control step, for the current stiffness K = k_phi, the gains g = (kp, kd, kt, ks) minimise

    J(g) = sum_j (xi_j - xi*)^2 + sum_j ((|lambda_j| - w_j*) / w_j*)^2

over the four roots lambda_j of ``model.char_poly(K, g)`` (each complex pair counted twice),
with xi_j = -Re(lambda_j)/|lambda_j| (1 for a stable real root), xi* = 0.707 and w_j* the
target frequency of root j: w* = r sqrt(K/J_q) for all four roots by default. When r2 differs
from r, roots are sorted by |lambda| and the two slowest are compared with w1 = min, the two
fastest with w2 = max. Box bounds on g (``model.Bounds``).

Scaled gain space: SLSQP works on x = g / g_nom(K) with

    g_nom = (K, J_theta w0, J_theta w0 / K, 1),   w0 = sqrt(K / J_q),

i.e. each scaled gain is O(1) for every K; bounds are scaled the same way. Gradients are
SciPy's default forward differences. Warm start: the previous step's gains (rescaled for the
new K); the first call starts from the generic scaled guess ``X_COLD``.

Caveat (measured, see README): with w1 = w2 the target has double roots, so the roots, and J, are
not differentiable at the optimum (J grows like |delta g| in two directions); SLSQP stalls with
gains ~1-2 % from the exact coefficient-matching solution and J ~ 1e-5. ``cost="coeff"`` is a
smooth diagnostic variant (not the paper's cost): sum_k ((c_k/c_4 - a_k)/a_k)^2 over the
normalised characteristic-polynomial coefficients vs the target polynomial's a_k.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import minimize

from .model import XI_TARGET, Bounds, char_poly, target_frequencies, target_poles

X_COLD = np.array([0.5, 1.5, 0.5, 0.1])  # scaled cold-start guess
# ftol 1e-8 / maxiter 50: tighter settings do not improve the gains (the cost is not smooth at
# its minimum when w1 = w2, see README) but cost several times more iterations.
DEFAULT_OPTIONS = {"ftol": 1e-8, "maxiter": 50}


def gain_scale(K: float, J_theta: float = 0.5, J_q: float = 0.5) -> np.ndarray:
    """g_nom(K): the natural size of (kp, kd, kt, ks) at stiffness K."""
    w0 = math.sqrt(K / J_q)
    return np.array([K, J_theta * w0, J_theta * w0 / K, 1.0])


def design_cost(
    gains,
    K: float,
    J_theta: float = 0.5,
    J_q: float = 0.5,
    r: float = 0.9,
    r2: float | None = None,
    xi: float = XI_TARGET,
) -> float:
    """The cost J(g) above, in unscaled gains."""
    lam = np.roots(char_poly(K, gains, J_theta, J_q))
    mag = np.abs(lam)
    z = -lam.real / np.maximum(mag, 1e-300)
    w1, w2 = target_frequencies(K, J_q, r, r2)
    if w1 == w2:
        wt = np.full(4, w1)
    else:
        mag = np.sort(mag)
        wt = np.array(sorted([w1, w1, w2, w2]))
    return float(np.sum((z - xi) ** 2) + np.sum(((mag - wt) / wt) ** 2))


def coeff_cost(
    gains,
    K: float,
    J_theta: float = 0.5,
    J_q: float = 0.5,
    r: float = 0.9,
    r2: float | None = None,
    xi: float = XI_TARGET,
) -> float:
    """Smooth diagnostic variant: relative coefficient mismatch to the target polynomial."""
    c = char_poly(K, gains, J_theta, J_q)
    a = np.poly(target_poles(K, J_q, r, r2, xi)).real
    return float(np.sum(((c[1:] / c[0] - a[1:]) / a[1:]) ** 2))


def design_gains(
    K: float,
    x0=None,
    *,
    J_theta: float = 0.5,
    J_q: float = 0.5,
    r: float = 0.9,
    r2: float | None = None,
    xi: float = XI_TARGET,
    bounds: Bounds | None = None,
    options: dict | None = None,
    cost: str = "roots",
    return_result: bool = False,
):
    """One SLSQP solve at stiffness ``K``. ``x0``: warm start gains (kp, kd, kt, ks) or None.

    cost: "roots" (the benchmark cost J above, default) or "coeff" (smooth variant).
    Returns the gains as an array of 4 floats (and the ``OptimizeResult`` if return_result).
    """
    b = bounds or Bounds()
    scale = gain_scale(K, J_theta, J_q)
    if x0 is None:
        z0 = X_COLD.copy()
    else:
        z0 = np.asarray(x0, dtype=float) / scale
    lo, hi = b.lower() / scale, b.upper() / scale
    z0 = np.clip(z0, lo, hi)

    fn = {"roots": design_cost, "coeff": coeff_cost}[cost]

    def objective(z):
        return fn(z * scale, K, J_theta, J_q, r, r2, xi)

    res = minimize(
        objective,
        z0,
        method="SLSQP",
        bounds=list(zip(lo, hi, strict=True)),
        options=DEFAULT_OPTIONS if options is None else options,
    )
    g = res.x * scale
    return (g, res) if return_result else g


class SlsqpScheduler:
    """Stateful gain scheduler: ``sched(K) -> (kp, kd, kt, ks)``, warm-started from the last call.

    ``sched.nit`` / ``sched.nfev`` accumulate SLSQP iterations and cost evaluations;
    ``sched.fails`` counts non-successful solves (the last iterate is still used).
    """

    def __init__(self, **design_kwargs):
        self.kw = design_kwargs
        self.last = None
        self.nit = 0
        self.nfev = 0
        self.calls = 0
        self.fails = 0
        self.max_cost = 0.0

    def __call__(self, K: float) -> np.ndarray:
        g, res = design_gains(K, self.last, return_result=True, **self.kw)
        self.last = g
        self.calls += 1
        self.nit += int(res.nit)
        self.nfev += int(res.nfev)
        self.fails += int(not res.success)
        self.max_cost = max(self.max_cost, float(res.fun))
        return g


def time_one_solve(
    K: float = 40.0,
    *,
    warm: bool = True,
    perturb: float = 1e-3,
    repeats: int = 200,
    **design_kwargs,
) -> dict:
    """Median wall time of one SLSQP solve at stiffness ``K``.

    warm=True: warm-started from the converged gains at K * (1 - perturb) (what a control step
    sees); warm=False: from the cold start ``X_COLD``.
    """
    x0 = design_gains(K * (1.0 - perturb), **design_kwargs) if warm else None
    times = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        g, res = design_gains(K, x0, return_result=True, **design_kwargs)
        times[i] = time.perf_counter() - t0
    return {
        "median_s": float(np.median(times)),
        "min_s": float(times.min()),
        "nit": int(res.nit),
        "nfev": int(res.nfev),
        "cost": float(res.fun),
        "gains": g,
        "success": bool(res.success),
    }
