"""``varistiff reproduce --out DIR``: every figure of the paper, summary.json, report.html."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.table import Table


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper's figures and claims")
    p.add_argument("--out", default="reproduce-out", help="output directory")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from varistiff.paper.reproduce import FIGURES, reproduce

    console = Console(stderr=False)
    err = Console(stderr=True)
    done = {"n": 0}

    def progress(label: str) -> None:
        done["n"] += 1
        err.print(f"[{done['n']}/{len(FIGURES)}] {label}")

    res = reproduce(args.out, progress)
    table = Table(title="Claims of the paper against our measurements")
    table.add_column("figure")
    table.add_column("claim")
    table.add_column("measured")
    table.add_column("status")
    for c in res["claims"]:
        status = "[green]reproduced[/]" if c.reproduced else "[red]NOT reproduced[/]"
        table.add_row(c.figure, c.text, c.measured, status)
    console.print(table)
    n_ok = sum(c.reproduced for c in res["claims"])
    console.print(
        f"{n_ok}/{len(res['claims'])} claims reproduced. "
        f"Report: {res['report']}  (figures, summary.json in {args.out})"
    )
    sys.stdout.flush()
    return 0
