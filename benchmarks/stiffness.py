"""Is the explicit adaptive pair (Dormand-Prince 5(4), ``integrator="adaptive"``) limited by
stability on the built-in robots? (issue 31, docs/performance.md, "Is the explicit pair
limited by stability?"). Figures printed, never asserted.

1. DOPRI5's stability bounds, from its Butcher tableau: on the negative real axis and on
   the imaginary axis (the springs are lossless: the modes are oscillations).
2. The fastest modes of ``planar_2r`` and ``arm7`` at the stiffest and the softest preset:
   the eigenvalues of the finite-difference Jacobian of the core's own plant (the
   accelerations of one semi-implicit Euler step of ``_core.RobotPlant`` with zero
   velocities, which is exactly f(y)), full and reduced model, at q = 0 and at random
   configurations; cross-checked on the reduced model against the linearisation
   ``robot_gains`` gives (M, B = diag(J_theta), K = diag(k_phi), dg/dq).
3. 10 s runs at the stiffest preset, ``integrator="adaptive"`` at rtol = atol = 1e-2 ..
   1e-10: a move (the robots' default controller and step) and a free swing with the
   controller off (``"none"``), the swing at the default 1 kHz tick and at a 1 Hz tick
   (nothing changes at a tick when the controller is off; the tick no longer caps the
   step). Printed: accepted and rejected steps, evaluations, the mean accepted step
   (10 s / accepted) and the largest (``params["work"]["h_max"]``), each times
   |lambda_max|, CPU ms per simulated second, end-stop contacts
   (their location counts its trial steps as rejected), and the evaluations the step's
   accuracy alone would need: the tight tolerances' count scaled by (tol / tol_ref)^(-1/5)
   (a 5th-order step grows as tol^(1/5) where stability does not bind), at least one step
   of 7 evaluations per control period.
4. A resting end-stop contact: arm7 holding its step while its wrist is pressed into its
   end stop, adaptive at 1e-3, 1e-6, 1e-9 and the default RK4 at 10 kHz.

    python benchmarks/stiffness.py [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import varistiff as vs
from varistiff import _core

# Dormand-Prince 5(4): the stages and the 5th-order weights (the step taken)
_A = np.zeros((7, 7))
_A[1, :1] = [0.2]
_A[2, :2] = [3 / 40, 9 / 40]
_A[3, :3] = [44 / 45, -56 / 15, 32 / 9]
_A[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
_A[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
_A[6, :6] = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
_B = _A[6].copy()

SWING_Q0 = {"planar_2r": [0.8, -0.5], "arm7": [0.0, 0.3, 0.0, 0.3, 0.0, 0.3, 0.3]}


def stability_function(z: complex) -> complex:
    """R(z) = 1 + z b' (I - z A)^-1 1 of the 5th-order solution."""
    return 1 + z * _B @ np.linalg.solve(np.eye(7) - z * _A, np.ones(7))


def stability_bounds() -> dict[str, float]:
    """The largest |h lambda| with |R| <= 1 from 0 along the negative real and the
    imaginary axis, and |R(i y)| at a few y beyond."""
    def first_exit(direction: complex) -> float:
        xs = np.linspace(1e-3, 6.0, 6001)
        r = np.array([abs(stability_function(direction * x)) for x in xs])
        out = np.nonzero(r > 1 + 1e-12)[0]
        return float(xs[out[0] - 1]) if len(out) else float("inf")

    return {
        "real": first_exit(-1.0),
        "imaginary": first_exit(1j),
        **{f"|R({y}i)|": abs(stability_function(1j * y)) for y in (1.5, 2.0, 3.3)},
    }


def _accelerations(plant, y: np.ndarray, n: int, sigma, h: float) -> np.ndarray:
    plant.reset(list(y))
    plant.step(np.zeros(n), np.asarray(sigma), h)
    return (plant.state()[3 * n:5 * n] - y[3 * n:5 * n]) / h


