"""Fig. 10: the controller structure of the DLR variable impedance joints, as a block
diagram drawn from data (matplotlib only).

Each block names the paper's equation and the source file that implements it, so the
diagram is a map of the code; ``tests/test_experiments.py`` checks that every file exists
and that every signal of an edge is produced by the block it leaves.
"""

from __future__ import annotations

from dataclasses import dataclass

from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import _mpl


@dataclass(frozen=True)
class Block:
    """One block: position (diagram units), title, the equation, the implementing file."""

    x: float
    y: float
    title: str
    eq: str
    code: str
    outputs: tuple[str, ...]


# The controller (12) with its nominal values and scheduling, and the plant it acts on.
BLOCKS: dict[str, Block] = {
    "trajectory": Block(0.0, 4.0, "link trajectory",
                        r"$q_d,\ \dot q_d,\ \ddot q_d$; $k_{\phi,d}$ or $k_{tot}$",
                        "crates/varistiff-core/src/sim/reference.rs", ("q_d", "k_phi_d")),
    "nominal": Block(3.2, 4.0, "nominal torque (13)", r"$\tau_d = J_q \ddot q_d + g(q_d)$",
                     "crates/varistiff-core/src/control/nominal.rs", ("tau_d",)),
    "preset": Block(6.6, 4.0, "stiffness preset (Figs. 8, 11)",
                    r"$\sigma_d(\tau_d, k_{\phi,d})$, (19)-(23)",
                    "crates/varistiff-core/src/preset/solve.rs", ("sigma_d",)),
    "theta_d": Block(3.2, 2.4, "desired motor position (18)",
                     r"$\theta_d = q_d + \phi_d(\tau_d,\sigma_d) + \frac{\tau_d}{k_p}(k_t+1)$",
                     "crates/varistiff-core/src/control/nominal.rs",
                     ("theta_d", "tau_d")),
    "feedforward": Block(0.0, 2.4, "feed-forward (11)",
                         r"$\tau_{\theta ff}$ from $q_d \ldots q_d^{(4)}$",
                         "crates/varistiff-core/src/control/nominal.rs", ("tau_ff",)),
    "schedule": Block(6.6, 2.4, "gain scheduling (14)",
                      r"$k_p,k_d,k_t,k_s(k_\phi, J_\theta, J_q, \partial g/\partial q)$, "
                      r"$\xi_j \to 0.707$",
                      "crates/varistiff-core/src/control/scheduler.rs", ("gains",)),
    "controller": Block(3.2, 0.8, "state feedback (12)",
                        r"$\tau_\theta = \tau_{\theta ff} + k_p\tilde\theta + k_d\dot{\tilde\theta}"
                        r" + k_t\tilde\tau + k_s\dot{\tilde\tau}$",
                        "crates/varistiff-core/src/control/state_feedback.rs", ("tau_theta",)),
    "plant": Block(10.0, 0.8, "VSA joint (4) / (6)-(7)",
                   r"motor $\theta$, element $\tau(\phi,\sigma)$, link $q$, adjuster $\sigma$",
                   "crates/varistiff-core/src/dynamics/plant.rs", ("state",)),
    "sensors": Block(10.0, -0.8, "encoders", r"$\theta,\ q,\ \sigma$ (+ rates)",
                     "crates/varistiff-core/src/sim/sensor.rs", ("theta", "q", "sigma")),
    "estimate": Block(6.6, -0.8, "torque from deflection (Sec. V.B)",
                      r"$\hat\tau = \tau(\theta - q, \sigma)$, "
                      r"$\dot{\hat\tau} = k_\phi(\dot\theta-\dot q)$",
                      "crates/varistiff-core/src/control/state_feedback.rs",
                      ("tau_hat", "k_phi")),
}

