"""The paper's design of (12) beside the robust design (the default since issue 14,
docs/control.md Sec. 9) on the paper's nominal scenarios: the settle-then-step of Figs. 12
and 13 at 100 % and 10 % preset, and the hard impact of Fig. 17."""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff.model.joints import joint
from varistiff.model.scenario import Pulse, Step
from varistiff.paper import scenarios as sc
from varistiff.paper.report import Claim
from varistiff.results import metrics
from varistiff.results.plots import _mpl, style_axes
from varistiff.sim.joint import ControllerSpec, simulate

DESIGNS = ("paper", "robust")
JOINTS = ("vs_joint", "qa_joint")


def settle_and_step(name: str, preset: float, design: str):
    """Figs. 12-13's scenario under ``design``."""
    j = joint(name)
    return simulate(
        j,
        ControllerSpec(kind="state-feedback", design=design),
        preset=preset,
        reference=Step(0.0, sc.STEP_SIZE, sc.STEP_T0, sc.STEP_DURATION),
        duration=sc.DURATION,
        initial=sc._initial(j, preset),
        model=sc.MODEL,
    )


def impact(design: str):
    """Fig. 17's scenario (QA-Joint, 100 % preset) under ``design``."""
    return simulate(
        "qa_joint",
        ControllerSpec(kind="state-feedback", design=design),
        preset=1.0,
        disturbance=Pulse(amplitude=40.0, t0=0.5, width=0.01),
        duration=4.0,
        model=sc.MODEL,
    )


def compare() -> sc.Outcome:
    """Both designs on the nominal scenarios: metrics, one figure, and the claims that the
    robust design is no worse than the paper's (settling, overshoot, residual, impact)."""
    out = sc.Outcome("designs")
    plt = _mpl()
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.6))
    m: dict[str, Any] = {}
    for col, name in enumerate(JOINTS):
        for preset in sc.PRESETS:
            key = f"{name} {preset:.0%}"
            m[key] = {}
            for design in DESIGNS:
                r = settle_and_step(name, preset, design)
                sm = sc.step_metrics(r)
                m[key][design] = {
                    k: sm[k] for k in (
                        "settling_time_initial",
                        "settling_time",
                        "overshoot",
                        "residual_rms",
                        "final_error",
                    )
                }
                axes[col].plot(r["t"], r["q"], label=f"{design}, {preset:.0%}")
        axes[col].set_title(f"{name}: settle, then a {sc.STEP_SIZE} rad step")
        axes[col].set_xlabel("time (s)")
        axes[col].set_ylabel("link position (rad)")
    m["qa_joint impact"] = {}
    for design in DESIGNS:
        r = impact(design)
        m["qa_joint impact"][design] = {"energy_decay_time": metrics.energy_decay_time(r, 0.51)}
        axes[2].plot(r["t"], r["E_kin"] + r["E_pot"], label=design)
    axes[2].set_title("qa_joint: hard impact (Fig. 17)")
    axes[2].set_xlabel("time (s)")
    axes[2].set_ylabel("mechanical energy (J)")
    style_axes(axes)
    fig.tight_layout()
    out.figures["designs_paper_vs_robust"] = fig
    out.metrics = m
    steps = [v for k, v in m.items() if not k.endswith("impact")]

    def no_worse(metric: str, slack: float) -> bool:
        return all(v["robust"][metric] <= v["paper"][metric] + slack for v in steps)

    ts = ", ".join(
        f"{k}: {v['robust']['settling_time_initial']:.2f} s vs "
        f"{v['paper']['settling_time_initial']:.2f} s"
        for k, v in m.items()
        if not k.endswith("impact")
    )
    out.claims.append(
        Claim(
            "designs",
            "the robust design settles no slower than the paper's at 100 % and 10 % preset",
            f"2 % settling from the initial deflection (robust vs paper): {ts}; after the step "
            "both within the band when the move ends",
            no_worse("settling_time_initial", 1e-9) and no_worse("settling_time", 1e-9),
        )
    )
    worst_os = max(v["robust"]["overshoot"] for v in steps)
    out.claims.append(
        Claim(
            "designs",
            "the robust design keeps the paper's damping: overshoot below 10 %, no residual "
            "oscillation",
            f"largest overshoot {worst_os:.1%}; residual RMS at most "
            f"{max(v['robust']['residual_rms'] for v in steps):.1e} rad "
            f"(margin: < 1e-3 of the step)",
            worst_os < 0.10
            and all(v["robust"]["residual_rms"] < 1e-3 * sc.STEP_SIZE for v in steps),
        )
    )
    ed = m["qa_joint impact"]
    out.claims.append(
        Claim(
            "designs",
            "the robust design dissipates the impact energy no slower than the paper's",
            f"time to 5 % of peak energy: {ed['robust']['energy_decay_time']:.2f} s (robust) vs "
            f"{ed['paper']['energy_decay_time']:.2f} s (paper)",
            bool(
                np.isfinite(ed["robust"]["energy_decay_time"])
                and ed["robust"]["energy_decay_time"] <= ed["paper"]["energy_decay_time"]
            ),
        )
    )
    return out
