"""``varistiff bench --precision``: work-precision benchmark (issue 31). Error against a
reference and cost per simulated second, for our RK4 at several fixed rates, our adaptive
integrator (Dormand-Prince 5(4)) at several tolerances, SciPy ``DOP853``/``Radau``/``LSODA``
on the same right-hand side called from Python, and MuJoCo from Python (RK4,
``implicitfast``, Euler), all measured in one run.

Error: the largest |q - q_ref| over every logged tick and every link (rad); the error at
the end is given beside it. Cost: CPU (or wall, ``clock``) seconds per simulated second,
the best of ``repeats`` runs for ours (and of up to ``MAX_REPEATS`` while they take less
than ``REPEAT_BUDGET`` s of that clock in all: the cheap runs, a few ms each, are the ones a
burst of load on a shared machine distorts), one run for the baselines.

Cases (the baselines' Python models live in ``benchmarks/baselines`` of a source checkout):

* ``joint_step_100``, ``joint_step_10``: the benchmark cam-roller joint (``bench.our_joint``)
  at 100 % and 10 % preset, step 0 -> 0.5 rad at 0.5 s, controller (12) scheduled at 1 kHz
  (zero-order hold), reduced model. SciPy integrates each control period with the command
  held (``scipy_closed_loop.simulate``, analytic gains = our closed-form design), as the
  core does; MuJoCo runs the same loop with the spring inside its step (``mjcb_passive``:
  RK4, implicitfast) and the ``varistiff bench`` Euler loop. Reference: SciPy DOP853 at
  rtol = atol = 1e-13; cross-check: our adaptive at 1e-12 against it.
* ``joint_free``: the same joint at 100 % preset, controller off, released from a 0.2 rad
  deflection (log at 10 Hz, so the tolerance, not a tick, sets the step). Reference: DOP853
  at 1e-13.
* ``planar_2r_free``: planar 2R arm on SEA joints released at rest from q0 = (0.8, -0.5),
  controller off; SciPy on Pinocchio's rigid body, MuJoCo through varistiff's actuator
  plugin. Reference: DOP853 at 1e-13.
* ``planar_2r_move``, ``arm7_move``: default joints and controller, step move of 0.3 rad.
  Ours only (no Python model of the robot controllers here). Reference: our adaptive at
  1e-12, cross-checked against our RK4 at 50 kHz (20 kHz with ``quick``).

"At equal error" (the ratios): each side's cost is that of its cheapest run whose error is
at or below the target error (no interpolation); when the baseline never reaches the
target, the target becomes the smallest error the baseline reached (``at_error``).
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import varistiff as vs
from varistiff.bench import baselines as bench
from varistiff.model.scenario import InitialState

#: Tolerance of the SciPy references, and of our own where no Python model exists.
REFERENCE_TOL = 1e-13
OURS_REFERENCE_TOL = 1e-12
DEFAULT = "rk4 10 kHz"

_now: Callable[[], float] = time.process_time


def _sigma(preset: float) -> float:
    lo, hi = 0.001, 0.02  # the benchmark element's sigma range (bench.our_joint)
    return lo + preset * (hi - lo)


def _row(family: str, setting: str, err_ticks: np.ndarray, cost: float, duration: float,
         evals: int | None) -> dict:
    return {
        "family": family,
        "setting": setting,
        "error": float(np.max(err_ticks)),
        "error_end": float(np.max(err_ticks[..., -1])),
        "cost_per_sim_s": cost / duration,
        "evaluations": evals,
    }


def _err(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    q, ref = np.atleast_2d(q), np.atleast_2d(ref)
    return np.abs(q - ref)


#: With more than one repeat, ours repeat up to this many times ...
MAX_REPEATS = 20
#: ... while their runs took less than this in all (s of the benchmark's clock).
REPEAT_BUDGET = 0.25


def _best(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """The least cost of ``repeats`` runs of ``fn`` (with ``repeats`` > 1: of up to
    :data:`MAX_REPEATS` while the runs so far took less than :data:`REPEAT_BUDGET`) and
    the last run's output."""
    best, out, spent, n = np.inf, None, 0.0, 0
    while n < repeats or (repeats > 1 and n < MAX_REPEATS and spent < REPEAT_BUDGET):
        t0 = _now()
        out = fn()
        dt = _now() - t0
        best, spent, n = min(best, dt), spent + dt, n + 1
    return best, out


