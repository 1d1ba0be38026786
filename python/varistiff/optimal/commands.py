"""Command tables: the optimal commands as CSV, and their open-loop replay through the
core's ordinary simulator (``varistiff simulate --controller none --commands FILE``).

A command file has a header and one row per control interval: ``t`` (s, the interval's
start; uniform spacing from 0), ``tau_m`` (N m), ``sigma_d`` (the adjuster set-point,
element unit) and optionally ``sigma`` (the adjuster position at t; its first value is the
preset at the start, else the first ``sigma_d``). Each row is held for one interval (zero-
order hold), the simulator's own hold of a controller's command. A robot's file has the
columns per joint, suffixed from 1: ``tau_m_1`` .. ``tau_m_n``, ``sigma_d_1`` .., optionally
``sigma_1`` ..; :func:`replay_robot` plays it on the core's robot plant.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.errors import ParameterError
from varistiff.model.config import defaults
from varistiff.model.presets import deflection_for_torque
from varistiff.model.scenario import KinematicAdjuster
from varistiff.sim.joint import simulate
from varistiff.stepping.plant import Plant

COLUMNS = ("t", "tau_m", "sigma_d", "sigma")


def write(path: str | Path, t: np.ndarray, tau_m: np.ndarray, sigma_d: np.ndarray,
          sigma: np.ndarray, suffixes: list[str] | None = None) -> None:
    """Writes a command file (full precision, ``repr`` of each float). A joint's columns
    are 1-D arrays; a robot's N x n arrays with ``suffixes`` ``["_1", ..., "_n"]``
    (columns ``tau_m_i``, then ``sigma_d_i``, then ``sigma_i``)."""
    cols = [np.asarray(a, dtype=float) for a in (tau_m, sigma_d, sigma)]
    cols = [a[:, None] if a.ndim == 1 else a for a in cols]
    sfx = [""] if suffixes is None else list(suffixes)
    if any(a.shape[1] != len(sfx) for a in cols):
        raise ParameterError(f"commands: {len(sfx)} suffixes for {cols[0].shape[1]} joints",
                             "suffixes")
    head = ["t"] + [f"{c}{s}" for c in COLUMNS[1:] for s in sfx]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for k, tk in enumerate(t):
            row = [tk] + [a[k, i] for a in cols for i in range(len(sfx))]
            w.writerow([repr(float(v)) for v in row])


def read(path: str | Path, n: int | None = None) -> dict[str, np.ndarray]:
    """A command file's columns; a :class:`ParameterError` naming the file, row and
    column for anything malformed (missing columns, non-numbers, non-uniform t).
    n: None for a joint's file (``tau_m``, ``sigma_d``); the joint count of a robot's
    (``tau_m_1`` .. ``tau_m_n``, ``sigma_d_1`` ..; optional ``sigma_1`` ..), whose
    ``tau_m``, ``sigma_d`` (and ``sigma``) are then returned as N x n arrays."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"commands = {str(p)!r} cannot be read: {exc.strerror}",
                             "commands") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise ParameterError(f"commands file {p} is empty", "commands")
    head = [h.strip() for h in rows[0]]
    if n is None:
        needed, shape = ["t", "tau_m", "sigma_d"], "t, tau_m, sigma_d[, sigma]"
    else:
        needed = ["t"] + [f"{c}_{i}" for c in ("tau_m", "sigma_d") for i in range(1, n + 1)]
        shape = f"t, tau_m_1..tau_m_{n}, sigma_d_1..sigma_d_{n}[, sigma_1..sigma_{n}]"
    for need in needed:
        if need not in head:
            raise ParameterError(
                f"commands file {p} has no column {need!r} (columns: {shape})",
                "commands",
            )
    cols: dict[str, list[float]] = {h: [] for h in head}
    for i, r in enumerate(rows[1:], start=2):
        if not r:
            continue
        if len(r) != len(head):
            raise ParameterError(f"commands file {p}, row {i}: {len(r)} fields, expected "
                                 f"{len(head)}", "commands")
        for h, v in zip(head, r, strict=False):
            try:
                x = float(v)
            except ValueError:
                raise ParameterError(f"commands file {p}, row {i}, column {h}: {v!r} is not a "
                                     "number", "commands") from None
            if not math.isfinite(x):
                raise ParameterError(f"commands file {p}, row {i}, column {h}: {v} is not "
                                     "finite", "commands")
            cols[h].append(x)
    out = {h: np.asarray(v) for h, v in cols.items()}
    t = out["t"]
    if len(t) < 1:
        raise ParameterError(f"commands file {p} has no rows", "commands")
    if len(t) == 1:
        raise ParameterError(f"commands file {p} needs at least 2 rows (the spacing of t is "
                             "the control period)", "commands")
    dt = t[1] - t[0]
    if t[0] != 0.0 or dt <= 0.0 or np.max(np.abs(np.diff(t) - dt)) > 1e-9 * max(1.0, t[-1]):
        raise ParameterError(f"commands file {p}: t must start at 0 and be uniformly spaced",
                             "commands")
    if n is not None:
        for c in ("tau_m", "sigma_d", "sigma"):
            names = [f"{c}_{i}" for i in range(1, n + 1)]
            if all(k in out for k in names):
                out[c] = np.column_stack([out[k] for k in names])
    return out


