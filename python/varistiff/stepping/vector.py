"""``VectorPlant``: N copies of a joint or robot plant stepped in one core call on all
cores (rayon, GIL released), from an ``(N, n)`` array of commands into preallocated
arrays. Copies may differ (a list of systems, or per-copy presets): the robustness
draws."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import ParameterError
from varistiff.sim.joint import _CONFIG, _dt
from varistiff.sim.robot import _RUN, Robot
from varistiff.stepping.setup import as_system, joint_setup, robot_plant_args


class VectorPlant:
    """N plants of ``system`` (a joint, a joint name or a robot), or of ``systems[i]``
    when ``system`` is a sequence of N systems (same kind and joint count: per-copy
    parameters). ``preset``: one for all or an ``(N,)`` (or ``(N, n)`` for a robot) array,
    per copy. The other keywords are :class:`Plant`'s, shared by the copies; ``threads``:
    the worker threads (None: all cores).

    :meth:`step` takes ``(N, n)`` motor torques and adjuster set-points and updates
    :attr:`states` (``(N, 6 n)``, blocks ``[theta, q, sigma, dtheta, dq, dsigma]``) and
    :attr:`status` (0 running, 1 diverged, 2 bad input; a stopped copy keeps its last good
    state and is skipped until :meth:`reset`) in place.
    """

    def __init__(self, system: Any, n: int | None = None, *, preset: Any = None,
                 threads: int | None = None, **kw: Any):
        if isinstance(system, Sequence) and not isinstance(system, str):
            systems = [as_system(s) for s in system]
            if n is not None and n != len(systems):
                raise ParameterError(f"n = {n} but {len(systems)} systems are given", "n")
        else:
            if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
                raise ParameterError(f"n = {n!r} must be an integer >= 1", "n")
            systems = [as_system(system)] * int(n)
        if not systems:
            raise ParameterError("a vector plant needs >= 1 copy", "n")
        self.is_robot = isinstance(systems[0], Robot)
        if any(isinstance(s, Robot) != self.is_robot for s in systems):
            raise ParameterError("the copies must be all joints or all robots", "system")
        count = len(systems)
        presets = self._presets(preset, count)
        if self.is_robot:
            self.control_dt = _dt("control_rate", kw.get("control_rate"), _CONFIG["control_dt"])
            for name in ("impact", "impact_time", "disturbance"):
                if name in kw:
                    raise ParameterError(
                        f"{name} is available on a single robot Plant, not a VectorPlant",
                        name)
            first = robot_plant_args(systems[0], dict(kw, preset=presets[0]))
            urdf = first["urdf"]
            joints, sigma, q0 = [], [], []
            for s, p in zip(systems, presets, strict=True):
                if str(s.urdf) != urdf:
                    raise ParameterError("the robot copies must share one URDF", "system")
                a = robot_plant_args(s, dict(kw, preset=p))
                joints.append(a["joints"])
                sigma.append(a["sigma"])
                q0.append(a["q0"])
            shared = {k: v for k, v in first.items() if k not in ("urdf", "joints", "sigma",
                                                                   "q0", "impact",
                                                                   "disturbances")}
            self._core = _core.VectorPlant.robots(urdf, joints, sigma, q0, threads=threads,
                                                  **shared)
            self.n = systems[0].n
        else:
            cores, specs = [], []
            for s, p in zip(systems, presets, strict=True):
                args = dict(kw) if p is None else dict(kw, preset=p)
                pj, _cj, _c, spec, self.control_dt = joint_setup(s, "none", args)
                cores.append(pj._core)
                specs.append(spec)
            self._core = _core.VectorPlant.joints(cores, specs, threads=threads)
            self.n = 1
        self.systems = systems
        self.physics_dt = float(self._core.physics_dt)
        self.states = np.zeros((count, 6 * self.n))
        self.status = np.zeros(count, dtype=np.uint8)
        self._core.state_into(self.states)
        self._measured = np.zeros((count, 5 * self.n))

    def _presets(self, preset: Any, count: int) -> list[Any]:
        if preset is None:
            return [_RUN["preset"] if self.is_robot else None] * count
        a = np.asarray(preset, dtype=float)
        if a.ndim == 0 or (self.is_robot and a.ndim == 1 and len(a) != count):
            return [preset] * count
        if len(a) != count:
            raise ParameterError(
                f"preset has {len(a)} rows: expected one per copy ({count})", "preset")
        return [x.tolist() if np.ndim(x) else float(x) for x in a]

    def __len__(self) -> int:
        return len(self.states)

    def reset(self, states: np.ndarray | None = None, seed: int | None = None,
              mask: np.ndarray | None = None) -> None:
        """Resets the copies where ``mask`` (None: all) to ``states`` (``(N, 6 n)``; None:
        their initial states), copy i's noise re-seeded with ``seed + i``."""
        s = None if states is None else np.ascontiguousarray(states, dtype=float)
        m = None if mask is None else [bool(x) for x in np.asarray(mask).reshape(-1)]
        self._core.reset(s, None if seed is None else int(seed), m)
        self._core.state_into(self.states)
        self.status[:] = np.frombuffer(bytes(self._core.status()), dtype=np.uint8)

    def step(self, tau_theta: np.ndarray, sigma_d: np.ndarray,
             duration: float | None = None) -> np.ndarray:
        """Holds ``tau_theta`` and ``sigma_d`` (``(N, n)``, or ``(N,)`` for joints) over
        ``duration`` (s; None: one control period) on every running copy; returns
        :attr:`states` (updated in place)."""
        shape = (len(self), self.n)
        tau, sd = (np.ascontiguousarray(a, dtype=float) for a in (tau_theta, sigma_d))
        for name, a in (("tau_theta", tau), ("sigma_d", sd)):
            if a.shape != shape and not (self.n == 1 and a.shape == shape[:1]):
                raise ParameterError(f"{name} has shape {a.shape}: expected {shape}", name)
        tau, sd = tau.reshape(shape), sd.reshape(shape)
        d = self.control_dt if duration is None else float(duration)
        self._core.step(tau, sd, d, self.states, self.status)
        return self.states

    def measure(self) -> np.ndarray:
        """What each copy's sensors measure now: ``(N, 5 n)``, blocks ``[theta, q, sigma,
        dtheta, dq]`` (a view reused by the next call)."""
        self._core.measure_into(self._measured)
        return self._measured

    def errors(self) -> list[str | None]:
        """Each stopped copy's error message (None: running)."""
        return list(self._core.errors())
