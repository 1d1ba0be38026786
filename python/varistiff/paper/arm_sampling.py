"""The arm section's sampling case (beyond the paper): arm7's light wrists (M_77 = 2.4e-4
kg m^2) at the stiffest preset put the paper's designed poles about one radian per 1 kHz
control period. The continuous design's sampled loop is then unstable and the wrist motor
limit-cycles at its torque limit; the sampling-aware design (the sampled eigenvalues placed
at exp(s T) of the same targets, docs/control.md Sec. 8) keeps the damping and rests.
"""

from __future__ import annotations

import numpy as np

from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import _mpl
from varistiff.sim.robot import robot, robot_gains, simulate_robot

#: The move of the case (rad): the point-to-point move of the robot tests, 1 kHz control.
Q1 = [0.3 - 0.5 * i / 6 for i in range(7)]
PRESETS = (0.6, 1.0)
DESIGNS = {"continuous": False, "sampling-aware": True}
CONTROLLERS = ("state-feedback", "modal")
DURATION, WINDOW = 4.0, 1.0


def sampling() -> Outcome:
    """arm7 at 1 kHz, presets 60 % and 100 %: sampled-loop damping at q1 and the wrist
    in the last second of the move, both designs, decentralised and modal."""
    plt = _mpl()
    arm = robot("arm7", joints="vs_joint")
    limit = float(arm.joints[-1].inertias["tau_theta_max"])
    out = Outcome("arm_sampling")
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    for preset in PRESETS:
        for c in CONTROLLERS:
            for label, aware in DESIGNS.items():
                d = robot_gains(arm, Q1, preset, c, sampling_aware=aware)
                r = simulate_robot(arm, c, preset=preset, reference="step", q1=Q1, t0=0.1,
                                   move_duration=0.6, duration=DURATION, sampling_aware=aware)
                last = r["t"] >= DURATION - WINDOW
                out.metrics[f"{preset:.0%} {c} {label}"] = {
                    "min_damping": min(d["damping"]),
                    "min_sampled_damping_1khz": min(d["sampled_damping"]),
                    "wrist_ptp": float(np.ptp(r["q_7"][last])),
                    "wrist_motor_peak": float(np.max(np.abs(r["tau_m_7"][last]))),
                    "completed": float(r.completed),
                }
                if preset == 1.0:
                    ax = axes[CONTROLLERS.index(c)]
                    ax.plot(r["t"], r["tau_m_7"], lw=0.8, label=label)
    for ax, c in zip(axes, CONTROLLERS, strict=True):
        ax.axhline(limit, color="k", ls=":", lw=0.8)
        ax.axhline(-limit, color="k", ls=":", lw=0.8, label="torque limit")
        ax.set_ylabel("wrist motor torque (N m)")
        ax.set_title(f"arm7, preset 100 %, 1 kHz, {c}", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    out.figures["arm_sampling"] = fig
    m = out.metrics
    keys = [(p, c) for p in PRESETS for c in CONTROLLERS]

    def get(p, c, label, key):
        return m[f"{p:.0%} {c} {label}"][key]

    out.claims.append(
        Claim(
            "arm",
            "(beyond the paper) at 1 kHz the continuous design's sampled arm7 loop "
            "(linearised, reduced model) is unstable at stiff presets; the sampling-aware "
            "design keeps its damping",
            "min damping of the sampled loop, continuous / sampling-aware: "
            + ", ".join(
                f"{p:.0%} {c}: {get(p, c, 'continuous', 'min_sampled_damping_1khz'):.2f} / "
                f"{get(p, c, 'sampling-aware', 'min_sampled_damping_1khz'):.2f}"
                for p, c in keys
            )
            + "; margin: continuous < 0 in every case; sampling-aware modal >= 0.7, "
            "decentralised >= 0.95 x its continuous design's continuous damping (the full "
            "model's motor coupling slows the wrist: its 60 % runs rest under both designs, "
            "wrist peak to peak "
            + ", ".join(f"{get(0.6, c, 'continuous', 'wrist_ptp'):.0e}" for c in CONTROLLERS)
            + " rad)",
            all(get(p, c, "continuous", "min_sampled_damping_1khz") < 0.0 for p, c in keys)
            and all(get(p, "modal", "sampling-aware", "min_sampled_damping_1khz") >= 0.7
                    for p in PRESETS)
            and all(
                get(p, "state-feedback", "sampling-aware", "min_sampled_damping_1khz")
                >= 0.95 * get(p, "state-feedback", "continuous", "min_damping")
                for p in PRESETS
            ),
        )
    )
    out.claims.append(
        Claim(
            "arm",
            "(beyond the paper) the sampling-aware design stops arm7's wrist limit cycle at "
            "the stiffest preset and 1 kHz",
            "wrist peak to peak in the last second, continuous / sampling-aware: "
            + ", ".join(
                f"{c}: {get(1.0, c, 'continuous', 'wrist_ptp'):.1e} / "
                f"{get(1.0, c, 'sampling-aware', 'wrist_ptp'):.1e} rad"
                for c in CONTROLLERS
            )
            + f"; wrist motor peak {get(1.0, 'modal', 'continuous', 'wrist_motor_peak'):.0f} / "
            f"{get(1.0, 'modal', 'sampling-aware', 'wrist_motor_peak'):.1e} N m (modal, limit "
            f"{limit:.0f}); margin: sampling-aware below 1e-9 rad, continuous above 1e-5 rad",
            all(get(1.0, c, "sampling-aware", "wrist_ptp") < 1e-9
                and get(1.0, c, "continuous", "wrist_ptp") > 1e-5 for c in CONTROLLERS),
        )
    )
    return out
