"""The sweep engine: a study's cases, in chunks, as tasks of a ``dask.distributed`` cluster.

Without a scheduler address a ``LocalCluster`` on 127.0.0.1 (processes, one thread each,
no dashboard); with one, ``distributed.Client(address)``: the same code path. Each finished
chunk is written at once (:class:`~varistiff.sweep.store.Store`), so an interrupt keeps
what is done and ``resume`` runs only the missing cases.

Failure semantics (docs/sweeps.md):
- a case that fails records its typed error in its row (``error``, ``error_class``);
- a worker that dies: the scheduler reassigns its tasks; a result lost with its worker
  is submitted again, up to ``RESUBMIT`` times;
- a task that raises (a bug, not a case's error) or keeps killing its workers (Dask's
  ``KilledWorker``, e.g. a case that crashes the process) is split into single cases, and
  a single case that still fails records that exception as its error (``KilledWorker``);
- every case is written exactly once: a chunk's rows are written by the client when the
  chunk's future first completes.
"""

from __future__ import annotations

import contextlib
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from varistiff.errors import ParameterError
from varistiff.sim.interrupts import FirstSigintStops
from varistiff.sweep.plot import summary_plot
from varistiff.sweep.run import _fail, _row, case_seconds, run_chunk
from varistiff.sweep.store import Store
from varistiff.sweep.study import Study

RESUBMIT = 3
#: Target wall time of one task (s): long enough that Dask's per-task cost (~1 ms) is
#: small, short enough to balance the load and to lose little on an interrupt.
TASK_SECONDS = (0.03, 0.25, 1.0)


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep; ``done`` of ``total`` cases are kept in ``out``."""

    def __init__(self, done: int, total: int, out: Path) -> None:
        super().__init__(f"sweep interrupted after {done} of {total} cases")
        self.done, self.total, self.out = done, total, out


@dataclass
class SweepResult:
    """What a sweep did: ``cases`` in cases.parquet, ``failed`` of them with an error,
    ``ran`` cases run now (the rest were done before a resume), wall ``seconds``."""

    out: Path
    cases: int
    failed: int
    ran: int
    chunks: int
    seconds: float
    workers: int

    def to_dict(self) -> dict[str, Any]:
        """The summary as plain JSON-able values (counts, seconds, paths as strings)."""
        return {
            "out": str(self.out),
            "cases": self.cases,
            "failed": self.failed,
            "ran": self.ran,
            "chunks": self.chunks,
            "seconds": self.seconds,
            "workers": self.workers,
        }


def chunk_size(study: Study, n_missing: int, workers: int) -> int:
    """Cases per task: each task at least ``TASK_SECONDS[0]``, about ``TASK_SECONDS[1]``
    when there are enough cases for every worker, at most ``TASK_SECONDS[2]``."""
    est = case_seconds(study)
    lo, mid, hi = (max(1, math.ceil(t / est)) for t in TASK_SECONDS)
    balanced = max(1, math.ceil(n_missing / (4 * max(workers, 1))))
    return max(1, min(max(lo, min(mid, balanced)), hi, max(n_missing, 1)))


def local_cluster(workers: int | None = None):
    """A LocalCluster on 127.0.0.1: ``workers`` processes (default 2) of one thread each,
    no dashboard, no worker profiler. Each worker's core batch uses cores / workers
    threads (the core's rayon pool, ``RAYON_NUM_THREADS``), so that the workers do not
    oversubscribe the cores."""
    import os

    import dask
    from distributed import LocalCluster

    n = workers or 2
    threads = max(1, (os.cpu_count() or 1) // n)
    # no statistical profiler in the workers: it samples the running task every 10 ms,
    # tens of per cent of CPU on short tasks (benchmarks/sweep_throughput.py)
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
            # the scheduler's plain HTTP routes (no dashboard) on a free port, not 8787
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
            silence_logs=logging.ERROR,
            env={"RAYON_NUM_THREADS": os.environ.get("RAYON_NUM_THREADS", str(threads))},
        )


@contextlib.contextmanager
def _workers_ignore_sigint():
    """SIGINT ignored while the LocalCluster spawns its workers: an ignored signal stays
    ignored across exec, so a Ctrl-C at the terminal (sent to the whole process group)
    reaches only this process, which ends the cluster, instead of printing a traceback
    from every worker. (A Ctrl-C during the start-up itself is dropped: blocking the
    signal instead would keep it, but only for the threads that block it, and a signal
    sent to the process goes to any thread that does not.)"""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


class _Cluster:
    """The client of a sweep and how to end it: ``close()`` in order when the work is
    done, ``abort()`` at once on Ctrl-C (the results in flight are not wanted)."""

    def __init__(self, client, local=None) -> None:
        self.client, self.local = client, local

    def close(self) -> None:
        self.client.close()
        if self.local is not None:
            self.local.close()

    def abort(self, futures=()) -> None:
        """Ends the sweep's work within tens of ms (an orderly close of a LocalCluster
        waits for its workers' running tasks, 1.6 to 2 s measured): our own LocalCluster's
        nannies are told not to restart their workers, the worker processes are killed
        (by their process ids), then the cluster is closed; on a cluster we only connected
        to, our tasks are cancelled and the client closed, the workers left running.
        Dask's shutdown messages are silenced."""
        import os
        import signal

        for name in ("distributed", "tornado", "asyncio"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            if self.local is not None:
                for nanny in list(self.local.workers.values()):
                    # a nanny restarts a worker that dies, unless it is closing gracefully
                    with contextlib.suppress(Exception):
                        nanny.close_gracefully("varistiff: interrupted")
                    proc = getattr(getattr(nanny, "process", None), "process", None)
                    pid = getattr(proc, "pid", None)
                    if pid is not None:
                        with contextlib.suppress(OSError):
                            os.kill(pid, signal.SIGKILL)
                self.client.close(timeout=0.5)  # its workers are gone: nothing to wait for
                self.local.close(timeout=1)
            else:
                self.client.cancel(list(futures))
                self.client.close(timeout=2)
        except (Exception, KeyboardInterrupt):
            pass


def _cluster(scheduler: str | None, workers: int | None) -> _Cluster:
    """The client for a scheduler address, or for a new LocalCluster."""
    from distributed import Client

    if scheduler is not None:
        try:
            return _Cluster(Client(scheduler, timeout="20s"))
        except (ValueError, TypeError) as exc:  # not an address (OSError: no answer)
            raise ParameterError(
                f"scheduler = {scheduler!r} is not a scheduler address ({exc}): give "
                "tcp://HOST:PORT",
                "scheduler",
            ) from None
    with _workers_ignore_sigint():
        cluster = local_cluster(workers)
    return _Cluster(Client(cluster), cluster)


def _n_workers(client) -> int:
    info = client.scheduler_info()
    return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))


