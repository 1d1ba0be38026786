"""Benchmark of getting results out (issue 13, fast results): ``to_pandas`` and the other
exports of a 60 s ``qa_joint`` run (60,001 samples x every signal), and the CLI end to end,
``varistiff simulate --joint qa_joint --duration 60 --no-plot`` in a fresh interpreter with
the CSV written, against the SciPy closed loop of ``benchmarks/`` per simulated second.

The CLI runs as a child process; with the CPU clock its time is the child's CPU time
(``RUSAGE_CHILDREN``), with the wall clock its wall time. The SciPy figure is the one
measured in the same ``varistiff bench`` run (``res["baselines"]``), so both sides see the
same load.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import varistiff as vs
from varistiff.results.joint import COLUMNS

#: The CLI run of the end-to-end target (``--out`` is added).
CLI_ARGS = ("simulate", "--joint", "qa_joint", "--duration", "60", "--no-plot", "--quiet")
CLI_SIM_S = 60.0
#: Targets (docs/results.md).
TARGETS = {"to_pandas_s": 20e-3, "cli_vs_scipy_ratio": 150.0}
#: SciPy baselines the CLI is compared with: SLSQP designs the gains (14) at every control
#: step like our scheduler; "analytic" is given beside it, for information.
BASELINES = ("scipy_closed_loop[slsqp]", "scipy_closed_loop[analytic]")


def _median(fn: Callable[[], Any], repeats: int, now: Callable[[], float]) -> float:
    ts = []
    for _ in range(repeats):
        t0 = now()
        fn()
        ts.append(now() - t0)
    return float(np.median(ts))


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cli_run(out_dir: Path, clock: str) -> float:
    """Time of one CLI run (child CPU or wall); raises RuntimeError when it fails."""
    cmd = [sys.executable, "-m", "varistiff", *CLI_ARGS, "--out", str(out_dir)]
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if proc.returncode != 0:
        raise RuntimeError(f"varistiff simulate failed: {proc.stderr.strip()[-300:]}")
    return cpu if clock == "cpu" else wall


def run(baselines: dict, quick: bool = False, clock: str = "cpu") -> dict:
    """Export timings of a 60 s run and the CLI end-to-end ratios; ``baselines`` are the
    SciPy timings of the same ``varistiff bench`` run."""
    now = time.process_time if clock == "cpu" else time.perf_counter
    repeats = 3 if quick else 7
    r = vs.simulate("qa_joint", duration=CLI_SIM_S, progress=False)
    r.to_pandas()  # imports pandas outside the timing
    out: dict[str, Any] = {"samples": r.n_samples, "signals": len(r), "clock": clock}
    out["to_pandas_s"] = _median(r.to_pandas, repeats, now)
    with tempfile.TemporaryDirectory() as tmp:
        out["to_csv_s"] = _median(lambda: r.to_csv(Path(tmp) / "t.csv"), repeats, now)
        try:
            r.to_arrow()
            out["to_arrow_s"] = _median(r.to_arrow, repeats, now)
            out["to_parquet_s"] = _median(
                lambda: r.to_parquet(Path(tmp) / "t.parquet"), repeats, now
            )
        except vs.MissingDependencyError:
            out["to_arrow_s"] = out["to_parquet_s"] = None
        try:
            r.to_polars()
            out["to_polars_s"] = _median(r.to_polars, repeats, now)
        except vs.MissingDependencyError:
            out["to_polars_s"] = None
        runs = [cli_run(Path(tmp) / f"cli{i}", clock) for i in range(repeats)]
    cli = float(np.median(runs))
    out["cli_end_to_end_s"] = cli
    out["cli_runs_s"] = runs
    out["cli_per_sim_s"] = cli / CLI_SIM_S
    out["ratios"] = {
        f"{b} / CLI end to end": baselines[b]["per_sim_s"] / out["cli_per_sim_s"]
        for b in BASELINES
        if baselines.get(b, {}).get("per_sim_s")
    }
    return out


def targets(res: dict) -> dict:
    """The target rows of ``varistiff bench`` for these measures."""
    key = f"{BASELINES[0]} / CLI end to end"
    return {
        f"to_pandas, 60,001 samples x {len(COLUMNS)} signals": (
            res.get("to_pandas_s"),
            TARGETS["to_pandas_s"],
            "<=",
        ),
        "speed-up: CLI simulate 60 s with CSV vs SciPy (SLSQP), per simulated s": (
            res.get("ratios", {}).get(key),
            TARGETS["cli_vs_scipy_ratio"],
            ">=",
        ),
    }
