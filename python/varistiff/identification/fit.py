"""``identify``: nonlinear least squares of an element (and compliance friction) to data.

Model of a measured torque (the torque transmitted through the compliance mechanism):

    tau_meas = tau(phi, sigma) + d_phi dphi + tau_f tanh(dphi / v_s)

with ``tau`` the element's law evaluated by the core and the friction terms those of the
simulator (``crates/varistiff-core/src/dynamics/dissipation.rs``). The friction terms are
fitted only when the data carry a deflection rate (column ``dphi``, or ``t``).
Standard errors and correlations come from the Gauss-Newton covariance
``s^2 (J^T J)^{-1}`` at the optimum, ``s^2 = SSR / (n - p)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from varistiff.errors import ConvergenceError, ParameterError, VaristiffError

from .data import deflection_rate, read_table
from .models import KINDS, NEEDS_SEVERAL_SIGMA, Family, family
from .result import IdentifyResult

DEFAULT_V_S = 1e-3
MIN_POINTS_PER_PARAMETER = 5
CAM_KNOT_CHOICES = (4, 5, 6, 8, 10, 12)


def identify(
    data: Any,
    element: str = "auto",
    *,
    v_s: float = DEFAULT_V_S,
    friction: bool | None = None,
    n_knots: int | None = None,
) -> IdentifyResult:
    """Identifies an elastic element (and compliance friction) from measurements.

    data: a CSV path, DataFrame or dict with columns ``phi`` (rad), ``sigma`` (the
    element's adjuster unit), ``tau`` (N m), optionally ``dphi`` (rad/s) or ``t`` (s).
    element: one of ``KINDS`` or ``"auto"`` (the kind with the smallest BIC).
    v_s: the smoothing velocity of the Coulomb term (rad/s, > 0; the simulator's default).
    friction: fit tau_f and d_phi (default: when a deflection rate is given).
    n_knots: cam-roller spline knots including phi = 0 (>= 4; default: chosen by BIC).
    """
    df = read_table(data)
    if len(df) < MIN_POINTS_PER_PARAMETER:
        raise ParameterError(
            f"data: {len(df)} points are too few: at least {MIN_POINTS_PER_PARAMETER} per "
            "parameter are needed",
            "points", float(len(df)), float(MIN_POINTS_PER_PARAMETER),
        )
    if not (isinstance(v_s, (int, float)) and np.isfinite(v_s) and v_s > 0):
        raise ParameterError(f"v_s = {v_s} must be a finite number > 0 (rad/s)", "v_s", v_s, 0.0)
    rate = deflection_rate(df)
    if friction is None:
        friction = rate is not None
    if friction and rate is None:
        raise ParameterError("friction needs a deflection rate: add a column dphi or t", "dphi")
    if element == "auto":
        return _auto(df, rate if friction else None, v_s, n_knots)
    if element not in KINDS:
        raise ParameterError(
            f"element = {element!r} is unknown: valid are {', '.join(KINDS)}, auto", "element"
        )
    return _fit_kind(df, element, rate if friction else None, v_s, n_knots)


def _check_points(kind: str, n: int, p: int, sigma: np.ndarray) -> None:
    need = MIN_POINTS_PER_PARAMETER * p
    if n < need:
        raise ParameterError(
            f"data: {n} points are too few for {kind} with {p} parameters: "
            f"at least {need} are needed",
            "points", float(n), float(need),
        )
    if kind in NEEDS_SEVERAL_SIGMA and np.unique(sigma).size < 2:
        raise ParameterError(
            f"data: a single sigma = {sigma[0]:.6g}: {kind} needs measurements at two or "
            "more sigma values (its parameters cannot be separated at one preset)",
            "sigma", float(sigma[0]),
        )


def _fit_kind(df: pd.DataFrame, kind: str, rate, v_s: float, n_knots: int | None):
    if kind == "cam_roller" and n_knots is None:
        fits = []
        for nk in CAM_KNOT_CHOICES:
            if MIN_POINTS_PER_PARAMETER * (nk + 2) > len(df):
                break
            try:
                fits.append(_fit(df, kind, rate, v_s, nk))
            except ConvergenceError:
                continue
        if not fits:
            return _fit(df, kind, rate, v_s, CAM_KNOT_CHOICES[0])
        best = min(fits, key=lambda r: r.bic)
        best.notes.append(
            "cam knots chosen by BIC among "
            + ", ".join(f"{len(r.knots)}: {r.bic:.1f}" for r in fits)
        )
        return best
    return _fit(df, kind, rate, v_s, n_knots or 8)


def _fit(df: pd.DataFrame, kind: str, rate, v_s: float, n_knots: int) -> IdentifyResult:
    phi, sigma, tau = (df[c].to_numpy() for c in ("phi", "sigma", "tau"))
    if kind == "cam_roller" and n_knots < 4:
        raise ParameterError(f"n_knots = {n_knots} must be >= 4", "n_knots", n_knots, 4.0)
    fam = family(kind, phi, sigma, tau, n_knots)
    m = len(fam.x0)
    p = m + (2 if rate is not None else 0)
    _check_points(kind, len(phi), p, sigma)
    s_eval = fam.sigma_eval(sigma)
    tau_range = float(np.ptp(tau)) or 1.0
    x0, lo, hi = fam.x0, fam.lower, fam.upper
    if rate is not None:
        x0 = np.concatenate([x0, [1e-3 * tau_range, 1e-6 * tau_range]])
        lo = np.concatenate([lo, [0.0, 0.0]])
        hi = np.concatenate([hi, [np.inf, np.inf]])
    penalty = np.full(len(phi), 1e3 * tau_range)

    def model(x: np.ndarray) -> np.ndarray:
        el = fam.build(x[:m])
        out = el.torque(phi, s_eval)
        if rate is not None:
            out = out + x[m] * np.tanh(rate / v_s) + x[m + 1] * rate
        return out

    def resid(x: np.ndarray) -> np.ndarray:
        try:
            r = model(x) - tau
        except VaristiffError:
            return penalty
        return r if np.all(np.isfinite(r)) else penalty

    if np.all(resid(x0) == penalty):
        raise ConvergenceError(f"{kind}: the start of the fit is not a valid element", kind)
    sol = least_squares(resid, x0, bounds=(lo, hi), x_scale="jac", method="trf",
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200 * (p + 1))
    r = resid(sol.x)
    if np.all(r == penalty):
        raise ConvergenceError(f"{kind}: the fit left the element's valid domain", kind)
    return _result(df, kind, fam, sol, r, rate, v_s, m)


def _result(df, kind, fam: Family, sol, r, rate, v_s, m) -> IdentifyResult:
    n, p = len(r), len(sol.x)
    ssr = float(r @ r)
    t = fam.T
    if rate is not None:
        t = np.block([[t, np.zeros((t.shape[0], 2))], [np.zeros((2, t.shape[1])), np.eye(2)]])
    names = list(fam.names) + (["tau_f_phi", "d_phi"] if rate is not None else [])
    values = t @ sol.x
    dof = max(n - p, 1)
    # column-scaled (the parameters span many decades: k ~ 1e5 N/m, f ~ 1e-4 m), so that
    # the pseudo-inverse does not discard well-determined directions
    jac = np.asarray(sol.jac)
    d = np.linalg.norm(jac, axis=0)
    d = np.where(d > 0, d, 1.0)
    js = jac / d
    cov_x = ssr / dof * (np.linalg.pinv(js.T @ js) / np.outer(d, d))
    cov = t @ cov_x @ t.T
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    np.fill_diagonal(corr, 1.0)
    rss_n = max(ssr / n, 1e-300)
    friction = None
    if rate is not None:
        friction = {
            "tau_f_phi": float(values[m]),
            "d_phi": float(values[m + 1]),
            "v_s": v_s,
        }
    return IdentifyResult(
        kind=kind,
        element=fam.build(sol.x[:m]),
        params=dict(zip(names, map(float, values), strict=True)),
        stderr=dict(zip(names, map(float, se), strict=True)),
        correlation=pd.DataFrame(corr, index=names, columns=names),
        residuals=r,
        rmse=float(np.sqrt(ssr / n)),
        aic=float(n * np.log(rss_n) + 2 * p),
        bic=float(n * np.log(rss_n) + p * np.log(n)),
        n_params=p,
        data=df,
        friction=friction,
        knots=None if fam.knots is None else np.asarray(fam.knots),
        ranges=dict(fam.ranges),
    )


def _auto(df, rate, v_s, n_knots) -> IdentifyResult:
    fits, skipped = [], []
    for kind in KINDS:
        try:
            fits.append(_fit_kind(df, kind, rate, v_s, n_knots))
        except VaristiffError as exc:
            skipped.append(f"{kind}: {exc}")
    if not fits:
        raise ParameterError("element = auto: no kind fits the data (" + "; ".join(skipped)
                             + ")", "element")
    fits.sort(key=lambda f: f.bic)
    best = fits[0]
    best.selection = pd.DataFrame(
        {
            "kind": [f.kind for f in fits],
            "n_params": [f.n_params for f in fits],
            "rmse": [f.rmse for f in fits],
            "aic": [f.aic for f in fits],
            "bic": [f.bic for f in fits],
        }
    )
    why = f"auto: {best.kind} has the smallest BIC ({best.bic:.1f}"
    if len(fits) > 1:
        nxt = fits[1]
        why += f"; next {nxt.kind} at {nxt.bic:.1f}, delta {nxt.bic - best.bic:.1f}"
    why += "); BIC = n ln(SSR/n) + p ln n penalises parameters"
    best.notes.append(why)
    best.notes.extend(f"auto skipped {s}" for s in skipped)
    return best
