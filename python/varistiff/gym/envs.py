"""``varistiff/Joint-v0`` and ``varistiff/Arm-v0``: one VSA joint, or a robot with a VSA
in every joint, reaching for a target angle; the task in :mod:`varistiff.gym.task`.

Options (keywords of ``gymnasium.make``): ``joint`` (a built-in joint name, a
:class:`varistiff.Joint` or a joint file; Joint-v0), ``robot`` (a built-in robot name or a
robot file or URDF; Arm-v0, default ``planar_2r``), ``preset_range`` ((lo, hi), the
stiffness presets drawn per joint at reset, fractions in [0, 1]), ``target_range`` (rad,
targets drawn in [-range, range]), ``testbed`` (Joint-v0: ``True`` or a
:class:`varistiff.TestBed`, the bench's plant, sensors and friction), ``control_rate``
(Hz, one env step), ``physics_rate`` (Hz), ``episode_length`` (steps, then
``truncated``), ``tau_max`` (N m, the torque of action 1), ``max_speed`` (rad/s, beyond it
``terminated``), ``action`` (``"torque"``, or ``"position"``: motor position references
under the core's motor PD, :mod:`varistiff.gym.task`), ``position_range`` (rad, the
reference of action 1; default twice ``target_range``), ``render_mode="rgb_array"`` (a
matplotlib frame).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

import varistiff as vs
from varistiff.errors import ParameterError, SimulationError
from varistiff.gym.task import TERMINATION_PENALTY, W_SPEED, W_TORQUE, Task
from varistiff.stepping import Plant, VectorPlant

_ANGLE, _RATE = 1.1e3, 1.1e4  # rad, rad/s: the core's divergence bounds and a margin

DEFAULTS: dict[str, Any] = dict(
    preset_range=(0.0, 1.0), target_range=0.5, testbed=None, control_rate=500.0,
    physics_rate=None, episode_length=1000, tau_max=None, max_speed=50.0,
    action="torque", position_range=None,
)


def _system(kind: str, joint: Any, robot: Any):
    if kind == "joint":
        if isinstance(joint, (str, Path)) and str(joint).endswith(".toml"):
            return vs.Joint.from_file(joint)
        return vs.joint(joint) if isinstance(joint, str) else joint
    return vs.robot(robot) if isinstance(robot, (str, Path)) else robot


class _Setup:
    """What a single and a vector environment share: system, task, spaces, plant keywords."""

    def __init__(self, kind: str, joint: Any, robot: Any, kw: dict[str, Any]):
        unknown = sorted(set(kw) - set(DEFAULTS))
        if unknown:
            raise ParameterError(
                f"unknown option {unknown[0]!r}: valid are {', '.join(DEFAULTS)}", unknown[0])
        o = {**DEFAULTS, **kw}
        self.kind = kind
        self.system = _system(kind, joint, robot)
        joints = [self.system] if kind == "joint" else list(self.system.joints)
        self.task = Task(joints, target_range=o["target_range"], preset_range=o["preset_range"],
                         tau_max=o["tau_max"], max_speed=o["max_speed"],
                         action=o["action"], position_range=o["position_range"])
        length = o["episode_length"]
        if not isinstance(length, int) or isinstance(length, bool) or length < 1:
            raise ParameterError(f"episode_length = {length!r} must be an integer >= 1",
                                 "episode_length")
        self.episode_length = length
        if o["testbed"] is not None and kind != "joint":
            raise ParameterError("testbed is available for Joint-v0 only", "testbed")
        self.plant_kw = dict(control_rate=o["control_rate"], physics_rate=o["physics_rate"])
        if o["testbed"] is not None:
            self.plant_kw["testbed"] = o["testbed"]
        n = self.task.n
        # the plant stops beyond the core's divergence bounds (1e3 rad, 1e4 rad/s): the
        # box holds every state it reaches, with room for sensor noise
        one = np.ones(n)
        high = np.concatenate([_ANGLE * one, _ANGLE * one, _RATE * one, _RATE * one,
                               2 * _ANGLE * one, one, self.task.target_range * one])
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (2 * n,), np.float64)


def _render(setup: _Setup, obs: np.ndarray) -> np.ndarray:
    """A frame: each joint's link (solid), motor (thin) and target (dashed) as dials."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = setup.task.n
    fig = Figure(figsize=(2.0 * n, 2.2), dpi=80)
    canvas = FigureCanvasAgg(fig)
    for i in range(n):
        ax = fig.add_subplot(1, n, i + 1)
        q, theta, target = obs[i], obs[n + i], obs[6 * n + i]
        for ang, style in ((target, "k--"), (theta, "C1-"), (q, "C0-")):
            ax.plot([0, np.sin(ang)], [0, np.cos(ang)], style, lw=1 if style != "C0-" else 3)
        ax.set_xlim(-1.1, 1.1)
        ax.set_ylim(-1.1, 1.1)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(f"joint {i + 1}", fontsize=8)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