def _single_case_rows(study: Study, ids: list[int], exc: BaseException) -> list[dict]:
    """Rows of cases whose task raised (a bug, not a case's typed error)."""
    return [_fail(_row(study, study.case(i)), exc) for i in ids]


def _chunks(study: Study, missing: list[int], chunk: int | None, n_workers: int) -> list:
    """The missing cases, in the study's run order, as chunks of tasks."""
    order = study.run_order(missing)
    k = chunk or chunk_size(study, len(order), n_workers)
    return [order[i : i + k] for i in range(0, len(order), k)]


def _results(
    client, study: Study, chunks: list[list[int]], stop: Callable[[], bool], pending: dict
):
    """Submits ``chunks`` and yields each chunk's (rows, trajectories) as it completes,
    with the failure semantics of this module; raises KeyboardInterrupt as soon as
    ``stop()`` (SIGINT, a cancel) says so (looked at every ``POLL`` s). ``pending``: the
    futures not yet done (filled here)."""
    from distributed import as_completed

    def submit(ids: list[int], attempt: int = 0):
        fut = client.submit(run_chunk, study, ids, pure=False, retries=1)
        pending[fut] = (ids, attempt)
        return fut

    queue = as_completed([submit(c) for c in chunks])
    while not queue.is_empty():
        if stop():
            raise KeyboardInterrupt
        if not queue.has_ready():
            time.sleep(POLL)
            continue
        for fut in queue.next_batch(block=False):
            ids, attempt = pending.pop(fut)
            state, value = _outcome(fut)
            if state == "ok":
                yield value
                continue
            if state == "lost" and attempt < RESUBMIT:  # went with a worker
                queue.add(submit(ids, attempt + 1))
                continue
            if len(ids) > 1:  # raised, or killed its workers: isolate the case
                for i in ids:
                    queue.add(submit([i], attempt))
                continue
            exc = value
            if state == "lost":
                exc = RuntimeError(
                    f"case {ids[0]} was lost {attempt + 1} times with its workers ({value})"
                )
            yield _single_case_rows(study, ids, exc), {}


