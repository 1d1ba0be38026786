"""The result of a robot simulation: named per-joint signals, like the single joint's
:class:`varistiff.results.joint.SimulationResult`.

Signals (SI units), joint i counted from 1 (the CSV columns, in this order): ``t``; per
joint ``<s>_i`` for each ``s`` of :data:`JOINT_SIGNALS` (motor and link angle, adjuster,
deflection, velocities, spring torque, stiffness, applied motor torque, link reference);
then :data:`CSV_TOTALS` (J; E_pot is the springs plus gravity, zero gravity potential at
q = 0). Both lists are the core's (``ROBOT_JOINT``, ``ROBOT_TOTAL`` in
``crates/varistiff-core/src/signals.rs``), units and meanings those of the single joint's
table. ``W_in`` (input work, J) is in the result and its DataFrame but not in the CSV.
"""

from __future__ import annotations

from typing import Any

from varistiff import _core
from varistiff.results.joint import SimulationResult

#: The per-joint signals, in the core's order (each ``<s>_<i>`` for joint i from 1).
JOINT_SIGNALS: tuple[str, ...] = tuple(_core.ROBOT_JOINT_SIGNALS)
#: The whole-robot signals after the per-joint ones (the core's order).
TOTAL_SIGNALS: tuple[str, ...] = tuple(_core.ROBOT_TOTAL_SIGNALS)
#: The totals in the CSV: all but the input work.
CSV_TOTALS: tuple[str, ...] = tuple(s for s in TOTAL_SIGNALS if s != "W_in")


def csv_columns(n: int) -> list[str]:
    """The CSV header of an n-joint run."""
    cols = ["t"]
    for i in range(1, n + 1):
        cols += [f"{s}_{i}" for s in JOINT_SIGNALS]
    return cols + list(CSV_TOTALS)


def signal_names(n: int) -> list[str]:
    """Every signal of an n-joint run in the core's order (the core's
    ``robot::signal_names``)."""
    cols = ["t"]
    for i in range(1, n + 1):
        cols += [f"{s}_{i}" for s in JOINT_SIGNALS]
    return cols + list(TOTAL_SIGNALS)


def observer_columns(n: int, observer: Any = None) -> list[str]:
    """The observer's columns of an n-joint run with ``observer`` (a
    :class:`varistiff.Observer`; None: none), in the core's order: per joint ``r_i``
    (residual, N m), ``tau_ext_i`` (applied external torque, N m) and, with a band-pass,
    ``r_bp_i`` (the band-passed residual, N m)."""
    if observer is None:
        return []
    kinds = ("r", "tau_ext") + (("r_bp",) if observer.band is not None else ())
    return [f"{k}_{i}" for i in range(1, n + 1) for k in kinds]


#: A robot's result is the one result type (:class:`SimulationResult`, with its n joints).
RobotResult = SimulationResult
