"""The element laws of ``crates/varistiff-core/src/elastic/`` as CasADi expressions.

The optimal control problem differentiates the dynamics by CasADi's algorithmic
differentiation through these expressions; ``tests/test_optimal_throw.py`` checks them
against the core's own evaluation (torque, stiffness and dtau/dsigma to 1e-10) for every
kind supported here. Each law is the one documented in the core's module of that kind.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff.errors import ParameterError
from varistiff.optimal import require_casadi

#: Element kinds (and cam profiles) with a CasADi expression.
SUPPORTED = ("quasi_antagonistic", "linear", "sinh_antagonistic", "bavs", "cam_roller")
SUPPORTED_PROFILES = ("circular_groove", "polynomial", "spline")


def _casadi():
    return require_casadi()


def _spline_lift(ca: Any, element: Any, phi: Any) -> Any:
    """The even cubic spline of spline.rs from the core's own pieces (knots x_i, values
    y_i, knot curvatures m_i), at x = |phi|: on [x_i, x_{i+1}] (the last piece beyond the
    last knot, as the core's) in powers of t = x - x_i, f = y_i + s_i t + m_i t^2 / 2 +
    (m_{i+1} - m_i) t^3 / (6 h_i), s_i = (y_{i+1} - y_i) / h_i - h_i (2 m_i + m_{i+1}) / 6,
    the same cubic as the core's form in a = (x_{i+1} - x) / h, b = (x - x_i) / h. The
    piece's coefficients are selected by ``pw_const`` (steps in x, derivative 0), so the
    graph holds one cubic. |phi| is a branch, not ``fabs``: its derivative is +-1
    everywhere, so AD gives f''(0) = m_0 at phi = 0, where ``fabs``'s zero derivative would
    drop it from k_phi."""
    x_k, y, m = (np.asarray(v, dtype=float) for v in element.cam_spline())
    h = np.diff(x_k)
    c = [y[:-1], (y[1:] - y[:-1]) / h - h * (2.0 * m[:-1] + m[1:]) / 6.0, m[:-1] / 2.0,
         (m[1:] - m[:-1]) / (6.0 * h)]
    x = ca.if_else(phi >= 0, phi, -phi)
    breaks = ca.DM(x_k[1:-1])
    x0, c0, c1, c2, c3 = (ca.pw_const(x, breaks, ca.DM(v)) for v in (x_k[:-1], *c))
    t = x - x0
    return c0 + t * (c1 + t * (c2 + t * c3))


def _lift(ca: Any, p: dict[str, Any], phi: Any) -> Any:
    """Cam lift f(phi) (m) of cam_profile.rs (the analytic profiles)."""
    if p["profile"] == "circular_groove":
        rho, r = p["rho"], p["radius"]
        return rho - ca.sqrt(rho * rho - (r * phi) ** 2)
    c = p["coeffs"]
    p2 = phi * phi
    return p2 * (c[0] + p2 * (c[1] + p2 * (c[2] + p2 * c[3])))


def check_supported(element: Any) -> None:
    """A :class:`ParameterError` unless ``element`` has a CasADi expression here."""
    p = element.params()
    if p["kind"] not in SUPPORTED:
        raise ParameterError(
            f"element kind {p['kind']!r} has no CasADi expression: valid are "
            f"{', '.join(SUPPORTED)}",
            "element",
        )
    if p["kind"] == "cam_roller" and p["profile"] not in SUPPORTED_PROFILES:
        raise ParameterError(
            f"cam profile {p['profile']!r} has no CasADi expression yet: valid are "
            f"{', '.join(SUPPORTED_PROFILES)}",
            "profile",
        )


def torque_expr(element: Any, phi: Any, sigma: Any) -> tuple[Any, Any]:
    """``(tau, j_r)``: the joint torque tau(phi, sigma) (N m) and the roller transmission
    j_r(phi) = df/dphi (m/rad, 0 without a modelled roller) as CasADi expressions of the
    symbols ``phi`` and ``sigma``."""
    ca = _casadi()
    p = element.params()
    kind = p["kind"]
    if kind == "quasi_antagonistic":
        a, b = p["a"], p["b"]
        return 2.0 * a * ca.exp(-b * sigma) * ca.sinh(b * phi), 0.0 * phi
    if kind == "linear":
        return p["k"] * phi, 0.0 * phi
    if kind == "sinh_antagonistic":
        k, a = p["k"], p["a"]
        return 2.0 * k * ca.sinh(a * phi) * ca.cosh(a * sigma), 0.0 * phi
    if kind == "bavs":
        ka, kb, ke = p["ka"], p["kb"], p["ke"]
        c = kb * ca.exp(ke * sigma) + ka * ca.exp(-ke * sigma)
        return 2.0 * c * ca.sinh(ke * phi), 0.0 * phi
    if kind == "cam_roller":
        if p["profile"] not in SUPPORTED_PROFILES:
            raise ParameterError(
                f"cam profile {p['profile']!r} has no CasADi expression yet: valid are "
                f"{', '.join(SUPPORTED_PROFILES)}",
                "profile",
            )
        f = _spline_lift(ca, element, phi) if p["profile"] == "spline" else _lift(ca, p, phi)
        df = ca.jacobian(f, phi)
        return p["k"] * (sigma + f) * df, df
    raise ParameterError(
        f"element kind {kind!r} has no CasADi expression: valid are {', '.join(SUPPORTED)}",
        "element",
    )


def phi_max_expr(element: Any, sigma: Any) -> Any:
    """The deflection limit phi_max(sigma) (rad): constant, or ``limit - sigma`` for the
    two-motor elements (sigma >= 0 on their range)."""
    p = element.params()
    if p["kind"] in ("sinh_antagonistic", "bavs"):
        return p["deflection_limit"] - sigma
    return element.phi_max + 0.0 * sigma


def spring_function(element: Any) -> Any:
    """A CasADi Function ``(phi, sigma) -> (tau, k_phi, dtau_dsigma, j_r, dj_r_dphi)``
    with k_phi, dtau/dsigma and dj_r/dphi by algorithmic differentiation of the law."""
    ca = _casadi()
    phi, sigma = ca.SX.sym("phi"), ca.SX.sym("sigma")
    tau, j_r = torque_expr(element, phi, sigma)
    return ca.Function(
        "spring",
        [phi, sigma],
        [tau, ca.jacobian(tau, phi), ca.jacobian(tau, sigma), j_r, ca.jacobian(j_r, phi)],
        ["phi", "sigma"],
        ["tau", "k_phi", "dtau_dsigma", "j_r", "dj_r_dphi"],
    )
