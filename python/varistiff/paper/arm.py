"""The arm section of ``varistiff reproduce``: the paper's controller on robots with a VSA
in every joint (beyond the paper, whose joints were built for the DLR arm).

* point-to-point moves of ``planar_2r`` and ``arm7`` at the 100 % and 10 % presets,
  decentralised and modal state feedback against motor PD;
* an impact on the ``arm7`` elbow (the paper's Fig. 17 on an arm);
* an outstretched against a folded ``planar_2r``, where the inertia coupling is strong;
* an animation of the arm's motion (GIF).

Metrics per case: overshoot, settling time, residual link oscillation, energy decay time
and the minimum damping of the linearised coupled closed loop along the motion.
"""

from __future__ import annotations

import numpy as np

from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.results import metrics
from varistiff.results.plots import _mpl, finish_stacked
from varistiff.sim.robot import robot, robot_gains, simulate_robot

CONTROLLERS = ("state-feedback", "modal", "pd")
T0, MOVE, DURATION = 0.2, 0.6, 3.0
#: Move of every joint (rad): within what the VS-Joint can hold against arm7's gravity at
#: the 10 % preset (15.3 N m).
AMPLITUDE = {"planar_2r": 0.2, "arm7": 0.1}


def _elbow(n: int) -> int:
    """The elbow joint, counted from 1 (joint 4 of a 7-joint arm, joint 2 of a 2R arm)."""
    return 4 if n >= 4 else n


def _single(r, i: int) -> dict[str, np.ndarray]:
    return {"t": r["t"], "q": r[f"q_{i}"], "q_d": r[f"q_d_{i}"]}


def _min_damping_along(arm, r, preset: float, controller: str) -> tuple[float, float]:
    """Minimum coupled closed-loop damping at five configurations along q_d: continuous,
    and sampled at the run's 1 kHz control rate (negative: unstable)."""
    if controller == "pd":
        return float("nan"), float("nan")
    t = r["t"]
    worst, worst_sampled = np.inf, np.inf
    for tk in np.linspace(T0, T0 + MOVE, 5):
        k = min(int(np.searchsorted(t, tk)), len(t) - 1)
        q = [float(r[f"q_d_{i}"][k]) for i in range(1, arm.n + 1)]
        d = robot_gains(arm, q, preset, controller, sampling_aware=False)
        worst = min(worst, min(d["damping"]))
        worst_sampled = min(worst_sampled, min(d["sampled_damping"]))
    return float(worst), float(worst_sampled)


def point_to_point() -> Outcome:
    """planar_2r and arm7, presets 1.0 and 0.1, three controllers."""
    plt = _mpl()
    out = Outcome("arm_p2p")
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    for row, name in enumerate(("planar_2r", "arm7")):
        arm = robot(name, joints="vs_joint")
        e = _elbow(arm.n)
        for col, preset in enumerate((1.0, 0.1)):
            ax = axes[row][col]
            for c in CONTROLLERS:
                amp = AMPLITUDE[name]
                r = _sim(arm, c, preset, amplitude=amp)
                ax.plot(r["t"], r[f"q_{e}"], label=c, lw=1)
                one = _single(r, e)
                t_end = T0 + MOVE
                xi, xi_sampled = _min_damping_along(arm, r, preset, c)
                last = r["t"] >= DURATION - 1.0
                out.metrics[f"{name} {preset:.0%} {c}"] = {
                    "overshoot": metrics.overshoot(one, t_end, 0.0, amp),
                    "settling_time": metrics.settling_time(one, t_end, amp, amp),
                    "residual_rms": metrics.residual_link_oscillation(one, DURATION - 1.0),
                    "min_damping": xi,
                    # the wrist: where the 1 kHz rate shows (arm_sampling.py)
                    "min_sampled_damping_1khz": xi_sampled,
                    "wrist_ptp": float(np.ptp(r[f"q_{arm.n}"][last])),
                    "completed": float(r.completed),
                }
            ax.plot(r["t"], r[f"q_d_{e}"], "k--", lw=0.8, label="q_d")
            ax.set_title(f"{name}, joint {e}, preset {preset:.0%}", fontsize="small")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize="x-small")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("link angle (rad)")
    fig.tight_layout()
    out.figures["arm_point_to_point"] = fig
    m = out.metrics
    cases = [(n, p) for n in ("planar_2r", "arm7") for p in (1.0, 0.1)]

    def res(n, p, c):
        return m[f"{n} {p:.0%} {c}"]["residual_rms"]

    out.claims.append(
        Claim(
            "arm",
            "on an arm, the modal state feedback damps the move where motor PD rings "
            "(the paper's Figs. 12-14, per mode)",
            "residual link oscillation of the elbow in the last second, modal / PD: "
            + ", ".join(f"{n} {p:.0%}: {res(n, p, 'modal'):.1e} / {res(n, p, 'pd'):.1e}"
                        for n, p in cases)
            + "; margin: at least 10x smaller in every case",
            all(res(n, p, "modal") < 0.1 * res(n, p, "pd") for n, p in cases),
        )
    )
    worst = min(cases, key=lambda c: m[f"{c[0]} {c[1]:.0%} state-feedback"]["min_damping"])
    out.claims.append(
        Claim(
            "arm",
            "(beyond the paper) the decentralised design, the paper's scheduling per joint, "
            "ignores the inertia coupling: it is reported, not claimed, to damp the arm",
            "minimum coupled damping along the move, decentralised: "
            + ", ".join(
                f"{n} {p:.0%}: {m[f'{n} {p:.0%} state-feedback']['min_damping']:.2f}"
                for n, p in cases
            )
            + f" (modal: 0.71 everywhere); worst: {worst[0]} at {worst[1]:.0%}; margin: the "
            "modal design's minimum exceeds the decentralised one's in every case",
            all(
                m[f"{n} {p:.0%} modal"]["min_damping"]
                > m[f"{n} {p:.0%} state-feedback"]["min_damping"]
                for n, p in cases
            ),
        )
    )
    return out


