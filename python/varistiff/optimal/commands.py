"""Command tables: the optimal commands as CSV, and their open-loop replay through the
core's ordinary simulator (``varistiff simulate --controller none --commands FILE``).

A command file has a header and one row per control interval: ``t`` (s, the interval's
start; uniform spacing from 0), ``tau_m`` (N m), ``sigma_d`` (the adjuster set-point,
element unit) and optionally ``sigma`` (the adjuster position at t; its first value is the
preset at the start, else the first ``sigma_d``). Each row is held for one interval (zero-
order hold), the simulator's own hold of a controller's command.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.config import defaults
from varistiff.errors import ParameterError
from varistiff.scenario import KinematicAdjuster
from varistiff.simulation import simulate

COLUMNS = ("t", "tau_m", "sigma_d", "sigma")


def write(path: str | Path, t: np.ndarray, tau_m: np.ndarray, sigma_d: np.ndarray,
          sigma: np.ndarray) -> None:
    """Writes a command file (full precision, ``repr`` of each float)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for row in zip(t, tau_m, sigma_d, sigma, strict=False):
            w.writerow([repr(float(v)) for v in row])


def read(path: str | Path) -> dict[str, np.ndarray]:
    """A command file's columns; a :class:`ParameterError` naming the file, row and
    column for anything malformed (missing columns, non-numbers, non-uniform t)."""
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
    for need in ("t", "tau_m", "sigma_d"):
        if need not in head:
            raise ParameterError(
                f"commands file {p} has no column {need!r} (columns: t, tau_m, sigma_d[, sigma])",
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


def replay(joint: Any, path: str | Path, model: str = "reduced",
           physics_rate: float | None = None, progress: bool | None = False) -> Any:
    """Plays the command file at ``path`` open loop on ``joint`` through the core's
    simulator and returns its :class:`~varistiff.results.SimulationResult`.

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
    if physics_rate is None:
        physics_rate = 1.0 / defaults("config")["physics_dt"]
    if not math.isfinite(physics_rate) or physics_rate <= 0.0:
        raise ParameterError(f"physics_rate = {physics_rate} must be > 0 (Hz)", "physics_rate")
    # the simulator needs an integer number of physics steps per control period
    physics_rate = max(1, round(physics_rate / control_rate)) * control_rate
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
