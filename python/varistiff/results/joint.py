"""Simulation results: named signals over time, like python-control's TimeResponseData.

The signals, their order, units and meanings are the core's table
(``crates/varistiff-core/src/signals.rs``, read here as ``_core.SIGNALS``); this order is
the CSV header. docs/results.md lists them.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.results.plots import plot_result
from varistiff.results.signal_buffer import UNITS as UNITS
from varistiff.results.signal_result import SignalResult

#: Signal names in storage order, owned by the core.
COLUMNS: tuple[str, ...] = tuple(name for name, _, _ in _core.SIGNALS)
#: Each signal's one-line description, from the core's table (units: ``UNITS``).
DESCRIPTIONS: dict[str, str] = {name: what for name, _, what in _core.SIGNALS}


class SimulationResult(SignalResult):
    """Named signals of one run; ``result["q"]`` or ``result.q``, in the order of
    :data:`COLUMNS`; ``error`` and ``params`` as for
    :class:`~varistiff.results.signal_result.SignalResult`.
    """

    def __init__(
        self,
        signals: Mapping[str, np.ndarray],
        params: dict[str, Any] | None = None,
        error: str | None = None,
        *,
        _from_core: bool = False,
    ) -> None:
        super().__init__(signals, COLUMNS, params, error, _from_core=_from_core)

    def to_csv(self, path: str | Path) -> Path:
        """Writes the signals as CSV with exactly the column names of :data:`COLUMNS`, in
        bulk; every number in its shortest exact form (reads back bit for bit)."""
        return self._write_csv(path, COLUMNS)

    def plot(self, title: str | None = None, axes=None):
        """Position, velocity, torque and stiffness panels, like the paper's Fig. 12."""
        return plot_result(self, title=title, axes=axes)

    def __repr__(self) -> str:
        status = "complete" if self.completed else f"stopped: {self.error}"
        return f"SimulationResult({self.n_samples} samples, {status})"
