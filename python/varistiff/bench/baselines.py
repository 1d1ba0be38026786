"""Side-by-side benchmark of varistiff against the SciPy, python-control and MuJoCo baselines.

Everything runs in one process: ``benchmarks.compare.run`` (the baselines at the repository
root, see ``benchmarks/README.md``) with "ours" plugged in, built on the *same* joint and
scenario, plus our Python call overhead and the batch speed-up. Agreement is checked before
any time is reported (``result["ok"]``).

Same computation on both sides:

* Joint: the benchmark's circular-groove cam roller (k_s = 60000 N/m, rho = 6 mm,
  R = 20 mm, sigma = 10 mm) with J_theta = J_q = 0.5 kg m^2, built with
  :meth:`varistiff.ElasticElement.cam_roller_circular` and :class:`varistiff.Joint`.
* Gains: both pole pairs at ``r sqrt(K/J_q)`` with damping ``xi`` (``ratios=(r, r)``,
  ``xi=(xi, xi)``) inside the benchmark's gain box; our scheduler designs them in closed
  form (the box is not active), the baselines with SLSQP or ``control.acker``.
* Reference: a plain step (``profile="step"``). Our built-in references are smooth (C4)
  and our controller adds the feed-forward (11), (13); at every control instant of a plain
  step the reference derivatives are zero, so the feed-forward vanishes and both sides
  compute the baselines' law (12) ``kp (q_d - theta) - kd theta' - kt tau - ks tau'``.
  Ours represents the step by a smooth step 0.25 us long that ends 0.25 us before the
  baselines' step instant (no control instant falls inside it).
* Integration: ours RK4 at 10 kHz (1 kHz ZOH control); SciPy RK45 (rtol 1e-8) per control
  period; MuJoCo semi-implicit Euler at 10 kHz.

``run(quick=...)`` returns a JSON-able dict; ``print_report`` prints rich tables.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import varistiff as vs
from varistiff import _core
from varistiff.bench import results as bench_results
from varistiff.bench import stepping as bench_stepping
from varistiff.errors import VaristiffError
from varistiff.model.control import GainBounds, Scheduler
from varistiff.sim.joint import _BATCH_DEFAULTS, _spec

#: Targets of the performance work (docs/performance.md).
TARGETS = {
    "scheduler_step_s": 1e-6,
    "closed_loop_per_sim_s": 2e-3,
    "batch_speedup": 1.8,
    "python_overhead_s": 100e-6,
}
#: Agreement tolerances of our own checks (beyond those of ``benchmarks.compare``).
TOL = {"batch_vs_sequential_q": 1e-12, "overhead_run_q": 1e-12}


class BenchmarksNotFound(VaristiffError):
    """The ``benchmarks`` package of the repository root could not be imported."""


def _candidate_roots() -> list[Path]:
    here = Path(__file__).resolve()
    roots = [Path.cwd(), *Path.cwd().parents, here.parents[3]]
    out: list[Path] = []
    for r in roots:
        if r not in out:
            out.append(r)
    return out


def import_compare():
    """``benchmarks.compare`` from the repository root (a clone: the current directory or a
    parent of it, or the root this file lives under). One-line error otherwise."""
    for root in _candidate_roots():
        if (root / "benchmarks" / "compare.py").is_file():
            if str(root) not in sys.path:
                sys.path.insert(0, str(root))
            try:
                return importlib.import_module("benchmarks.compare")
            except ImportError as exc:  # a baseline dependency is missing
                raise BenchmarksNotFound(
                    f"cannot import benchmarks.compare from {root}: {exc} "
                    "(install the extras: pip install -e '.[bench]')",
                    "benchmarks",
                ) from None
    raise BenchmarksNotFound(
        "varistiff bench needs the baselines of a source checkout (benchmarks/compare.py, "
        "not part of an installed package): run it from the root of a varistiff clone",
        "benchmarks",
    )


# ---------- ours, on the benchmark's joint and scenario ------------------------------------
def our_joint(bj) -> vs.Joint:
    """Our joint equal to the benchmark ``model.Joint`` ``bj`` (reduced model, no gravity).
    The deflection limit is set just inside the groove, rho/R (never reached here)."""
    el = vs.ElasticElement.cam_roller_circular(
        bj.k_s, bj.rho, bj.R, 0.001, 0.02, 0.999 * bj.rho / bj.R
    )
    return vs.Joint(el, bj.J_theta, bj.J_q, name="benchmark_cam_roller")


def _bounds(b) -> GainBounds:
    lo, hi = b.lower(), b.upper()
    return GainBounds(min=tuple(float(x) for x in lo), max=tuple(float(x) for x in hi))


def _controller(sc) -> vs.ControllerSpec:
    return vs.ControllerSpec(
        kind="state-feedback",
        bounds=_bounds(sc.bounds),
        ratios=(sc.r, sc.r if sc.r2 is None else sc.r2),
        xi=(sc.xi, sc.xi),
        # the baselines implement the paper's design of (12) (issue 14 made "robust" the
        # default)
        design="paper",
    )


def _case(sc, duration: float | None = None) -> dict[str, Any]:
    """Keyword arguments of :func:`varistiff.simulate` for benchmark scenario ``sc``."""
    if sc.profile != "step":
        raise ValueError(
            f"ours runs the benchmark with profile='step' only (got {sc.profile!r}): our "
            "references are smooth and our controller adds feed-forward"
        )
    j = sc.joint
    return dict(
        joint=our_joint(j),
        controller=_controller(sc),
        sigma=j.sigma,
        reference=vs.Step(q0=sc.q0, q1=sc.q1, t0=sc.t_step - 0.5e-6, duration=0.25e-6),
        duration=sc.duration if duration is None else duration,
        control_rate=1.0 / sc.dt_control,
        physics_rate=10.0 / sc.dt_control,
        model="reduced",  # the baselines' two-inertia model (6)-(7)
    )


def make_ours(compare) -> dict[str, Callable]:
    """The "ours" callables of ``compare.run`` (benchmark defaults)."""
    from benchmarks.baselines.model import Scenario

    sc = Scenario(profile="step")
    j = sc.joint
    kw = dict(
        bounds=_bounds(sc.bounds),
        xi=(sc.xi, sc.xi),
        ratios=(sc.r, sc.r if sc.r2 is None else sc.r2),
    )
    sched = Scheduler(**kw)

    def gains(out: dict) -> np.ndarray:
        return np.array([out["kp"], out["kd"], out["kt"], out["ks"]])

    def design(K: float, x0=None) -> np.ndarray:
        if x0 is None:
            sched.reset()
        else:
            sched.set_warm_start([float(v) for v in x0])
        return gains(sched.schedule(j.J_theta, j.J_q, float(K)))

    def place(K: float) -> np.ndarray:
        return gains(sched.schedule(j.J_theta, j.J_q, float(K)))

    def closed_loop(scenario) -> dict:
        case = _case(scenario)
        res = vs.simulate(case.pop("joint"), case.pop("controller"), **case)
        return {k: np.asarray(res[k]) for k in ("t", "q", "theta", "kp", "kd", "kt", "ks")}

    return {"design": design, "place": place, "closed_loop": closed_loop}


# ---------- our own measurements ------------------------------------------------------------
#: Clock of the single-threaded timings (set by ``run``): wall or process CPU time.
_now: Callable[[], float] = time.perf_counter


def _median_per_call(fn: Callable, n: int) -> float:
    ts = np.empty(n)
    for i in range(n):
        t0 = _now()
        fn()
        ts[i] = _now() - t0
    return float(np.median(ts))


def python_overhead(sc, n: int) -> dict:
    """Median wall time of one ``simulate()`` of a 1-sample run (duration 0: one control
    step, no physics), of the raw extension call with a prepared spec, and of one
    ``Scheduler.schedule`` call (closed form, through Python)."""
    case = _case(sc, duration=0.0)
    joint, ctrl = case.pop("joint"), case.pop("controller")
    res = vs.simulate(joint, ctrl, **case)
    ok_len = res.n_samples == 1 and res.error is None
    t_sim = _median_per_call(lambda: vs.simulate(joint, ctrl, **case), n)
    # the spec simulate() builds for this case: simulate's defaults, then the case
    spec, _ = _spec(joint, ctrl, **{**_BATCH_DEFAULTS, **case})
    t_core = _median_per_call(lambda: _core.simulate(joint._core, spec, None, None), n)
    s = Scheduler(
        bounds=_bounds(sc.bounds),
        xi=(sc.xi, sc.xi),
        ratios=(sc.r, sc.r if sc.r2 is None else sc.r2),
    )
    K = sc.joint.k_phi(0.0)
    t_sched = _median_per_call(lambda: s.schedule(sc.joint.J_theta, sc.joint.J_q, K), n)
    return {
        "simulate_1_sample_s": t_sim,
        "core_simulate_1_sample_s": t_core,
        "python_wrapper_s": t_sim - t_core,
        "scheduler_schedule_py_s": t_sched,
        "calls": n,
        "one_sample_ok": bool(ok_len),
    }


def closed_loop_rate(sc, repeats: int) -> dict:
    """Our scheduled closed loop on the benchmark joint, 1 s and 3 s runs from Python,
    per simulated second, per control step (1 kHz) and per physics step (10 kHz)."""
    out = {}
    for dur in (1.0, sc.duration):
        case = _case(sc, duration=dur)
        joint, ctrl = case.pop("joint"), case.pop("controller")
        ts = []
        for _ in range(repeats):
            t0 = _now()
            vs.simulate(joint, ctrl, **case)
            ts.append(_now() - t0)
        med = float(np.median(ts))
        per = med / dur
        out[f"{dur:g}s"] = {
            "median_s": med,
            "per_sim_s": per,
            "per_control_step_s": per * sc.dt_control,
            "per_physics_step_s": per * sc.dt_control / 10,
            "control_steps_per_s": 1.0 / (per * sc.dt_control),
            "physics_steps_per_s": 10.0 / (per * sc.dt_control),
            "runs": ts,
        }
    return out


def batch_speedup(sc, n_cases: int, duration: float, repeats: int) -> dict:
    """``simulate_batch`` of ``n_cases`` scenarios (presets sigma spread over [5, 20] mm) on
    all cores vs the same cases one after the other with ``simulate`` (RAYON_NUM_THREADS
    cannot change in a running process). Checks the trajectories are identical. Always
    wall time (the batch is multi-threaded)."""
    cases = []
    for i in range(n_cases):
        c = _case(sc, duration=duration)
        c["sigma"] = 0.005 + 0.015 * i / max(n_cases - 1, 1)
        cases.append(c)
    t_seq, t_par, c_seq, c_par = [], [], [], []
    seq = par = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        seq = [vs.simulate(**dict(c)) for c in cases]
        t_seq.append(time.perf_counter() - t0)
        c_seq.append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        par = vs.simulate_batch(cases)
        t_par.append(time.perf_counter() - t0)
        c_par.append(time.process_time() - c0)
    diff = max(
        float(np.max(np.abs(np.asarray(a["q"]) - np.asarray(b["q"]))))
        for a, b in zip(seq, par, strict=True)
    )
    complete = all(r.error is None for r in par)
    ms, mp = float(np.median(t_seq)), float(np.median(t_par))
    return {
        "cases": n_cases,
        "case_duration_s": duration,
        "sequential_s": ms,
        "batch_s": mp,
        "speedup": ms / mp,
        # best of the repeats: the least disturbed by other jobs on shared cores
        "speedup_best": min(t_seq) / min(t_par),
        # CPU seconds of the batch (all threads) over those of the sequential run: the
        # work added by going parallel (1 = none); 2 cores could give at most 2 / this
        "cpu_work_ratio": float(np.median(c_par)) / float(np.median(c_seq)),
        # CPU seconds per wall second: the cores this process actually got (the speed-up
        # is about cores_got_batch / cores_got_sequential / cpu_work_ratio)
        "cores_got_sequential": float(np.median(np.array(c_seq) / np.array(t_seq))),
        "cores_got_batch": float(np.median(np.array(c_par) / np.array(t_par))),
        "cores_usable": _cores(),
        "rayon_num_threads": os.environ.get("RAYON_NUM_THREADS"),
        "max_q_diff": diff,
        "all_complete": complete,
        "runs_sequential": t_seq,
        "runs_batch": t_par,
        "cpu_sequential_s": c_seq,
        "cpu_batch_s": c_par,
    }


def _cores() -> int | None:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count()


def criterion_estimates(root: Path | None = None) -> dict:
    """Median times (s) of the last ``cargo bench -p varistiff-bench`` run, read from
    ``target/criterion`` (empty when the Rust benches have not been run)."""
    root = root or next((r for r in _candidate_roots() if (r / "benchmarks").is_dir()), None)
    out: dict[str, float] = {}
    if root is None:
        return out
    base = root / "target" / "criterion"
    for est in sorted(base.glob("*/*/new/estimates.json")):
        try:
            data = json.loads(est.read_text())
            out[f"{est.parts[-4]}/{est.parts[-3]}"] = data["median"]["point_estimate"] * 1e-9
        except (OSError, KeyError, ValueError):
            continue
    return out


def _targets(res: dict) -> dict:
    crit = res["criterion"]
    cl = res["ours_closed_loop"]["1s"]["per_sim_s"]
    crit_cl = crit.get("closed_loop/1s_1kHz_control_10kHz_rk4")
    rows = {
        "scheduler step (Rust, criterion)": (
            crit.get("scheduler/unconstrained"),
            TARGETS["scheduler_step_s"],
            "<=",
        ),
        "simulated second, scheduled loop (Python, benchmark joint)": (
            cl,
            TARGETS["closed_loop_per_sim_s"],
            "<=",
        ),
        "simulated second, scheduled loop (Rust, criterion, VS-Joint)": (
            crit_cl,
            TARGETS["closed_loop_per_sim_s"],
            "<=",
        ),
        "batch speed-up on all cores": (
            res["batch"]["speedup"],
            TARGETS["batch_speedup"],
            ">=",
        ),
        "Python overhead of one simulate()": (
            res["overhead"]["simulate_1_sample_s"],
            TARGETS["python_overhead_s"],
            "<",
        ),
    }
    if "results" in res:  # exports and the CLI end to end (varistiff.bench.results)
        rows.update(bench_results.targets(res["results"]))
    if "stepping" in res:  # varistiff.bench.stepping
        rows.update(bench_stepping.targets(res["stepping"]))
    ops = {"<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b, "<": lambda a, b: a < b}
    out = {}
    for name, (value, target, op) in rows.items():
        met = None if value is None else bool(ops[op](value, target))
        out[name] = {"value": value, "target": target, "op": op, "met": met}
    return out


def run(
    quick: bool = False, clock: str = "cpu", progress: Callable[[str], None] | None = None
) -> dict:
    """The whole comparison. ``quick``: 1 repeat, 0.2 s SLSQP loops, fewer calls (~20 s on
    2 cores); otherwise 3 repeats (~60 s). ``clock``: ``"cpu"`` (default: process CPU time
    of the single-threaded runs, robust on a machine shared with other jobs) or ``"wall"``;
    the batch speed-up is always wall time. Returns a JSON-able dict."""
    global _now
    say = progress or (lambda _m: None)
    compare = import_compare()
    if clock not in compare.CLOCKS:
        raise ValueError(f"clock = {clock!r} is unknown: {', '.join(compare.CLOCKS)}")
    _now = compare.CLOCKS[clock]
    from benchmarks.baselines.model import Scenario

    t_start = time.perf_counter()
    say("baselines and ours on the benchmark joint (agreement checks, then timings)")
    cmp = compare.run(ours=make_ours(compare), quick=quick, profile="step", clock=clock)
    sc = Scenario(profile="step")
    say("Python call overhead")
    overhead = python_overhead(sc, 200 if quick else 1000)
    say("our closed loop per simulated second")
    ours_cl = closed_loop_rate(sc, 3 if quick else 7)
    say("batch speed-up")
    batch = batch_speedup(sc, 32 if quick else 64, 0.5 if quick else 1.0, 1 if quick else 3)
    say("results: exports of a 60 s run and the CLI end to end")
    results = bench_results.run(cmp["timings"], quick=quick, clock=clock)
    say("stepping from Python: Plant, Joint-v0, vector env, VectorPlant")
    stepping = bench_stepping.run(quick=quick)
    checks = dict(cmp["checks"])
    checks["batch_vs_sequential_q"] = {
        "value": batch["max_q_diff"],
        "tol": TOL["batch_vs_sequential_q"],
        "ok": bool(batch["max_q_diff"] <= TOL["batch_vs_sequential_q"] and batch["all_complete"]),
        "note": "simulate_batch vs simulate one by one (identical results)",
    }
    checks["overhead_run_one_sample"] = {
        "value": 0.0 if overhead["one_sample_ok"] else 1.0,
        "tol": 0.0,
        "ok": overhead["one_sample_ok"],
        "note": "the overhead run returns exactly one sample, no error",
    }
    per_step = {}
    for name, t in cmp["timings"].items():
        if t.get("per_sim_s"):
            per_step[name] = t["per_sim_s"] * sc.dt_control
    for name, t in cmp["ours"].items():
        if t.get("per_sim_s"):
            per_step[f"ours: {name}"] = t["per_sim_s"] * sc.dt_control
    machine = dict(cmp["machine"])
    machine["loadavg_1min"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    machine["varistiff"] = vs.__version__
    res = {
        "machine": machine,
        "settings": dict(cmp["settings"], bench_quick=quick),
        "checks": checks,
        "ok": all(c["ok"] for c in checks.values()),
        "baselines": cmp["timings"],
        "ours": cmp["ours"],
        "ratios": cmp["ratios"],
        "per_control_step_s": per_step,
        "ours_closed_loop": ours_cl,
        "overhead": overhead,
        "batch": batch,
        "criterion": criterion_estimates(),
        "results": results,
        "stepping": stepping,
    }
    res["targets"] = _targets(res)
    res["total_wall_s"] = time.perf_counter() - t_start
    return res


# ---------- report ----------------------------------------------------------------------------
def fmt_time(s: float | None) -> str:
    """A duration ``s`` (seconds, >= 0; ``None`` or NaN: ``"-"``) with a readable unit
    (s, ms, us or ns)."""
    if s is None or (isinstance(s, float) and math.isnan(s)):
        return "-"
    if s >= 1:
        return f"{s:.3g} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    if s >= 1e-6:
        return f"{s * 1e6:.3g} us"
    return f"{s * 1e9:.3g} ns"


def machine_text(m: dict[str, Any]) -> str:
    """The start of a report's machine line: the CPU and its logical and usable cores."""
    return (f"[bold]machine[/]: {m['cpu']}, {m['cores_logical']} logical cores "
            f"({m['cores_usable']} usable)")


