"""``varistiff optimize throw``: the fastest throw with variable stiffness, against the
best fixed preset and a rigid actuator with the same motor (docs/optimal-control.md).

Writes DIR/commands.csv (replay it with ``varistiff simulate --controller none
--commands``), DIR/trajectory.csv, DIR/summary.json and a plot DIR/throw.png.
"""

from __future__ import annotations

import argparse
import inspect
from pathlib import Path

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.joints import joint as resolve_joint
from varistiff.optimal import commands
from varistiff.optimal.throw import MAX_ITER, MODELS, OBJECTIVES, ThrowProblem, stiffness_profile
from varistiff.optimal.throw import preset_fraction as _fraction
from varistiff.sim.robot import robot

from ._common import dumps, finite_float
from .simulate_robot_cmd import joints_arg

#: The problem's own defaults (horizon, intervals, model, objective): read, not repeated.
_DEFAULT = {k: v.default for k, v in inspect.signature(ThrowProblem).parameters.items()}


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("optimize", help="optimal control of explosive motions (throw)")
    osub = p.add_subparsers(dest="problem", required=True, parser_class=type(p))
    t = osub.add_parser("throw", help="the fastest throw: link or tip speed, or range, at the "
                        "horizon (docs/optimal-control.md)")
    t.add_argument("--joint", help="built-in joint name or joint file (.toml)")
    t.add_argument("--robot", help="built-in robot name, URDF file or robot file (.toml)")
    t.add_argument("--joints", help="with --robot: one joint for all joints, or a "
                   "comma-separated list, one per joint (default the robot's, else vs_joint)")
    t.add_argument("--horizon", type=finite_float("--horizon"), default=_DEFAULT["horizon"],
                   help="T (s)")
    # free text, checked by the problem: an unknown objective is one line, exit 2
    t.add_argument("--objective", default=_DEFAULT["objective"],
                   help=f"one of {', '.join(OBJECTIVES)}")
    t.add_argument("--model", default=_DEFAULT["model"], help=f"one of {', '.join(MODELS)}")
    t.add_argument("--intervals", type=int, default=_DEFAULT["intervals"],
                   help="N, piecewise constant controls")
    t.add_argument("--tau-max", type=finite_float("--tau-max"), default=None,
                   help="motor torque limit (N m; default the joint's tau_theta_max)")
    t.add_argument("--dtheta-max", type=float, default=None,
                   help="motor speed limit (rad/s; default the joint's dtheta_max)")
    t.add_argument("--dsigma-max", type=float, default=None,
                   help="adjuster speed limit (sigma unit/s; default the joint's dsigma_max)")
    t.add_argument("--release-angle", type=finite_float("--release-angle"), default=None,
                   help="the release's angle at T (rad; default free): --joint the link "
                   "angle q(T); --robot the elevation of the tip's velocity above the "
                   "horizontal, in (-pi/2, pi/2), in the vertical plane of --direction")
    t.add_argument("--link", type=int, default=None,
                   help="with --robot, link-speed: the joint k (1..n, default n) whose dq_k(T) "
                   "is maximised")
    t.add_argument("--direction", default=None,
                   help="with --robot: x,y,z of the direction of tip-speed and distance (base "
                   "frame; default 1,0,0)")
    t.add_argument("--ground", type=finite_float("--ground"), default=None,
                   help="with --robot, distance: the floor's height z (m; default the tip's "
                   "height at the start)")
    t.add_argument("--q0", default=None,
                   help="with --robot: start configuration, one value or n comma-separated "
                   "(rad; default 0)")
    t.add_argument("--tip", default=None,
                   help="with --robot: the end-effector link (default the URDF's outermost)")
    t.add_argument("--deflection-margin", type=finite_float("--deflection-margin"),
                   default=None, help="keep |phi| <= (1 - margin) phi_max (default 0 for a "
                   "joint, 0.005 for a robot: the plant's end stop sits at phi_max)")
    t.add_argument("--max-iter", type=int, default=None,
                   help=f"IPOPT's iteration limit per start (>= 1, default {MAX_ITER}); a "
                   "solve that reaches it is not converged: exit 2")
    t.add_argument("--json", action="store_true", help="print the result as JSON")
    t.add_argument("--out", default=None, help="output directory (commands, trajectory, plot)")
    t.add_argument("--no-plot", action="store_true", help="skip the plot")
    t.set_defaults(func=_run)