def _ours_q(r, n: int) -> np.ndarray:
    if n == 0:
        return np.atleast_2d(np.asarray(r["q"]))
    return np.array([np.asarray(r[f"q_{i}"]) for i in range(1, n + 1)])


def _ours_settings(quick: bool, rates=None, tols=None) -> list[tuple[str, str, dict]]:
    rates = rates or ((10000.0, 2000.0, 1000.0) if quick else (10000.0, 5000.0, 2000.0, 1000.0))
    tols = tols or ((1e-6, 1e-10) if quick else (1e-4, 1e-6, 1e-8, 1e-10))
    out = [("ours rk4", f"rk4 {r / 1000:g} kHz", dict(physics_rate=r)) for r in rates]
    out += [("ours adaptive", f"adaptive tol {t:g}", dict(integrator="adaptive", rtol=t, atol=t))
            for t in tols]
    return out


def _ours_rows(run: Callable[..., Any], n: int, ref: np.ndarray, duration: float,
               settings, repeats: int) -> list[dict]:
    rows = []
    for family, label, kw in settings:
        cost, r = _best(lambda kw=kw: run(**kw), repeats)
        work = r.params.get("work", {})
        rows.append(_row(family, label, _err(_ours_q(r, n), ref), cost, duration,
                         work.get("evaluations")))
    return rows


# ---------- cases --------------------------------------------------------------------------
def joint_step(preset: float, quick: bool, repeats: int, say) -> dict:
    """The closed-loop joint case at ``preset`` (fraction of the sigma range): our rows,
    SciPy per control period, MuJoCo from Python, against SciPy DOP853 at 1e-13."""
    from benchmarks.baselines import mujoco_joint, scipy_closed_loop
    from benchmarks.baselines.model import Joint, Scenario

    duration = 1.0 if quick else 3.0
    sc = Scenario(profile="step", joint=Joint(sigma=_sigma(preset)), duration=duration)
    case = bench._case(sc)
    joint, ctrl = case.pop("joint"), case.pop("controller")

    def ours(**kw):
        return vs.simulate(joint, ctrl, **{**case, **kw})

    say(f"single joint, step, preset {preset:.0%}: reference (SciPy DOP853 at 1e-13)")
    t0 = _now()
    ref = scipy_closed_loop.simulate(sc, designer="analytic", method="DOP853",
                                     rtol=REFERENCE_TOL, atol=REFERENCE_TOL)
    ref_cost = _now() - t0
    q_ref = np.atleast_2d(ref["q"])
    rows = _ours_rows(ours, 0, q_ref, duration, _ours_settings(quick), repeats)
    check = ours(integrator="adaptive", rtol=OURS_REFERENCE_TOL, atol=OURS_REFERENCE_TOL)
    cross = float(np.max(_err(_ours_q(check, 0), q_ref)))
    say(f"single joint, step, preset {preset:.0%}: SciPy per control period")
    scipy_runs = [("DOP853", 1e-6), ("Radau", 1e-6), ("LSODA", 1e-6)] if quick else [
        ("DOP853", 1e-3), ("DOP853", 1e-6), ("DOP853", 1e-9), ("Radau", 1e-4), ("Radau", 1e-8),
        ("LSODA", 1e-6), ("LSODA", 1e-9)]
    for method, tol in scipy_runs:
        t0 = _now()
        r = scipy_closed_loop.simulate(sc, designer="analytic", method=method, rtol=tol,
                                       atol=tol)
        cost = _now() - t0
        rows.append(_row(f"scipy {method}", f"{method} tol {tol:g}", _err(r["q"], q_ref), cost,
                         duration, int(r["rhs_evals"])))
    say(f"single joint, step, preset {preset:.0%}: MuJoCo from Python")
    mj_runs = [("RK4", 1e-3), ("implicitfast", 1e-4)] if quick else [
        ("RK4", 1e-3), ("RK4", 5e-4), ("RK4", 1e-4), ("implicitfast", 1e-4),
        ("implicitfast", 1e-5)]
    for integ, dt in mj_runs:
        t0 = _now()
        r = mujoco_joint.simulate_scheduled_passive(sc, integrator=integ, timestep=dt)
        cost = _now() - t0
        rows.append(_row(f"mujoco {integ}", f"{integ} dt {dt:g} s (spring in the step)",
                         _err(r["q"], q_ref), cost, duration, int(r["callbacks"])))
    t0 = _now()
    r = mujoco_joint.simulate_scheduled(sc, designer="analytic", timestep=1e-4)
    cost = _now() - t0
    rows.append(_row("mujoco Euler", "Euler dt 0.0001 s (bench loop, spring held per step)",
                     _err(r["q"], q_ref), cost, duration, None))
    return {
        "description": f"benchmark cam-roller joint, preset {preset:.0%} (sigma "
        f"{_sigma(preset):.4g} m), step 0 -> 0.5 rad at 0.5 s, controller (12) at 1 kHz, "
        f"{duration:g} s, error at the 1 kHz ticks",
        "duration_s": duration,
        "reference": {"method": "SciPy DOP853 per control period", "tol": REFERENCE_TOL,
                      "cost_per_sim_s": ref_cost / duration},
        "reference_check": {"what": "ours adaptive 1e-12 vs the reference", "value": cross},
        "rows": rows,
    }


