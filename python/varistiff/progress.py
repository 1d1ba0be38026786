"""Progress display for long runs: the core releases the GIL, so the work runs in a worker
thread while a rich spinner with elapsed time runs here (on stderr, off when not a TTY)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import wait as _wait
from typing import TypeVar

T = TypeVar("T")


def run_with_progress(label: str, fn: Callable[[], T], enabled: bool | None = None) -> T:
    """Runs ``fn()`` and shows ``label`` with a spinner and elapsed time meanwhile."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return fn()
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with ThreadPoolExecutor(max_workers=1) as pool:
        future = pool.submit(fn)
        with Progress(
            SpinnerColumn(),
            TextColumn("{task.description}"),
            TimeElapsedColumn(),
            transient=True,
        ) as progress:
            progress.add_task(label, total=None)
            while not future.done():
                progress.refresh()
                future_wait(future, 0.1)
        return future.result()


def future_wait(future, seconds: float) -> None:
    """Waits up to ``seconds`` for ``future`` to finish."""
    _wait([future], timeout=seconds)
