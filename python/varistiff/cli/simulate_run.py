"""The one path of ``varistiff simulate`` for a joint and a robot: the run, its outputs
(trajectory, summary.json with the same keys, the plot), Ctrl-C and errors. What differs
between a joint and a robot is the scenario the command line describes (a joint's
reference against per-joint moves, impacts, walls, the observer): each builds a
:class:`RunCase`, ``simulate_cmd._joint_case`` and ``simulate_robot_cmd.robot_case``.

summary.json: ``parameters``, ``completed``, ``partial``, ``error``, ``samples``,
``metrics`` (docs/metrics.md: ``settling_time``, ``overshoot``, ``residual_rms``, ...;
a robot's are its worst joint's), ``trajectory`` (``path``, ``streamed``, ``samples``),
``min_sampled_damping``, and the case's own keys (``collision`` with the observer,
``metrics_note`` for a streamed joint).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from varistiff.errors import SimulationError, SimulationInterrupted
from varistiff.results.plots import save
from varistiff.sim.dispatch import simulate

from ._common import dumps


@dataclass
class RunCase:
    """One run as the command line describes it.

    system: a :class:`varistiff.Joint` or :class:`varistiff.Robot`; controller and kwargs:
    what :func:`varistiff.simulate` takes besides the run options of :func:`run_options`;
    metrics: the run's metrics from its result (docs/metrics.md); stream: given the
    trajectory path, what ``simulate(stream=...)`` takes and a function that closes it and
    returns the metrics of the streamed run (None: none over the log) and its samples;
    extra: the case's own summary keys from the result; plot: the figure of a result.
    """

    system: Any
    controller: Any
    kwargs: dict[str, Any]
    title: str
    metrics: Callable[[Any], dict[str, Any]]
    stream: Callable[[Path], tuple[Any, Callable[[Any], tuple[dict | None, int]]]]
    plot: Callable[[Any, str], Any]
    extra: Callable[[Any], dict[str, Any]] = field(default=lambda result: {})


def run_options(args: argparse.Namespace) -> dict[str, Any]:
    """The options every run takes from the command line, as ``simulate`` keywords."""
    return dict(
        duration=args.duration,
        model=args.model,
        control_rate=args.control_rate,
        physics_rate=args.physics_rate,
        rtol=args.rtol,
        atol=args.atol,
        log_rate=args.log_rate,
        memory_limit=args.memory_limit,
        progress=False if args.quiet else None,
    )


def write_trajectory(result: Any, path: Path, fmt: str) -> None:
    """``result.to_csv`` or ``result.to_parquet``: in bulk, from the result's buffer."""
    if fmt == "parquet":
        result.to_parquet(path)
    else:
        result.to_csv(path)


def execute(args: argparse.Namespace, case: RunCase) -> int:
    """Runs ``case``; writes trajectory, summary.json and the plot to ``args.out`` (made
    just before the run: bad input has written nothing). Ctrl-C writes the partial
    outputs, marked ``partial``, and exits 130; a diverged run writes what it computed,
    then raises its :class:`SimulationError` (exit 2)."""
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    traj = out_dir / f"trajectory.{'parquet' if args.format == 'parquet' else 'csv'}"
    stream, close = case.stream(traj) if args.stream else (None, None)
    kw = {**run_options(args), **case.kwargs, "raise_on_error": False}
    if stream is not None:
        kw["stream"] = stream
    partial = False
    try:
        result = simulate(case.system, case.controller, **kw)
    except SimulationError as exc:  # a failure before the log: keep what was computed
        result = exc.partial
    except SimulationInterrupted as exc:
        result, partial = exc.result, True
    if close is not None:
        metrics, samples = close(result)
    else:
        write_trajectory(result, traj, args.format)
        metrics, samples = case.metrics(result), result.n_samples
    summary = {
        "parameters": result.params,
        "completed": result.completed,
        "partial": partial,
        "error": result.error,
        "samples": samples,
        "metrics": {} if metrics is None else metrics,
        "trajectory": {"path": str(traj), "streamed": stream is not None, "samples": samples},
        "min_sampled_damping": result.params.get("min_sampled_damping"),
        **case.extra(result),
    }
    (out_dir / "summary.json").write_text(dumps(summary) + "\n")
    if partial:
        # a streamed run stopped right after a segment keeps no sample in memory
        t = result["t"]
        where = f"at t = {float(t[-1]):g} s" if len(t) else f"after {samples} samples"
        print(f"varistiff: interrupted {where}; partial outputs in {out_dir}", file=sys.stderr)
        return 130
    if not args.no_plot and stream is None and result.n_samples:
        save(case.plot(result, case.title), str(out_dir / "trajectory"))
    if result.error is not None:
        raise SimulationError(result.error)
    print(json.dumps({"out": str(out_dir), "completed": result.completed,
                      **summary["metrics"]}, default=str))  # fmt: skip
    return 0