def joint_free(quick: bool, repeats: int, say, scipy_runs=None) -> dict:
    """The open-loop joint case; ``scipy_runs``: (method, tol) pairs instead of the
    defaults."""
    from benchmarks.baselines import free_swing
    from benchmarks.baselines.model import Joint

    say("single joint, controller off, free oscillation")
    duration, phi0 = (1.0 if quick else 3.0), 0.2
    bj = Joint(sigma=_sigma(1.0))
    joint = bench.our_joint(bj)
    rate = 10.0
    t_eval = np.arange(round(duration * rate) + 1) / rate
    kw0 = dict(controller="none", model="reduced", sigma=bj.sigma, duration=duration,
               initial=InitialState(theta=phi0, q=0.0, dtheta=0.0, dq=0.0), control_rate=rate)

    def ours(**kw):
        return vs.simulate(joint, **{**kw0, **kw})

    q_ref, _, _ = free_swing.joint_free(bj, phi0, t_eval, "DOP853", REFERENCE_TOL, REFERENCE_TOL,
                                        _now)
    tols = (1e-5, 1e-7, 1e-9) if quick else (1e-5, 1e-7, 1e-9, 1e-11)
    rows = _ours_rows(ours, 0, q_ref, duration,
                      _ours_settings(quick, rates=(10000.0, 1000.0), tols=tols), repeats)
    runs = scipy_runs or [("DOP853", t) for t in tols] + (
        [("Radau", 1e-7), ("LSODA", 1e-7)] if quick else
        [("Radau", 1e-6), ("Radau", 1e-9), ("LSODA", 1e-6), ("LSODA", 1e-9)])
    for method, tol in runs:
        q, cost, nfev = free_swing.joint_free(bj, phi0, t_eval, method, tol, tol, _now)
        rows.append(_row(f"scipy {method}", f"{method} tol {tol:g}", _err(q, q_ref), cost,
                         duration, nfev))
    return {
        "description": f"benchmark joint, preset 100 %, controller off, released from phi = "
        f"{phi0} rad, {duration:g} s, error at 10 Hz ticks",
        "duration_s": duration,
        "reference": {"method": "SciPy DOP853", "tol": REFERENCE_TOL},
        "rows": rows,
    }