def _sim(arm, controller: str, preset: float, **kw):
    # the paper's continuous design (arm_sampling.py compares it with the sampling-aware one)
    args = dict(preset=preset, reference="step", amplitude=0.2, t0=T0,
                move_duration=MOVE, duration=DURATION, sampling_aware=False)
    args.update(kw)
    return simulate_robot(arm, controller, **args)


def impact() -> Outcome:
    """Fig. 17 on an arm: a 30 N m, 10 ms pulse on the arm7 elbow."""
    plt = _mpl()
    arm = robot("arm7", joints="vs_joint")
    runs = {
        c: _sim(arm, c, 0.5, reference="hold", impact=(4, 30.0, 0.01), impact_time=0.2)
        for c in CONTROLLERS
    }
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    out = Outcome("arm_impact")
    for c, r in runs.items():
        e = r["E_kin"] + r["E_pot"] - (r["E_kin"][0] + r["E_pot"][0])
        axes[0].plot(r["t"], r["q_4"], label=c, lw=1)
        axes[1].plot(r["t"], e, label=c, lw=1)
        out.metrics[c] = {"energy_decay_time": _decay(r)}
    finish_stacked(fig, axes, ("elbow angle (rad)", "energy above rest (J)"),
                   "arm7: hard impact on the elbow (30 N m, 10 ms)")
    out.figures["arm_impact"] = fig
    sf, pd = out.metrics["state-feedback"]["energy_decay_time"], out.metrics["pd"][
        "energy_decay_time"
    ]
    out.claims.append(
        Claim(
            "arm",
            "on an arm, state feedback dissipates the impact energy faster than PD control "
            "(Fig. 17)",
            f"time to 5 % of peak energy: {sf:.2f} s (decentralised), "
            f"{out.metrics['modal']['energy_decay_time']:.2f} s (modal) vs {pd:.2f} s (PD); "
            "margin: at least 3x faster",
            bool(3.0 * sf <= pd),
        )
    )
    return out


def _decay(r, fraction: float = 0.05) -> float:
    e = r["E_kin"] + r["E_pot"]
    e = e - e[0]
    k = int(np.argmax(e))
    above = np.nonzero(np.abs(e[k:]) > fraction * e[k])[0]
    return float(r["t"][k + above[-1]] - r["t"][k]) if len(above) else 0.0


def coupling() -> Outcome:
    """Outstretched against folded planar_2r: the coupled damping of both designs."""
    plt = _mpl()
    arm = robot("planar_2r", joints="vs_joint")
    configs = {"outstretched": [0.3, 0.0], "folded": [0.3, -2.2]}
    out = Outcome("arm_coupling")
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    width = 0.35
    for k, c in enumerate(("state-feedback", "modal")):
        vals = [min(robot_gains(arm, q, 0.5, c, sampling_aware=False)["damping"])
                for q in configs.values()]
        ax.bar(np.arange(2) + k * width, vals, width, label=c)
        for name, v in zip(configs, vals, strict=True):
            out.metrics.setdefault(name, {})[f"min_damping {c}"] = v
    ax.axhline(1 / np.sqrt(2), color="k", ls="--", lw=0.8, label="target 0.707")
    ax.set_xticks(np.arange(2) + width / 2, list(configs))
    ax.set_ylabel("min damping of the coupled loop")
    ax.set_title("planar_2r, preset 50 %: inertia coupling", fontsize="small")
    ax.legend(fontsize="x-small")
    fig.tight_layout()
    out.figures["arm_coupling"] = fig
    m = out.metrics
    out.claims.append(
        Claim(
            "arm",
            "the modal design keeps the coupled arm damped where the decentralised one "
            "loses damping to the inertia coupling",
            "min damping, decentralised / modal: "
            + ", ".join(
                f"{n} {m[n]['min_damping state-feedback']:.2f} / {m[n]['min_damping modal']:.2f}"
                for n in configs
            )
            + "; margin: modal >= 0.6 in both",
            all(m[n]["min_damping modal"] >= 0.6 for n in configs),
        )
    )
    return out


def animation(out_dir) -> str:
    """A GIF of planar_2r's point-to-point move under modal state feedback; returns its path."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    plt = _mpl()
    arm = robot("planar_2r", joints="vs_joint")
    r = _sim(arm, "modal", 0.5, amplitude=0.5, duration=2.0)
    if not r.completed:
        raise RuntimeError(f"animation run stopped: {r.error}")
    l1 = l2 = 0.5  # the link lengths of planar_2r.urdf (joint origins 0.5 m apart)
    frames = range(0, len(r["t"]), 40)

    def points(k):
        q1, q2 = r["q_1"][k], r["q_2"][k]
        x1, z1 = -l1 * np.sin(q1), -l1 * np.cos(q1)
        return [0.0, x1, x1 - l2 * np.sin(q1 + q2)], [0.0, z1, z1 - l2 * np.cos(q1 + q2)]

    fig, ax = plt.subplots(figsize=(4, 4))
    ax.set_xlim(-1.1, 1.1)
    ax.set_ylim(-1.1, 0.3)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    (line,) = ax.plot([], [], "o-", lw=3)
    title = ax.set_title("")

    def draw(k):
        xs, zs = points(k)
        line.set_data(xs, zs)
        title.set_text(f"planar_2r, modal, preset 50 %: t = {r['t'][k]:.2f} s")
        return line, title

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    path = str(out_dir / "arm_planar_2r.gif")
    anim.save(path, writer=PillowWriter(fps=25))
    plt.close(fig)
    return path