def eigenvalues(name: str, preset: float, q: np.ndarray, model: str) -> np.ndarray:
    """Eigenvalues (1/s) of the Jacobian of (theta, q, dtheta, dq)' at rest at ``q`` with
    relaxed springs and the adjuster held (its own lag, 1 / 10 ms, is slow)."""
    arm = vs.robot(name)
    n, h, e = arm.n, 1e-6, 1e-6
    sigma = arm.sigma_from_fraction(preset)
    plant = _core.RobotPlant(str(arm.urdf), [j._core for j in arm.joints], sigma, list(q),
                             model=model, physics_rate=1 / h, integrator="euler")  # fmt: skip
    y = np.concatenate([q, q, sigma, np.zeros(3 * n)])
    jac = np.zeros((4 * n, 4 * n))
    jac[:2 * n, 2 * n:] = np.eye(2 * n)
    for col, i in enumerate([*range(2 * n), *range(3 * n, 5 * n)]):
        yp, ym = y.copy(), y.copy()
        yp[i] += e
        ym[i] -= e
        acc_p = _accelerations(plant, yp, n, sigma, h)
        jac[2 * n:, col] = (acc_p - _accelerations(plant, ym, n, sigma, h)) / (2 * e)
    return np.linalg.eigvals(jac)


def linearised_fastest(name: str, preset: float) -> float:
    """|lambda|_max of the reduced model's linearisation from ``robot_gains`` at q = 0."""
    arm = vs.robot(name)
    d = vs.sim.robot.robot_gains(arm, None, preset, "modal")
    m, b, k, g = (np.array(d[x]) for x in ("M", "B", "K", "dg_dq"))
    n = arm.n
    z, eye = np.zeros((n, n)), np.eye(n)
    a = np.block([[z, z, eye, z], [z, z, z, eye],
                  [-np.linalg.solve(b, k), np.linalg.solve(b, k), z, z],
                  [np.linalg.solve(m, k), -np.linalg.solve(m, k + g), z, z]])  # fmt: skip
    return float(np.abs(np.linalg.eigvals(a)).max())


def modes(quick: bool) -> dict[tuple[str, str, float], float]:
    rng = np.random.default_rng(0)
    fastest = {}
    print("\nfastest mode |lambda|_max (rad/s), at q = 0 and the largest over "
          f"{5 if quick else 40} configurations")  # fmt: skip
    for name in ("planar_2r", "arm7"):
        n = vs.robot(name).n
        for model in ("full", "reduced"):
            for preset in (1.0, 0.0):
                ws = []
                for k in range(5 if quick else 40):
                    q = rng.uniform(-np.pi, np.pi, n) if k else np.zeros(n)
                    ws.append(float(np.abs(eigenvalues(name, preset, q, model)).max()))
                fastest[(name, model, preset)] = max(ws)
                extra = ""
                if model == "reduced":
                    lin = linearised_fastest(name, preset)
                    extra = f"  (robot_gains' linearisation at q = 0: {lin:.1f})"
                print(f"  {name:9s} {model:7s} preset {preset:.0%}: q = 0 {ws[0]:7.1f}, max "
                      f"{max(ws):7.1f} rad/s = {max(ws) / 2 / np.pi:6.1f} Hz{extra}")  # fmt: skip
    return fastest