def planar_2r_free(quick: bool, repeats: int, say, scipy_runs=None) -> dict:
    """The 2R free swing; ``scipy_runs``: (method, tol) pairs instead of the defaults."""
    from benchmarks.baselines import free_swing

    say("planar_2r, controller off, free swing")
    duration, rate = (2.0 if quick else 10.0), 10.0
    q0 = np.array([0.8, -0.5])
    robot = vs.robot("planar_2r", joints="sea")
    p = robot.joints[0].params()
    t_eval = np.arange(round(duration * rate) + 1) / rate
    out: dict[str, Any] = {
        "description": f"planar_2r on SEA joints, controller off, released at rest from q0 = "
        f"(0.8, -0.5), {duration:g} s, error at 10 Hz ticks",
        "duration_s": duration,
        "reference": {"method": "SciPy DOP853 on Pinocchio", "tol": REFERENCE_TOL},
    }
    try:
        q_ref, _, _ = free_swing.planar_2r_free(str(robot.urdf), float(p["k"]),
                                                float(p["J_theta"]), q0, t_eval, "DOP853",
                                                REFERENCE_TOL, REFERENCE_TOL, _now)
    except ImportError as exc:
        out.update(rows=[], skipped=f"no reference: {exc}")
        return out

    def ours(**kw):
        return vs.simulate(robot, controller="none", reference="hold", q0=q0,
                           duration=duration, model="reduced", control_rate=rate, **kw)

    tols = (1e-5, 1e-7, 1e-9) if quick else (1e-5, 1e-7, 1e-9, 1e-11)
    rows = _ours_rows(ours, 2, q_ref, duration,
                      _ours_settings(quick, rates=(10000.0, 1000.0), tols=tols), repeats)
    runs = scipy_runs or (
        [("DOP853", 1e-7), ("Radau", 1e-7), ("LSODA", 1e-7)] if quick else
        [("DOP853", 1e-5), ("DOP853", 1e-7), ("DOP853", 1e-9), ("Radau", 1e-6),
         ("Radau", 1e-9), ("LSODA", 1e-6), ("LSODA", 1e-9)])
    for method, tol in runs:
        q, cost, nfev = free_swing.planar_2r_free(str(robot.urdf), float(p["k"]),
                                                  float(p["J_theta"]), q0, t_eval, method,
                                                  tol, tol, _now)
        rows.append(_row(f"scipy {method}", f"{method} tol {tol:g} (Pinocchio)",
                         _err(q, q_ref), cost, duration, nfev))
    mj = [("RK4", 1e-3), ("implicitfast", 1e-4)] if quick else [
        ("RK4", 1e-3), ("RK4", 5e-4), ("RK4", 1e-4), ("implicitfast", 1e-4),
        ("implicitfast", 1e-5)]
    try:
        for integ, dt in mj:
            q, cost, steps = free_swing.planar_2r_free_mujoco("sea", q0, t_eval, integ, dt, _now)
            rows.append(_row(f"mujoco {integ}", f"{integ} dt {dt:g} s (varistiff plugin)",
                             _err(q, q_ref), cost, duration, steps))
    except (ImportError, vs.VaristiffError) as exc:
        out["mujoco_skipped"] = str(exc).splitlines()[0]
    out["rows"] = rows
    return out


def robot_move(name: str, quick: bool, repeats: int, say) -> dict:
    """The step move of robot ``name`` (default joints and controller): our rows against
    our adaptive integrator at 1e-12, cross-checked with our RK4 at 20-50 kHz."""
    say(f"{name}, step move: reference (ours adaptive at 1e-12)")
    duration = {"planar_2r": (1.5, 3.0), "arm7": (2.0, 10.0)}[name][0 if quick else 1]
    robot = vs.robot(name)
    n = len(robot.joint_names)

    def ours(**kw):
        return vs.simulate(robot, reference="step", amplitude=0.3, duration=duration, **kw)

    ref = ours(integrator="adaptive", rtol=OURS_REFERENCE_TOL, atol=OURS_REFERENCE_TOL)
    q_ref = _ours_q(ref, n)
    check_rate = 20000.0 if quick else 50000.0
    check = ours(physics_rate=check_rate)
    cross = float(np.max(_err(_ours_q(check, n), q_ref)))
    say(f"{name}, step move: ours")
    rows = _ours_rows(ours, n, q_ref, duration, _ours_settings(quick), repeats)
    return {
        "description": f"{name}, default joints and controller, step move of 0.3 rad, "
        f"{duration:g} s, error at the 1 kHz ticks, every link",
        "duration_s": duration,
        "reference": {"method": "ours adaptive", "tol": OURS_REFERENCE_TOL},
        "reference_check": {"what": f"ours rk4 {check_rate / 1000:g} kHz vs the reference",
                            "value": cross},
        "rows": rows,
    }


