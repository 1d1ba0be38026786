"""Speed of the throw's optimal control (issue 29; docs/optimal-control.md).

    python -m benchmarks.throw_solve [--joint qa_joint | --robot planar_2r [--objective O]]
        [--intervals 100] [--repeats 3] [--json F]

Measures, for one joint at N intervals over 0.4 s (reduced model): the NLP's construction
(CasADi expansion and derivative generation), one IPOPT solve of the variable-stiffness
problem from the default start, the same from the fixed-stiffness optimum (the warm start
the comparison uses), and the whole comparison (`ThrowProblem.compare`: fixed, variable,
rigid, every start). Wall and CPU time (this process) and the load average, since the
machine is shared. Not asserted by any test (target: one solve <= 2 s).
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
    from varistiff.joints import joint
    from varistiff.optimal.throw import ThrowProblem
    from varistiff.robot import robot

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--joint", default="qa_joint")
    ap.add_argument("--robot", default=None, help="a robot instead of the joint")
    ap.add_argument("--objective", default="link-speed")
    ap.add_argument("--intervals", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    out = run(a.joint, a.intervals, a.repeats, a.robot, a.objective)
    text = json.dumps(out, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
