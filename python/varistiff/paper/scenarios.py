"""The paper's simulated figures (Figs. 12, 13, 14, 16, 17) as scenarios on the public API.

Every scenario returns a :class:`Outcome`: its figures, the metrics behind the paper's
claims (docs/metrics.md) and the claims checked against those metrics, with stated margins.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from varistiff.model.joints import joint
from varistiff.model.scenario import InitialState, Pulse, RectVelocity, Step
from varistiff.paper.report import Claim
from varistiff.results import metrics
from varistiff.results.plots import _mpl, finish_stacked, plot_result
from varistiff.sim.joint import ControllerSpec, simulate

# Scenario constants (documented in docs/reproduce.md).
STEP_T0 = 2.0  # s: the position step starts after the settling phase
STEP_SIZE = 0.5  # rad
STEP_DURATION = 1.0  # s
INITIAL_DEFLECTION = 0.95  # fraction of phi_max: "non-zero initial conditions"
DURATION = 6.0  # s
PRESETS = (1.0, 0.1)  # the paper's 100 % and 10 % presets
# The paper designs its controller on, and simulates, the reduced model (6)-(7); the
# library's default is the full model (4).
MODEL = "reduced"
# The paper's figures use the paper's design of (12); the library's default since issue 14
# is the robust design (docs/control.md Sec. 9), compared in varistiff.paper.designs.
DESIGN = "paper"


@dataclass
class Outcome:
    """Figures (file stem -> matplotlib Figure), metrics and checked claims of one figure."""

    name: str
    figures: dict[str, Any] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    claims: list[Claim] = field(default_factory=list)


def _initial(j, preset: float) -> InitialState:
    """The link deflected by INITIAL_DEFLECTION phi_max from a resting motor."""
    el = j.element
    sigma = el.sigma_from_fraction(preset)
    phi0 = INITIAL_DEFLECTION * el.phi_limit(sigma)
    return InitialState(theta=0.0, q=-phi0)


def settle_and_step(name: str, preset: float, controller: str = "state-feedback"):
    """Settling from non-zero initial conditions, then a smooth position step (Figs. 12-14)."""
    j = joint(name)
    return simulate(
        j,
        ControllerSpec(kind=controller, design=DESIGN),
        preset=preset,
        reference=Step(0.0, STEP_SIZE, STEP_T0, STEP_DURATION),
        duration=DURATION,
        initial=_initial(j, preset),
        model=MODEL,
    )


def step_metrics(r) -> dict[str, float]:
    """Metrics of a settle-and-step run."""
    t_end_move = STEP_T0 + STEP_DURATION
    return {
        "settling_time_initial": metrics.settling_time(
            r, 0.0, 0.0, float(-r["q"][0]), t_end=STEP_T0
        ),
        "settling_time": metrics.settling_time(r, t_end_move, STEP_SIZE, STEP_SIZE),
        "overshoot": metrics.overshoot(r, t_end_move, 0.0, STEP_SIZE),
        "residual_rms": metrics.residual_link_oscillation(r, DURATION - 1.0),
        "motor_tracking_rms": float(
            np.sqrt(np.mean((r["theta"] - r["theta_d"])[r["t"] > DURATION - 1.0] ** 2))
        ),
        "stiffness_variation": metrics.stiffness_variation(r),
        "bounds_active_fraction": metrics.bounds_active_fraction(r),
        "achieved_damping": metrics.mean_achieved_damping(r, r.params["J_theta"], r.params["J_q"]),
        "final_error": float(abs(r["q"][-1] - STEP_SIZE)),
    }


def _two_column_figure(results: list[tuple[str, Any]], title: str):
    plt = _mpl()
    fig, axes = plt.subplots(
        4, len(results), figsize=(5.2 * len(results), 8.4), sharex=True, squeeze=False
    )
    for col, (label, r) in enumerate(results):
        plot_result(r, title=label, axes=axes[:, col])
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig12_13(name: str, fig_id: str) -> Outcome:
    """Figs. 12 (VS-Joint) and 13 (QA-Joint): high (100 %) and low (10 %) preset."""
    runs = {p: settle_and_step(name, p) for p in PRESETS}
    out = Outcome(fig_id)
    label = {1.0: "100 % preset", 0.1: "10 % preset"}
    out.figures[f"{fig_id}_{name}"] = _two_column_figure(
        [(label[p], runs[p]) for p in PRESETS],
        f"{name}: state feedback (12), settling then a {STEP_SIZE} rad step",
    )
    m = {label[p]: step_metrics(runs[p]) for p in PRESETS}
    out.metrics = m
    hi, lo = m["100 % preset"], m["10 % preset"]
    if name == "vs_joint":
        out.claims.append(
            Claim(
                fig_id,
                "the stiffness varies by more than a factor of two during motion (100 %)",
                f"max/min k_phi = {hi['stiffness_variation']:.2f}",
                hi["stiffness_variation"] > 2.0,
            )
        )
    damped = all(v["overshoot"] < 0.10 and v["residual_rms"] < 1e-3 * STEP_SIZE for v in (hi, lo))
    out.claims.append(
        Claim(
            fig_id,
            "in both situations the motion is properly damped",
            f"overshoot {hi['overshoot']:.1%} / {lo['overshoot']:.1%}, residual RMS "
            f"{hi['residual_rms']:.1e} / {lo['residual_rms']:.1e} rad (margins: < 10 %, "
            f"< 1e-3 of the step)",
            damped,
        )
    )
    out.claims.append(
        Claim(
            fig_id,
            "for the low stiffness, the settling time is slower",
            f"2 % settling from the initial deflection: {hi['settling_time_initial']:.2f} s "
            f"(100 %) vs {lo['settling_time_initial']:.2f} s (10 %) (margin: > 1.5x)",
            bool(lo["settling_time_initial"] > 1.5 * hi["settling_time_initial"]),
        )
    )
    stable = all(
        r.completed and m_["final_error"] < 0.02 * STEP_SIZE
        for r, m_ in zip(runs.values(), (hi, lo), strict=True)
    )
    out.claims.append(
        Claim(
            fig_id,
            "the controller remains always stable despite the strong nonlinearity",
            f"final link error {hi['final_error']:.1e} / {lo['final_error']:.1e} rad",
            stable,
        )
    )
    return out


def fig14() -> Outcome:
    """Fig. 14: QA-Joint, high preset, motor PD only (no vibration damping)."""
    pd = settle_and_step("qa_joint", 1.0, controller="pd")
    sf = settle_and_step("qa_joint", 1.0)
    out = Outcome("fig14")
    out.figures["fig14_qa_joint_pd"] = _two_column_figure(
        [("motor PD only", pd), ("state feedback (12), for comparison", sf)],
        "qa_joint, 100 % preset: no vibration damping",
    )
    mpd, msf = step_metrics(pd), step_metrics(sf)
    out.metrics = {"motor PD": mpd, "state feedback": msf}
    out.claims.append(
        Claim(
            "fig14",
            "with PD control only, the link displays very strong oscillations",
            f"residual link RMS {mpd['residual_rms']:.2e} rad (PD) vs {msf['residual_rms']:.2e} "
            f"(state feedback); margin: PD > 100x and > 1 % of the step",
            mpd["residual_rms"] > 100 * msf["residual_rms"]
            and mpd["residual_rms"] > 0.01 * STEP_SIZE,
        )
    )
    link_amp = float(np.ptp(pd["q"][pd["t"] > DURATION - 1.0]))
    motor_amp = float(np.ptp((pd["theta"] - pd["theta_d"])[pd["t"] > DURATION - 1.0]))
    out.metrics["motor PD"]["motor_ptp_last_second"] = motor_amp
    out.metrics["motor PD"]["link_ptp_last_second"] = link_amp
    out.claims.append(
        Claim(
            "fig14",
            "while the motor position is relatively well controlled",
            f"peak-to-peak in the last second: motor error {motor_amp:.2e} rad, "
            f"link {link_amp:.2e} rad (margin: motor < half the link)",
            motor_amp < 0.5 * link_amp,
        )
    )
    return out


FIG16_REFERENCE = RectVelocity(q0=0.0, velocity=1.0, t0=0.5, duration=1.5, edge=0.3)
FIG16_DURATION = 4.0  # s
FIG16_PRESETS = (1.0, 0.1)  # maximal and small stiffness
#: The panels of Fig. 17 (and its test-bed version), top to bottom.
FIG17_LABELS = ("link position (rad)", "spring torque (N m)", "mechanical energy (J)")
FIG16_LABEL = {1.0: "maximal stiffness", 0.1: "small stiffness (10 %)"}


def fig16_runs(**kw) -> dict[float, Any]:
    """Fig. 16's runs by preset; ``kw`` goes to :func:`simulate` (e.g. ``testbed``)."""
    kw.setdefault("model", MODEL)
    controller = kw.pop("controller", ControllerSpec(design=DESIGN))
    return {
        p: simulate("vs_joint", controller, preset=p, reference=FIG16_REFERENCE,
                    duration=FIG16_DURATION, **kw)
        for p in FIG16_PRESETS
    }