class CommandTable:
    """A zero-order-hold command table as a simulator controller: the row of the
    control instant ``t`` (the last row after the table ends)."""

    def __init__(self, table: dict[str, np.ndarray]) -> None:
        self.tau = [float(x) for x in table["tau_m"]]
        self.sigma_d = [float(x) for x in table["sigma_d"]]
        self.dt = float(table["t"][1] - table["t"][0])

    def __call__(self, meas: dict, _ref: dict) -> tuple[float, float]:
        k = min(int(meas["t"] / self.dt + 0.5), len(self.tau) - 1)
        return self.tau[k], self.sigma_d[k]


def _physics_rate(physics_rate: float | None, control_rate: float) -> float:
    """The replay's physics rate (Hz): ``physics_rate`` (None: the core's default) rounded to
    the nearest integer multiple of ``control_rate`` (at least 1), since the simulator needs
    an integer number of physics steps per control period."""
    if physics_rate is None:
        physics_rate = 1.0 / defaults("config")["physics_dt"]
    if not math.isfinite(physics_rate) or physics_rate <= 0.0:
        raise ParameterError(f"physics_rate = {physics_rate} must be > 0 (Hz)", "physics_rate")
    return max(1, round(physics_rate / control_rate)) * control_rate


def replay(joint: Any, path: str | Path, model: str = "reduced",
           physics_rate: float | None = None, progress: bool | None = False) -> Any:
    """Plays the command file at ``path`` open loop on ``joint`` through the core's
    simulator and returns its :class:`~varistiff.results.joint.SimulationResult`.

    The control period is the table's spacing, the duration its length; the adjuster is
    the core's kinematic law with the default time constant and ``rate_max`` the joint's
    ``dsigma_max`` (the optimiser's adjuster model); the start is at rest at the first
    ``sigma`` (else ``sigma_d``). physics_rate: Hz (None: the core's default, 10 kHz),
    rounded to the nearest integer multiple of the table's control rate (at least 1).
    """
    table = read(path)
    n = len(table["t"])
    dt = float(table["t"][1] - table["t"][0])
    lo, hi = joint.element.sigma_range
    sigma0 = float(table["sigma"][0] if "sigma" in table else table["sigma_d"][0])
    if not lo <= sigma0 <= hi:
        raise ParameterError(
            f"commands: the preset sigma = {sigma0} at t = 0 is outside the joint's sigma "
            f"range [{lo}, {hi}]", "sigma", sigma0, lo, hi)
    control_rate = 1.0 / dt
    physics_rate = _physics_rate(physics_rate, control_rate)
    adj = KinematicAdjuster(
        time_constant=defaults("adjuster", "kinematic")["time_constant"],
        rate_max=joint.limits["dsigma_max"],
    )
    return simulate(
        joint,
        CommandTable(table),
        sigma=sigma0,
        duration=n * dt,
        model=model,
        adjuster=adj,
        control_rate=control_rate,
        physics_rate=physics_rate,
        progress=progress,
    )


def replay_robot(robot: Any, path: str | Path, model: str = "reduced",
                 physics_rate: float | None = None, q0: Any = None) -> dict[str, Any]:
    """Plays the robot command file at ``path`` open loop on ``robot`` through the core's
    robot plant (:class:`varistiff.stepping.Plant`: the plant, integrator and adjuster that
    ``simulate`` runs, stepped one table row at a time) and returns the nodes: ``t``
    (N + 1, s) and ``theta``, ``q``, ``sigma``, ``dtheta``, ``dq`` ((N + 1) x n).

    The adjusters are the robot plant's (the kinematic law, default time constant, no rate
    limit); the start is at rest at ``q0`` (rad, default 0) with the presets at the first
    ``sigma_i`` (else ``sigma_d_i``) and the motors where the springs hold gravity there.
    physics_rate: Hz (None: the core's default), rounded to an integer multiple of the
    table's control rate.
    """
    n = robot.n
    table = read(path, n)
    rows = len(table["t"])
    dt = float(table["t"][1] - table["t"][0])
    sigma0 = np.asarray(table["sigma"][0] if "sigma" in table else table["sigma_d"][0], float)
    for i, j in enumerate(robot.joints):
        lo, hi = j.element.sigma_range
        if not lo <= sigma0[i] <= hi:
            raise ParameterError(
                f"commands: the preset sigma_{i + 1} = {sigma0[i]} at t = 0 is outside joint "
                f"{i + 1}'s sigma range [{lo}, {hi}]", "sigma", sigma0[i], lo, hi)
    q = np.zeros(n) if q0 is None else np.broadcast_to(np.asarray(q0, float), (n,)).copy()
    grav = np.asarray(robot.rigid_body.gravity(q), float)
    theta = q + np.array([deflection_for_torque(j, float(g), float(s)) if g != 0.0 else 0.0
                          for j, g, s in zip(robot.joints, grav, sigma0, strict=True)])
    control_rate = 1.0 / dt
    physics_rate = _physics_rate(physics_rate, control_rate)
    plant = Plant(robot, model=model, physics_rate=physics_rate, control_rate=control_rate,
                  q0=list(q))
    plant.reset(np.concatenate([theta, q, sigma0, np.zeros(3 * n)]))
    states = [plant.state]
    for k in range(rows):
        plant.step((table["tau_m"][k], table["sigma_d"][k]), dt)
        states.append(plant.state)
    out: dict[str, Any] = {"t": np.array([s.t for s in states])}
    for name in ("theta", "q", "sigma", "dtheta", "dq"):
        out[name] = np.array([getattr(s, name) for s in states])
    return out
