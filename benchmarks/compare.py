"""Benchmark harness: agreement checks first, then median timings, optional "ours" slot.

    python -m benchmarks.compare [--quick] [--repeats N] [--json out.json]

``run(ours)`` with ``ours`` a dict of callables with the baselines' signatures (all optional):

    "design":      (K, x0=None) -> (kp, kd, kt, ks)       like scipy_slsqp.design_gains
    "place":       (K) -> (kp, kd, kt, ks)                like control_place.place_gains
    "closed_loop": (scenario: Scenario) -> dict           like scipy_closed_loop.simulate
                   (needs arrays "t", "q", "theta" at the 1 kHz control instants; gains
                   "kp", "kd", "kt", "ks" are checked when present)

Defaults of every callable must be the benchmark defaults (``model.Joint()``, r = 0.9, ...);
wrap with ``functools.partial`` otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

from .baselines import control_place, mujoco_joint, scipy_closed_loop, scipy_slsqp
from .baselines.model import Joint, Scenario, analytic_gains

# Agreement tolerances (measured values on the dev machine in the README; ~4-30x margin).
TOL = {
    # python-control acker vs exact coefficient matching, max relative gain error
    "place_vs_analytic_rel": 1e-8,
    # SLSQP (benchmark cost) vs placement: max |dg| / |g_place| per gain; warm-started (1 %
    # off) or in the loop, measured <= 3.6 %; cold start measured up to 16 % (local stall)
    "slsqp_vs_place_rel": 0.08,
    "slsqp_cold_vs_place_rel": 0.25,
    # SLSQP (smooth coefficient cost) vs placement (measured ~5e-4)
    "slsqp_coeff_vs_place_rel": 5e-3,
    # trajectories, max |dq| (rad) over the run
    "pd_scipy_vs_mujoco_q": 5e-4,  # measured 3.9e-5 (quintic), 1.2e-4 (step)
    "sched_scipy_vs_mujoco_q": 5e-4,  # analytic gains, 3 s; measured 4.8e-5 (1st order in dt)
    "sched_slsqp_scipy_vs_mujoco_q": 5e-4,  # SLSQP gains, short run; measured 1.8e-5
    "sched_slsqp_vs_analytic_q": 1e-3,  # SLSQP vs exact gains in the loop; measured 1.4e-4
    # ours
    "ours_gain_rel": 0.08,  # vs placement (ours solves the same cost as SLSQP)
    "ours_q": 1e-3,  # ours closed loop vs SciPy (exact gains), rad
}


def machine_info() -> dict:
    import control
    import mujoco
    import scipy

    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores_logical": os.cpu_count(),
        "cores_usable": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "mujoco": mujoco.__version__,
    }


# The clock of every timing: wall time (default) or the CPU time of this process. On a
# machine shared with other jobs the wall time of single-threaded work is inflated by the
# time slices of the others; the process CPU time is not (every timed run here is
# single-threaded). ``run(clock=...)`` sets it.
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
_now = CLOCKS["wall"]


def _median_time(fn: Callable, repeats: int) -> tuple[float, list[float], object]:
    ts, out = [], None
    for _ in range(repeats):
        t0 = _now()
        out = fn()
        ts.append(_now() - t0)
    return float(np.median(ts)), ts, out


def _per_call(fn: Callable, n: int) -> float:
    ts = np.empty(n)
    for i in range(n):
        t0 = _now()
        fn()
        ts[i] = _now() - t0
    return float(np.median(ts))


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-12)))


def _maxdiff(a: dict, b: dict, key: str = "q") -> float:
    n = min(len(a[key]), len(b[key]))
    return float(np.max(np.abs(np.asarray(a[key][:n]) - np.asarray(b[key][:n]))))


def stiffness_grid(joint: Joint | None = None) -> list[float]:
    """K values checked: k_phi at phi = 0 and 0.1 rad for sigma in {0.001, 0.01, 0.02}."""
    j = joint or Joint()
    ks = []
    for sigma in (0.001, 0.01, 0.02):
        jj = Joint(j.J_theta, j.J_q, j.k_s, j.rho, j.R, sigma)
        ks += [jj.k_phi(0.0), jj.k_phi(0.1)]
    return ks


def run(
    ours: dict[str, Callable] | None = None,
    *,
    repeats: int = 3,
    short_duration: float = 0.4,
    quick: bool = False,
    verbose: bool = False,
    profile: str = "quintic",
    clock: str = "wall",
) -> dict:
    """Run every baseline, check agreement, then report median timings (seconds).

    Closed loops with the SLSQP designer (~9 s of wall per simulated second) run a shortened
    scenario (step at 0.05 s, ``short_duration`` s) and are reported per simulated second.
    ``profile`` is the reference shape of both scenarios: ``"quintic"`` (default) or
    ``"step"`` (a plain step: the reference is piecewise constant at every control instant,
    so a controller with feed-forward computes the same law as the baselines' (12)).
    ``clock``: ``"wall"`` (default) or ``"cpu"`` (process CPU time, see ``CLOCKS``).
    Returns {"machine", "checks", "timings", "ours", "ratios", "ok"}.
    """
    global _now
    if clock not in CLOCKS:
        raise ValueError(f"clock = {clock!r} is unknown: {', '.join(CLOCKS)}")
    _now = CLOCKS[clock]
    ours = ours or {}
    if quick:
        repeats, short_duration = 1, 0.2
    full = Scenario(profile=profile)
    short = Scenario(t_step=0.05, duration=short_duration, profile=profile)
    j = full.joint
    log = print if verbose else (lambda *a, **k: None)
    checks: dict[str, dict] = {}

    def check(name, value, tol, note=""):
        checks[name] = {"value": float(value), "tol": tol, "ok": bool(value <= tol), "note": note}
        log(f"check {name}: {value:.3g} <= {tol:.3g}: {value <= tol}")

    # ---------- gains -----------------------------------------------------------------
    grid = stiffness_grid(j)
    place = {K: control_place.place_gains(K) for K in grid}
    check(
        "place_vs_analytic_rel",
        max(_rel(place[K], analytic_gains(K)) for K in grid),
        TOL["place_vs_analytic_rel"],
        "acker vs coefficient matching, K grid",
    )
    check(
        "place_pole_err_rel",
        max(control_place.check_gains(place[K], K)["pole_err_rel"] for K in grid),
        1e-6,
        "eig(A - B F) vs target (double poles: ~sqrt(eps))",
    )
    check(
        "slsqp_cold_vs_place_rel",
        max(_rel(scipy_slsqp.design_gains(K), place[K]) for K in grid),
        TOL["slsqp_cold_vs_place_rel"],
        "cold start, benchmark cost: stalls (measured up to 16 % at K = 80)",
    )
    check(
        "slsqp_warm_vs_place_rel",
        max(_rel(scipy_slsqp.design_gains(K, 1.01 * place[K]), place[K]) for K in grid),
        TOL["slsqp_vs_place_rel"],
        "warm start from placement gains * 1.01, benchmark cost",
    )
    check(
        "slsqp_coeff_vs_place_rel",
        max(_rel(scipy_slsqp.design_gains(K, cost="coeff"), place[K]) for K in grid),
        TOL["slsqp_coeff_vs_place_rel"],
        "cold start, smooth coefficient cost",
    )

    # ---------- trajectories (these runs are also the first timing repeat) ---------------
    timings: dict[str, dict] = {}

    def timed(name, fn, sim_seconds, note=""):
        med, ts, out = _median_time(fn, repeats)
        timings[name] = {
            "median_s": med,
            "per_sim_s": med / sim_seconds if sim_seconds else None,
            "runs": ts,
            "sim_s": sim_seconds,
            "note": note,
        }
        log(f"time {name}: {med:.4g} s")
        return out

    pd_sp = timed("scipy_pd_continuous", lambda: scipy_closed_loop.simulate_pd(full), 3.0)
    pd_mj = timed("mujoco_pd_10kHz", lambda: mujoco_joint.simulate_pd(full), 3.0)
    check("pd_scipy_vs_mujoco_q", _maxdiff(pd_sp, pd_mj), TOL["pd_scipy_vs_mujoco_q"], "3 s")
    cl_an = timed(
        "scipy_closed_loop[analytic]",
        lambda: scipy_closed_loop.simulate(full, designer="analytic"),
        full.duration,
        "RK45 rtol 1e-8 atol 1e-10 per 1 ms; design cost excluded",
    )
    mj_an = timed(
        "mujoco_scheduled[analytic]",
        lambda: mujoco_joint.simulate_scheduled(full, designer="analytic"),
        full.duration,
    )
    check(
        "sched_scipy_vs_mujoco_q",
        _maxdiff(cl_an, mj_an),
        TOL["sched_scipy_vs_mujoco_q"],
        "exact gains, 3 s",
    )
    cl_sq = timed(
        "scipy_closed_loop[slsqp]",
        lambda: scipy_closed_loop.simulate(short, designer="slsqp"),
        short.duration,
        f"short scenario ({short.duration} s)",
    )
    mj_sq = timed(
        "mujoco_scheduled[slsqp]",
        lambda: mujoco_joint.simulate_scheduled(short, designer="slsqp"),
        short.duration,
        f"short scenario ({short.duration} s)",
    )
    check(
        "sched_slsqp_scipy_vs_mujoco_q",
        _maxdiff(cl_sq, mj_sq),
        TOL["sched_slsqp_scipy_vs_mujoco_q"],
        "SLSQP gains, short run",
    )
    cl_an_short = scipy_closed_loop.simulate(short, designer="analytic")
    check(
        "sched_slsqp_vs_analytic_q",
        _maxdiff(cl_sq, cl_an_short),
        TOL["sched_slsqp_vs_analytic_q"],
        "SciPy loop, SLSQP vs exact gains",
    )
    g_loop = np.stack([cl_sq[k] for k in ("kp", "kd", "kt", "ks")])
    g_exact = np.stack([analytic_gains(K) for K in cl_sq["k_phi"]], axis=1)
    check(
        "slsqp_in_loop_vs_exact_rel",
        _rel(g_loop, g_exact),
        TOL["slsqp_vs_place_rel"],
        "SLSQP gains each step vs exact at the same K",
    )
    d = cl_sq.get("designer", {})
    check("slsqp_fails_in_loop", d.get("fails", 0), 0, "non-converged SLSQP solves")

    # ---------- per-call timings -----------------------------------------------------
    K0 = j.k_phi(0.0)
    x_warm = scipy_slsqp.design_gains(K0 * (1 - 1e-3))
    n_solve = 20 if quick else 100
    for name, fn, n in [
        ("slsqp_solve_warm", lambda: scipy_slsqp.design_gains(K0, x_warm), n_solve),
        ("slsqp_solve_cold", lambda: scipy_slsqp.design_gains(K0), n_solve // 2),
        (
            "slsqp_coeff_solve_warm",
            lambda: scipy_slsqp.design_gains(K0, x_warm, cost="coeff"),
            n_solve,
        ),
        ("control_acker", lambda: control_place.place_gains(K0), 10 * n_solve),
        ("analytic_gains", lambda: analytic_gains(K0), 10 * n_solve),
    ]:
        timings[name] = {"median_s": _per_call(fn, n), "per_sim_s": None, "calls": n}
    timings["slsqp_in_loop_per_step"] = {
        "median_s": None,
        "per_sim_s": None,
        "nit": d.get("nit_per_call"),
        "nfev": d.get("nfev_per_call"),
        "note": "SLSQP iterations / cost evaluations per control step (short run)",
    }

    # ---------- ours -----------------------------------------------------------------
    ours_t: dict[str, dict] = {}
    ratios: dict[str, float] = {}
    if "design" in ours:
        check(
            "ours_design_vs_place_rel",
            max(_rel(ours["design"](K), place[K]) for K in grid),
            TOL["ours_gain_rel"],
        )
        med = _per_call(lambda: ours["design"](K0, x_warm), n_solve)
        ours_t["design_warm"] = {"median_s": med}
        ratios["slsqp_solve_warm / ours design"] = timings["slsqp_solve_warm"]["median_s"] / med
    if "place" in ours:
        check(
            "ours_place_vs_place_rel",
            max(_rel(ours["place"](K), place[K]) for K in grid),
            TOL["place_vs_analytic_rel"] * 100,
        )
        med = _per_call(lambda: ours["place"](K0), 10 * n_solve)
        ours_t["place"] = {"median_s": med}
        ratios["control_acker / ours place"] = timings["control_acker"]["median_s"] / med
    if "closed_loop" in ours:
        med_full, ts, o_full = _median_time(lambda: ours["closed_loop"](full), repeats)
        med_short, ts_short, o_short = _median_time(lambda: ours["closed_loop"](short), repeats)
        check("ours_closed_loop_vs_scipy_analytic_q", _maxdiff(o_full, cl_an), TOL["ours_q"])
        check("ours_closed_loop_vs_scipy_slsqp_q", _maxdiff(o_short, cl_sq), TOL["ours_q"])
        if all(k in o_full for k in ("kp", "kd", "kt", "ks")):
            g_o = np.stack([np.asarray(o_full[k]) for k in ("kp", "kd", "kt", "ks")])
            g_a = np.stack([cl_an[k] for k in ("kp", "kd", "kt", "ks")])
            n = min(g_o.shape[1], g_a.shape[1])
            check(
                "ours_closed_loop_gains_vs_analytic_rel",
                _rel(g_o[:, :n], g_a[:, :n]),
                TOL["ours_gain_rel"],
            )
        per = med_full / full.duration
        per_short = med_short / short.duration
        ours_t["closed_loop"] = {"median_s": med_full, "per_sim_s": per, "runs": ts}
        ours_t["closed_loop[short]"] = {
            "median_s": med_short,
            "per_sim_s": per_short,
            "runs": ts_short,
        }
        # same scenario on both sides of each ratio
        for base in ("scipy_closed_loop[slsqp]", "mujoco_scheduled[slsqp]"):
            ratios[f"{base} / ours closed_loop (short)"] = timings[base]["per_sim_s"] / per_short
        for base in ("scipy_closed_loop[analytic]", "mujoco_scheduled[analytic]"):
            ratios[f"{base} / ours closed_loop (3 s)"] = timings[base]["per_sim_s"] / per

    return {
        "machine": machine_info(),
        "settings": {
            "repeats": repeats,
            "short_duration": short.duration,
            "quick": quick,
            "profile": profile,
            "clock": clock,
        },
        "checks": checks,
        "timings": timings,
        "ours": ours_t,
        "ratios": ratios,
        "ok": all(c["ok"] for c in checks.values()),
    }


def _fmt(s: float | None) -> str:
    if s is None:
        return "-"
    if s >= 1:
        return f"{s:.3g} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} us"


def print_agreement(con, res: dict) -> None:
    """The table of agreement checks (run before any timing), and a warning if one failed.
    Shared by this harness and ``varistiff bench``."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title="agreement (checked before timing)")
    for c in ("check", "value", "tolerance", "ok", "note"):
        t.add_column(c)
    for name, c in res["checks"].items():
        ok = "[green]yes[/]" if c["ok"] else "[red]NO[/]"
        t.add_row(escape(name), f"{c['value']:.3g}", f"{c['tol']:.3g}", ok, c.get("note", ""))
    con.print(t)
    if not res["ok"]:
        con.print("[red bold]agreement FAILED: the timings below compare different things[/]")


def print_report(res: dict) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    con = Console(width=max(Console().width, 130))
    m = res["machine"]
    con.print(
        f"[bold]machine[/]: {m['cpu']}, {m['cores_logical']} logical cores "
        f"({m['cores_usable']} usable); Python {m['python']}, numpy {m['numpy']}, scipy "
        f"{m['scipy']}, control {m['control']}, mujoco {m['mujoco']}"
    )
    print_agreement(con, res)
    t = Table(
        title=f"timings (median of {res['settings']['repeats']} runs / many calls, "
        f"{res['settings'].get('clock', 'wall')} clock)"
    )
    for c in ("baseline", "median", "per simulated s", "note"):
        t.add_column(c)
    for name, v in res["timings"].items():
        note = v.get("note", "")
        if name == "slsqp_in_loop_per_step" and v.get("nit") is not None:
            note = f"{v['nit']:.1f} iterations, {v['nfev']:.0f} cost evals per step"
        t.add_row(escape(name), _fmt(v.get("median_s")), _fmt(v.get("per_sim_s")), note)
    for name, v in res["ours"].items():
        t.add_row(f"[bold]ours: {name}[/]", _fmt(v.get("median_s")), _fmt(v.get("per_sim_s")), "")
    con.print(t)
    if res["ratios"]:
        t = Table(title="speed-up of ours (baseline time / our time)")
        t.add_column("pair")
        t.add_column("ratio")
        for k, v in res["ratios"].items():
            t.add_row(escape(k), f"{v:.3g}x")
        con.print(t)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 repeat, 0.2 s SLSQP closed loops")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="write the result dict to this file")
    ap.add_argument("--profile", choices=("quintic", "step"), default="quintic")
    ap.add_argument("--clock", choices=tuple(CLOCKS), default="wall")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = run(repeats=a.repeats, quick=a.quick, verbose=a.verbose, profile=a.profile, clock=a.clock)
    res["total_wall_s"] = time.perf_counter() - t0
    print_report(res)
    print(f"total {res['total_wall_s']:.1f} s")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=2, default=lambda o: np.asarray(o).tolist())
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
