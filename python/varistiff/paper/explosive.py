"""The report's "Explosive motions" section (beyond the paper; docs/optimal-control.md):
the fastest throw of vs_joint, qa_joint and qbmove over 0.4 s by optimal control, against
the best fixed preset and a rigid actuator with the same motor, and of the robot
planar_2r (tip speed, vs_joint in both joints) against the rigid arm, with the optimal
stiffness profiles. Needs CasADi (the extra ``optimal``); without it the section is
skipped.

The robot's solve is kept to a few seconds: N = 20 intervals of 5 RK4 substeps (4 ms)
and one start for the variable and the rigid problem, no fixed-preset problem (the
comparison of `varistiff optimize throw` solves it from 3 + 2 + 2 starts). Its gain is
within a few per cent of the N = 100 optimum of benchmarks/throw_solve.py
(docs/optimal-control.md, "Results on planar_2r").
"""

from __future__ import annotations

import numpy as np

from varistiff.model.joints import joint
from varistiff.optimal import require_casadi
from varistiff.optimal.throw import ThrowProblem, stiffness_profile
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import _mpl, style_axes
from varistiff.sim.robot import robot

JOINTS = ("vs_joint", "qa_joint", "qbmove")
HORIZON, INTERVALS = 0.4, 30
#: The robot of the section, its objective, and its transcription (intervals, RK4
#: substeps per interval): about 4 s of CPU from one start.
ROBOT, ROBOT_OBJECTIVE = "planar_2r", "tip-speed"
ROBOT_INTERVALS, ROBOT_SUBSTEPS = 20, 5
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
    style_axes(axes)
    fig.tight_layout()
    out.figures["explosive_throw"] = fig
    _robot_throw(out, plt)
    return out


def _robot_throw(out: Outcome, plt) -> None:
    """planar_2r's fastest tip speed against the rigid arm with the same motors: metrics,
    the claim gain > 1, and the figure of the tip speed and the stiffness profiles."""
    p = ThrowProblem(robot(ROBOT), horizon=HORIZON, intervals=ROBOT_INTERVALS,
                     objective=ROBOT_OBJECTIVE, substeps=ROBOT_SUBSTEPS)
    var = p.solve("variable", max_guesses=1)
    rig = p.solve("rigid", max_guesses=1)
    gain = var.value / rig.value
    profiles = [stiffness_profile(p, var, i) for i in range(p.n)]
    joints = [j.name for j in p.joints]
    out.metrics[ROBOT] = {
        "objective": ROBOT_OBJECTIVE,
        "joints": joints,
        "intervals": p.intervals,
        "substeps": p.substeps,
        "tip_speed": var.value,
        "rigid_tip_speed": rig.value,
        "gain": gain,
        "link_speeds": var.extra["link_speeds"],
        "converged": bool(var.converged and rig.converged),
        "max_violation": max(var.max_violation, rig.max_violation),
        "stiffness_profile": profiles,
    }
    out.claims.append(Claim(
        "Explosive motions",
        f"{ROBOT} ({', '.join(joints)}): the springs let the tip move faster than the rigid "
        "arm with the same motors (gain > 1 in tip speed along +x)",
        f"gain {gain:.3g} ({var.value:.3g} against {rig.value:.3g} m/s; stiffness "
        + "; ".join(f"joint {i + 1} {pr['description']}" for i, pr in enumerate(profiles))
        + ")",
        bool(gain > 1.0 and var.converged and rig.converged),
    ))
    tip_var = [p.objective_value(var.x[k, p.n:2 * p.n], var.x[k, 4 * p.n:])["value"]
               for k in range(len(var.t))]
    tip_rig = [p.objective_value(rig.x[k, p.n:2 * p.n], rig.x[k, 4 * p.n:])["value"]
               for k in range(len(rig.t))]
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    axes[0].plot(var.t, tip_var, label=f"variable stiffness (gain {gain:.2f})")
    axes[0].plot(rig.t, tip_rig, ls=":", label="rigid arm, same motors")
    axes[0].set_ylabel("tip speed along +x (m/s)")
    axes[0].set_title(f"{ROBOT}, fastest tip speed, {HORIZON} s, reduced model, N = "
                      f"{p.intervals}", fontsize="small")
    sig = var.block("sigma")
    for i, el in enumerate(p.elements):
        k = np.asarray(el.stiffness(np.zeros(len(var.t)), sig[:, i]))
        axes[1].plot(var.t, k, label=f"joint {i + 1} ({joints[i]})")
    axes[1].set_ylabel("k_phi(0, sigma_i) (N m/rad)")
    axes[1].set_xlabel("time (s)")
    style_axes(axes)
    fig.tight_layout()
    out.figures["explosive_throw_planar_2r"] = fig
