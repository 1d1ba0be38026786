"""Sweep throughput: cases per second of ``varistiff sweep`` on a Dask LocalCluster of 2
workers against the same cases in this process (docs/sweeps.md).

    python -m benchmarks.sweep_throughput [--cases N] [--duration S] [--repeats R] [--json F]

Three timings of the same cases (single joint, 1 s simulated each by default, metrics
included):

- ``batch``: ``varistiff.simulate_batch`` over all cases at once, all cores (the core's
  rayon batch), without the metrics;
- ``in_process``: the sweep's own task function (``run_chunk``: ``simulate_batch`` +
  metrics) over all cases in one call: the work the tasks do, without Dask;
- ``dask``: ``run_sweep`` on an already running LocalCluster of 2 single-threaded worker
  processes (via its scheduler address; cluster start-up reported separately), the parts,
  cases.parquet and the summary plot written.

Dask's overhead is ``dask / in_process - 1`` (target < 10 % for 1 s cases), in wall time
and in CPU time (the client process, which hosts the LocalCluster's scheduler, plus the
worker processes, against this process's CPU time for ``in_process``). On cores shared
with other jobs the wall times vary by tens of per cent from run to run; the CPU times do
not, so the CPU overhead is the steadier figure. The timings alternate and the median of
``--repeats`` is kept.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import tempfile
import time
from pathlib import Path

STUDY = """\
schema_version = 1
name = "throughput"
[system]
joint = "qa_joint"
[scenario]
duration = {duration}
reference = "step"
t0 = 0.2
move_duration = 0.3
[random]
seed = 1
draws = {cases}
[random.params]
"scenario.preset" = {{ uniform = [0.3, 1.0] }}
"controller.damping" = {{ uniform = [0.0, 0.05] }}
"""


def _machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return {"cpu": cpu, "cores": os.cpu_count(), "load_1min": load,
            "python": platform.python_version()}


def _processes(cluster) -> list:
    """This process (client and scheduler) and the workers' processes."""
    import psutil
    from distributed import Client

    with Client(cluster.scheduler_address) as c:
        pids = list(c.run(os.getpid).values())
    return [psutil.Process()] + [psutil.Process(p) for p in pids]


def _cpu(procs) -> float:
    return sum(p.cpu_times().user + p.cpu_times().system for p in procs)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=400)
    ap.add_argument("--duration", type=float, default=1.0, help="simulated s per case")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    ap.add_argument("--no-plot", dest="plot", action="store_false",
                    help="time the dask runs without the summary plot")
    args = ap.parse_args(argv)

    from varistiff.sim.joint import simulate_batch
    from varistiff.sweep import loads_study, run_sweep
    from varistiff.sweep.engine import local_cluster
    from varistiff.sweep.run import case_config, joint_kwargs, run_chunk

    study = loads_study(STUDY.format(cases=args.cases, duration=args.duration), "bench.toml")
    ids = list(range(study.n_cases))
    kws = [joint_kwargs(case_config(study, study.case(i))) for i in ids]

    t = time.perf_counter()
    cluster = local_cluster(args.workers)
    startup = time.perf_counter() - t
    tmp = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    times: dict[str, list[float]] = {"batch": [], "in_process": [], "dask": []}
    cpu: dict[str, list[float]] = {"in_process": [], "dask": []}
    chunks = 0
    try:
        run_sweep(study, tmp / "warm", scheduler=cluster.scheduler_address, plot=False)
        procs = _processes(cluster)
        for r in range(args.repeats):
            t = time.perf_counter()
            simulate_batch(kws, progress=False)
            times["batch"].append(time.perf_counter() - t)
            t, c = time.perf_counter(), time.process_time()
            rows, _ = run_chunk(study, ids)
            times["in_process"].append(time.perf_counter() - t)
            cpu["in_process"].append(time.process_time() - c)
            assert len(rows) == len(ids)
            t, c = time.perf_counter(), _cpu(procs)
            res = run_sweep(
                study, tmp / f"run{r}", scheduler=cluster.scheduler_address, plot=args.plot
            )
            times["dask"].append(time.perf_counter() - t)
            cpu["dask"].append(_cpu(procs) - c)
            chunks = res.chunks
            assert res.cases == len(ids)
    finally:
        cluster.close()
        shutil.rmtree(tmp, ignore_errors=True)
    med = {k: statistics.median(v) for k, v in times.items()}
    rate = {k: len(ids) / v for k, v in med.items()}
    out = {
        "machine": _machine(),
        "cases": len(ids),
        "simulated_s_per_case": args.duration,
        "workers": args.workers,
        "chunks": chunks,
        "cluster_startup_s": startup,
        "seconds": med,
        "cases_per_s": rate,
        "dask_vs_batch": rate["dask"] / rate["batch"],
        "dask_overhead": med["dask"] / med["in_process"] - 1.0,
        "cpu_seconds": {k: statistics.median(v) for k, v in cpu.items()},
    }
    out["dask_cpu_overhead"] = out["cpu_seconds"]["dask"] / out["cpu_seconds"]["in_process"] - 1
    print(f"machine: {out['machine']}")
    print(f"{len(ids)} cases x {args.duration:g} s simulated, {chunks} chunks on "
          f"{args.workers} workers (LocalCluster start-up {startup:.2f} s, not counted)")
    for k in times:
        print(f"  {k:>10}: {med[k]:7.3f} s  {rate[k]:8.1f} cases/s")
    print(f"  dask / batch throughput ratio: {out['dask_vs_batch']:.2f}")
    print(f"  Dask overhead over the same work in-process: wall "
          f"{100 * out['dask_overhead']:+.1f} %, CPU {100 * out['dask_cpu_overhead']:+.1f} %"
          " (target < 10 %)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
