"""What running ``varistiff robustness`` through the sweep engine costs (docs/robustness.md).

    python -m benchmarks.robustness_engine [--cases N] [--repeats R] [--workers W] [--json F]

The same seeded study (qa_joint, step, 50 % preset, the three controllers) four ways:

- ``one_batch``: the implementation before the engine: every case in one
  ``simulate_batch`` (:func:`varistiff.studies.robustness.case_run`), then the metrics and
  :func:`varistiff.studies.robustness.summarise`;
- ``in_process``: :func:`varistiff.studies.robustness.study`'s default, the engine's chunks in this
  process (:mod:`varistiff.sweep.in_process`, chunk of ``CHUNK_SECONDS`` x cores);
- ``in_process_chunk_X``: the same with other target chunk times (s), to choose the default;
- ``dask``: ``study(..., workers=W)``: a LocalCluster started, the chunks run on it, closed
  (start-up and shut-down included: what ``--workers W`` costs).

Wall and CPU time (this process; for ``dask`` the workers' CPU is not counted) per
repeat, alternating, medians kept. The summaries must be equal: the script checks it.
Speed is not asserted by any test.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time


def _one_batch(n: int, seed: int) -> dict:
    from varistiff.model.joints import joint
    from varistiff.sim.joint import simulate_batch
    from varistiff.studies import robustness as R

    nominal = joint("qa_joint")
    cases = R.draw_cases(n, seed)
    batch = [R.case_run(nominal, c, k) for k in R.CONTROLLERS.values() for c in cases]
    head = {"joint": "qa_joint", "cases": n, "seed": seed, "preset": R.PRESET,
            "scenario": "step"}
    return R.summarise(head, simulate_batch(batch, progress=False), n)


def _engine(n: int, seed: int, chunk_seconds: float | None = None, workers=None) -> dict:
    from varistiff.studies import robustness as R
    from varistiff.sweep import in_process

    old = in_process.CHUNK_SECONDS
    if chunk_seconds is not None:
        in_process.CHUNK_SECONDS = chunk_seconds
    try:
        return R.study("qa_joint", n, seed, progress=False, workers=workers)
    finally:
        in_process.CHUNK_SECONDS = old


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def main(argv=None) -> dict:
    from varistiff.files.jsonio import dumps

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunks", type=float, nargs="*", default=[0.03, 0.3])
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    ways = {
        "one_batch": lambda: _one_batch(args.cases, args.seed),
        "in_process": lambda: _engine(args.cases, args.seed),
        **{f"in_process_chunk_{c:g}": (lambda c=c: _engine(args.cases, args.seed, c))
           for c in args.chunks},
        "dask": lambda: _engine(args.cases, args.seed, workers=args.workers),
    }
    _engine(1, 0)  # imports, caches
    times: dict[str, list] = {k: [] for k in ways}
    ref = None
    for _ in range(args.repeats):
        for name, fn in ways.items():
            out, wall, cpu = _timed(fn)
            times[name].append((wall, cpu))
            text = dumps(out)  # JSON: NaN compares equal to NaN
            if ref is None:
                ref = text
            assert text == ref, f"{name} gives another summary"
    res = {
        "cases": args.cases, "runs": 3 * args.cases, "cores": os.cpu_count(),
        "load_1min": os.getloadavg()[0],
        **{k: {"wall_s": statistics.median(t[0] for t in v),
               "cpu_s": statistics.median(t[1] for t in v)} for k, v in times.items()},
    }
    print(json.dumps(res, indent=1))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1)
    return res


if __name__ == "__main__":
    main()
