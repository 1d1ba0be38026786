"""``varistiff optimize throw``: the fastest throw with variable stiffness, against the
best fixed preset and a rigid actuator with the same motor (docs/optimal-control.md).

Writes DIR/commands.csv (replay it with ``varistiff simulate --controller none
--commands``), DIR/trajectory.csv, DIR/summary.json and a plot DIR/throw.png.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from varistiff.errors import ParameterError
from varistiff.joints import joint as resolve_joint
from varistiff.optimal import commands
from varistiff.optimal.throw import MODELS, OBJECTIVES, ThrowProblem

from ._common import dumps, finite_float


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("optimize", help="optimal control of explosive motions (throw)")
    osub = p.add_subparsers(dest="problem", required=True, parser_class=type(p))
    t = osub.add_parser("throw", help="maximal link speed at the horizon (docs/optimal-control.md)")
    t.add_argument("--joint", help="built-in joint name or joint file (.toml)")
    t.add_argument("--robot", help="robot name or file (not implemented yet)")
    t.add_argument("--joints", help="robot joints (with --robot; not implemented yet)")
    t.add_argument("--horizon", type=finite_float("--horizon"), default=0.4, help="T (s)")
    # free text, checked by the problem: an unknown objective is one line, exit 2
    t.add_argument("--objective", default="link-speed", help=f"one of {', '.join(OBJECTIVES)}")
    t.add_argument("--model", default="reduced", help=f"one of {', '.join(MODELS)}")
    t.add_argument("--intervals", type=int, default=100, help="N, piecewise constant controls")
    t.add_argument("--tau-max", type=finite_float("--tau-max"), default=None,
                   help="motor torque limit (N m; default the joint's tau_theta_max)")
    t.add_argument("--dtheta-max", type=float, default=None,
                   help="motor speed limit (rad/s; default the joint's dtheta_max)")
    t.add_argument("--dsigma-max", type=float, default=None,
                   help="adjuster speed limit (sigma unit/s; default the joint's dsigma_max)")
    t.add_argument("--release-angle", type=finite_float("--release-angle"), default=None,
                   help="link angle q(T) required at the release (rad; default free)")
    t.add_argument("--json", action="store_true", help="print the result as JSON")
    t.add_argument("--out", default=None, help="output directory (commands, trajectory, plot)")
    t.add_argument("--no-plot", action="store_true", help="skip the plot")
    t.set_defaults(func=_run)


def _fraction(problem, sigma: float) -> float:
    """The preset fraction of ``sigma`` (1 = stiffest, 0 = softest)."""
    el = problem.element
    soft, stiff = el.sigma_from_fraction(0.0), el.sigma_from_fraction(1.0)
    return 1.0 if stiff == soft else float((sigma - soft) / (stiff - soft))


def stiffness_profile(problem, sol) -> dict:
    """k_phi(0, sigma(t)) along the optimum: start, end, extremes, and a description."""
    el = problem.element
    sig = sol.x[:, 2]
    k = np.asarray(el.stiffness(np.zeros_like(sig), sig))
    k0, k1 = float(k[0]), float(k[-1])
    rel = (k1 - k0) / max(k0, 1e-300)
    if abs(rel) < 0.05 and (k.max() - k.min()) < 0.05 * k0:
        desc = "constant stiffness"
    elif rel > 0.05:
        desc = "soft first, then stiff"
    elif rel < -0.05:
        desc = "stiff first, then soft"
    else:
        desc = "stiffness changed and returned"
    return {
        "description": desc,
        "k_phi0_start": k0,
        "k_phi0_end": k1,
        "k_phi0_min": float(k.min()),
        "k_phi0_max": float(k.max()),
        "preset_start": _fraction(problem, float(sig[0])),
        "preset_end": _fraction(problem, float(sig[-1])),
    }


def _run(args: argparse.Namespace) -> int:
    if args.robot is not None:
        raise ParameterError(
            "optimize throw --robot is not implemented yet: use --joint", "--robot")
    if args.joint is None:
        raise ParameterError("optimize throw needs --joint NAME|FILE", "--joint")
    if args.horizon <= 0.0:
        raise ParameterError(f"--horizon = {args.horizon} must be > 0 (s)", "--horizon",
                             args.horizon, 0.0)
    j = resolve_joint(args.joint)
    limits = {"tau_theta_max": args.tau_max, "dtheta_max": args.dtheta_max,
              "dsigma_max": args.dsigma_max}
    problem = ThrowProblem(
        j, horizon=args.horizon, intervals=args.intervals, model=args.model,
        objective=args.objective, limits=limits, release_angle=args.release_angle,
    )
    res = problem.compare()
    var, fix, rig = res["variable"], res["fixed"], res["rigid"]
    parts = [s for s in (var, fix, rig) if s is not None]
    profile = stiffness_profile(problem, var)
    if fix is not None and var.value <= fix.value * (1 + 1e-6):
        # no gain over the best fixed preset: the schedule found is one of many optima
        profile["note"] = ("no better than the best fixed preset: the stiffness schedule "
                           "does not matter beyond it")
    out = {
        "joint": args.joint,
        "model": args.model,
        "objective": args.objective,
        "horizon": problem.horizon,
        "intervals": problem.intervals,
        "substeps": problem.substeps,
        "link_speed": var.value,
        "preset_start": _fraction(problem, var.sigma0),
        "sigma_start": var.sigma0,
        "stiffness_profile": profile,
        "gain_over_fixed": None if fix is None else var.value / fix.value,
        "fixed_stiffness": None if fix is None else {
            "value": fix.value,
            "preset": _fraction(problem, fix.sigma0),
            "sigma": fix.sigma0,
        },
        "rigid": None if rig is None else {
            "value": rig.value, "closed_form": problem.rigid_closed_form()},
        "gain": res["gain"],
        "gain_fixed": None if fix is None or rig is None else fix.value / rig.value,
        "converged": all(s.converged for s in parts),
        "max_violation": max(s.max_violation for s in parts),
        "limits": dict(problem.limits),
        "starts": {k: [s.converged_starts, s.starts] for k, s in
                   (("variable", var), ("fixed", fix), ("rigid", rig)) if s is not None},
        "solve_time": {k: s.solve_time for k, s in
                       (("variable", var), ("fixed", fix), ("rigid", rig)) if s is not None},
        "infeasible": [k for k, s in (("fixed", fix), ("rigid", rig)) if s is None],
    }
    if args.out is not None:
        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        _write_outputs(d, problem, var, fix, rig, args.no_plot)
        out["out"] = str(d)
        (d / "summary.json").write_text(dumps(out) + "\n")
    if args.json:
        print(dumps(out))
    else:
        fixed = ("infeasible" if fix is None else
                 f"{fix.value:.4g} rad/s at the best fixed preset "
                 f"{out['fixed_stiffness']['preset']:.3g}")
        rigid = "infeasible" if rig is None else f"{rig.value:.4g} rad/s"
        gain = "none" if res["gain"] is None else f"{res['gain']:.3g}"
        print(
            f"link speed {var.value:.4g} rad/s (variable stiffness, "
            f"{out['stiffness_profile']['description']}); fixed stiffness {fixed}; rigid "
            f"{rigid}; gain {gain}"
        )
    return 0


def _write_outputs(d: Path, problem, var, fix, rig, no_plot: bool) -> None:
    n = problem.intervals
    commands.write(d / "commands.csv", var.t[:n], var.u[:, 0], var.u[:, 1], var.x[:n, 2])
    el = problem.element
    phi = var.x[:, 0] - var.x[:, 1]
    # the solution may touch the limit within IPOPT's tolerance (1e-9 rad): evaluate there
    lim = np.array([el.phi_limit(s) for s in var.x[:, 2]])
    ev = el.evaluate(np.clip(phi, -lim, lim), var.x[:, 2])
    cols = {
        "t": var.t, "theta": var.x[:, 0], "q": var.x[:, 1], "sigma": var.x[:, 2],
        "dtheta": var.x[:, 3], "dq": var.x[:, 4], "phi": phi,
        "tau": np.asarray(ev["tau"]), "k_phi": np.asarray(ev["k_phi"]),
        # the preset's stiffness k_phi(0, sigma(t)): the stiffness profile
        "k_phi0": np.asarray(el.stiffness(np.zeros(n + 1), var.x[:, 2])),
        "tau_m": np.append(var.u[:, 0], np.nan), "sigma_d": np.append(var.u[:, 1], np.nan),
        "dq_fixed": fix.x[:, 4] if fix is not None else np.full(n + 1, np.nan),
        "dq_rigid": rig.x[:, 4] if rig is not None else np.full(n + 1, np.nan),
    }
    with open(d / "trajectory.csv", "w") as fh:
        fh.write(",".join(cols) + "\n")
        for i in range(n + 1):
            fh.write(",".join(repr(float(c[i])) for c in cols.values()) + "\n")
    if not no_plot:
        _plot(d / "throw.png", cols, problem)


def _plot(path: Path, c: dict, problem) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    t = c["t"]
    ax[0].plot(t, c["dq"], label="link dq (variable)")
    ax[0].plot(t, c["dtheta"], label="motor dtheta", ls="--")
    ax[0].plot(t, c["dq_fixed"], label="link dq (best fixed)")
    ax[0].plot(t, c["dq_rigid"], label="rigid (an optimum: only dq(T) counts)", ls=":")
    ax[0].set_ylabel("speed (rad/s)")
    ax[0].legend(fontsize=8)
    ax[1].step(t, c["tau_m"], where="post")
    ax[1].set_ylabel("tau_m (N m)")
    ax[2].plot(t, c["k_phi"], label="k_phi(phi, sigma)")
    ax[2].plot(t, c["k_phi0"], ls="--", label="preset k_phi(0, sigma)")
    ax[2].set_ylabel("k_phi (N m/rad)")
    ax[2].legend(fontsize=8)
    ax[3].plot(t, c["phi"], label="phi")
    ax[3].set_ylabel("phi (rad)")
    ax[3].set_xlabel("t (s)")
    fig.suptitle(f"throw: {problem.joint.name}, {problem.model} model")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
