"""Rigid-body dynamics of ``arm7`` timed side by side from Python: varistiff's
``RigidBody`` against Pinocchio, same URDF, same state, same process.

    python benchmarks/rigid_vs_pinocchio.py [--robot arm7] [--number 20000] [--repeat 7]

Prints the machine, the best-of-``repeat`` time per call of each function (process CPU
time, as ``varistiff bench``: steadier than wall time on shared cores) and the ratio
Pinocchio / ours (> 1: ours is faster). Both sides pay a Python call and numpy in/out;
the Rust core alone is timed by ``cargo bench -p varistiff-bench --bench rigid``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (
        f"{cpu}, {os.cpu_count()} logical cores, load average {load:.2f}, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )


def best_time(fn, number: int, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, (time.process_time() - t0) / number)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="arm7", help="built-in robot name or URDF path")
    ap.add_argument("--number", type=int, default=20000, help="calls per repeat")
    ap.add_argument("--repeat", type=int, default=7, help="repeats (best is kept)")
    args = ap.parse_args(argv)

    import pinocchio as pin
    import varistiff as vs

    path = vs.robot_urdf(args.robot)
    ours = vs.load_rigid_body(path)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    if model.nq != model.nv:
        raise SystemExit("continuous joints: Pinocchio's q differs; pick a revolute-only robot")
    rng = np.random.default_rng(0)
    n = ours.n
    q, dq, tau = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-5, 5, n)
    pairs = {
        "aba": (lambda: ours.aba(q, dq, tau), lambda: pin.aba(model, data, q, dq, tau)),
        "rnea": (lambda: ours.rnea(q, dq, tau), lambda: pin.rnea(model, data, q, dq, tau)),
        "crba": (lambda: ours.mass_matrix(q), lambda: pin.crba(model, data, q)),
        "gravity": (
            lambda: ours.gravity(q),
            lambda: pin.computeGeneralizedGravity(model, data, q),
        ),
        "gravity_jacobian": (
            lambda: ours.gravity_jacobian(q),
            lambda: pin.computeGeneralizedGravityDerivatives(model, data, q),
        ),
    }
    print(f"machine: {machine()}")
    print(f"robot: {ours.name} (n = {n}), Pinocchio {pin.__version__}")
    print(f"{'function':18s}{'ours (us)':>12s}{'Pinocchio (us)':>16s}{'ratio':>8s}")
    for name, (mine, theirs) in pairs.items():
        a = best_time(mine, args.number, args.repeat) * 1e6
        b = best_time(theirs, args.number, args.repeat) * 1e6
        print(f"{name:18s}{a:12.2f}{b:16.2f}{b / a:8.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