def _floats(option: str, text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise ParameterError(f"{option} = {text!r} must be comma-separated numbers",
                             option) from None


def _problem(args: argparse.Namespace) -> ThrowProblem:
    if (args.robot is None) == (args.joint is None):
        raise ParameterError("optimize throw needs --joint NAME|FILE or --robot NAME|FILE "
                             "(one of them)", "--joint")
    if args.horizon <= 0.0:
        raise ParameterError(f"--horizon = {args.horizon} must be > 0 (s)", "--horizon",
                             args.horizon, 0.0)
    if args.max_iter is not None and args.max_iter < 1:
        raise ParameterError(f"--max-iter = {args.max_iter} must be >= 1", "--max-iter",
                             args.max_iter, 1)
    limits = {"tau_theta_max": args.tau_max, "dtheta_max": args.dtheta_max,
              "dsigma_max": args.dsigma_max}
    common = dict(horizon=args.horizon, intervals=args.intervals, model=args.model,
                  objective=args.objective, limits=limits, release_angle=args.release_angle,
                  deflection_margin=args.deflection_margin,
                  solver_options=None if args.max_iter is None else
                  {"ipopt.max_iter": args.max_iter})
    if args.robot is None:
        for opt in ("joints", "link", "direction", "ground", "q0", "tip"):
            if getattr(args, opt) is not None:
                raise ParameterError(f"--{opt.replace('_', '-')} is for --robot", f"--{opt}")
        return ThrowProblem(resolve_joint(args.joint), **common)
    arm = robot(args.robot, joints=joints_arg(args.joints))
    return ThrowProblem(arm, **common, link=args.link,
                        direction=_floats("--direction", args.direction), ground=args.ground,
                        q0=_floats("--q0", args.q0), tip=args.tip)


def _per_joint(problem, values):
    """A number for a joint, a list for a robot."""
    vals = [float(v) for v in np.atleast_1d(values)]
    return vals if problem.is_robot else vals[0]


def summarise(problem: ThrowProblem, res: dict) -> dict:
    """The JSON of ``optimize throw`` for the comparison ``res`` of ``problem``."""
    var, fix, rig = res["variable"], res["fixed"], res["rigid"]
    parts = [s for s in (var, fix, rig) if s is not None]
    n = problem.n
    fractions = [_fraction(el, s) for el, s in zip(problem.elements, var.sigma_start,
                                                   strict=True)]
    profiles = [stiffness_profile(problem, var, i) for i in range(n)]
    if fix is not None and var.value <= fix.value * (1 + 1e-6):
        # no gain over the best fixed preset: the schedule found is one of many optima
        for p in profiles:
            p["note"] = ("no better than the best fixed preset: the stiffness schedule "
                         "does not matter beyond it")
    key = problem.objective.replace("-", "_")
    out = {"objective": problem.objective, "model": problem.model}
    if problem.is_robot:
        out.update(robot=problem.robot.name, joints=[j.name for j in problem.joints],
                   joint_names=problem.links.joint_names)
    else:
        out["joint"] = problem.joint.name
    out.update({
        "horizon": problem.horizon,
        "intervals": problem.intervals,
        "substeps": problem.substeps,
        "deflection_margin": problem.deflection_margin,
        "release_angle": problem.release_angle,
        key: var.value,
        "value": var.value,
        "preset_start": _per_joint(problem, fractions),
        "sigma_start": _per_joint(problem, var.sigma_start),
        "stiffness_profile": profiles if problem.is_robot else profiles[0],
        "gain_over_fixed": None if fix is None else var.value / fix.value,
        "fixed_stiffness": None if fix is None else {
            "value": fix.value,
            "preset": _per_joint(problem, [_fraction(el, s) for el, s in
                                           zip(problem.elements, fix.sigma_start, strict=True)]),
            "sigma": _per_joint(problem, fix.sigma_start),
        },
        "rigid": None if rig is None else {
            "value": rig.value, "closed_form": problem.rigid_closed_form()},
        "gain": res["gain"],
        "gain_fixed": None if fix is None or rig is None or rig.value <= 0 else
        fix.value / rig.value,
        "converged": all(s.converged for s in parts),
        "max_violation": max(s.max_violation for s in parts),
        "limits": dict(problem.limits),
        "starts": {k: [s.converged_starts, s.starts] for k, s in
                   (("variable", var), ("fixed", fix), ("rigid", rig)) if s is not None},
        "solve_time": {k: s.solve_time for k, s in
                       (("variable", var), ("fixed", fix), ("rigid", rig)) if s is not None},
        "infeasible": [k for k, s in (("fixed", fix), ("rigid", rig)) if s is None],
    })
    if problem.is_robot:
        out.update({
            "link_speeds": var.extra["link_speeds"],
            "tip": {"link": problem.links.tip_link, "position": var.extra["tip_position"],
                    "velocity": var.extra["tip_velocity"],
                    "elevation": var.extra["release_elevation"]},
            "link": problem.link,
            "direction": problem.direction.tolist(),
            "ground": problem.ground,
            "q0": problem.q0.tolist(),
        })
        if key != "link_speed":
            out["link_speed"] = var.extra["link_speeds"][problem.link - 1]
    return out


def _run(args: argparse.Namespace) -> int:
    problem = _problem(args)
    res = problem.compare()
    var, fix, rig = res["variable"], res["fixed"], res["rigid"]
    out = summarise(problem, res)
    if not problem.is_robot:
        out["joint"] = args.joint  # as given: a name or a joint file
    if args.out is not None:
        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        _write_outputs(d, problem, var, fix, rig, args.no_plot)
        out["out"] = str(d)
        (d / "summary.json").write_text(dumps(out) + "\n")
    if args.json:
        print(dumps(out))
    else:
        unit = {"link-speed": "rad/s", "tip-speed": "m/s", "distance": "m"}[problem.objective]
        fixed = ("infeasible" if fix is None else
                 f"{fix.value:.4g} {unit} at the best fixed preset "
                 f"{out['fixed_stiffness']['preset']}")
        rigid = "infeasible" if rig is None else f"{rig.value:.4g} {unit}"
        gain = "none" if res["gain"] is None else f"{res['gain']:.3g}"
        prof = out["stiffness_profile"]
        desc = ("; ".join(p["description"] for p in prof) if isinstance(prof, list)
                else prof["description"])
        print(
            f"{problem.objective} {var.value:.4g} {unit} (variable stiffness, {desc}); fixed "
            f"stiffness {fixed}; rigid {rigid}; gain {gain}"
        )
    return 0


def _write_outputs(d: Path, problem, var, fix, rig, no_plot: bool) -> None:
    N, n = problem.intervals, problem.n
    sfx = [f"_{i + 1}" for i in range(n)] if problem.is_robot else [""]
    commands.write(d / "commands.csv", var.t[:N], var.block("tau_m"), var.block("sigma_d"),
                   var.block("sigma")[:N], suffixes=sfx)
    cols: dict[str, np.ndarray] = {"t": var.t}
    for i, el in enumerate(problem.elements):
        theta, q, sig = (var.block(b)[:, i] for b in ("theta", "q", "sigma"))
        phi = theta - q
        # the solution may touch the limit within IPOPT's tolerance (1e-9 rad): evaluate there
        lim = np.array([el.phi_limit(s) for s in sig])
        ev = el.evaluate(np.clip(phi, -lim, lim), sig)
        nan = np.full(N + 1, np.nan)
        c = {
            "theta": theta, "q": q, "sigma": sig, "dtheta": var.block("dtheta")[:, i],
            "dq": var.block("dq")[:, i], "phi": phi,
            "tau": np.asarray(ev["tau"]), "k_phi": np.asarray(ev["k_phi"]),
            # the preset's stiffness k_phi(0, sigma(t)): the stiffness profile
            "k_phi0": np.asarray(el.stiffness(np.zeros(N + 1), sig)),
            "tau_m": np.append(var.block("tau_m")[:, i], np.nan),
            "sigma_d": np.append(var.block("sigma_d")[:, i], np.nan),
            "dq_fixed": fix.block("dq")[:, i] if fix is not None else nan,
            "dq_rigid": rig.block("dq")[:, i] if rig is not None else nan,
        }
        cols.update({k + sfx[i]: v for k, v in c.items()})
    with open(d / "trajectory.csv", "w") as fh:
        fh.write(",".join(cols) + "\n")
        for k in range(N + 1):
            fh.write(",".join(repr(float(c[k])) for c in cols.values()) + "\n")
    if not no_plot:
        _plot(d / "throw.png", cols, problem, sfx)


def _plot(path: Path, c: dict, problem, sfx: list[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    t = c["t"]
    for s in sfx:
        j = f" {s[1:]}" if s else ""
        ax[0].plot(t, c["dq" + s], label=f"link dq{j} (variable)")
        ax[0].plot(t, c["dtheta" + s], label=f"motor dtheta{j}", ls="--")
        ax[0].plot(t, c["dq_fixed" + s], label=f"link dq{j} (best fixed)")
        ax[0].plot(t, c["dq_rigid" + s], label=f"rigid{j} (an optimum: only T counts)", ls=":")
        ax[1].step(t, c["tau_m" + s], where="post", label=f"tau_m{j}")
        ax[2].plot(t, c["k_phi" + s], label=f"k_phi{j}(phi, sigma)")
        ax[2].plot(t, c["k_phi0" + s], ls="--", label=f"preset k_phi{j}(0, sigma)")
        ax[3].plot(t, c["phi" + s], label=f"phi{j}")
    ax[0].set_ylabel("speed (rad/s)")
    ax[0].legend(fontsize=7)
    ax[1].set_ylabel("tau_m (N m)")
    ax[2].set_ylabel("k_phi (N m/rad)")
    ax[2].legend(fontsize=7)
    ax[3].set_ylabel("phi (rad)")
    ax[3].set_xlabel("t (s)")
    name = problem.robot.name if problem.is_robot else problem.joint.name
    fig.suptitle(f"throw: {name}, {problem.model} model, {problem.objective}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