def fig16_metrics(runs: dict[float, Any]) -> dict[str, dict[str, float]]:
    """Per preset: link velocity overshoot, residual torque, stiffness variation."""
    ref = FIG16_REFERENCE
    out = {}
    for p, r in runs.items():
        v_d = np.gradient(r["q_d"], r["t"])
        over = float(np.max(r["dq"]) - np.max(v_d)) / float(np.max(v_d))
        after = r["t"] > ref.t0 + ref.duration + ref.edge + 1.0
        out[f"{p:.0%} preset"] = {
            "velocity_overshoot": over,
            "residual_torque_rms": float(np.std(r["tau"][after])),
            "stiffness_variation": metrics.stiffness_variation(r),
        }
    return out


def fig16_overshoot_claim(m: dict[str, dict[str, float]], where: str = "") -> Claim:
    """The claim of Fig. 16 on the metrics ``m`` of :func:`fig16_metrics`."""
    return Claim(
        "fig16",
        "a critically damped velocity step response independent of the stiffness" + where,
        ", ".join(
            f"{k}: velocity overshoot {v['velocity_overshoot']:.1%}"
            for k, v in m.items() if k in ("100% preset", "10% preset")
        )
        + " (margin < 10 %)",
        all(m[k]["velocity_overshoot"] < 0.10 for k in ("100% preset", "10% preset")),
    )


