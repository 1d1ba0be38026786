"""A study's chunks run in this process, one after the other, without a cluster.

Each chunk is :func:`~varistiff.sweep.run.run_chunk`, the same function a Dask task runs:
one ``simulate_batch`` on all cores (the core's rayon pool), then the metrics. This is
the default of ``varistiff robustness``: a LocalCluster costs seconds to start
(docs/sweeps.md), the in-process chunks none. Chunks are small (about
:data:`CHUNK_SECONDS` of wall time), so Ctrl-C stops within one look of the core (a few
ms), keeps every finished case, and leaves only the interrupted chunk's few finished
cases to measure.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

from varistiff.errors import SimulationInterrupted
from varistiff.sim.interrupts import FirstSigintStops
from varistiff.sim.long_run import RunControl
from varistiff.sim.progress import SimulationProgress
from varistiff.sweep.run import ChunkInterrupted, case_seconds, run_chunk
from varistiff.sweep.study import Study

#: Target wall time of one in-process chunk (s) on all cores.
CHUNK_SECONDS = 0.1


def chunk_size(study: Study, cores: int | None = None) -> int:
    """Cases per chunk: about :data:`CHUNK_SECONDS` of work on ``cores`` (default: this
    machine's), a multiple of the cores so that the batch keeps them all busy."""
    cores = max(1, cores or os.cpu_count() or 1)
    per_core = max(1, math.ceil(CHUNK_SECONDS / case_seconds(study)))
    return per_core * cores


def run_rows(
    study: Study,
    *,
    chunk: int | None = None,
    control: Any = None,
    progress: bool | None | Callable[[int, int], None] = None,
) -> tuple[list[dict], bool]:
    """Runs every case of ``study`` here; returns (rows of the finished cases,
    interrupted). Ctrl-C (SIGINT on the main thread) or ``control.cancel()`` stops the
    running chunk and keeps its finished cases. progress: None (a bar of simulated time on
    a terminal for runs beyond 2 s), False, or a callable ``(done, total)`` of cases."""
    control = control if control is not None else RunControl()
    ids = study.run_order(range(study.n_cases))
    k = chunk or chunk_size(study)
    report = progress if callable(progress) else None
    bar = None if callable(progress) else progress
    periods = round(study_seconds(study) * 1000.0) * len(ids)  # at 1 kHz (robustness)
    rows: list[dict] = []
    stopped = False
    with (
        SimulationProgress(control, periods, 1000.0, study.name, bar),
        FirstSigintStops(control.cancel) as sigint,
    ):
        for a in range(0, len(ids), k):
            if control.cancelled:
                stopped = True
                break
            try:
                done, _ = run_chunk(study, ids[a : a + k], control)
            except ChunkInterrupted as exc:
                rows += exc.rows
                stopped = True
                break
            except SimulationInterrupted:  # a chunk of another kind: its cases are lost
                stopped = True
                break
            rows += done
            if report is not None:
                report(len(rows), len(ids))
    return rows, stopped or sigint.hit or control.cancelled


def study_seconds(study: Study) -> float:
    """Simulated seconds of one case (for the progress bar)."""
    if study.kind != "simulate":
        return study.robustness.case_seconds()
    return float(study.base["scenario"]["duration"])
