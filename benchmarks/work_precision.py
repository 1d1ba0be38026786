"""Work-precision measurements of the adaptive integrator against the fixed-step RK4
default (issue 31): largest error of q over the run (at every control tick) against a
reference, and the wall time per simulated second (best of 3; arm7: one run). The
reference is RK4 at 1 MHz (single joint) or 200 kHz (arm7), on the same control ticks.

    python benchmarks/work_precision.py [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import varistiff as vs
from varistiff.model.scenario import Step


def _best(f, n=3):
    best, out = np.inf, None
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def _joint(duration, **kw):
    return vs.simulate("vs_joint", reference=Step(0.0, 0.5, 0.5, 0.5), duration=duration, **kw)


def _arm7(duration, **kw):
    robot = vs.robot("arm7")
    return vs.simulate(robot, reference="step", amplitude=0.3, duration=duration, **kw)


def _q(r, n):
    """Every logged link angle (the closed loop settles: the end alone hides the error)."""
    return np.array([r["q"]]) if n == 1 else np.array([r[f"q_{i}"] for i in range(1, n + 1)])


def table(name, run, n, duration, ref_rate, cases, repeat=3):
    ref = _q(run(duration, physics_rate=ref_rate), n)
    print(f"\n{name}: {duration} s, reference RK4 at {ref_rate:g} Hz")
    print(f"{'integrator':<28}{'max |q - q_ref| (rad)':>24}{'ms / sim s':>12}{'evaluations':>13}")
    for label, kw in cases:
        t, r = _best(lambda kw=kw: run(duration, **kw), repeat)
        err = np.abs(_q(r, n) - ref).max()
        print(f"{label:<28}{err:>24.3e}{1e3 * t / duration:>12.2f}"
              f"{r.params['work']['evaluations']:>13}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    cases = [
        ("rk4 10 kHz (default)", {}),
        ("rk4 5 kHz", dict(physics_rate=5000.0)),
        ("rk4 2 kHz", dict(physics_rate=2000.0)),
        *[(f"adaptive tol {t:g}", dict(integrator="adaptive", rtol=t, atol=t))
          for t in (1e-4, 1e-6, 1e-8, 1e-10)],
    ]
    table("single joint vs_joint, step, preset 1.0", _joint, 1, 3.0, 1e6, cases)
    if not a.quick:
        table("arm7, step move", _arm7, 7, 10.0, 2e5, cases, repeat=1)


if __name__ == "__main__":
    main()