# ---------- ratios ---------------------------------------------------------------------------
def _cheapest(rows: list[dict], pred: Callable[[dict], bool], err: float) -> dict | None:
    ok = [r for r in rows if pred(r) and r["error"] <= err]
    return min(ok, key=lambda r: r["cost_per_sim_s"]) if ok else None


def equal_error_ratio(rows: list[dict], other: Callable[[dict], bool],
                      ours: Callable[[dict], bool], err: float) -> dict:
    """cost(cheapest ``other`` run at error <= err) / cost(cheapest ``ours`` run at error <=
    err); when no ``other`` run reaches ``err``, at the smallest error an ``other`` run
    reached."""
    others = [r for r in rows if other(r)]
    at = err
    if others and not any(r["error"] <= err for r in others):
        at = min(r["error"] for r in others)
    b, o = _cheapest(rows, other, at), _cheapest(rows, ours, at)
    value = None if b is None or o is None else b["cost_per_sim_s"] / o["cost_per_sim_s"]
    return {"value": value, "at_error": at, "other": b and b["setting"],
            "ours": o and o["setting"]}


def _is(prefix: str) -> Callable[[dict], bool]:
    return lambda r: r["family"].startswith(prefix)


def ratios(cases: dict) -> dict:
    """The issue's ratios at equal error (``met`` against its goals) and more for
    information (``target`` None)."""
    out: dict[str, dict] = {}

    def add(name, case, other, ours, err, target):
        if case not in cases or not cases[case].get("rows"):
            return
        r = equal_error_ratio(cases[case]["rows"], other, ours, err)
        r.update(target=target, op=">=",
                 met=None if target is None or r["value"] is None else bool(r["value"] >= target))
        out[name] = r

    default = lambda r: r["setting"] == DEFAULT  # noqa: E731
    for p in ("100", "10"):
        c = f"joint_step_{p}"
        main = p == "100"
        add(f"single joint {p} % step: SciPy DOP853 / ours at equal error (<= 1e-8 rad)", c,
            _is("scipy DOP853"), _is("ours"), 1e-8, 200.0 if main else None)
        add(f"single joint {p} % step: MuJoCo from Python / ours at equal error (<= 1e-8 rad)",
            c, _is("mujoco"), _is("ours"), 1e-8, 40.0 if main else None)
        add(f"single joint {p} % step: MuJoCo implicitfast / ours at its error", c,
            _is("mujoco implicitfast"), _is("ours"), 0.0, None)
        add(f"single joint {p} % step: default rk4 10 kHz / ours adaptive (<= 1e-8 rad)", c,
            default, _is("ours adaptive"), 1e-8, 3.0 if main else None)
        add(f"single joint {p} % step: default rk4 10 kHz / ours, any integrator (<= 1e-8 rad)",
            c, default, _is("ours"), 1e-8, None)
    add("single joint free oscillation: SciPy DOP853 / ours at equal error (<= 1e-8 rad)",
        "joint_free", _is("scipy DOP853"), _is("ours"), 1e-8, None)
    add("planar_2r free swing: SciPy DOP853 / ours at equal error (<= 1e-8 rad)",
        "planar_2r_free", _is("scipy DOP853"), _is("ours"), 1e-8, None)
    add("planar_2r free swing: MuJoCo (plugin) / ours at equal error (<= 1e-8 rad)",
        "planar_2r_free", _is("mujoco"), _is("ours"), 1e-8, None)
    add("planar_2r move: default rk4 10 kHz / ours adaptive (<= 1e-6 rad)", "planar_2r_move",
        default, _is("ours adaptive"), 1e-6, None)
    add("arm7 move: default rk4 10 kHz / ours adaptive (<= 1e-6 rad)", "arm7_move", default,
        _is("ours adaptive"), 1e-6, 4.0)
    add("arm7 move: default rk4 10 kHz / ours, any integrator (<= 1e-6 rad)", "arm7_move",
        default, _is("ours"), 1e-6, None)
    return out


