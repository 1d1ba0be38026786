"""Ctrl-C latency of the long runs (issue 18.3; docs/reliability.md Sec. 5).

    python -m benchmarks.sigint_latency [--repeats R] [--json F] [--only NAME ...]

Each target runs in a subprocess; once it is well inside its work, SIGINT is sent. Two
latencies per run, from the signal:

- ``raised``: until the Python call raises ``SimulationInterrupted`` carrying the partial
  result (the child prints ``time.monotonic()`` there; CLOCK_MONOTONIC is one clock for
  the whole machine);
- ``exit``: until the process has exited (interpreter teardown included; for the CLI, the
  partial outputs written and exit status 130).

Targets: ``simulate`` (1e5 s), ``simulate_batch`` (4 x 1e4 s), ``robustness`` (300 cases
in this process), ``robustness_workers`` (the same on a LocalCluster of 2 workers), and
the CLI's ``robustness --cases 300 --json --out DIR`` without and with ``--workers 2``.
Medians and maxima over ``--repeats``. Speed is not asserted by any test (the tests
assert the issue's 1 s bound).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

_PY = {
    "simulate": 'vs.simulate("qa_joint", duration=1e5, log_rate=1.0, progress=False)',
    "simulate_batch": 'vs.simulate_batch([dict(joint="qa_joint", duration=1e4, log_rate=1.0)]'
    " * 4, progress=False)",
    "robustness": 'study("qa_joint", 300, 0, progress=ready)',
    "robustness_workers": 'study("qa_joint", 300, 0, progress=ready, workers=2)',
}
#: seconds after "ready" before the signal (well inside the work)
_SETTLE = {"simulate": 0.5, "simulate_batch": 0.5, "robustness": 1.0, "robustness_workers": 1.0}


def _python(what: str) -> list[str]:
    code = f"""
        import sys, time, varistiff as vs
        from varistiff.studies.robustness import study
        said = []
        def ready(done, total):
            if done and not said:
                said.append(1)
                print("ready", flush=True)
        if {what!r}.startswith("simulate"):
            print("ready", flush=True)
        try:
            {_PY[what]}
        except vs.SimulationInterrupted as e:
            print("raised", time.monotonic(), flush=True)
        """
    return [sys.executable, "-c", textwrap.dedent(code)]


def _cli(workers: int | None, out: str) -> list[str]:
    cmd = [sys.executable, "-m", "varistiff.cli", "robustness", "--joint", "qa_joint",
           "--cases", "300", "--json", "--quiet", "--out", out]
    return cmd + (["--workers", str(workers)] if workers else [])


def _once(cmd: list[str], settle: float, wait_ready) -> dict:
    p = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        # a shell's background job ignores SIGINT, and so would its children
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    wait_ready(p)
    time.sleep(settle)
    t = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    t_exit = time.monotonic()
    res = {"exit": t_exit - t, "returncode": p.returncode}
    for line in out.splitlines():
        if line.startswith("raised "):
            res["raised"] = float(line.split()[1]) - t
    if p.returncode not in (0, 130):
        res["stderr"] = err[-500:]
    return res


def _ready_line(p) -> None:
    while p.stdout.readline().strip() != "ready":
        if p.poll() is not None:
            raise RuntimeError(p.stderr.read())


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", default=None)
    ap.add_argument("--only", nargs="*", default=None)
    args = ap.parse_args(argv)
    runs: dict[str, list[dict]] = {}
    names = [*_PY, "cli_robustness", "cli_robustness_workers"]
    for name in args.only or names:
        runs[name] = []
        for _ in range(args.repeats):
            if name in _PY:
                r = _once(_python(name), _SETTLE[name], _ready_line)
            else:
                with tempfile.TemporaryDirectory() as d:
                    out = os.path.join(d, "rb")
                    workers = 2 if name.endswith("workers") else None

                    def ready(p, out=out, workers=workers):
                        t0 = time.monotonic()
                        while not os.path.exists(out) and time.monotonic() - t0 < 60:
                            time.sleep(0.02)
                        time.sleep(8.0 if workers else 1.0)  # the cluster starts meanwhile

                    r = _once(_cli(workers, out), 0.0, ready)
            runs[name].append(r)
            print(name, json.dumps(r), flush=True)
    summary = {"load_1min": os.getloadavg()[0], "cores": os.cpu_count()}
    for name, rs in runs.items():
        entry = {}
        for key in ("raised", "exit"):
            xs = [r[key] * 1e3 for r in rs if key in r]
            if xs:
                entry[f"{key}_ms"] = {"median": statistics.median(xs), "max": max(xs),
                                      "min": min(xs), "n": len(xs)}
        entry["returncodes"] = sorted({r["returncode"] for r in rs})
        summary[name] = entry
    print(json.dumps(summary, indent=1))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "runs": runs}, f, indent=1)
    return summary


if __name__ == "__main__":
    main()
