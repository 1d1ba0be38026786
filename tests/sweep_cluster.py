"""Helpers of the sweep tests: a real ``dask.distributed`` scheduler and workers as
subprocesses on 127.0.0.1 (as ``dask scheduler`` / ``dask worker`` start them), and the
sweep CLI as a subprocess in its own process group so that a test can kill it with its
LocalCluster and leave nothing behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

TIMEOUT = 120.0


class DaskCluster:
    """A scheduler and ``n`` single-threaded workers (no nanny: killing a worker's process
    is losing that worker) in ``tmp``; ``close()`` ends exactly these processes."""

    def __init__(self, tmp: Path, n: int) -> None:
        self.tmp = Path(tmp)
        self.tmp.mkdir(parents=True, exist_ok=True)
        info = self.tmp / "scheduler.json"
        self.log = open(self.tmp / "dask.log", "w")  # noqa: SIM115 (closed in close)
        self.scheduler = self._spawn(
            "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
            "--no-dashboard", "--scheduler-file", str(info),
        )
        self.workers: list[subprocess.Popen] = []
        try:
            self.address = self._wait_address(info)
            for i in range(n):
                self.add_worker(f"w{i}")
            self.wait_for_workers(n)
        except BaseException:
            self.close()
            raise

    def _spawn(self, module: str, *args: str) -> subprocess.Popen:
        return subprocess.Popen(
            [sys.executable, "-m", module, *args], cwd=self.tmp, stdout=self.log,
            stderr=subprocess.STDOUT,
        )

    def _wait_address(self, info: Path) -> str:
        t0 = time.monotonic()
        while time.monotonic() - t0 < TIMEOUT:
            if self.scheduler.poll() is not None:
                raise RuntimeError(f"dask scheduler exited: {self.read_log()}")
            try:
                return json.loads(info.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)
        raise TimeoutError("dask scheduler did not start")

    def add_worker(self, name: str) -> subprocess.Popen:
        w = self._spawn(
            "distributed.cli.dask_worker", self.address, "--nthreads", "1", "--no-nanny",
            "--no-dashboard", "--host", "127.0.0.1", "--name", name,
            "--local-directory", str(self.tmp),
        )
        self.workers.append(w)
        return w

    def wait_for_workers(self, n: int) -> None:
        from distributed import Client

        with Client(self.address, timeout="60s") as c:
            c.wait_for_workers(n, timeout=TIMEOUT)

    def read_log(self) -> str:
        self.log.flush()
        return (self.tmp / "dask.log").read_text()

    def close(self) -> None:
        # the workers first, while their scheduler still answers: a worker terminated
        # together with its scheduler waits out its reconnection (15 s at teardown)
        for group in (self.workers, [self.scheduler]):
            for p in group:
                if p.poll() is None:
                    p.terminate()
            for p in group:
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.log.close()


def sweep_process(*args: str) -> subprocess.Popen:
    """``varistiff sweep ARGS`` in a new process group (its LocalCluster's workers too)."""
    return subprocess.Popen(
        [sys.executable, "-m", "varistiff.cli", "sweep", *args], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
    )


def kill_group(p: subprocess.Popen) -> None:
    """SIGKILL for the process group the test started (the sweep and its workers)."""
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    p.wait()


def wait_for_parts(out: Path, n: int, p: subprocess.Popen) -> int:
    """Waits until ``out/parts`` holds at least ``n`` parts (or the sweep ended)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < TIMEOUT:
        k = len(list((out / "parts").glob("part-*.parquet"))) if (out / "parts").exists() else 0
        if k >= n or p.poll() is not None:
            return k
        time.sleep(0.01)
    raise TimeoutError("no part written")