def _machine() -> dict:
    import scipy

    try:
        import mujoco

        mj = mujoco.__version__
    except ImportError:
        mj = None
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = os.getloadavg() if hasattr(os, "getloadavg") else (None, None, None)
    return {
        "cpu": platform.processor() or platform.machine(),
        "cores_logical": os.cpu_count(),
        "cores_usable": cores,
        "loadavg_1min": load[0],
        "loadavg_5min": load[1],
        "loadavg_15min": load[2],
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "mujoco": mj,
        "varistiff": vs.__version__,
    }


def run(quick: bool = False, clock: str = "cpu",
        progress: Callable[[str], None] | None = None) -> dict:
    """The whole work-precision benchmark; a JSON-able dict (``machine``, ``settings``,
    ``cases``, ``ratios``, ``targets``, ``total_wall_s``). Needs a source checkout
    (:func:`varistiff.bench.baselines.import_compare`)."""
    global _now
    bench.import_compare()
    if clock not in ("cpu", "wall"):
        raise vs.ParameterError(f"clock = {clock!r} is unknown: cpu, wall", "clock")
    _now = time.process_time if clock == "cpu" else time.perf_counter
    say = progress or (lambda _m: None)
    repeats = 1 if quick else 3
    t_start = time.perf_counter()
    machine = _machine()
    cases = {
        "joint_step_100": joint_step(1.0, quick, repeats, say),
        "joint_step_10": joint_step(0.1, quick, repeats, say),
        "joint_free": joint_free(quick, repeats, say),
        "planar_2r_free": planar_2r_free(quick, repeats, say),
        "planar_2r_move": robot_move("planar_2r", quick, repeats, say),
        "arm7_move": robot_move("arm7", quick, repeats, say),
    }
    rat = ratios(cases)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {
        "machine": dict(machine, loadavg_1min_end=load),
        "settings": {
            "quick": quick,
            "clock": clock,
            "repeats_ours": repeats,
            "repeats_ours_max": MAX_REPEATS if repeats > 1 else repeats,
            "repeat_budget_s": REPEAT_BUDGET if repeats > 1 else 0.0,
            "repeats_baselines": 1,
            "error": "max over the logged ticks and the links of |q - q_ref| (rad); "
            "error_end: at the last tick",
            "equal_error": "cheapest run whose error is at or below the target error, no "
            "interpolation; if the baseline never reaches the target: at the smallest error "
            "it reached (at_error)",
            "closed_loop_baselines": "SciPy integrates each 1 ms control period with the "
            "command held (the core's zero-order hold); MuJoCo steps the same controller "
            "every control period",
        },
        "cases": cases,
        "ratios": rat,
        "targets": {k: v for k, v in rat.items() if v["target"] is not None},
        "total_wall_s": time.perf_counter() - t_start,
    }


# ---------- report ----------------------------------------------------------------------------
def _e(x: float | None) -> str:
    return "-" if x is None else f"{x:.1e}"


