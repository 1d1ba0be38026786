"""Simulation results: named signals over time, like python-control's TimeResponseData.

The signals, their order, units and meanings are the core's table
(``crates/varistiff-core/src/signals.rs``, read here as ``_core.SIGNALS``); this order is
the CSV header. docs/results.md lists them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.results.plots import plot_result
from varistiff.results.robot_plots import plot_robot_result
from varistiff.results.signal_buffer import UNITS as UNITS
from varistiff.results.signal_result import SignalResult

#: Signal names in storage order, owned by the core.
COLUMNS: tuple[str, ...] = tuple(name for name, _, _ in _core.SIGNALS)
#: Each signal's one-line description, from the core's table (units: ``UNITS``).
DESCRIPTIONS: dict[str, str] = {name: what for name, _, what in _core.SIGNALS}


class SimulationResult(SignalResult):
    """The result of one run, of a joint or a robot (one type; ``varistiff.RobotResult`` is
    this class): named signals, ``result["q"]`` or ``result.q``; per-joint signals under
    the one naming rule of :mod:`varistiff.results.signal_result` (``q_2``,
    ``result.joint("q")``; a joint's ``q`` is also ``q_1``).

    signals: the named signals; names (default :data:`COLUMNS`, a joint's) their order;
    n: the number of joints; csv: the documented CSV columns (default ``names``; a robot's
    are :func:`varistiff.results.robot.csv_columns`). ``error`` is None for a complete run,
    or the message of the error that stopped it (the signals then hold what was computed
    until then). ``params`` records every parameter used.
    """

    def __init__(
        self,
        signals: Mapping[str, np.ndarray],
        params: dict[str, Any] | None = None,
        error: str | None = None,
        *,
        names: Sequence[str] = COLUMNS,
        n: int = 1,
        csv: Sequence[str] | None = None,
        _from_core: bool = False,
        _params_base: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(
            signals, names, params, error, _from_core=_from_core, _params_base=_params_base
        )
        self.n = int(n)
        self._csv = tuple(self.names if csv is None else csv)

    @property
    def is_joint(self) -> bool:
        """Whether this is a single joint's run (its signals named as :data:`COLUMNS`)."""
        return self.names == COLUMNS

    def to_csv(self, path: str | Path) -> Path:
        """Writes the documented CSV columns in bulk (a joint's: exactly :data:`COLUMNS`;
        a robot's: :func:`varistiff.results.robot.csv_columns`, then the observer's
        columns when the run had one, docs/safety.md), every number in its shortest exact
        form (reads back bit for bit), and returns the path."""
        extra = [c for i in range(1, self.n + 1) for c in (f"r_{i}", f"tau_ext_{i}", f"r_bp_{i}")
                 if c in self._signals and c not in self._csv]  # fmt: skip
        return self._write_csv(path, [*self._csv, *extra])

    def plot(self, title: str | None = None, axes=None, path: str | Path | None = None):
        """A joint's run: position, velocity, torque and stiffness panels, like the paper's
        Fig. 12. A robot's: link angles and references, deflections, spring torques and
        energies (saved to ``path`` when given). Returns the figure."""
        if self.is_joint:
            return plot_result(self, title=title, axes=axes)
        return plot_robot_result(self, path)

    def __repr__(self) -> str:
        status = "complete" if self.completed else f"stopped: {self.error}"
        joints = "" if self.is_joint else f"{self.n} joints, "
        return f"SimulationResult({joints}{self.n_samples} samples, {status})"
