"""Speed of the throw's optimal control (issue 29; docs/optimal-control.md).

    python -m benchmarks.throw_solve [--joint qa_joint | --robot planar_2r [--objective O]]
        [--intervals 100] [--repeats 3] [--json F]
    python -m benchmarks.throw_solve --robot arm7 --objective tip-speed --intervals 10 \
        --quick [--substeps M] [--max-iter K]

Measures, for one joint at N intervals over 0.4 s (reduced model): the NLP's construction
(CasADi expansion and derivative generation), one IPOPT solve of the variable-stiffness
problem from the default start, the same from the fixed-stiffness optimum (the warm start
the comparison uses), and the whole comparison (`ThrowProblem.compare`: fixed, variable,
rigid, every start). Wall and CPU time (this process) and the load average, since the
machine is shared. Not asserted by any test (target: one solve <= 2 s).

``--quick``: one solve of the variable problem and one of the rigid problem, each from the
first built-in start only (as the reproduce report's robot), with the NLP's build time,
IPOPT's iterations, status, time in the Hessian and the Jacobian, the constraint violation
and the gain; for robots too large for the whole comparison (arm7).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def run(joint_name: str, intervals: int, repeats: int, robot_name: str | None = None,
        objective: str = "link-speed") -> dict:
    from varistiff.model.joints import joint
    from varistiff.optimal.throw import ThrowProblem
    from varistiff.sim.robot import robot

    def system():
        return joint(joint_name) if robot_name is None else robot(robot_name)

    rows: dict[str, list[tuple[float, float]]] = {}
    values: dict[str, float] = {}
    for _ in range(repeats):
        p = ThrowProblem(system(), horizon=0.4, intervals=intervals, objective=objective)
        _, w, c = _timed(lambda p=p: p._solver("variable"))
        rows.setdefault("build", []).append((w, c))
        cold, w, c = _timed(lambda p=p: p.solve("variable"))
        rows.setdefault("solve_variable_default_start", []).append((w, c))
        fixed = p.solve("fixed")
        warm, w, c = _timed(
            lambda p=p, f=fixed: p.solve("variable", extra_starts=[f], guesses=False))
        rows.setdefault("solve_variable_from_fixed", []).append((w, c))
        p2 = ThrowProblem(system(), horizon=0.4, intervals=intervals, objective=objective)
        res, w, c = _timed(p2.compare)
        rows.setdefault("compare_all", []).append((w, c))
        values = {"variable_default_start": cold.value, "variable_from_fixed": warm.value,
                  "fixed": fixed.value, "compare_variable": res["variable"].value,
                  "gain": res["gain"], "iterations_default_start": cold.iterations,
                  "iterations_from_fixed": warm.iterations}
    out = {
        "system": joint_name if robot_name is None else robot_name,
        "objective": objective,
        "intervals": intervals,
        "repeats": repeats,
        "load_average": os.getloadavg(),
        "values": values,
    }
    for k, v in rows.items():
        out[k] = {"wall_median_s": statistics.median(x for x, _ in v),
                  "cpu_median_s": statistics.median(y for _, y in v)}
    return out


def quick(system_name: str, robot_name: str | None, objective: str, intervals: int,
          substeps: int | None, max_iter: int | None, horizon: float = 0.4,
          print_level: int = 0, amplitude: float | None = None) -> dict:
    """One variable and one rigid solve, one start each (see the module's docstring). A
    solve that fails (no convergence, infeasible) is reported with its message.
    ``amplitude``: instead of the built-in first start of the variable problem, the
    wind-up-then-throw torque at this fraction of tau_theta_max (signed along the throw,
    the presets at mid-range), rolled out (the built-in start's amplitude is capped so
    that its rollout stays inside the motor speed and deflection limits)."""
    import numpy as np
    from varistiff.errors import ConvergenceError, InfeasibleError
    from varistiff.model.joints import joint
    from varistiff.optimal.throw import Solution, ThrowProblem, stiffness_profile
    from varistiff.sim.robot import robot

    system = joint(system_name) if robot_name is None else robot(robot_name)
    opts = {} if max_iter is None else {"ipopt.max_iter": max_iter}
    if print_level:
        opts["ipopt.print_level"] = print_level
    p = ThrowProblem(system, horizon=horizon, intervals=intervals, objective=objective,
                     substeps=substeps, solver_options=opts)
    out: dict = {"system": system_name if robot_name is None else robot_name,
                 "objective": objective, "horizon": horizon, "intervals": intervals,
                 "substeps": p.substeps, "n": p.n}
    for kind in ("variable", "rigid"):
        _, w, c = _timed(lambda k=kind: p._solver(k))
        out[f"build_{kind}"] = {"wall_s": w, "cpu_s": c}
        w0, c0 = time.perf_counter(), time.process_time()
        extra = None
        if kind == "variable" and amplitude is not None:
            n, N = p.n, p.intervals
            t = (np.arange(N) + 0.5) / N
            us = np.zeros((2 * n, N))
            us[:n] = (amplitude * p._throw_signs())[:, None] * np.where(t < 0.5, -1.0, 1.0)
            us[n:] = 0.5 * p._adjustable[:, None]
            xs = p.rollout(kind, us, 0.5 * p._adjustable)
            lo, wz = p._sigma_scale()
            x = xs.copy()
            x[2 * n:3 * n] = lo[:, None] + wz[:, None] * xs[2 * n:3 * n]
            uu = us.copy()
            uu[:n] *= p._lim["tau_theta_max"][:, None]
            uu[n:] = lo[:, None] + wz[:, None] * us[n:]
            extra = [Solution("variable", float("nan"), np.linspace(0, p.horizon, N + 1), x.T,
                              uu.T, False, float("nan"), "", 0, 0, 0.0)]
            out["start_amplitude"] = amplitude
        try:
            sol = (p.solve(kind, extra_starts=extra, guesses=False) if extra else
                   p.solve(kind, max_guesses=1))
        except (ConvergenceError, InfeasibleError) as exc:
            st = p._solver(kind)["solver"].stats()
            out[kind] = {"failed": str(exc), "status": st.get("return_status"),
                         "iterations": st.get("iter_count"),
                         "wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}
            print(f"{kind}: {exc}", flush=True)
            continue
        w, c = time.perf_counter() - w0, time.process_time() - c0
        st = p._solver(kind)["solver"].stats()
        out[kind] = {
            "value": sol.value, "converged": sol.converged, "status": sol.status,
            "max_violation": sol.max_violation, "iterations": sol.iterations,
            "wall_s": w, "cpu_s": c,
            "t_wall_hess_s": st.get("t_wall_nlp_hess_l"),
            "t_wall_jac_g_s": st.get("t_wall_nlp_jac_g"),
            "link_speeds": sol.extra.get("link_speeds"),
        }
        if kind == "variable":
            out[kind]["stiffness_profile"] = [stiffness_profile(p, sol, i) for i in range(p.n)]
        print(f"{kind}: {out[kind]['value']:.4g} converged {sol.converged} "
              f"({sol.status}, {sol.iterations} iterations, {w:.1f} s wall)", flush=True)
    rv, vv = out["rigid"].get("value"), out["variable"].get("value")
    out["gain"] = vv / rv if rv and vv is not None else None
    out["load_average"] = os.getloadavg()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--joint", default="qa_joint")
    ap.add_argument("--robot", default=None, help="a robot instead of the joint")
    ap.add_argument("--objective", default="link-speed")
    ap.add_argument("--intervals", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    ap.add_argument("--quick", action="store_true",
                    help="one variable and one rigid solve from one start each")
    ap.add_argument("--substeps", type=int, default=None,
                    help="RK4 substeps per interval (default: interval / 2 ms)")
    ap.add_argument("--max-iter", type=int, default=None, help="IPOPT's iteration limit")
    ap.add_argument("--horizon", type=float, default=0.4)
    ap.add_argument("--print-level", type=int, default=0, help="IPOPT's print level (--quick)")
    ap.add_argument("--amplitude", type=float, default=None,
                    help="--quick: the variable start's torque, fraction of tau_theta_max")
    a = ap.parse_args()
    if a.quick:
        out = quick(a.joint, a.robot, a.objective, a.intervals, a.substeps, a.max_iter,
                    a.horizon, a.print_level, a.amplitude)
    else:
        out = run(a.joint, a.intervals, a.repeats, a.robot, a.objective)
    text = json.dumps(out, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
