"""The ``--robot`` branch of ``varistiff robustness``: the robot controllers' Monte-Carlo
study (:mod:`varistiff.robot_robustness`), printed as a table or JSON with the single
joint's keys per controller."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from varistiff.errors import ParameterError, SimulationInterrupted

from ._common import dumps
from .robustness_cmd import print_table
from .sweep_cmd import _Bar

_KEYS = (
    "stable_fraction",
    "settling_time_median",
    "settled_fraction",
    "residual_rms_median",
    "static_error_median",
    "energy_decay_median",
    "faster_than_pd_fraction",
)


def run_robot(args: argparse.Namespace) -> int:
    """Runs the robot study of ``args`` (``--robot``, ``--cases``, ``--seed``,
    ``--preset``, ``--scenario``, ``--design``, ``--json``, ``--out``)."""
    from varistiff.robot_robustness import CONTROLLERS, study

    if args.robot is None:
        raise ParameterError("one of --joint or --robot is required", "joint")
    if args.joint is not None:
        raise ParameterError("--joint and --robot exclude each other: give one", "robot")
    if args.plot is not None:
        raise ParameterError("--plot is not available with --robot", "plot")
    for opt in ("workers", "scheduler"):
        if getattr(args, opt, None) is not None:
            raise ParameterError(
                f"--{opt} is not available with --robot: a robot study runs in this process",
                opt,
            )
    ctrls = dict(CONTROLLERS)
    if args.design in ("robust", "paper"):
        # one design of the scheduled controllers (default: both, as separate entries)
        ctrls = {
            "state-feedback": {"controller": "state-feedback", "design": args.design},
            "modal": {"controller": "modal", "design": args.design},
            "fixed-gain": ctrls["fixed-gain"],
            "pd": ctrls["pd"],
        }
    try:
        # a bar of cases (rate, ETA) on a terminal, as the sweep's
        with _Bar(f"robustness {args.robot}", not args.quiet and sys.stderr.isatty()) as bar:
            res = study(args.robot, args.cases, args.seed, preset=args.preset,
                        scenario=args.scenario, controllers=ctrls, progress=bar)
        partial = False
    except SimulationInterrupted as exc:  # keep the draws every controller finished
        res, partial = exc.result, True
    res.pop("partial", None)
    out = None
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").write_text(dumps({"partial": partial, **res}) + "\n")
    _report(args, res, partial)
    if partial:
        where = f"; partial outputs in {out}" if out is not None else ""
        print(
            f"varistiff: interrupted after {res['cases']} of {args.cases} cases per "
            f"controller{where}",
            file=sys.stderr,
        )
        return 130
    return 0


def _report(args: argparse.Namespace, res: dict, partial: bool) -> None:
    """The study as JSON (the keys per controller) or as a table."""
    if args.json:
        slim = {
            **res,
            "controllers": {
                k: {m: v[m] for m in _KEYS if m in v} for k, v in res["controllers"].items()
            },
        }
        print(dumps({"partial": True, **slim} if partial else slim))
        return
    title = (
        f"robustness of {res['robot']} ({args.scenario}, preset {args.preset}): "
        f"{res['cases']} cases, seed {args.seed}" + (" (partial: interrupted)" if partial else "")
    )
    print_table(title, res["controllers"], args.scenario == "impact")
