"""``varistiff simulate --robot``: one robot run, written as trajectory.csv (the columns of
:func:`varistiff.robot_results.csv_columns`; with ``--format parquet``, trajectory.parquet
holding every signal of the result), summary.json and a plot. With ``--stream`` the
trajectory is written in segments as the run goes (bounded memory for any duration, the
same columns; no plot, the result in memory holds only the last segment)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from varistiff.errors import ParameterError, SimulationInterrupted
from varistiff.robot import robot, simulate_robot

from ._common import dumps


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
        "--sampling-aware",
        action="store_true",
        help="with --robot: design the scheduled gains for the loop sampled at --control-rate "
        "(default: the paper's continuous design)",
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


def run_robot(args: argparse.Namespace) -> int:
    """Runs ``simulate`` for ``--robot``; nothing is written when the input is bad (the
    output directory is made just before the run). Ctrl-C writes the partial outputs,
    marks them ``partial`` in summary.json and exits 130."""
    from varistiff import _core

    _core.check_tolerance(args.rtol, args.atol)
    if args.reference not in ("step", "hold"):
        raise ParameterError(
            f"--reference = {args.reference!r} is not available with --robot: valid are "
            "step, hold",
            "--reference",
        )
    if args.memory_limit is not None:
        from varistiff.long_run import parse_bytes

        parse_bytes(args.memory_limit, "--memory-limit")
    arm = robot(args.robot, joints=joints_arg(args.joints))
    q0 = _floats("--q0", args.q0)
    q1 = _floats("--q1", args.q1)
    impact = _impact(args.impact)
    if impact is not None and not 1 <= impact[0] <= arm.n:
        raise ParameterError(
            f"--impact joint {impact[0]} does not exist: valid are 1..{arm.n}", "--impact"
        )
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    fmt = getattr(args, "format", "csv")
    traj = out_dir / f"trajectory.{'parquet' if fmt == 'parquet' else 'csv'}"
    partial = False
    try:
        result = simulate_robot(
            arm,
            args.controller,
            preset=args.preset,
            reference=args.reference,
            amplitude=args.amplitude,
            q0=q0,
            q1=q1,
            t0=0.5,  # the single joint's CLI step: from 0.5 s, lasting 0.5 s
            move_duration=0.5,
            duration=args.duration,
            model=args.model,
            control_rate=args.control_rate,
            physics_rate=args.physics_rate,
            integrator="euler" if args.integrator == "semi-implicit" else args.integrator,
            rtol=args.rtol,
            atol=args.atol,
            impact=impact,
            log_rate=args.log_rate,
            memory_limit=args.memory_limit,
            progress=False if args.quiet else None,
            stream=traj if args.stream else None,
            # --design: of state-feedback and modal (default: the core's robot default)
            **({} if getattr(args, "design", None) is None else {"design": args.design}),
            sampling_aware=args.sampling_aware,
        )
    except SimulationInterrupted as exc:  # keep what was computed, then report
        result, partial = exc.result, True
    streamed = result.params.get("stream")
    if not args.stream:
        if fmt == "parquet":
            result.to_parquet(traj)
        else:
            result.to_csv(traj)
    # the summary holds no metric computed over the log, so a streamed run's is exact
    samples = streamed["samples"] if streamed else len(result["t"])
    summary = {
        "parameters": result.params,
        "completed": result.completed,
        "partial": partial,
        "error": result.error,
        "samples": samples,
        "trajectory": {"path": str(traj), "streamed": bool(args.stream), "samples": samples},
    }
    (out_dir / "summary.json").write_text(dumps(summary) + "\n")
    if partial:
        # a streamed run stopped right after a segment keeps no sample in memory
        t = result["t"]
        where = f"at t = {float(t[-1]):g} s" if len(t) else f"after {samples} samples"
        print(f"varistiff: interrupted {where}; partial outputs in {out_dir}", file=sys.stderr)
        return 130
    if not args.no_plot and not args.stream and len(result["t"]):
        import matplotlib.pyplot as plt

        fig = result.plot(out_dir / "trajectory.png")
        fig.savefig(out_dir / "trajectory.svg")
        plt.close(fig)
    if result.error is not None:
        from varistiff.errors import SimulationError

        raise SimulationError(result.error)
    print(json.dumps({"out": str(out_dir), "completed": result.completed}))
    return 0
