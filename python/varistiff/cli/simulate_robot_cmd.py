"""``varistiff simulate --robot``: the robot's options and its case of the one run path
(:mod:`.simulate_run`: trajectory.csv with the columns of
:func:`varistiff.results.robot.csv_columns`, or with ``--format parquet`` trajectory.parquet
holding every signal of the result; summary.json with a joint run's keys; a plot). With
``--stream`` the trajectory is written in segments as the run goes (bounded memory for any
duration, the same columns; no plot, the result in memory holds only the last segment).
The command tables of ``--commands`` (open loop, a robot's columns) are here too."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from varistiff.errors import ParameterError
from varistiff.model.config import defaults
from varistiff.model.observer import DEFAULT_GAIN, REACTIONS, TORQUE_SOURCES, Observer
from varistiff.model.scenario import Wall
from varistiff.optimal.commands import read as read_commands
from varistiff.optimal.commands import replay_robot
from varistiff.results import metrics
from varistiff.sim.robot import robot

from ._common import band, dumps
from .simulate_run import RunCase

#: The move of ``simulate --robot --reference step``: the single joint's CLI step, from
#: 0.5 s lasting 0.5 s (``simulate_cmd._reference``).
#: The move of ``--reference step``: the core's (the single joint's step timing).
STEP_T0, STEP_DURATION = defaults("robot")["t0"], defaults("robot")["move_duration"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The robot options of ``simulate`` (the rest are shared with the single joint)."""
    p.add_argument(
        "--robot", help="built-in robot name, URDF path or robot file (.toml; instead of --joint)"
    )
    p.add_argument(
        "--joints",
        default=None,
        help="with --robot: one joint for all joints, or a comma-separated list, one per joint "
        "(built-in names or joint files; default: the robot file's, else vs_joint)",
    )
    p.add_argument("--q0", help="with --robot: start configuration a,b,... (rad, default 0)")
    p.add_argument("--q1", help="with --robot: point-to-point target a,b,... (rad)")
    p.add_argument(
        "--impact",
        help="with --robot: LINK:TORQUE:WIDTH, a smooth torque pulse (N m, s) on joint LINK "
        "(from 1) at t = 0.5 s",
    )
    p.add_argument(
        "--wall",
        metavar="LINK:Q_WALL[:STIFFNESS[:SIDE]]",
        help="with --robot: a wall on joint LINK (from 1) at Q_WALL rad, of STIFFNESS N m/rad "
        "(> 0, default the core's) blocking q beyond it on SIDE (+1: q > Q_WALL, default; -1: "
        "q < Q_WALL): a clamping contact",
    )
    p.add_argument(
        "--observer",
        action="store_true",
        help="with --robot: run the momentum observer (collision detection, docs/safety.md); "
        "adds r_i and tau_ext_i to the trajectory and 'collision' to summary.json",
    )
    add_observer_options(
        p, sensor=True,
        auto="calibrated per joint on a collision-free run of the same scenario",
        band_note="; adds r_bp_i",
    )
    p.add_argument(
        "--sampling-aware",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="with --robot: design the scheduled gains for the loop sampled at --control-rate "
        "(the default; --no-sampling-aware: the paper's continuous design)",
    )


def joints_arg(text: str | None) -> str | list[str] | None:
    """``--joints``: None (the robot file's or the default), one joint, or one per joint."""
    if text is None:
        return None
    names = text.split(",")
    return names[0] if len(names) == 1 else names


