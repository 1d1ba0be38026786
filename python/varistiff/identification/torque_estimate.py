"""Torque from deflection: tau_hat = tau(phi_measured, sigma) with an identified element,
and its error against a torque sensor (docs/identify.md, "Torque from deflection"); the
studies that identify a joint and run these estimates are :mod:`.torque_study`.

The built-in controller (12) already takes its torque this way (``state_feedback.rs``:
``tau_hat = el.eval(theta - q, sigma).tau`` with its own joint model), so an identified
joint replaces the torque sensor by passing it as ``simulate(..., controller_joint=J)``.

Error model of the estimate against the transmitted torque tau(phi) + tau_fric:

    tau_hat - tau_true = k_phi e_phi - tau_f tanh(dphi / v_s) - d_phi dphi

with e_phi the deflection measurement error: two encoders (theta, q) of resolution Delta
quantise independently, var(e_phi) = 2 Delta^2 / 12, plus 2 sigma_n^2 of white noise.
The friction part is the dead zone: up to +-tau_f on every reversal, at any resolution.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff.model.elements import ElasticElement


def tau_hat(element: ElasticElement, phi: Any, sigma: Any) -> np.ndarray:
    """The torque estimate from a measured deflection (N m), clamped like the controller's:
    sigma to the element's range, phi to +-phi_limit(sigma)."""
    p, s = np.broadcast_arrays(np.asarray(phi, float), np.asarray(sigma, float))
    lo, hi = element.sigma_range
    s = np.clip(s, lo, hi)
    lim = np.array([element.phi_limit(x) for x in s.ravel()]).reshape(s.shape)
    return element.torque(np.clip(p, -lim, lim), s)


def quantise(x: np.ndarray, step: float) -> np.ndarray:
    """An encoder reading of resolution ``step`` (rad; 0: exact)."""
    return x if step <= 0 else step * np.round(x / step)


def deflection_error_std(step: float, noise_std: float) -> float:
    """Predicted std of the measured deflection (rad): two encoders of resolution ``step``
    with independent rounding errors, each with white noise ``noise_std``."""
    return float(np.sqrt(2.0 * step**2 / 12.0 + 2.0 * noise_std**2))


def estimate_errors(
    element: ElasticElement,
    loops,
    encoder_step: float = 0.0,
    encoder_noise: float = 0.0,
    sensor_noise: float = 0.0,
    seed: int = 0,
    friction: dict[str, float] | None = None,
) -> dict[str, float]:
    """Errors (N m) of tau_hat and of a torque sensor (tau_true + white ``sensor_noise``)
    against the transmitted torque, on loops from ``simulate_loops(..., positions=True)``;
    and the prediction of the error model above. With an identified ``friction``
    (tau_f_phi, d_phi, v_s) also the error of tau_hat plus that friction model evaluated
    at the deflection rate of the loops ("compensated")."""
    rng = np.random.default_rng(seed)
    th = loops["theta"].to_numpy() + encoder_noise * rng.standard_normal(len(loops))
    q = loops["q"].to_numpy() + encoder_noise * rng.standard_normal(len(loops))
    phi_m = quantise(th, encoder_step) - quantise(q, encoder_step)
    sig = loops["sigma"].to_numpy()
    est = tau_hat(element, phi_m, sig)
    true = loops["tau_true"].to_numpy()
    err = est - true
    sensor = sensor_noise * rng.standard_normal(len(loops))
    k = element.stiffness(np.clip(loops["phi"].to_numpy(), -element.phi_max, element.phi_max),
                          sig)
    e_phi = deflection_error_std(encoder_step, encoder_noise)
    fric = true - loops["tau_el"].to_numpy()
    predicted = float(np.sqrt(np.mean((k * e_phi) ** 2) + np.mean(fric**2)))
    scale = float(np.max(np.abs(true)))
    out = {}
    if friction is not None:
        dphi = loops["dphi"].to_numpy()
        comp = est + friction["tau_f_phi"] * np.tanh(dphi / friction["v_s"]) + friction[
            "d_phi"] * dphi
        out["compensated_rms"] = float(np.sqrt(np.mean((comp - true) ** 2)))
    return out | {
        "estimate_rms": float(np.sqrt(np.mean(err**2))),
        "estimate_max": float(np.max(np.abs(err))),
        "estimate_rms_percent": 100.0 * float(np.sqrt(np.mean(err**2))) / scale,
        "predicted_rms": predicted,
        "sensor_rms": float(np.sqrt(np.mean(sensor**2))),
        "friction_rms": float(np.sqrt(np.mean(fric**2))),
        "torque_peak": scale,
    }

