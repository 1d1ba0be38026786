"""``varistiff reproduce --out DIR``: every figure of the paper, summary.json, report.html."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.table import Table


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers this sub-command (its options and handler) on ``sub``."""
    p = sub.add_parser("reproduce", help="reproduce the paper's figures and claims")
    p.add_argument("--out", default="reproduce-out", help="output directory")
    p.add_argument(
        "--testbed-seed",
        type=int,
        default=0,
        help="seed of the test bed of Figs. 15-17 (mismatch draw and sensor noise)",
    )
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from varistiff.paper.reproduce import FIGURES, reproduce  # here: pandas; CLI starts without

    # wide enough for the tables when the output is not a terminal (a log, a pipe)
    console = Console(stderr=False, width=None if sys.stdout.isatty() else 130)
    err = Console(stderr=True)
    done = {"n": 0}

    def progress(label: str) -> None:
        done["n"] += 1
        err.print(f"[{done['n']}/{len(FIGURES) + 1}] {label}")  # + the arm animation

    res = reproduce(args.out, progress, testbed_seed=args.testbed_seed)
    table = Table(title="Claims of the paper against our measurements")
    table.add_column("figure")
    table.add_column("claim")
    table.add_column("measured")
    table.add_column("status")
    for c in res["claims"]:
        status = "[green]reproduced[/]" if c.reproduced else "[red]NOT reproduced[/]"
        table.add_row(c.figure, c.text, c.measured, status)
    console.print(table)
    console.print(_metrics_table(res["summary"]))
    n_ok = sum(c.reproduced for c in res["claims"])
    console.print(
        f"{n_ok}/{len(res['claims'])} claims reproduced. "
        f"Report: {res['report']}  (figures, summary.json in {args.out})"
    )
    sys.stdout.flush()
    return 0


# The metrics shown in the terminal (all of them are in summary.json and report.html).
_SHOWN = {
    "settling_time_initial": "settle (s)",
    "overshoot": "overshoot",
    "residual_rms": "residual (rad)",
    "stiffness_variation": "k max/min",
    "achieved_damping": "damping",
    "bounds_active_fraction": "bounds",
    "velocity_overshoot": "v overshoot",
    "energy_decay_time": "E decay (s)",
}


def _metrics_table(summary: dict) -> Table:
    """Figure / case / metric rows of the main metrics of docs/metrics.md."""
    table = Table(title="Metrics per figure (docs/metrics.md)")
    table.add_column("figure")
    table.add_column("case")
    for header in _SHOWN.values():
        table.add_column(header, justify="right")
    for fig, cases in summary.items():
        if not isinstance(cases, dict):
            continue
        bed = cases.get("testbed")
        if isinstance(bed, dict):  # the test-bed runs of an experiment (Figs. 16, 17)
            cases = {k: v for k, v in cases.items() if k != "testbed"}
            cases.update({f"test bed, {k}": v for k, v in bed.items()})
        for case, values in cases.items():
            if not isinstance(values, dict) or not any(k in values for k in _SHOWN):
                continue
            cells = []
            for m in _SHOWN:
                v = values.get(m)
                cells.append("" if v is None else f"{v:.2g}")
            table.add_row(fig, case, *cells)
    return table