def print_report(res: dict, console=None) -> None:
    """Prints the result of :func:`run` as rich tables."""
    from rich.markup import escape
    from rich.table import Table

    m = res["machine"]
    con = bench.report_console(
        console,
        f"{bench.machine_text(m)}, load average {m['loadavg_1min'] or 0:.2f} "
        f"(end {m['loadavg_1min_end'] or 0:.2f}); {res['settings']['clock']} clock; Python "
        f"{m['python']}, scipy {m['scipy']}, mujoco {m['mujoco']}, varistiff {m['varistiff']}",
    )
    for name, c in res["cases"].items():
        t = Table(title=f"{name}: {escape(c['description'])}")
        for col in ("method", "error (max)", "error (end)", "per simulated s", "evaluations"):
            t.add_column(col)
        for r in sorted(c.get("rows", []), key=lambda r: (r["family"], r["cost_per_sim_s"])):
            ev = "-" if r["evaluations"] is None else f"{r['evaluations']:,}"
            t.add_row(escape(f"{r['family']}: {r['setting']}"), _e(r["error"]),
                      _e(r["error_end"]), bench.fmt_time(r["cost_per_sim_s"]), ev)
        con.print(t)
        ref = c["reference"]
        line = f"  reference: {ref['method']} at tol {ref['tol']:g}"
        if "reference_check" in c:
            line += f"; {c['reference_check']['what']}: {_e(c['reference_check']['value'])} rad"
        for k in ("skipped", "mujoco_skipped"):
            if k in c:
                line += f"; {k}: {c[k]}"
        con.print(escape(line))
    t = Table(title="ratios at equal error (cost of the other / cost of ours)")
    for col in ("ratio", "value", "at error", "runs (other / ours)", "goal", "met"):
        t.add_column(col)
    for name, v in res["ratios"].items():
        val = "-" if v["value"] is None else f"{v['value']:,.3g}x"
        goal = "-" if v["target"] is None else f">= {v['target']:g}x"
        met = {True: "[green]yes[/]", False: "[red]NO[/]", None: "-"}[v["met"]]
        t.add_row(escape(name), val, _e(v["at_error"]),
                  escape(f"{v['other']} / {v['ours']}"), goal, met)
    con.print(t)
    con.print(f"total {res['total_wall_s']:.1f} s")


_STYLE = {  # family: (colour, marker)
    "ours rk4": ("tab:blue", "o"),
    "ours adaptive": ("tab:green", "s"),
    "scipy DOP853": ("tab:red", "^"),
    "scipy Radau": ("tab:purple", "v"),
    "scipy LSODA": ("tab:pink", "<"),
    "mujoco RK4": ("tab:orange", "D"),
    "mujoco implicitfast": ("tab:brown", "x"),
    "mujoco Euler": ("tab:gray", "+"),
}


def figure(res: dict):
    """The work-precision diagram of :func:`run`'s result: per case, error (max over the
    ticks) against cost per simulated second, log-log, one marker per run (errors below
    1e-16 drawn at 1e-16). Returns a matplotlib Figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = [(k, c) for k, c in res["cases"].items() if c.get("rows")]
    ncol = 3
    nrow = -(-len(cases) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
    seen: dict[str, Any] = {}
    for ax, (name, c) in zip(axes.flat, cases, strict=False):
        fams: dict[str, list] = {}
        for r in c["rows"]:
            fams.setdefault(r["family"], []).append(r)
        for fam, rows in fams.items():
            rows = sorted(rows, key=lambda r: (-r["error"], r["cost_per_sim_s"]))
            colour, marker = _STYLE.get(fam, ("black", "."))
            (h,) = ax.plot([r["cost_per_sim_s"] for r in rows],
                           [max(r["error"], 1e-16) for r in rows], marker=marker, color=colour,
                           linestyle="-" if fam.startswith("ours") else ":", label=fam)
            seen.setdefault(fam, h)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("CPU s per simulated s" if res["settings"]["clock"] == "cpu"
                      else "wall s per simulated s")
        ax.set_ylabel("max |q - q_ref| (rad)")
        ax.grid(True, which="major", alpha=0.3)
    for ax in list(axes.flat)[len(cases):]:
        ax.axis("off")
    m = res["machine"]
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=min(len(seen), 8),
               fontsize=8)
    fig.suptitle(f"work precision (varistiff {m['varistiff']}, {m['cores_usable']} cores, "
                 f"load average {m['loadavg_1min'] or 0:.1f})", fontsize=11)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    return fig