def fig16() -> Outcome:
    """Fig. 16: VS-Joint on a rectangular velocity profile, small and maximal stiffness."""
    out = Outcome("fig16")
    runs = fig16_runs()
    plt = _mpl()
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    for p, r in runs.items():
        lab = FIG16_LABEL[p]
        axes[0].plot(r["t"], r["dq"], label=f"link velocity, {lab}")
        axes[1].plot(r["t"], r["tau"], label=f"spring torque, {lab}")
    axes[0].plot(
        runs[1.0]["t"],
        np.gradient(runs[1.0]["q_d"], runs[1.0]["t"]),
        "k--",
        lw=0.8,
        label="desired velocity",
    )
    finish_stacked(fig, axes, ("velocity (rad/s)", "torque (N m)"),
                   "vs_joint: rectangular velocity profile, state feedback (12)")
    out.figures["fig16_vs_joint_velocity"] = fig
    out.metrics = fig16_metrics(runs)
    out.claims.append(fig16_overshoot_claim(out.metrics))
    return out


FIG17_IMPACT = Pulse(amplitude=40.0, t0=0.5, width=0.01)


def impact(controller: str, **kw):
    """Fig. 17's scenario: a hard impact (short torque pulse) on the QA-Joint's link;
    ``kw`` goes to :func:`simulate` (e.g. ``testbed``)."""
    kw.setdefault("model", MODEL)
    return simulate(
        "qa_joint",
        ControllerSpec(kind=controller, design=DESIGN),
        preset=1.0,
        disturbance=FIG17_IMPACT,
        duration=4.0,
        **kw,
    )


def fig17_metrics(runs: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Per controller: time to 5 % of the peak energy, residual link RMS."""
    return {
        lab: {
            "energy_decay_time": metrics.energy_decay_time(r, FIG17_IMPACT.t0 + 0.01),
            "residual_rms": metrics.residual_rms(r, 3.0),
        }
        for lab, r in runs.items()
    }


def fig17_claim(m: dict[str, dict[str, float]], where: str = "") -> Claim:
    """The claim of Fig. 17 on the metrics ``m`` of :func:`fig17_metrics`."""
    pd_t = m["motor PD"]["energy_decay_time"]
    sf_t = m["state feedback"]["energy_decay_time"]
    faster = bool(np.isfinite(sf_t) and (not np.isfinite(pd_t) or sf_t < 0.5 * pd_t))
    return Claim(
        "fig17",
        "state feedback dissipates the impact energy faster than PD control" + where,
        f"time to 5 % of peak energy: {sf_t:.2f} s (state feedback) vs {pd_t:.2f} s (PD); "
        "margin: at least 2x faster",
        faster,
    )


def fig17() -> Outcome:
    """Fig. 17: QA-Joint hard impact, motor PD vs state feedback, energy over time."""
    runs = {"motor PD": impact("pd"), "state feedback": impact("state-feedback")}
    plt = _mpl()
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
    for lab, r in runs.items():
        axes[0].plot(r["t"], r["q"], label=lab)
        axes[1].plot(r["t"], r["tau"], label=lab)
        axes[2].plot(r["t"], r["E_kin"] + r["E_pot"], label=lab)
    finish_stacked(fig, axes, FIG17_LABELS,
                   "qa_joint: hard impact on the link (40 N m, 10 ms pulse)")
    out = Outcome("fig17")
    out.figures["fig17_qa_joint_impact"] = fig
    out.metrics = fig17_metrics(runs)
    out.claims.append(fig17_claim(out.metrics))
    return out