def runs(fastest: dict, quick: bool) -> None:
    tols = [1e-2, 1e-4, 1e-6, 1e-8] if quick else [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10]
    duration = 2.0 if quick else 10.0
    for name in ("planar_2r", "arm7"):
        arm = vs.robot(name)
        for model in ("full", "reduced"):
            lam = fastest[(name, model, 1.0)]
            for case, controller, rate in (("move", vs.sim.robot._RUN["controller"], None),
                                           ("swing, 1 kHz tick", "none", None),
                                           ("swing, 1 Hz tick", "none", 1.0)):  # fmt: skip
                kw = {"q0": SWING_Q0[name]} if controller == "none" else {}
                print(f"\n{name}, {model} model, {case} ({controller}), preset 100 %, "
                      f"{duration:g} s; |lambda|_max {lam:.0f} rad/s")  # fmt: skip
                print("   tol    accepted rejected  rej%   evals   mean h (s)  h|lam|  "
                      "max h (s)  h|lam|  ms/sim-s  stops  accuracy-only evals")  # fmt: skip
                rows = []
                for tol in tols:
                    t = time.process_time()
                    log = min(10.0, rate or 10.0)
                    r = vs.simulate(arm, controller, preset=1.0, duration=duration,
                                    integrator="adaptive", rtol=tol, atol=tol, control_rate=rate,
                                    model=model, log_rate=log, **kw)  # fmt: skip
                    cpu = (time.process_time() - t) / duration * 1e3
                    w = r.params["work"]
                    rows.append((tol, w, cpu, r.params["end_stop_hits"], r.error))
                ref_tol, ref_w = rows[-2][0], rows[-2][1]  # 1e-8: far inside the region
                for tol, w, cpu, stops, err in rows:
                    h = duration / w["accepted"]
                    rej = w["rejected"] / (w["accepted"] + w["rejected"])
                    # one step of 7 evaluations per control period at least: the tick's cap
                    floor = 7 * duration * (rate or 1000.0)
                    ideal = max(ref_w["evaluations"] * (tol / ref_tol) ** (-0.2), floor)
                    print(f"  {tol:6.0e} {w['accepted']:9d} {w['rejected']:8d} {rej:5.1%} "
                          f"{w['evaluations']:8d} {h:11.3e} {h * lam:7.2f} {w['h_max']:10.3e} "
                          f"{w['h_max'] * lam:6.2f} {cpu:9.2f} {stops:5d}"
                          f"  {ideal:8.0f} ({w['evaluations'] / ideal:.2f}x)"
                          + (f"  ERROR {err}" if err else ""))  # fmt: skip


def contact(quick: bool) -> None:
    """arm7 holding its step (default controller) while a constant 80 N m on the wrist
    link from 2 s presses its spring into the end stop (the spring gives at most
    k_phi phi_max ~ 54 N m there) for the rest of the run: a resting contact."""
    arm = vs.robot("arm7")
    duration = 4.0 if quick else 10.0
    push = {7: vs.ConstantTorque(80.0, 2.0)}
    for model in ("full", "reduced"):
        print(f"\narm7, {model} model, move with the wrist in its end stop from 2 s, "
              f"{duration:g} s")  # fmt: skip
        print("   run          accepted rejected    evals   mean h (s)  max h (s)  ms/sim-s  stops"
              "  error")  # fmt: skip
        for tol in (1e-3, 1e-6, 1e-9, None):
            kw = {"integrator": "adaptive", "rtol": tol, "atol": tol} if tol else {}
            t = time.process_time()
            r = vs.simulate(arm, preset=1.0, duration=duration, model=model, log_rate=10,
                            disturbance=push, **kw)  # fmt: skip
            cpu = (time.process_time() - t) / duration * 1e3
            w = r.params["work"]
            label = f"adaptive {tol:.0e}" if tol else "rk4 10 kHz"
            print(f"  {label:14s} {w['accepted']:8d} {w['rejected']:8d} {w['evaluations']:8d} "
                  f"{duration / w['accepted']:11.3e} {w['h_max']:10.3e} {cpu:9.1f} "
                  f"{r.params['end_stop_hits']:5d}  "
                  f"{(r.error or '-')[:90]}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 s runs, 4 tolerances, 5 configurations")
    a = ap.parse_args()
    b = stability_bounds()
    print("DOPRI5 (5th-order solution) stability: |R(z)| <= 1 from 0 to "
          f"|h lambda| = {b['real']:.3f} on the negative real axis, {b['imaginary']:.3f} on the "
          "imaginary axis; beyond, per step: "
          + ", ".join(f"{k} = {v:.4f}" for k, v in b.items() if k.startswith("|")))  # fmt: skip
    fastest = modes(a.quick)
    runs(fastest, a.quick)
    contact(a.quick)


if __name__ == "__main__":
    main()
