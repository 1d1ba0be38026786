"""``varistiff sweep STUDY.toml --out DIR [--scheduler tcp://HOST:PORT] [--workers N]
[--resume] [--chunk-size K] [--quiet]``: a study's cases on a Dask cluster
(docs/sweeps.md). Prints one JSON line; Ctrl-C keeps the finished cases and exits 130."""

from __future__ import annotations

import argparse
import json
import sys

from varistiff.errors import ParameterError, VaristiffError
from varistiff.sweep import SweepInterrupted, load_study, run_sweep

from ._common import bounded_int


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Registers ``varistiff sweep STUDY.toml --out DIR`` (see docs/sweeps.md)."""
    p = sub.add_parser("sweep", help="run a study file's cases on a Dask cluster")
    p.add_argument("study", help="study file (.toml), see docs/sweeps.md")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--scheduler", default=None, help="tcp://HOST:PORT of a dask scheduler (default: local)"
    )
    p.add_argument(
        "--workers",
        type=bounded_int("--workers", 1, 1024),
        default=2,
        help="local worker processes (without --scheduler)",
    )
    p.add_argument("--resume", action="store_true", help="run only the cases missing in --out")
    p.add_argument(
        "--chunk-size",
        type=bounded_int("--chunk-size", 1, 100_000),
        default=None,
        help="cases per task (default: sized so that a task takes about 0.25 s)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


class _Bar:
    """A rich progress bar of cases on stderr: done/total, rate (cases/s) and ETA."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.label, self.enabled = label, enabled
        self.bar = self.task = None

    def __enter__(self):
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TaskProgressColumn(),
                TextColumn("{task.fields[rate]}"),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self.bar.__enter__()
        return self

    def __call__(self, done: int, total: int) -> None:
        import time

        if self.bar is None:
            return
        if self.task is None:
            self.task = self.bar.add_task(self.label, total=total, completed=done, rate="")
            self.first = done
        if done == self.first:  # nothing run yet (the cluster is starting): no rate
            self.t0 = time.monotonic()
            return
        dt = time.monotonic() - self.t0
        rate = f"{(done - self.first) / dt:.3g} cases/s" if dt > 0 else ""
        self.bar.update(self.task, completed=done, rate=rate)

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.__exit__(*exc)


def _run(args: argparse.Namespace) -> int:
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as exc:
        raise VaristiffError(
            f"varistiff sweep needs dask.distributed and pyarrow ({exc}): "
            "pip install 'varistiff[sweep]'"
        ) from None
    study = load_study(args.study)
    if args.scheduler is not None and not args.scheduler.strip():
        raise ParameterError("--scheduler is empty: give tcp://HOST:PORT", "--scheduler")
    enabled = not args.quiet and sys.stderr.isatty()
    try:
        with _Bar(f"sweep {study.name}", enabled) as bar:
            res = run_sweep(
                study,
                args.out,
                scheduler=args.scheduler,
                workers=args.workers,
                resume=args.resume,
                chunk=args.chunk_size,
                progress=bar,
            )
    except SweepInterrupted as exc:
        print(
            f"varistiff: {exc}; they are kept in {exc.out} (--resume completes the sweep)",
            file=sys.stderr,
        )
        return 130
    except OSError as exc:  # e.g. a scheduler that does not answer
        if args.scheduler is None:
            raise
        raise ParameterError(f"--scheduler {args.scheduler}: {exc}", "--scheduler") from None
    print(json.dumps(res.to_dict()))
    return 0