def report_console(console, machine_line: str):
    """``console`` (default: a new stdout console, at least 120 columns) with a report's
    ``machine_line`` printed."""
    from rich.console import Console

    con = console or Console(width=max(Console().width, 120))
    con.print(machine_line)
    return con


def print_report(res: dict, console=None) -> None:
    """Prints the result of :func:`run` as rich tables (checks, timings, ratios, targets)
    on ``console`` (default: a new stdout console)."""
    from rich.markup import escape
    from rich.table import Table

    m = res["machine"]
    con = report_console(
        console,
        f"{machine_text(m)}, load average {m.get('loadavg_1min', 0):.2f}; "
        f"Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, control "
        f"{m['control']}, mujoco {m['mujoco']}, varistiff {m['varistiff']}",
    )
    import_compare().print_agreement(con, res)

    t = Table(title=f"closed loops and solvers (median, {res['settings']['clock']} clock)")
    for c in ("run", "median", "per simulated s", "per control step", "control steps/s"):
        t.add_column(c)
    for name, v in list(res["baselines"].items()) + [
        (f"ours: {k}", v) for k, v in res["ours"].items()
    ]:
        per = v.get("per_sim_s")
        step = None if not per else per * 1e-3
        rate = "-" if not step else f"{1 / step:,.0f}"
        t.add_row(escape(name), fmt_time(v.get("median_s")), fmt_time(per), fmt_time(step), rate)
    for k, v in res["ours_closed_loop"].items():
        t.add_row(
            f"ours: scheduled loop {k} (Python API)",
            fmt_time(v["median_s"]),
            fmt_time(v["per_sim_s"]),
            fmt_time(v["per_control_step_s"]),
            f"{v['control_steps_per_s']:,.0f}",
        )
    con.print(t)

    t = Table(title="speed-up of ours (baseline time / our time, same scenario)")
    t.add_column("pair")
    t.add_column("ratio")
    for k, v in res["ratios"].items():
        t.add_row(escape(k), f"{v:,.3g}x")
    con.print(t)

    o, b = res["overhead"], res["batch"]
    t = Table(title="Python overhead and batch")
    t.add_column("measure")
    t.add_column("value")
    t.add_row("simulate(), 1-sample run", fmt_time(o["simulate_1_sample_s"]))
    t.add_row(
        "  of which the extension call (_core.simulate)", fmt_time(o["core_simulate_1_sample_s"])
    )
    t.add_row("  of which the Python wrapper", fmt_time(o["python_wrapper_s"]))
    t.add_row("Scheduler.schedule() from Python", fmt_time(o["scheduler_schedule_py_s"]))
    t.add_row(
        f"{b['cases']} x {b['case_duration_s']:g} s sequential / simulate_batch",
        f"{fmt_time(b['sequential_s'])} / {fmt_time(b['batch_s'])} = "
        f"{b['speedup']:.2f}x on {b['cores_usable']} cores (best run {b['speedup_best']:.2f}x)",
    )
    t.add_row(
        "cores obtained (CPU s per wall s): sequential / batch",
        f"{b['cores_got_sequential']:.2f} / {b['cores_got_batch']:.2f}",
    )
    t.add_row(
        "batch CPU work / sequential CPU work",
        f"{b['cpu_work_ratio']:.3f} (parallel overhead; ideal 1)",
    )
    con.print(t)

    if "results" in res:
        r = res["results"]
        t = Table(title=f"results of a 60 s run ({r['samples']:,} x {r['signals']}) and the CLI")
        t.add_column("measure")
        t.add_column("value")
        for k in ("to_pandas_s", "to_arrow_s", "to_polars_s", "to_parquet_s", "to_csv_s"):
            t.add_row(k[:-2] + "()", fmt_time(r.get(k)))
        t.add_row("CLI simulate --duration 60, CSV, no plot", fmt_time(r["cli_end_to_end_s"]))
        for k, v in r["ratios"].items():
            t.add_row(escape(k), f"{v:,.3g}x")
        con.print(t)

    if res["criterion"]:
        t = Table(title="Rust core (last `cargo bench -p varistiff-bench`, median)")
        t.add_column("bench")
        t.add_column("time")
        for k, v in res["criterion"].items():
            t.add_row(escape(k), fmt_time(v))
        con.print(t)

    t = Table(title="targets")
    for c in ("target", "measured", "goal", "met"):
        t.add_column(c)
    for name, v in res["targets"].items():
        val = v["value"]
        is_ratio = "speed-up" in name
        shown = "-" if val is None else (f"{val:.2f}x" if is_ratio else fmt_time(val))
        goal = f"{v['op']} {v['target']:.2f}x" if is_ratio else f"{v['op']} {fmt_time(v['target'])}"
        met = {True: "[green]yes[/]", False: "[red]NO[/]", None: "not measured"}[v["met"]]
        t.add_row(escape(name), shown, goal, met)
    con.print(t)
    con.print(f"total {res['total_wall_s']:.1f} s")
