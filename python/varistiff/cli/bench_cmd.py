"""``varistiff bench [--json] [--quick] [--clock cpu|wall] [--precision]``: varistiff against
the SciPy, python-control and MuJoCo baselines of ``benchmarks/`` (run from the root of a
clone). ``--precision``: the work-precision benchmark instead (:mod:`varistiff.bench.precision`).

Agreement checks come first; the exit status is 1 when one fails (the timings are still
printed, flagged). ``--json`` prints the whole result as one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import sys

from varistiff.bench import arm as bench_arm
from varistiff.bench import baselines as bench
from varistiff.bench import precision as bench_precision
from varistiff.errors import ParameterError

from ._common import dumps


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser(
        "bench",
        help="benchmark against the SciPy, python-control and MuJoCo baselines",
        description="Runs benchmarks/compare.py with varistiff plugged in on the same joint "
        "and scenario, plus the Python call overhead and the batch speed-up. Run it from "
        "the repository root: the baselines are not part of an installed package.",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument(
        "--quick", action="store_true", help="1 repeat, shorter runs (~20 s instead of ~60 s)"
    )
    p.add_argument(
        "--clock",
        choices=("cpu", "wall"),
        default="cpu",
        help="clock of the single-threaded timings (default cpu: process CPU time, robust "
        "when other jobs share the cores); the batch speed-up is always wall time",
    )
    p.add_argument(
        "--no-arm",
        action="store_true",
        help="skip the arm benchmark (arm7 with VSA joints against Pinocchio and MuJoCo loops)",
    )
    p.add_argument(
        "--precision",
        action="store_true",
        help="the work-precision benchmark instead: error against a reference and cost per "
        "simulated second of our RK4 and adaptive integrators, SciPy DOP853/Radau/LSODA and "
        "MuJoCo, with the ratios at equal error (--quick: ~30 s)",
    )
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="with --precision: also write the work-precision diagram (PNG, SVG or PDF)",
    )
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console

    err = Console(stderr=True)
    if args.precision and args.no_arm:
        raise ParameterError(
            "--no-arm belongs to the default bench; --precision runs its own cases", "no_arm"
        )
    if args.plot and not args.precision:
        raise ParameterError("--plot needs --precision (the work-precision diagram)", "plot")
    bench.import_compare()  # before any output: one line and exit 2 outside a clone

    def progress(msg: str) -> None:
        if not args.json:
            err.print(f"[dim]{msg}...[/]")

    if args.precision:
        res = bench_precision.run(quick=args.quick, clock=args.clock, progress=progress)
        if args.json:
            print(dumps(res))
        else:
            bench_precision.print_report(res)
        if args.plot:
            bench_precision.figure(res).savefig(args.plot, dpi=110)
        sys.stdout.flush()
        return 0
    res = bench.run(quick=args.quick, clock=args.clock, progress=progress)
    if not args.no_arm:
        progress("arm7 against Pinocchio and MuJoCo loops")
        res["arm"] = bench_arm.run(quick=args.quick, clock=args.clock)
        res["ok"] = bool(res["ok"] and res["arm"].get("ok", True))
    if args.json:
        print(dumps(res))
    else:
        bench.print_report(res)
        if "arm" in res:
            bench_arm.print_report(res["arm"])
    sys.stdout.flush()
    return 0 if res["ok"] else 1
