"""The stepping figures of ``varistiff bench`` (docs/performance.md, "Stepping from
Python"): the fixed cost of one short ``simulate()``, one ``Plant.step`` of a control
period, ``varistiff/Joint-v0``'s ``env.step`` beside Gymnasium's MuJoCo
``InvertedPendulum-v5`` in the same run, the vector environment of 1024 joints against
the single one, and ``VectorPlant`` of 1024 arm7 copies on 1 and 2 threads. Measured,
never asserted; a figure whose library is missing is None."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

import varistiff as vs

#: The issue's targets (docs/performance.md).
TARGETS = {
    "simulate_short_s": 50e-6,
    "plant_step_s": 10e-6,
    "vector_env_speedup": 20.0,
    "vector_plant_2_core_speedup": 1.6,
}


def _per_call(fn: Callable[[], Any], n: int, repeats: int = 3, clock: str = "cpu") -> float:
    """The best of ``repeats`` medians over batches: time per call (s), process CPU time
    (``clock="cpu"``: robust on a shared machine, for single-threaded work) or wall time
    (``"wall"``: for the thread speed-ups)."""
    now = time.process_time if clock == "cpu" else time.perf_counter
    best = float("inf")
    for _ in range(repeats):
        batch = max(1, n // 20)
        ts = []
        for _ in range(20):
            t0 = now()
            for _ in range(batch):
                fn()
            ts.append((now() - t0) / batch)
        best = min(best, float(np.median(ts)))
    return best


def simulate_short(n: int) -> float:
    """One ``vs.simulate(joint, "state-feedback", duration=0.001)`` (s)."""
    j = vs.joint("vs_joint")
    return _per_call(lambda: vs.simulate(j, "state-feedback", duration=0.001), n)


def plant_step(n: int) -> float:
    """One ``Plant.step`` of one control period (1 ms, 10 physics steps) (s)."""
    p = vs.Plant("vs_joint")
    cmd = (0.0, p.state.sigma)
    return _per_call(lambda: p.step(cmd), n)


def _env_stepper(gym, env_id: str, action_size: int, done_index: int):
    """A call that steps the (unwrapped) environment ``env_id`` with zero actions, resetting
    it when entry ``done_index`` of ``step``'s return says the episode ended."""
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    a = np.zeros(action_size)

    def step():
        if env.step(a)[done_index]:
            env.reset()

    return step


def gym_steps(n: int, n_vec: int) -> dict[str, float | None]:
    """Joint-v0 ``env.step`` (s), MuJoCo ``InvertedPendulum-v5`` ``env.step`` (s), and
    the vector env of ``n_vec`` joints per step (s) and its speed-up in steps per
    second against the single env."""
    try:
        import gymnasium as gym

        import varistiff.gym  # noqa: F401 - here: it imports gymnasium, optional
    except ImportError:
        return {"joint_env_step_s": None, "mujoco_pendulum_step_s": None,
                "vector_env_step_s": None, "vector_env_speedup": None}
    joint_step = _env_stepper(gym, "varistiff/Joint-v0", 2, 3)  # ends when truncated
    t_joint = _per_call(joint_step, n)
    t_mujoco = None
    try:  # ends when terminated
        t_mujoco = _per_call(_env_stepper(gym, "InvertedPendulum-v5", 1, 2), n)
    except Exception:  # MuJoCo's environments not installed  # noqa: BLE001
        t_mujoco = None
    venv = gym.make_vec("varistiff/Joint-v0", num_envs=n_vec,
                        vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    actions = np.zeros((n_vec, 2))
    t_vec = _per_call(lambda: venv.step(actions), max(20, n // 50), clock="wall")
    t_joint_wall = _per_call(joint_step, n, clock="wall")
    t_vec_cpu = _per_call(lambda: venv.step(actions), max(20, n // 50))
    return {
        "joint_env_step_s": t_joint,
        "mujoco_pendulum_step_s": t_mujoco,
        "vector_env_step_s": t_vec,
        "vector_env_step_cpu_s": t_vec_cpu,
        "joint_env_step_wall_s": t_joint_wall,
        # steps per second, wall time of both (the vector env runs on every core)
        "vector_env_speedup": (n_vec / t_vec) / (1.0 / t_joint_wall),
        "vector_env_copies": n_vec,
    }


def vector_plant_threads(copies: int, n: int) -> dict[str, float]:
    """One step (1 ms) of ``copies`` arm7 copies on 1 and on 2 threads (s), and the
    speed-up."""
    arm = vs.robot("arm7")
    out = {}
    for threads in (1, 2):
        vp = vs.VectorPlant(arm, copies, threads=threads)
        tau = np.zeros((copies, arm.n))
        sd = vp.states[:, 2 * arm.n:3 * arm.n].copy()
        out[threads] = _per_call(lambda vp=vp, tau=tau, sd=sd: vp.step(tau, sd), n, repeats=2,
                                 clock="wall")
    return {"one_thread_s": out[1], "two_threads_s": out[2],
            "speedup": out[1] / out[2], "copies": copies}


def run(quick: bool = False) -> dict[str, Any]:
    """Every stepping figure (~10 s quick, ~30 s otherwise, on 2 cores)."""
    k = 1 if quick else 4
    gym_figures = gym_steps(500 * k, 1024)
    import os

    res = {
        "loadavg_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "simulate_short_s": simulate_short(200 * k),
        "plant_step_s": plant_step(2000 * k),
        **gym_figures,
        "vector_plant_arm7": vector_plant_threads(1024, 5 * k),
    }
    return res


def targets(res: dict[str, Any]) -> dict[str, tuple]:
    """Rows of the bench's target table: (value, target, op)."""
    pend = res["mujoco_pendulum_step_s"]
    return {
        "simulate(joint, duration=0.001) per call (CPU time)": (
            res["simulate_short_s"], TARGETS["simulate_short_s"], "<="),
        "Plant.step of one control period (1 ms, 10 physics steps, CPU time)": (
            res["plant_step_s"], TARGETS["plant_step_s"], "<="),
        "Joint-v0 env.step speed-up over MuJoCo InvertedPendulum-v5 (CPU time)": (
            None if pend is None or res["joint_env_step_s"] is None
            else pend / res["joint_env_step_s"], 1.0, ">="),
        "vector env of 1024 joints speed-up over the single env (steps/s, wall)": (
            res["vector_env_speedup"], TARGETS["vector_env_speedup"], ">="),
        "VectorPlant of 1024 arm7 copies speed-up, 1 to 2 threads (wall)": (
            res["vector_plant_arm7"]["speedup"], TARGETS["vector_plant_2_core_speedup"], ">="),
    }


if __name__ == "__main__":  # pragma: no cover - a quick look from the command line
    import json
    import sys

    r = run(quick="--quick" in sys.argv)
    print(json.dumps({"results": r, "targets": {k: v for k, v in targets(r).items()}},
                     indent=1, default=str))