class VsaEnv(gym.Env):
    """One joint (``kind="joint"``) or robot reaching for a target (module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, kind: str = "joint", *, joint: Any = "vs_joint",
                 robot: Any = "planar_2r", render_mode: str | None = None, **kw: Any):
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode = {render_mode!r}: valid is 'rgb_array'",
                                 "render_mode")
        self._setup = s = _Setup(kind, joint, robot, kw)
        self.render_mode = render_mode
        self.observation_space, self.action_space = s.observation_space, s.action_space
        self.task = s.task
        self.plant = Plant(s.system, **s.plant_kw)
        self._n = s.task.n
        self._target = np.zeros((1, self._n))
        self._obs = np.zeros(7 * self._n)
        self._steps = 0
        self._done = True
        self._scalar = s.kind == "joint" and s.task.action == "torque"
        self._measured = np.zeros((1, 5 * self._n))
        t = self.task
        self._tau_max, self._lo, self._hi = float(t.tau_max[0]), float(t.lo[0]), float(t.hi[0])
        self._span = self._hi - self._lo if self._hi > self._lo else 1.0

    def _observe(self) -> np.ndarray:
        if self._scalar:
            # Joint-v0's fast path: task.observe's arithmetic on floats, operation for
            # operation (so it equals the vector env's to the bit)
            _t, theta, _dth, q, dq, sigma, _ds = self.plant._core.measure()
            dtheta = _dth
            t = self.task
            s = 2.0 * (sigma - t.lo[0]) / self._span - 1.0
            self._obs = np.array([q, theta, dq, dtheta, theta - q, s, self._target[0, 0]])
            return self._obs
        m = self.plant.measure()
        row = np.concatenate([np.atleast_1d(x) for x in (m.theta, m.q, m.sigma, m.dtheta,
                                                            m.dq)]).reshape(1, -1)
        self._measured = row  # what the next action is chosen on (the position action)
        self._obs = self.task.observe(row, self._target)[0]
        return self._obs

    def _step_scalar(self, action: Any):
        """Joint-v0's step on floats: the arithmetic of Task.commands and Task.reward."""
        a = action if (isinstance(action, np.ndarray) and action.shape == (2,)
                       and action.dtype == np.float64) else None
        if a is None:
            a = self.task.check_actions(action, None)[0]
        a0, a1 = a.tolist()
        if not (-1.0 <= a0 <= 1.0 and -1.0 <= a1 <= 1.0):  # also False for NaN
            self.task.check_actions(a, None)  # raises the typed error
        t = self.task
        tau = a0 * self._tau_max
        sd = self._lo + (a1 + 1.0) * 0.5 * (self._hi - self._lo)
        diverged = False
        try:
            self.plant._core.step(tau, sd, self.plant.control_dt)
        except SimulationError:
            diverged = True  # the plant keeps its last good state
        self._steps += 1
        _theta, q, _sigma, dtheta, dq, _ds = self.plant._core.state()
        target = self._target[0, 0]
        r = -((q - target) ** 2 + W_SPEED * dq**2 + W_TORQUE * a0**2)
        terminated = diverged or abs(dq) > t.max_speed or abs(dtheta) > t.max_speed
        if terminated:
            r = r - TERMINATION_PENALTY
        truncated = self._steps >= self._setup.episode_length and not terminated
        self._done = terminated or truncated
        return self._observe(), r, terminated, truncated, {"diverged": diverged}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new episode: target and presets drawn from the (re-)seeded generator, the
        joint at rest at q = 0; returns (observation, {"target": ...})."""
        super().reset(seed=seed)
        target, sigma, noise_seed = self.task.draw(self.np_random)
        self._target = target.reshape(1, -1)
        self.plant.reset(self.task.initial_state(sigma), seed=noise_seed)
        self._steps = 0
        self._done = False
        return self._observe(), {"target": target}

    def step(self, action: Any):
        """One control period under ``action`` (2 n values in [-1, 1]; else a
        ParameterError); returns (observation, reward, terminated, truncated, info)."""
        if self._done:
            raise ParameterError("step() after the episode ended: call reset()", "action")
        if self._scalar:
            return self._step_scalar(action)
        a = self.task.check_actions(action, None)
        tau, sd = self.task.commands(a, self._measured)
        n = self._n
        diverged = False
        try:
            self.plant.step((tau[0, 0], sd[0, 0]) if self._setup.kind == "joint" else
                            (tau[0], sd[0]))
        except SimulationError:
            diverged = True  # the plant keeps its last good state
        self._steps += 1
        state = self.plant.state.to_array().reshape(1, 6 * n)
        reward, terminated = self.task.reward(state, self._target, a,
                                              np.array([diverged]))
        truncated = self._steps >= self._setup.episode_length and not terminated[0]
        self._done = bool(terminated[0] or truncated)
        return (self._observe(), float(reward[0]), bool(terminated[0]), bool(truncated),
                {"diverged": diverged})

    def render(self):
        """An RGB frame (``render_mode="rgb_array"``), else None."""
        if self.render_mode == "rgb_array":
            return _render(self._setup, self._obs)
        return None


class VsaVectorEnv(VectorEnv):
    """``num_envs`` copies stepped in one core call (:class:`varistiff.VectorPlant`):
    copy i equals a single :class:`VsaEnv` seeded with ``seed + i``. Autoreset: next step
    (Gymnasium's default), the action of a copy that ended is ignored and its reset
    observation returned."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, kind: str = "joint", num_envs: int = 1, *, joint: Any = "vs_joint",
                 robot: Any = "planar_2r", render_mode: str | None = None,
                 threads: int | None = None, max_episode_steps: int | None = None,
                 **kw: Any):
        if max_episode_steps is not None:
            kw.setdefault("episode_length", max_episode_steps)
        self._setup = s = _Setup(kind, joint, robot, kw)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.single_observation_space = s.observation_space
        self.single_action_space = s.action_space
        self.observation_space = batch_space(s.observation_space, self.num_envs)
        self.action_space = batch_space(s.action_space, self.num_envs)
        self.task = s.task
        self.plant = VectorPlant(s.system, self.num_envs, threads=threads, **s.plant_kw)
        n = s.task.n
        self._target = np.zeros((self.num_envs, n))
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._rngs: list[np.random.Generator] = []
        self._measured = np.zeros((self.num_envs, 5 * n))

    def _observe(self) -> np.ndarray:
        self._measured = self.plant.measure()  # what the next actions are chosen on
        return self.task.observe(self._measured, self._target)

    def _reset_copies(self, mask: np.ndarray) -> None:
        states = self.plant.states.copy()
        seeds = [0] * self.num_envs
        for i in np.flatnonzero(mask):
            target, sigma, seeds[i] = self.task.draw(self._rngs[i])
            self._target[i] = target
            states[i] = self.task.initial_state(sigma)
        self.plant._core.reset(states, None, [bool(x) for x in mask], seeds)
        self.plant._core.state_into(self.plant.states)
        self.plant.status[mask] = 0
        self._steps[mask] = 0
        self._ended[mask] = False

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Every copy starts a new episode; copy i's generator is seeded with
        ``seed + i`` (or ``seed[i]``); returns (observations, {"target": ...})."""
        from gymnasium.utils import seeding

        if seed is None and self._rngs:
            pass
        else:
            seeds = (seed if isinstance(seed, list) else
                     [None if seed is None else seed + i for i in range(self.num_envs)])
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self._reset_copies(np.ones(self.num_envs, dtype=bool))
        return self._observe(), {"target": self._target.copy()}

    def step(self, actions: Any):
        """One control period of every copy under ``actions`` (``(N, 2 n)`` in [-1, 1];
        else a ParameterError); returns batched (observations, rewards, terminated,
        truncated, info)."""
        a = self.task.check_actions(actions, self.num_envs)
        tau, sd = self.task.commands(a, self._measured)
        ended = self._ended.copy()
        states = self.plant.step(tau, sd)
        diverged = self.plant.status != 0
        self._steps += 1
        reward, terminated = self.task.reward(states, self._target, a, diverged)
        truncated = (self._steps >= self._setup.episode_length) & ~terminated
        if ended.any():  # next-step autoreset: those copies start again, the action unused
            self._reset_copies(ended)
            reward[ended] = 0.0
            terminated[ended] = False
            truncated[ended] = False
        self._ended = terminated | truncated
        return self._observe(), reward, terminated, truncated, {"diverged": diverged}

    def render(self):
        """Copy 0's RGB frame (``render_mode="rgb_array"``), else None."""
        if self.render_mode == "rgb_array":
            return _render(self._setup, self._observe()[0])
        return None


def joint_env(**kw: Any) -> VsaEnv:
    """``varistiff/Joint-v0``."""
    return VsaEnv("joint", **kw)


def arm_env(**kw: Any) -> VsaEnv:
    """``varistiff/Arm-v0``."""
    return VsaEnv("robot", **kw)


def joint_vector_env(num_envs: int = 1, **kw: Any) -> VsaVectorEnv:
    """The vector entry point of ``varistiff/Joint-v0``."""
    return VsaVectorEnv("joint", num_envs, **kw)


def arm_vector_env(num_envs: int = 1, **kw: Any) -> VsaVectorEnv:
    """The vector entry point of ``varistiff/Arm-v0``."""
    return VsaVectorEnv("robot", num_envs, **kw)
