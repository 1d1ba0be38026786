"""Figs. 16 and 17 as the experiments they are: each run on the test bed
(:mod:`varistiff.sim.testbed`, seeded) beside the ideal simulation, the claims checked on both.

Plots: test-bed curves solid, ideal ones dashed, in the same colour per case.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from varistiff.paper import scenarios
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import FIG16_LABEL, FIG16_REFERENCE, Outcome
from varistiff.results.plots import _mpl, finish_stacked
from varistiff.sim.testbed import TestBed

TESTBED_SEED = 0  # the seed of the bench's mismatch draw and sensor noise
#: Fig. 16 "independent of the stiffness": the two presets' link velocities differ by less
#: than this fraction of the plateau velocity at every instant (on the test bed).
INDEPENDENCE_MARGIN = 0.10
REST_WINDOW = 0.5  # s: the last part of a Fig. 16 run, with the link at rest


def bed(seed: int = TESTBED_SEED) -> TestBed:
    """The test bed of the experiments."""
    return TestBed(seed=seed)


def velocity_difference(runs: dict[float, Any]) -> float:
    """max_t |dq(100 %) - dq(10 %)| / plateau velocity over the run."""
    a, b = (runs[p]["dq"] for p in scenarios.FIG16_PRESETS)
    n = min(len(a), len(b))
    return float(np.max(np.abs(a[:n] - b[:n])) / abs(FIG16_REFERENCE.velocity))


def rest_motion(r: Any) -> dict[str, float]:
    """Link motion at rest in the last REST_WINDOW s: peak-to-peak of q (rad), and the
    position error |q - q_d| at the end (rad)."""
    last = r["t"] > r["t"][-1] - REST_WINDOW
    return {
        "rest_link_ptp": float(np.ptp(r["q"][last])),
        "final_position_error": float(abs(np.mean(r["q"][last] - r["q_d"][last]))),
    }


def fig16(seed: int = TESTBED_SEED) -> Outcome:
    """Fig. 16 on the test bed beside the ideal runs."""
    tb = bed(seed)
    ideal = scenarios.fig16_runs()
    test = scenarios.fig16_runs(testbed=tb)
    plt = _mpl()
    fig, axes = plt.subplots(2, 1, figsize=(6.8, 6.4), sharex=True)
    for i, p in enumerate(scenarios.FIG16_PRESETS):
        c = f"C{i}"
        lab = FIG16_LABEL[p]
        axes[0].plot(test[p]["t"], test[p]["dq"], c, lw=1.0, label=f"test bed, {lab}")
        axes[0].plot(ideal[p]["t"], ideal[p]["dq"], c, ls="--", lw=1.0, label=f"ideal, {lab}")
        axes[1].plot(test[p]["t"], test[p]["tau"], c, lw=1.0, label=f"test bed, {lab}")
        axes[1].plot(ideal[p]["t"], ideal[p]["tau"], c, ls="--", lw=1.0, label=f"ideal, {lab}")
    axes[0].plot(ideal[1.0]["t"], np.gradient(ideal[1.0]["q_d"], ideal[1.0]["t"]), "k:",
                 lw=0.8, label="desired velocity")
    finish_stacked(fig, axes, ("link velocity (rad/s)", "spring torque (N m)"),
                   f"vs_joint, rectangular velocity profile: test bed (solid, seed {seed}) "
                   "and ideal (dashed)", "small")
    out = Outcome("fig16")
    out.figures["fig16_vs_joint_velocity"] = fig
    out.metrics = scenarios.fig16_metrics(ideal)
    m = scenarios.fig16_metrics(test)
    for p in scenarios.FIG16_PRESETS:
        m[f"{p:.0%} preset"].update(rest_motion(test[p]))
    desc = test[1.0].params["testbed"]
    m["velocity_difference"] = velocity_difference(test)
    m["velocity_difference_ideal"] = velocity_difference(ideal)
    m["q_resolution"] = desc["q_resolution"]
    m["theta_resolution"] = desc["theta_resolution"]
    m["seed"] = seed
    m["mismatch_factors"] = desc["mismatch_factors"]
    out.metrics["testbed"] = m
    out.claims.append(scenarios.fig16_overshoot_claim(out.metrics))
    out.claims.append(scenarios.fig16_overshoot_claim(m, " (test bed)"))
    out.claims.append(
        Claim(
            "fig16",
            "the velocity response is independent of the stiffness (test bed)",
            f"largest difference of the link velocities at the two presets: "
            f"{m['velocity_difference']:.1%} of the plateau velocity (margin < "
            f"{INDEPENDENCE_MARGIN:.0%}; ideal {m['velocity_difference_ideal']:.1%})",
            m["velocity_difference"] < INDEPENDENCE_MARGIN,
        )
    )
    return out


def fig17(seed: int = TESTBED_SEED) -> Outcome:
    """Fig. 17 on the test bed beside the ideal runs."""
    tb = bed(seed)
    kinds = {"motor PD": "pd", "state feedback": "state-feedback"}
    ideal = {lab: scenarios.impact(k) for lab, k in kinds.items()}
    test = {lab: scenarios.impact(k, testbed=tb) for lab, k in kinds.items()}
    plt = _mpl()
    fig, axes = plt.subplots(3, 1, figsize=(6.8, 7.6), sharex=True)
    for i, lab in enumerate(kinds):
        c = f"C{i}"
        for runs, ls, where in ((test, "-", "test bed"), (ideal, "--", "ideal")):
            r = runs[lab]
            axes[0].plot(r["t"], r["q"], c, ls=ls, lw=1.0, label=f"{where}, {lab}")
            axes[1].plot(r["t"], r["tau"], c, ls=ls, lw=1.0, label=f"{where}, {lab}")
            axes[2].plot(r["t"], r["E_kin"] + r["E_pot"], c, ls=ls, lw=1.0,
                         label=f"{where}, {lab}")
    finish_stacked(fig, axes, scenarios.FIG17_LABELS,
                   f"qa_joint, hard impact (40 N m, 10 ms): test bed (solid, seed {seed}) "
                   "and ideal (dashed)", "small")
    out = Outcome("fig17")
    out.figures["fig17_qa_joint_impact"] = fig
    out.metrics = scenarios.fig17_metrics(ideal)
    m: dict[str, Any] = scenarios.fig17_metrics(test)
    m["seed"] = seed
    m["mismatch_factors"] = test["state feedback"].params["testbed"]["mismatch_factors"]
    out.metrics["testbed"] = m
    out.claims.append(scenarios.fig17_claim(out.metrics))
    out.claims.append(scenarios.fig17_claim(m, " (test bed)"))
    return out
