"""Torque from deflection: tau_hat = tau(phi_measured, sigma) with an identified element,
and a study of its error against a torque sensor (docs/identify.md, "Torque from
deflection").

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

from varistiff.elements import ElasticElement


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


def study(
    joint: Any = "vs_joint",
    frictions: tuple[float, ...] = (0.0, 0.002, 0.01, 0.03),
    encoder_bits: tuple[int, ...] = (14, 17, 20),
    sensor_noise: float = 0.001,
    encoder_noise: float = 0.0,
    n_knots: int = 8,
    seed: int = 0,
):
    """The torque-from-deflection study: for each compliance friction (a fraction of the
    peak torque of the loops) a bench run (loops at three presets measured by a torque
    sensor with white noise ``sensor_noise`` x peak) identifies the element and the
    friction; a second run at the middle preset compares tau_hat from encoders of each
    resolution (bits per turn, on theta and q) with the transmitted torque. Returns a
    DataFrame with one row per (friction, bits)."""
    import pandas as pd

    from varistiff.joints import joint as get_joint

    from .fit import identify
    from .loops import loop_rate, simulate_loops

    j = get_joint(joint) if isinstance(joint, str) else joint
    el = j.element
    sig = [el.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
    m = min(el.phi_limit(s) for s in sig)
    peak = float(el.torque(0.85 * el.phi_limit(sig[1]), sig[1]))
    v_s = 0.02 * 0.35 * m * min(loop_rate(j, s) for s in sig)
    rows = []
    for frac in frictions:
        tau_f = frac * peak
        bench = simulate_loops(j, sig, tau_f_phi=tau_f, v_s=v_s, noise=sensor_noise * peak,
                               seed=seed)
        fit = identify(bench, element=el.kind, v_s=v_s, n_knots=n_knots)
        run = simulate_loops(j, [sig[1]], tau_f_phi=tau_f, v_s=v_s, positions=True)
        for bits in encoder_bits:
            step = 2.0 * np.pi / 2**bits
            e = estimate_errors(fit.element, run, step, encoder_noise, sensor_noise * peak, seed,
                                friction=fit.friction)
            rows.append({
                "tau_f_fraction": frac,
                "tau_f": tau_f,
                "tau_f_identified": fit.friction["tau_f_phi"],
                "encoder_bits": bits,
                **e,
            })
    return pd.DataFrame(rows)


def closed_loop_study(
    truth: Any,
    identified: Any,
    frictions: tuple[float, ...] = (0.0, 0.005, 0.01),
    encoder_bits: tuple[int, ...] = (0, 14, 17),
    preset: float = 0.5,
    step: float = 0.3,
    duration: float = 2.0,
    design: str = "paper",
):
    """The controller (12) (``design``: "paper", the paper's design this Sec. V.B study
    reproduces, or "robust", docs/control.md Sec. 9) on the true plant, with its torque
    from the deflection through
    the true joint model or through the ``identified`` one (``controller_joint``), under
    compliance friction (a fraction of the peak torque at ``preset``) and quantised
    encoders (bits per turn; 0: exact). Returns a DataFrame: tracking RMS and final error
    (rad) with each model and the largest difference of the link trajectories."""
    import pandas as pd

    from varistiff.joints import joint as get_joint
    from varistiff.scenario import Dissipation, SensorNoise, Step
    from varistiff.simulation import ControllerSpec, simulate

    truth = get_joint(truth) if isinstance(truth, str) else truth
    el = truth.element
    sigma = el.sigma_from_fraction(preset)
    peak = float(el.torque(0.85 * el.phi_limit(sigma), sigma))
    ref = Step(0.0, step, 0.2, 0.3)
    rows = []
    for frac in frictions:
        for bits in encoder_bits:
            quant = 0.0 if bits == 0 else 2.0 * np.pi / 2**bits
            kw = dict(
                controller=ControllerSpec(kind="state-feedback", design=design),
                reference=ref, duration=duration, sigma=sigma,
                noise=SensorNoise(theta_quant=quant, q_quant=quant) if quant else None,
                dissipation=Dissipation(tau_f_phi=frac * peak) if frac else None,
            )
            a = simulate(truth, **kw)
            b = simulate(truth, controller_joint=identified, **kw)
            rows.append({
                "tau_f_fraction": frac,
                "encoder_bits": bits,
                "rms_true_model": float(np.sqrt(np.mean((a.q - a.q_d) ** 2))),
                "final_true_model": float(abs(a.q[-1] - a.q_d[-1])),
                "rms_identified": float(np.sqrt(np.mean((b.q - b.q_d) ** 2))),
                "final_identified": float(abs(b.q[-1] - b.q_d[-1])),
                "max_q_difference": float(np.max(np.abs(a.q - b.q))),
            })
    return pd.DataFrame(rows)
