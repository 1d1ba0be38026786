"""Parametrised element families for identification.

Each family maps a free vector ``x`` (what the optimiser moves, with box bounds that keep
the element valid) onto the element's physical parameters by a *linear* map ``p = T x``
(so the covariance of ``p`` is ``T cov(x) T^T``) and builds the element from its spec
(``ElasticElement.from_spec``): every torque the fit sees is evaluated by the Rust core.

Initial guesses use variable projection: the torque of every family is linear in its
scale parameters once the exponent (or the cam shape) is fixed, so a 1-D grid over the
exponent with a linear least-squares solve per node gives a start near the optimum.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.elements import ElasticElement

KINDS = ("quasi_antagonistic", "sinh_antagonistic", "linear", "bavs", "cam_roller")
#: Kinds whose parameters cannot be separated from data at one sigma (structurally
#: unidentifiable): BAVS (ka, kb enter as kb e^{ke s} + ka e^{-ke s}) and the cam roller
#: (tau = k (sigma + f) f' at one sigma fixes only k (sigma + f)^2, not k and f apart).
NEEDS_SEVERAL_SIGMA = ("bavs", "cam_roller")
PHI_MARGIN = 1.02


@dataclass
class Family:
    """One element kind, parametrised for a data set."""

    kind: str
    names: tuple[str, ...]
    T: np.ndarray
    x0: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    ranges: dict[str, float]
    knots: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def physical(self, x: np.ndarray) -> np.ndarray:
        """The physical parameters (SI, in the order of ``names``) of the scaled
        optimisation vector ``x`` (``T @ x``)."""
        return self.T @ x

    def build(self, x: np.ndarray) -> ElasticElement:
        """The elastic element of this family at the scaled parameters ``x`` (within
        ``ranges``)."""
        p: dict = dict(zip(self.names, self.physical(x), strict=True))
        if self.knots is not None:  # cam roller: the free lifts f1..fn at knots[1:]
            f = np.concatenate([[0.0], [p.pop(n) for n in self.names[1:]]])
            p["profile"] = {"kind": "spline", "phi_samples": self.knots, "f_samples": f}
        return ElasticElement.from_spec({"kind": self.kind, **p, **self.ranges})

    def sigma_eval(self, sigma: np.ndarray) -> np.ndarray:
        """The sigma at which the element is evaluated (a linear spring has only 0)."""
        return np.zeros_like(sigma) if self.kind == "linear" else sigma


def _lin(features: list[np.ndarray], tau: np.ndarray) -> tuple[np.ndarray, float]:
    a = np.column_stack(features)
    coef, *_ = np.linalg.lstsq(a, tau, rcond=None)
    return coef, float(np.sum((a @ coef - tau) ** 2))


def _exp_grid(max_arg: float) -> np.ndarray:
    """Exponents b with b * max_arg up to 40 (beyond, sinh overflows the useful range)."""
    return np.geomspace(1e-3, 40.0, 400) / max(max_arg, 1e-12)


def _sigma_range(kind: str, sigma: np.ndarray) -> tuple[float, float]:
    lo, hi = float(sigma.min()), float(sigma.max())
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        pad = 1e-6 * max(1.0, abs(hi))
        lo, hi = lo - pad, hi + pad
        if kind == "cam_roller" and lo <= 0.0:
            lo = float(sigma.min())
    return lo, hi


def family(
    kind: str, phi: np.ndarray, sigma: np.ndarray, tau: np.ndarray, n_knots: int = 8
) -> Family:
    """The family of ``kind`` for the data, with ranges that hold every data point and a
    start from variable projection."""
    amax = float(np.max(np.abs(phi)))
    if amax <= 0.0:
        raise ParameterError("data: every phi is 0: the deflection must vary", "phi")
    phi_max = PHI_MARGIN * amax
    if kind == "linear":
        (k,), _ = _lin([phi], tau)
        if k <= 0:
            raise ParameterError(f"data: a linear fit gives k = {k:.4g} <= 0", "tau", k)
        one = np.eye(1)
        return Family(kind, ("k",), one, np.array([k]), np.array([0.0]), np.array([np.inf]),
                      {"phi_max": phi_max})
    if kind == "quasi_antagonistic":
        lo, hi = _sigma_range(kind, sigma)
        best = None
        for b in _exp_grid(amax + float(np.max(np.abs(sigma)))):
            g = 2.0 * np.exp(-b * sigma) * np.sinh(b * phi)
            (a,), sse = _lin([g], tau)
            if a > 0 and (best is None or sse < best[0]):
                best = (sse, a, b)
        if best is None:
            raise ParameterError("data: no QA law with a > 0 fits (torque sign?)", "tau")
        _, a, b = best
        return Family(kind, ("a", "b"), np.eye(2), np.array([a, b]), np.zeros(2),
                      np.full(2, np.inf),
                      {"sigma_min": lo, "sigma_max": hi, "phi_max": phi_max})
    if kind in ("sinh_antagonistic", "bavs"):
        if np.any(sigma < 0):
            raise ParameterError(
                f"data: sigma = {sigma.min():.4g} < 0: the {kind} co-contraction must be >= 0",
                "sigma", float(sigma.min()), 0.0,
            )
        smax = max(float(sigma.max()), 1e-9)
        limit = PHI_MARGIN * float(np.max(np.abs(phi) + sigma))
        limit = max(limit, smax * PHI_MARGIN)
        ranges = {"sigma_max": smax, "deflection_limit": limit}
        best = None
        for e in _exp_grid(limit):
            if kind == "sinh_antagonistic":
                (k,), sse = _lin([2.0 * np.sinh(e * phi) * np.cosh(e * sigma)], tau)
                ok, coef = k > 0, (k, e)
            else:
                s = 2.0 * np.sinh(e * phi)
                (ka, kb), sse = _lin([s * np.exp(-e * sigma), s * np.exp(e * sigma)], tau)
                ka, kb = max(ka, 1e-9 * abs(kb)), max(kb, ka)
                ok, coef = kb > 0, (ka, kb, e)
            if ok and (best is None or sse < best[0]):
                best = (sse, coef)
        if best is None:
            raise ParameterError(f"data: no {kind} law with positive stiffness fits", "tau")
        if kind == "sinh_antagonistic":
            k, e = best[1]
            return Family(kind, ("k", "a"), np.eye(2), np.array([k, e]), np.zeros(2),
                          np.full(2, np.inf), ranges)
        ka, kb, e = best[1]
        # free x = (ka, kb - ka, ke): kb >= ka by the bound on x[1]
        t = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        return Family(kind, ("ka", "kb", "ke"), t, np.array([ka, max(kb - ka, 1e-3 * kb), e]),
                      np.array([1e-12 * kb, 0.0, 0.0]), np.full(3, np.inf), ranges)
    if kind == "cam_roller":
        return _cam_family(phi, sigma, tau, n_knots)
    raise ParameterError(f"element = {kind!r} is unknown: valid are {', '.join(KINDS)}, auto",
                         "element")


def cam_knots(phi: np.ndarray, n_knots: int) -> np.ndarray:
    """Knots 0 < ... < max|phi| at quantiles of |phi| (dense where the data are)."""
    a = np.abs(phi)
    q = np.quantile(a, np.linspace(0.0, 1.0, n_knots)[1:])
    knots = np.unique(np.concatenate([[0.0], q]))
    knots[-1] = a.max()
    if len(knots) < 4:
        knots = np.linspace(0.0, a.max(), 4)
    return knots


def _cam_family(phi, sigma, tau, n_knots) -> Family:
    if np.any(sigma <= 0):
        raise ParameterError(
            f"data: sigma = {sigma.min():.4g}: the cam-roller preload must be > 0 (m)",
            "sigma", float(sigma.min()), 0.0,
        )
    lo, hi = _sigma_range("cam_roller", sigma)
    knots = cam_knots(phi, n_knots)
    # start: f = c phi^2, tau = 2kc sigma phi + 2kc^2 phi^3 (linear in alpha, beta)
    (alpha, beta), _ = _lin([sigma * phi, phi**3], tau)
    if alpha <= 0 or beta <= 0:
        raise ParameterError("data: the torque does not grow with the preload and the "
                             "deflection as a cam roller's does", "tau")
    c = beta / alpha
    k = alpha / (2.0 * c)
    f0 = c * knots[1:] ** 2
    n = len(f0)
    # free x = (k, increments d_i >= 0), f_j = sum_{i <= j} d_i
    t = np.zeros((n + 1, n + 1))
    t[0, 0] = 1.0
    t[1:, 1:] = np.tril(np.ones((n, n)))
    x0 = np.concatenate([[k], np.diff(np.concatenate([[0.0], f0]))])
    names = ("k", *[f"f{i}" for i in range(1, n + 1)])
    ranges = {"sigma_min": lo, "sigma_max": hi, "phi_max": float(knots[-1])}
    return Family("cam_roller", names, t, x0, np.zeros(n + 1), np.full(n + 1, np.inf), ranges,
                  knots=knots)