#: Seconds between two looks of the client at its futures and at SIGINT.
POLL = 0.01


def run_sweep(
    study: Study,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    chunk: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_chunk: Callable[[int], None] | None = None,
    plot: bool = True,
) -> SweepResult:
    """Runs ``study``, writing DIR ``out`` (see :mod:`varistiff.sweep.store`).

    scheduler: ``tcp://HOST:PORT`` of a running ``dask.distributed`` scheduler, or None for
    a LocalCluster of ``workers`` processes (default 2). resume: run only the cases missing
    in ``out``. chunk: cases per task (None: sized from the study, see :func:`chunk_size`).
    progress(done, total): called as cases finish (``done`` counts cases from before a
    resume). on_chunk(n_written): called after each chunk is written (tests use it).
    plot: write DIR/summary.png (see :mod:`varistiff.sweep.plot`).
    Ctrl-C raises :class:`SweepInterrupted` after writing cases.parquet of the cases done.
    """
    t0 = time.monotonic()
    store = Store(out, study, resume)
    total = study.n_cases
    done_ids = store.done_ids()
    missing = [i for i in range(total) if i not in done_ids]
    done = total - len(missing)
    if progress is not None:
        progress(done, total)
    ran, n_chunks, n_workers = 0, 0, 0
    cluster, pending = None, {}
    try:
        if missing:
            cluster = _cluster(scheduler, workers)
            n_workers = _n_workers(cluster.client)
            if progress is not None:  # the cluster is up: the rate counts from here
                progress(done, total)
            chunks = _chunks(study, missing, chunk, n_workers)
            n_chunks = len(chunks)
            with FirstSigintStops() as sigint:  # ``hit``: checked between chunks
                results = _results(cluster.client, study, chunks, lambda: sigint.hit, pending)
                for rows, trajectories in results:
                    store.write_chunk(rows, trajectories)
                    ran += len(rows)
                    done += len(rows)
                    if progress is not None:
                        progress(done, total)
                    if on_chunk is not None:
                        on_chunk(done)
    except KeyboardInterrupt:
        if cluster is not None:
            cluster.abort(pending)
            cluster = None
        store.merge()
        raise SweepInterrupted(done, total, store.dir) from None
    finally:
        if cluster is not None:
            cluster.close()
    table = store.merge()
    if plot:
        summary_plot(study, table, store.dir / "summary.png")
    failed = sum(e is not None for e in table["error_class"].to_pylist())
    return SweepResult(
        store.dir, table.num_rows, failed, ran, n_chunks, time.monotonic() - t0, n_workers
    )


def run_rows(
    study: Study,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk: int | None = None,
    control: Any = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[dict], bool]:
    """Runs every case of ``study`` on Dask (as :func:`run_sweep`, without an output
    directory) and returns (rows of the finished cases, interrupted). Ctrl-C or
    ``control.cancel()`` stops it: the cluster is closed and the rows done are returned
    with ``interrupted`` True."""
    rows: list[dict] = []
    total = study.n_cases
    cluster, pending = _cluster(scheduler, workers), {}
    stopped = False
    try:
        chunks = _chunks(study, list(range(total)), chunk, _n_workers(cluster.client))
        with FirstSigintStops() as sigint:  # ``hit``: checked between chunks

            def stop() -> bool:
                return sigint.hit or (control is not None and control.cancelled)

            if progress is not None:
                progress(0, total)
            for chunk_rows, _ in _results(cluster.client, study, chunks, stop, pending):
                rows += chunk_rows
                if progress is not None:
                    progress(len(rows), total)
            stopped = stop()
    except KeyboardInterrupt:
        stopped = True
        cluster.abort(pending)
        cluster = None
    finally:
        if cluster is not None:
            cluster.close()
    return rows, stopped


def _outcome(fut) -> tuple[str, Any]:
    """("ok", result), ("error", the exception the task raised) or ("lost", reason): a
    task cancelled or whose result went with its worker."""
    import asyncio

    if fut.status == "error":
        return "error", fut.exception()
    if fut.status != "finished":
        return "lost", fut.status
    try:
        return "ok", fut.result()
    except (Exception, asyncio.CancelledError) as exc:  # the data died with its worker
        return "lost", exc
