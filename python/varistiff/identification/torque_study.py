"""Studies of the torque from deflection (docs/identify.md, "Torque from deflection"):
a bench run identifies the element and friction, then tau_hat from quantised encoders
(:mod:`.torque_estimate`) is compared with the transmitted torque, or drives the
controller (12) in closed loop."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from varistiff.model.joints import joint as get_joint
from varistiff.model.scenario import Dissipation, SensorNoise, Step
from varistiff.sim.joint import ControllerSpec, simulate

from .fit import identify
from .loops import loop_rate, simulate_loops
from .torque_estimate import estimate_errors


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
    j = get_joint(joint) if isinstance(joint, str) else joint
    el = j.element
    sig = [el.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
    m = min(el.phi_limit(s) for s in sig)
    peak = float(el.torque(0.85 * el.phi_limit(sig[1]), sig[1]))
    v_s = 0.02 * 0.35 * m * min(loop_rate(j, s) for s in sig)
    rows = []
    for frac in frictions:
        tau_f = frac * peak
        bench = simulate_loops(
            j, sig, tau_f_phi=tau_f, v_s=v_s, noise=sensor_noise * peak, seed=seed
        )
        fit = identify(bench, element=el.kind, v_s=v_s, n_knots=n_knots)
        run = simulate_loops(j, [sig[1]], tau_f_phi=tau_f, v_s=v_s, positions=True)
        for bits in encoder_bits:
            step = 2.0 * np.pi / 2**bits
            e = estimate_errors(
                fit.element,
                run,
                step,
                encoder_noise,
                sensor_noise * peak,
                seed,
                friction=fit.friction,
            )
            rows.append(
                {
                    "tau_f_fraction": frac,
                    "tau_f": tau_f,
                    "tau_f_identified": fit.friction["tau_f_phi"],
                    "encoder_bits": bits,
                    **e,
                }
            )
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
                reference=ref,
                duration=duration,
                sigma=sigma,
                noise=SensorNoise(theta_quant=quant, q_quant=quant) if quant else None,
                dissipation=Dissipation(tau_f_phi=frac * peak) if frac else None,
            )
            a = simulate(truth, **kw)
            b = simulate(truth, controller_joint=identified, **kw)
            rows.append(
                {
                    "tau_f_fraction": frac,
                    "encoder_bits": bits,
                    "rms_true_model": float(np.sqrt(np.mean((a.q - a.q_d) ** 2))),
                    "final_true_model": float(abs(a.q[-1] - a.q_d[-1])),
                    "rms_identified": float(np.sqrt(np.mean((b.q - b.q_d) ** 2))),
                    "final_identified": float(abs(b.q[-1] - b.q_d[-1])),
                    "max_q_difference": float(np.max(np.abs(a.q - b.q))),
                }
            )
    return pd.DataFrame(rows)