def _floats(option: str, text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError(
            f"{option} = {text!r} is not a list of numbers a,b,...", option
        ) from None
    return values


def _impact(text: str | None) -> tuple[int, float, float] | None:
    if text is None:
        return None
    parts = text.split(":")
    try:
        link, torque, width = int(parts[0]), float(parts[1]), float(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise ParameterError(
            f"--impact = {text!r} is not LINK:TORQUE:WIDTH (e.g. 2:40:0.01)", "--impact"
        ) from None
    return link, torque, width


def _wall(text: str | None, n: int) -> dict[int, Wall] | None:
    """``--wall LINK:Q_WALL[:STIFFNESS[:SIDE]]`` as simulate's ``disturbance``."""
    if text is None:
        return None
    parts = text.split(":")
    try:
        if not 2 <= len(parts) <= 4:
            raise ValueError
        link, q_wall = int(parts[0]), float(parts[1])
        rest = [float(v) for v in parts[2:]]
    except ValueError:
        raise ParameterError(
            f"--wall = {text!r} is not LINK:Q_WALL[:STIFFNESS[:SIDE]] (e.g. 1:0.25:5e3)",
            "--wall",
        ) from None
    if not 1 <= link <= n:
        raise ParameterError(f"--wall joint {link} does not exist: valid are 1..{n}", "--wall")
    kw: dict[str, float] = {"q_wall": q_wall}
    if rest:
        kw["stiffness"] = rest[0]
    if len(rest) > 1:
        if rest[1] not in (1.0, -1.0):
            raise ParameterError(f"--wall side = {rest[1]:g} must be +1 or -1", "--wall")
        kw["side"] = rest[1]
    return {link: Wall(**kw)}


def add_observer_options(
    p: argparse.ArgumentParser, *, sensor: bool, auto: str, band_note: str = ""
) -> None:
    """The options of ``--observer`` (which each command adds with its own help): the gain,
    the torque source (``sensor``: where the plant's spring torque is known), the
    threshold (``auto``: how the command calibrates it), the band-pass and the reaction.
    Their defaults are the library's (:class:`varistiff.Observer`, :data:`REACTIONS`)."""
    p.add_argument(
        "--observer-gain", type=float, default=None,
        help=f"with --observer: K_O (1/s, > 0; default {DEFAULT_GAIN:g})",
    )
    if sensor:
        p.add_argument(
            "--observer-torque", default=TORQUE_SOURCES[0], choices=TORQUE_SOURCES,
            help="with --observer: the observer's spring torque tau_J, from the measured "
            "deflection through the model's element (default) or a simulated joint-torque "
            "sensor (the plant's true spring torque, docs/safety.md)",
        )
    p.add_argument(
        "--threshold", default="auto",
        help="with --observer: detection threshold (N m, > 0), one per joint T1,T2,..., or "
        f"auto (default: {auto})",
    )
    p.add_argument(
        "--band", default=None, metavar="LOW:HIGH",
        help="with --observer: a first-order band-pass on the residual before the threshold "
        f"(Hz; LOW >= 0, 0: no high-pass; HIGH > LOW, inf: no low-pass){band_note}",
    )
    p.add_argument(
        "--reaction", default=REACTIONS[0], choices=REACTIONS,
        help="with --observer: the reaction from the control step after a detection "
        "(default none; stiffness: the softest presets, float: motor torque g(q), retract: "
        "the reference held 0.1 rad back along the residual)",
    )


def _observer(args: argparse.Namespace) -> Observer | None:
    """``--observer`` and its options as an :class:`Observer` (None without it)."""
    band_text = getattr(args, "band", None)
    torque = getattr(args, "observer_torque", "deflection")
    given = (
        args.observer_gain is not None
        or torque != "deflection"
        or args.threshold != "auto"
        or args.reaction != "none"
        or band_text is not None
    )
    if not args.observer:
        if given:
            raise ParameterError(
                "--observer-gain, --observer-torque, --threshold, --band and --reaction "
                "need --observer",
                "--observer",
            )
        return None
    threshold: float | str | list[float] = args.threshold
    if threshold != "auto":
        try:
            values = [float(v) for v in args.threshold.split(",")]
        except ValueError:
            raise ParameterError(
                f"--threshold = {args.threshold!r} is not a number (N m), a list T1,T2,... "
                "or auto", "--threshold",
            ) from None
        threshold = values[0] if len(values) == 1 else values
    gain = DEFAULT_GAIN if args.observer_gain is None else args.observer_gain
    return Observer(gain=gain, threshold=threshold, band=band(band_text), torque=torque)


def run_commands(args: argparse.Namespace) -> int:
    """``--robot R --controller none --commands FILE``: the robot command table (columns
    ``t``, ``tau_m_i``, ``sigma_d_i``[, ``sigma_i``], e.g. optimize throw's commands.csv)
    played open loop on the core's robot plant (:func:`varistiff.optimal.commands.
    replay_robot`); writes trajectory.csv (the nodes) and summary.json (``final``)."""
    if args.controller != "none":
        raise ParameterError(
            f"--commands plays a command table open loop: it needs --controller none, not "
            f"{args.controller}", "--controller")
    if args.stream or args.observer or args.impact or args.q1 or getattr(args, "wall", None):
        raise ParameterError("--commands takes none of --stream, --observer, --impact, --q1, "
                             "--wall", "--commands")
    arm = robot(args.robot, joints=joints_arg(args.joints))
    q0 = _floats("--q0", args.q0)
    read_commands(args.commands, arm.n)  # a malformed file: exit 2 before anything is written
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    rep = replay_robot(arm, args.commands, model=args.model or "reduced",
                       physics_rate=args.physics_rate, q0=q0)
    names = ("theta", "q", "sigma", "dtheta", "dq")
    with open(out_dir / "trajectory.csv", "w") as fh:
        cols = ["t"] + [f"{k}_{i}" for k in names for i in range(1, arm.n + 1)]
        fh.write(",".join(cols) + "\n")
        for r in range(len(rep["t"])):
            row = [rep["t"][r]] + [v for k in names for v in rep[k][r]]
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
    final = {"t": float(rep["t"][-1])}
    final.update({k: [float(v) for v in rep[k][-1]] for k in names})
    summary = {"robot": arm.name, "joints": [j.name for j in arm.joints],
               "commands": str(args.commands), "model": args.model or "reduced",
               "final": final, "trajectory": {"path": str(out_dir / "trajectory.csv")}}
    (out_dir / "summary.json").write_text(dumps(summary) + "\n")
    print(json.dumps({"out": str(out_dir), "final": final}))
    return 0


def robot_case(args: argparse.Namespace) -> RunCase:
    """A robot's run (:class:`.simulate_run.RunCase`): the per-joint move of
    ``--reference``/``--q0``/``--q1``, ``--impact``, ``--wall``, the observer and the
    sampling-aware design; metrics are the worst joint's (none over a streamed log, of
    which only the last segment stays in memory)."""
    if args.reference not in ("step", "hold"):
        raise ParameterError(
            f"--reference = {args.reference!r} is not available with --robot: valid are "
            "step, hold",
            "--reference",
        )
    arm = robot(args.robot, joints=joints_arg(args.joints))
    impact = _impact(args.impact)
    if impact is not None and not 1 <= impact[0] <= arm.n:
        raise ParameterError(
            f"--impact joint {impact[0]} does not exist: valid are 1..{arm.n}", "--impact"
        )
    observer = _observer(args)
    wall = _wall(getattr(args, "wall", None), arm.n)
    kw = dict(
        preset=args.preset,
        reference=args.reference,
        amplitude=args.amplitude,
        q0=_floats("--q0", args.q0),
        q1=_floats("--q1", args.q1),
        t0=STEP_T0,
        move_duration=STEP_DURATION,
        integrator=args.integrator,  # the core's names (IntegratorSpec::from_name)
        impact=impact,
        # --design: of state-feedback and modal (default: the core's robot default)
        **({} if getattr(args, "design", None) is None else {"design": args.design}),
        **({} if args.sampling_aware is None else {"sampling_aware": args.sampling_aware}),
        **({} if observer is None else {"observer": observer, "reaction": args.reaction}),
        **({} if wall is None else {"disturbance": wall}),
    )
    t_move = None if args.reference == "hold" else STEP_T0 + STEP_DURATION

    def stream(traj: Path):
        # the core writes the file; the summary holds no metric over the log
        return traj, lambda result: (None, result.params["stream"]["samples"])

    return RunCase(
        system=arm,
        controller=defaults("robot")["controller"] if args.controller is None else args.controller,
        kwargs=kw,
        title=f"{arm.name}, preset {args.preset:g}",
        metrics=lambda result: metrics.robot_run_summary(result, t_move),
        stream=stream,
        plot=lambda result, title: result.plot(),
        extra=lambda result: {} if observer is None else {
            "collision": result.params.get("collision")},
    )
