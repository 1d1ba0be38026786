"""Cam synthesis for the cam-roller spring: the lift f(phi) that gives a wanted
torque-deflection curve at one preload (derivation in docs/elements.md, "Cam synthesis").

With V = k/2 (sigma + f)^2 (paper (3)) and the target's potential
U(phi) = int_0^phi tau*(p) dp, matching V(phi, sigma0) - V(0, sigma0) = U gives

    f(phi) = sqrt(sigma0^2 + 2 U(phi) / k) - sigma0,

and then tau = k (sigma0 + f) f' = dU/dphi = tau* exactly. The lift is laid as a C2 spline
through dense samples of this f; the cam-roller element then evaluates it in the core.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from varistiff.errors import InfeasibleError, ParameterError
from varistiff.model.elements import ElasticElement
from varistiff.model.joints import Joint, joint

from .data import read_table
from .stiffness_design import design_for_stiffness_range

N_KNOTS = 97


@dataclass
class CamDesign:
    """A synthesised cam: the element (preload range [preload, sigma_max]), its lift
    samples and the feasibility margins."""

    element: ElasticElement
    spring_rate: float
    preload: float
    phi: np.ndarray
    lift: np.ndarray
    travel_used: float
    travel: float
    min_convex_radius: float
    roller_radius: float
    cam_radius: float
    target: Any

    def to_dict(self) -> dict[str, Any]:
        """The design as a JSON-able dict (SI units: spring rate N/m, preload m, ...)."""
        return {
            "spring_rate": self.spring_rate,
            "preload": self.preload,
            "sigma_range": list(self.element.sigma_range),
            "phi_max": self.element.phi_max,
            "phi_samples": self.phi.tolist(),
            "f_samples": self.lift.tolist(),
            "travel_used": self.travel_used,
            "travel": self.travel,
            "min_convex_radius": self.min_convex_radius,
            "roller_radius": self.roller_radius,
            "cam_radius": self.cam_radius,
        }

    def joint(self, inertias_from: Any = "vs_joint", name: str = "designed_cam"):
        """A joint with the designed element and the inertias of ``inertias_from``."""
        ref = joint(inertias_from) if isinstance(inertias_from, str) else inertias_from
        i = ref.inertias
        return Joint(self.element, i["J_theta"], i["J_q"], i["J_c"], i["J_r"], i["J_sigma"],
                     i["gear_ratio"], i["tau_theta_max"], name=name)


def _positive(name: str, v: float, unit: str) -> float:
    if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
        raise ParameterError(f"{name} = {v} must be a finite number > 0 ({unit})", name, v, 0.0)
    return float(v)


def _target(target: Any) -> tuple[np.ndarray, np.ndarray]:
    df = read_table(target, required=("phi", "tau"), optional=(), what="target")
    phi, tau = df["phi"].to_numpy(), df["tau"].to_numpy()
    if np.any(phi < 0):
        raise ParameterError(
            "target: phi must be >= 0 (the cam is even: give the curve for phi >= 0)",
            "phi", float(phi.min()), 0.0,
        )
    if np.any(np.diff(phi) <= 0):
        raise ParameterError("target: phi must be strictly increasing", "phi")
    if phi[0] > 0:
        phi, tau = np.concatenate([[0.0], phi]), np.concatenate([[0.0], tau])
    if len(phi) < 4:
        raise ParameterError(
            f"target: {len(phi)} points are too few: at least 4 (with phi = 0) are needed",
            "points", float(len(phi)), 4.0,
        )
    if abs(tau[0]) > 1e-9 * np.max(np.abs(tau)):
        raise ParameterError(f"target: tau(0) = {tau[0]:.4g} must be 0 (a centring spring)",
                             "tau", float(tau[0]))
    if np.any(np.diff(tau) <= 0):
        i = int(np.argmax(np.diff(tau) <= 0)) + 1
        raise ParameterError(
            f"target: tau is not strictly increasing at phi = {phi[i]:.4g} rad: a cam-roller "
            "spring's torque rises with the deflection (k_phi > 0)",
            "tau", float(tau[i]),
        )
    return phi, tau


def design_cam(
    target: Any,
    spring_rate: float,
    preload: float | None = None,
    *,
    travel: float = 0.03,
    cam_radius: float = 0.03,
    roller_radius: float = 0.005,
    n_knots: int = N_KNOTS,
) -> CamDesign:
    """Synthesises the cam lift for a target torque curve at one preload.

    target: CSV path or table with columns ``phi`` (rad, >= 0, increasing) and ``tau``
    (N m, strictly increasing, tau(0) = 0); or one row ``tau, k_min, k_max``: the stiffness
    range (N m/rad) wanted at the nominal torque tau (Fig. 8's question), answered by the
    quadratic cam needing the least travel (``stiffness_design.py``; preload not given).
    spring_rate: k (N/m, > 0). preload: the
    spring compression sigma0 at which the target holds (m, > 0; default: the preload with
    which the design uses half the travel, sigma0 + f(phi_end) = travel / 2). travel: the
    spring's usable compression (m, > 0). cam_radius: radius at which the roller runs on
    the cam (m, > 0); roller_radius (m, >= 0). Raises InfeasibleError naming the violated
    condition: lift within the travel, convex curvature radius above the roller radius.
    """
    k = _positive("spring_rate", spring_rate, "N/m")
    travel = _positive("travel", travel, "m")
    cam_radius = _positive("cam_radius", cam_radius, "m")
    if not (np.isfinite(roller_radius) and roller_radius >= 0):
        raise ParameterError(f"roller_radius = {roller_radius} must be >= 0 (m)",
                             "roller_radius", roller_radius, 0.0)
    if _is_stiffness_target(target):
        return _stiffness_design(target, k, preload, travel, cam_radius, roller_radius)
    phi, tau = _target(target)
    # odd extension: tau is odd in phi, so its spline has tau''(0) = 0 and U is even
    ext = CubicSpline(np.concatenate([-phi[:0:-1], phi]), np.concatenate([-tau[:0:-1], tau]))
    u_spline = ext.antiderivative()
    phi_end = float(phi[-1])
    grid = np.linspace(0.0, phi_end, int(n_knots))
    u = u_spline(grid) - u_spline(0.0)
    u_end = float(u[-1])
    if preload is None:
        half = 0.25 * travel**2 - 2.0 * u_end / k
        if half <= 0:
            raise InfeasibleError(
                f"travel: the target stores U = {u_end:.4g} J, which needs a spring "
                f"compression sqrt(2U/k) = {np.sqrt(2 * u_end / k):.4g} m > travel/2 = "
                f"{travel / 2:.4g} m even without preload (raise the spring rate or travel)",
                "travel", float(np.sqrt(2 * u_end / k)), 0.0, travel / 2,
            )
        preload = float(np.sqrt(half))
    s0 = _positive("preload", preload, "m")
    lift = np.sqrt(s0**2 + 2.0 * np.maximum(u, 0.0) / k) - s0
    lift[0] = 0.0
    if np.any(np.diff(lift) < 0):  # cannot happen for an increasing tau >= 0; kept as a guard
        i = int(np.argmax(np.diff(lift) < 0)) + 1
        raise InfeasibleError(f"lift: f decreases at phi = {grid[i]:.4g} rad (tau < 0 there)",
                              "lift", float(grid[i]))
    used = s0 + float(lift[-1])
    if used >= travel:
        raise InfeasibleError(
            f"travel: preload {s0:.4g} m + lift {lift[-1]:.4g} m = {used:.4g} m exceeds the "
            f"spring travel {travel:.4g} m (lower the preload, raise the spring rate)",
            "travel", used, 0.0, travel,
        )
    try:
        el = ElasticElement.cam_roller_spline(k, grid, lift, s0, travel - float(lift[-1]),
                                              phi_end)
    except ParameterError as exc:
        raise InfeasibleError(f"lift: the cam-roller element rejects the lift ({exc})",
                              "lift") from None
    r_min = _min_convex_radius(el, s0, phi_end, cam_radius)
    if r_min <= roller_radius:
        raise InfeasibleError(
            f"curvature: the roller path's convex radius of curvature falls to {r_min:.4g} m, "
            f"below the roller radius {roller_radius:.4g} m: the cam surface would be "
            "undercut (soften the target's concave part or use a larger cam radius)",
            "curvature", r_min, roller_radius,
        )
    return CamDesign(el, k, s0, grid, lift, used, travel, r_min, float(roller_radius),
                     cam_radius, (phi, tau))


def path_curvature(el: ElasticElement, phi: np.ndarray, cam_radius: float) -> np.ndarray:
    """Curvature (1/m) of the roller-centre path of a cam-roller element's lift.

    The cam surface runs under the roller at radius R: unrolled (planar approximation,
    f << R), the roller centre follows y(x) = f(x / R), so y' = f'/R, y'' = f''/R^2 and
    the curvature is y'' / (1 + y'^2)^{3/2} (> 0: concave, a groove)."""
    lo, _ = el.sigma_range
    ev = el.evaluate(phi, lo)  # f', f'' do not depend on the preload
    y1, y2 = ev["j_r"] / cam_radius, ev["dj_r_dphi"] / cam_radius**2
    return y2 / (1.0 + y1**2) ** 1.5


def _min_convex_radius(el: ElasticElement, s0: float, phi_end: float, cam_radius: float):
    """Smallest radius of curvature of the roller-centre path where it is convex: there the
    cam surface is the path offset by the roller radius towards the centre of curvature,
    which needs 1/|curvature| > roller radius (else the surface is undercut)."""
    kappa = path_curvature(el, np.linspace(0.0, phi_end, 4001), cam_radius)
    convex = kappa < 0
    return float(np.min(1.0 / -kappa[convex])) if convex.any() else float("inf")


def _is_stiffness_target(target: Any) -> bool:
    import pandas as pd

    if isinstance(target, (str, Path)):
        try:
            cols = pd.read_csv(target, nrows=0).columns
        except (OSError, ValueError):
            return False
    else:
        cols = pd.DataFrame(target).columns
    return "k_min" in {str(c).strip() for c in cols}


def _stiffness_design(target, k, preload, travel, cam_radius, roller_radius) -> CamDesign:
    df = read_table(target, required=("tau", "k_min", "k_max"), optional=(), what="target")
    if len(df) != 1:
        raise ParameterError(
            f"target: a stiffness-range target has exactly one row tau, k_min, k_max "
            f"({len(df)} given)", "points", float(len(df)), 1.0, 1.0,
        )
    if preload is not None:
        raise ParameterError(
            "preload: does not apply to a stiffness-range target (the preset range is "
            "part of the design)", "preload", preload,
        )
    row = df.iloc[0]
    el, info = design_for_stiffness_range(float(row["tau"]), float(row["k_min"]),
                                          float(row["k_max"]), k, travel)
    phi = np.linspace(0.0, info["phi_max"], N_KNOTS)
    r_min = _min_convex_radius(el, info["sigma_min"], info["phi_max"], cam_radius)
    if r_min <= roller_radius:  # f'' = 2 c2 > 0: concave path, kept as a guard
        raise InfeasibleError(f"curvature: convex radius {r_min:.4g} m below the roller "
                              f"radius {roller_radius:.4g} m", "curvature", r_min)
    return CamDesign(el, k, info["sigma_min"], phi, info["c2"] * phi**2,
                     info["travel_used"], travel, r_min, float(roller_radius), cam_radius,
                     info)
