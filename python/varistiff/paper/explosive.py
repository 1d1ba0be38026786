"""The report's "Explosive motions" section (beyond the paper; docs/optimal-control.md):
the fastest throw of vs_joint, qa_joint and qbmove over 0.4 s by optimal control, against
the best fixed preset and a rigid actuator with the same motor, and the optimal stiffness
profiles. Needs CasADi (the extra ``optimal``); without it the section is skipped.
"""

from __future__ import annotations

import numpy as np

from varistiff.joints import joint
from varistiff.optimal import require_casadi
from varistiff.optimal.throw import ThrowProblem
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.plots import _mpl

JOINTS = ("vs_joint", "qa_joint", "qbmove")
HORIZON, INTERVALS = 0.4, 30
#: The bang-bang check of the reference notes on the reduced QA-Joint (rad/s).
BANG_BANG_QA = 7.4


def throw() -> Outcome:
    """One comparison per joint; claims: the spring beats the rigid actuator (gain > 1),
    and on the QA-Joint the optimum reaches at least the notes' bang-bang 7.4 rad/s."""
    out = Outcome("explosive")
    try:
        require_casadi()
    except ImportError:
        out.metrics["skipped"] = {"reason": 1.0}
        return out
    plt = _mpl()
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    for name in JOINTS:
        p = ThrowProblem(joint(name), horizon=HORIZON, intervals=INTERVALS)
        res = p.compare()
        var, fix, rig = res["variable"], res["fixed"], res["rigid"]
        el = p.element
        k0 = np.asarray(el.stiffness(np.zeros(len(var.t)), var.x[:, 2]))
        out.metrics[name] = {
            "link_speed": var.value,
            "fixed_link_speed": fix.value,
            "rigid_link_speed": rig.value,
            "gain": res["gain"],
            "gain_over_fixed": var.value / fix.value,
            "k_phi0_start": float(k0[0]),
            "k_phi0_end": float(k0[-1]),
            "max_violation": max(var.max_violation, fix.max_violation, rig.max_violation),
        }
        out.claims.append(Claim(
            "Explosive motions",
            f"{name}: a spring lets the link move faster than the motor (gain > 1 over the "
            "rigid actuator with the same motor)",
            f"gain {res['gain']:.3g} ({var.value:.3g} against {rig.value:.3g} rad/s; best "
            f"fixed preset {fix.value:.3g} rad/s)",
            bool(res["gain"] > 1.0 and var.converged),
        ))
        if name == "qa_joint":
            out.claims.append(Claim(
                "Explosive motions",
                "reduced QA-Joint, 0.4 s: the optimum reaches at least the reference notes' "
                f"bang-bang check, {BANG_BANG_QA} rad/s",
                f"{var.value:.3g} rad/s",
                bool(var.value >= BANG_BANG_QA),
            ))
        axes[0].plot(var.t, var.x[:, 4], label=f"{name} (gain {res['gain']:.2f})")
        axes[1].plot(var.t, k0 / k0.max(), label=name)
    axes[0].set_ylabel("link speed (rad/s)")
    axes[0].set_title("fastest throw, 0.4 s, reduced model", fontsize="small")
    axes[1].set_ylabel("k_phi(0, sigma) / max")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    fig.tight_layout()
    out.figures["explosive_throw"] = fig
    return out
