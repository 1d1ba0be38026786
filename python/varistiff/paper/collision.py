"""The report's "Safety" section (beyond the paper; docs/safety.md): a collision during a
move detected by the momentum observer from the spring's own torque, and the four
reactions side by side.

The joint (VS-Joint) runs as the one-link robot on the test bench of
:class:`varistiff.TestBed` (its drawn mismatch, friction, quantised noisy encoders, one
control step of delay, the full model as the plant; the controller and the observer keep
the nominal joint), under motor PD, through the collision study's move
(:mod:`varistiff.studies.collision`: 0.6 rad in 1 s from t = 1 s). A smooth 20 ms impact
of :data:`AMPLITUDE` N m hits the link at :data:`IMPACT_T0` s; the threshold is automatic
(a collision-free calibration run).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.model.joints import joint
from varistiff.model.observer import REACTIONS, Observer
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import _mpl
from varistiff.sim.robot import one_link_robot, simulate_robot
from varistiff.sim.testbed import TestBed
from varistiff.studies import collision as CS

JOINT = "vs_joint"
#: The impact (peak N m, start s) and the preset of the runs.
AMPLITUDE, IMPACT_T0, PRESET = 10.0, 1.4, 1.0
#: The detection delay the claim allows (s): the collision study's worst at 10 N m is
#: 11.2 ms (docs/safety.md).
DELAY_BOUND = 0.015


def runs(seed: int = 0) -> dict[str, Any]:
    """The runs of the section on the test bench seeded ``seed`` (an integer in
    [0, 2^32 - 1]): one per reaction (:data:`REACTIONS`), each a RobotResult with the
    observer's columns (r_1, tau_ext_1) and ``params["collision"]``."""
    j = joint(JOINT)
    bed = TestBed(seed=seed)
    with tempfile.TemporaryDirectory(prefix="varistiff-report-collision-") as tmp:
        nominal = one_link_robot(j, Path(tmp) / "nominal.urdf")
        plant = one_link_robot(bed.plant(j), Path(tmp) / "plant.urdf")
        kw = dict(
            model=bed.model,
            dissipation=bed.dissipation(j),
            controller_robot=nominal,
            preset=PRESET,
            q0=[0.0],
            q1=[CS.MOVE],
            t0=CS.MOVE_T0,
            move_duration=CS.MOVE_TIME,
            duration=CS.DURATION,
            noise=bed.noise(j),
            delay_steps=bed.delay_steps,
            impact=(1, AMPLITUDE, CS.WIDTH),
            impact_time=IMPACT_T0,
            observer=Observer(CS.GAIN, "auto"),
        )
        return {r: simulate_robot(plant, CS.CONTROLLER, reaction=r, **kw) for r in REACTIONS}


def plot(results: dict[str, Any], impact_time: float):
    """The section's figure: left, the residual r and the applied torque tau_ext of the
    first run (``results``' first reaction) around the impact, with the threshold and the
    detection; middle and right, the spring torque and the link position (and its planned
    path, dashed) under each reaction."""
    plt = _mpl()
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.8))
    first = next(iter(results.values()))
    c = first.params["collision"]
    t = np.asarray(first["t"])
    win = (t >= impact_time - 0.05) & (t <= impact_time + 0.15)
    ax = axes[0]
    ax.plot(t[win], np.asarray(first["tau_ext_1"])[win], "k-", lw=1.2, label="tau_ext (applied)")
    ax.plot(t[win], np.asarray(first["r_1"])[win], "C0-", lw=1.2, label="r (observer)")
    thr = c["threshold"][0]
    for s in (-1.0, 1.0):
        ax.axhline(s * thr, color="C3", ls=":", lw=1.0)
    if c["detected"]:
        ax.axvline(c["t_detect"], color="C3", lw=1.0, label=f"detected, +{1e3 * c['delay']:.1f} ms")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("torque (N m)")
    ax.set_title(f"detection (threshold {thr:.2f} N m, dotted)", fontsize="small")
    ax.legend(fontsize="x-small")
    t_from = c["t_detect"] - 0.1 if c["detected"] else impact_time - 0.1
    for k, (name, r) in enumerate(results.items()):
        tt = np.asarray(r["t"])
        keep = tt >= t_from
        axes[1].plot(tt[keep], np.asarray(r["tau_1"])[keep], f"C{k}-", lw=1.0, label=name)
        axes[2].plot(tt[keep], np.asarray(r["q_1"])[keep], f"C{k}-", lw=1.0, label=name)
    tt = np.asarray(first["t"])
    keep = tt >= t_from
    axes[2].plot(tt[keep], np.asarray(first["q_d_1"])[keep], "k--", lw=0.8, label="planned")
    axes[1].set_ylabel("spring torque tau (N m)")
    axes[2].set_ylabel("link position q (rad)")
    axes[1].set_title("reactions: spring torque", fontsize="small")
    axes[2].set_title("reactions: link position", fontsize="small")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    for ax in axes[1:]:
        ax.set_xlabel("time (s)")
        if c["detected"]:
            ax.axvline(c["t_detect"], color="0.5", lw=0.8)
        ax.legend(fontsize="x-small")
    fig.tight_layout()
    return fig


def _peak_after(r, t_from: float) -> float:
    t = np.asarray(r["t"])
    return float(np.max(np.abs(np.asarray(r["tau_1"])[t >= t_from])))


def collision(seed: int = 0) -> Outcome:
    """The section: its figure ``safety_collision``, metrics (detection, and per reaction
    the peak spring torque after the detection and the link's largest distance from its
    planned path) and the claim that the impact is detected, with the right sign, within
    :data:`DELAY_BOUND` s."""
    out = Outcome("safety")
    results = runs(seed)
    c = results["none"].params["collision"]
    out.metrics["detection"] = {
        "detected": float(bool(c["detected"])),
        "delay": float(c["delay"]) if c["detected"] else float("nan"),
        "threshold": float(c["threshold"][0]),
        "amplitude": AMPLITUDE,
    }
    for name, r in results.items():
        rc = r.params["collision"]
        t_d = rc["t_detect"] if rc["detected"] else IMPACT_T0
        t = np.asarray(r["t"])
        after = t >= t_d
        dev = np.abs(np.asarray(r["q_1"]) - np.asarray(r["q_d_1"]))[after]
        out.metrics[f"reaction_{name}"] = {
            "peak_spring_torque": _peak_after(r, t_d),
            "path_deviation": float(np.max(dev)),
        }
    ok = bool(c["detected"]) and c["sign"] == 1.0 and 0.0 <= c["delay"] <= DELAY_BOUND
    delay = f"{1e3 * c['delay']:.1f} ms" if c["detected"] else "not detected"
    out.claims.append(
        Claim(
            "Safety (docs/safety.md)",
            f"a {AMPLITUDE:g} N m, 20 ms impact during a move of the test-bed joint is "
            f"detected from the spring torque, with its sign, within "
            f"{1e3 * DELAY_BOUND:g} ms (auto threshold)",
            f"{delay} (threshold {c['threshold'][0]:.2f} N m)",
            ok,
        )
    )
    out.figures["safety_collision"] = plot(results, IMPACT_T0)
    return out
