"""Simulated loading/unloading loops (a Fig. 15-type test bench) for friction studies.

The link rests against a stiff, critically damped wall (a torque sensor on a fixed link);
the motor is moved slowly and sinusoidally so that the deflection sweeps
phi_c +- A, phi_c = phi_limit / 2, A = 0.35 phi_limit. The wall measures the torque
transmitted through the compliance mechanism, tau(phi) + d_phi dphi + tau_f tanh(dphi/v_s)
(quasi-static), as in crates/varistiff-core/tests/sim_friction_hysteresis.rs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from varistiff.model.scenario import Dissipation, InitialState
from varistiff.sim.joint import simulate


@dataclass(frozen=True)
class _Wall:
    q_wall: float
    stiffness: float
    damping: float
    blend: float
    side: float = 1.0

    def to_dict(self):
        return {"kind": "wall", "q_wall": self.q_wall, "stiffness": self.stiffness,
                "damping": self.damping, "blend": self.blend, "side": self.side}


def loop_rate(joint, sigma: float) -> float:
    """Angular frequency of the sweep: 2 % of the motor-against-spring frequency at its
    softest point (slow enough to be quasi-static)."""
    el = joint.element
    m = el.phi_limit(sigma)
    k_lo = float(el.stiffness(0.15 * m, sigma))
    return 0.02 * float(np.sqrt(k_lo / joint.J_theta))


def simulate_loops(
    joint,
    sigmas,
    tau_f_phi: float = 0.0,
    d_phi: float = 0.0,
    v_s: float | None = None,
    cycles: float = 2.0,
    noise: float = 0.0,
    seed: int = 0,
    every: int = 10,
    positions: bool = False,
) -> pd.DataFrame:
    """Columns phi, sigma, tau (transmitted, wall-measured; plus Gaussian ``noise`` N m),
    dphi of slow deflection loops at each sigma, after the first half cycle; with
    ``positions`` also theta, q (rad), the element torque tau_el = tau(phi) and the
    noise-free transmitted torque tau_true (N m).
    v_s: Coulomb smoothing velocity (rad/s; default 2 % of the peak deflection rate)."""
    rng = np.random.default_rng(seed)
    el = joint.element
    frames = []
    for sigma in np.atleast_1d(sigmas):
        sigma = float(sigma)
        m = el.phi_limit(sigma)
        phi_c, amp = 0.5 * m, 0.35 * m
        tau_lo = float(el.torque(phi_c - amp, sigma))
        k_max = float(max(el.stiffness(phi_c + amp, sigma), el.stiffness(0.0, sigma)))
        w = loop_rate(joint, sigma)
        vs = 0.02 * amp * w if v_s is None else v_s
        k_w = 50.0 * k_max
        wall = _Wall(0.0, k_w, 2.0 * np.sqrt(k_w * joint.J_q), 0.1 * max(tau_lo, 1e-9) / k_w)
        kp = 10.0 * k_max
        kd = 2.0 * np.sqrt(kp * joint.J_theta)

        def ctrl(meas, _ref, sigma=sigma, phi_c=phi_c, amp=amp, w=w, kp=kp, kd=kd):
            s, c = np.sin(w * meas["t"]), np.cos(w * meas["t"])
            phi_d = phi_c - amp * c
            theta_d = meas["q"] + phi_d
            ff = float(el.torque(phi_d, sigma))
            return (ff + kp * (theta_d - meas["theta"]) + kd * (amp * w * s - meas["dtheta"]),
                    sigma)

        period = 2 * np.pi / w
        q0 = tau_lo / k_w
        res = simulate(
            joint, ctrl, sigma=sigma, disturbance=wall, duration=cycles * period,
            initial=InitialState(theta=q0 + phi_c - amp, q=q0, sigma=sigma),
            model="full", dissipation=Dissipation(d_phi=d_phi, tau_f_phi=tau_f_phi, v_s=vs),
            log_every=every,
        )
        keep = res["t"] >= 0.5 * period
        tau = -res["tau_ext"][keep]
        frame = pd.DataFrame({
            "phi": res["phi"][keep],
            "sigma": sigma,
            "tau": tau + noise * rng.standard_normal(tau.size),
            "dphi": (res["dtheta"] - res["dq"])[keep],
        })
        if positions:
            frame["theta"] = res["theta"][keep]
            frame["q"] = res["q"][keep]
            frame["tau_el"] = res["tau"][keep]
            frame["tau_true"] = tau
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