# (from, to, signals, arc bend, label position along the arrow): what flows where.
EDGES: tuple[tuple[str, str, tuple[str, ...], float, float], ...] = (
    ("trajectory", "nominal", ("q_d",), 0.0, 0.5),
    ("trajectory", "feedforward", ("q_d",), 0.0, 0.5),
    ("trajectory", "preset", ("k_phi_d",), -0.25, 0.5),
    ("nominal", "preset", ("tau_d",), 0.0, 0.5),
    ("nominal", "theta_d", ("tau_d",), 0.0, 0.5),
    ("preset", "theta_d", ("sigma_d",), 0.0, 0.5),
    ("preset", "plant", ("sigma_d",), -0.25, 0.5),
    ("feedforward", "controller", ("tau_ff",), 0.0, 0.5),
    ("theta_d", "controller", ("theta_d", "tau_d"), 0.0, 0.5),
    ("schedule", "controller", ("gains",), 0.0, 0.5),
    ("controller", "plant", ("tau_theta",), 0.0, 0.3),
    ("plant", "sensors", ("state",), 0.0, 0.5),
    ("sensors", "estimate", ("theta", "q", "sigma"), 0.0, 0.5),
    ("sensors", "controller", ("theta",), 0.2, 0.75),
    ("estimate", "controller", ("tau_hat",), 0.0, 0.5),
    ("estimate", "schedule", ("k_phi",), 0.0, 0.22),
)

LABELS = {
    "q_d": r"$q_d$", "k_phi_d": r"$k_{\phi,d}$", "tau_d": r"$\tau_d$", "sigma_d": r"$\sigma_d$",
    "theta_d": r"$\theta_d,\dot\theta_d$", "tau_ff": r"$\tau_{\theta ff}$", "gains": "gains",
    "tau_theta": r"$\tau_\theta$", "state": "", "theta": r"$\theta,\dot\theta$", "q": "q",
    "sigma": r"$\sigma$", "tau_hat": r"$\hat\tau,\dot{\hat\tau}$", "k_phi": r"$k_\phi$",
}

W, H = 3.0, 1.0  # block size (diagram units)


def figure():
    """The block diagram as a matplotlib Figure."""
    from matplotlib.patches import FancyBboxPatch

    plt = _mpl()
    fig, ax = plt.subplots(figsize=(13.0, 6.4))
    patches = {}
    for name, b in BLOCKS.items():
        plant_side = name in ("plant", "sensors")
        p = FancyBboxPatch((b.x - W / 2, b.y - H / 2), W, H, boxstyle="round,pad=0.04",
                           fc="#fbe9d0" if plant_side else "#dde8f6", ec="k", lw=1.0)
        ax.add_patch(p)
        patches[name] = p
        ax.text(b.x, b.y + 0.22, b.title, ha="center", va="center", fontsize=9,
                fontweight="bold")
        ax.text(b.x, b.y - 0.05, b.eq, ha="center", va="center", fontsize=7.5)
        ax.text(b.x, b.y - 0.36, b.code.replace("crates/varistiff-core/src/", ""),
                ha="center", va="center", fontsize=6, family="monospace", color="0.35")
    for src, dst, signals, bend, at in EDGES:
        a, b = BLOCKS[src], BLOCKS[dst]
        ax.annotate("", xy=(b.x, b.y), xytext=(a.x, a.y),
                    arrowprops=dict(arrowstyle="-|>", lw=1.0, color="0.2",
                                    patchA=patches[src], patchB=patches[dst],
                                    connectionstyle=f"arc3,rad={bend}"))
        text = ", ".join(LABELS[s] for s in signals if LABELS[s])
        if text:
            # a point of the arc at fraction ``at`` (matplotlib's arc3: a quadratic Bezier
            # whose control point is offset by bend x the chord, normal to it)
            cx = (a.x + b.x) / 2 + bend * (b.y - a.y)
            cy = (a.y + b.y) / 2 - bend * (b.x - a.x)
            u = 1 - at
            mx = u * u * a.x + 2 * u * at * cx + at * at * b.x
            my = u * u * a.y + 2 * u * at * cy + at * at * b.y
            ax.text(mx, my, text,
                    ha="center", va="center", fontsize=7.5,
                    bbox=dict(fc="white", ec="none", pad=0.5))
    ax.text(-1.5, -1.75, "controller (blue) uses the nominal model; plant and sensors "
            "(orange) are the simulated joint or the test bed", fontsize=7.5, color="0.3")
    ax.set_xlim(-1.7, 11.7)
    ax.set_ylim(-1.9, 5.6)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Fig. 10: controller structure of the variable impedance joint "
                 "(generated from varistiff.paper.fig10)")
    fig.tight_layout()
    return fig


def fig10() -> Outcome:
    """Fig. 10 as an outcome (a diagram: no metric, no claim)."""
    out = Outcome("fig10")
    out.figures["fig10_controller_structure"] = figure()
    out.metrics = {"blocks": len(BLOCKS), "edges": len(EDGES)}
    return out
