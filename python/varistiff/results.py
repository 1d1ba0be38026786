"""Simulation results: named signals over time, like python-control's TimeResponseData.

The signals and their order are the core's (``SIGNAL_NAMES`` in
``crates/varistiff-core/src/sim/result.rs``, read here as ``_core.SIGNAL_NAMES``); this
order is the CSV header, see docs/results.md for units and meanings.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import _core

#: Signal names in storage order, owned by the core.
COLUMNS: tuple[str, ...] = tuple(_core.SIGNAL_NAMES)


class SimulationResult(Mapping[str, np.ndarray]):
    """Named signals of one run; ``result["q"]`` or ``result.q``.

    ``error`` is None for a complete run, or the message of the error that stopped it
    (the signals then hold what was computed until then). ``params`` records every
    parameter used; ``metrics`` is filled by :func:`varistiff.metrics.compute`.
    """

    def __init__(
        self,
        signals: Mapping[str, np.ndarray],
        params: dict[str, Any] | None = None,
        error: str | None = None,
    ) -> None:
        missing = [c for c in COLUMNS if c not in signals]
        if missing:
            raise ValueError(f"missing signals: {missing}")
        n = len(signals["t"])
        self._signals = {c: np.asarray(signals[c], dtype=float) for c in COLUMNS}
        for c, a in self._signals.items():
            if a.shape != (n,):
                raise ValueError(f"signal {c} has shape {a.shape}, expected ({n},)")
        self.params: dict[str, Any] = dict(params or {})
        self.error = error
        self.metrics: dict[str, float] = {}

    # Mapping protocol -------------------------------------------------------------------
    def __getitem__(self, key: str) -> np.ndarray:
        return self._signals[key]

    def __iter__(self) -> Iterator[str]:
        return iter(COLUMNS)

    def __len__(self) -> int:
        return len(COLUMNS)

    def __getattr__(self, key: str) -> np.ndarray:
        signals = self.__dict__.get("_signals")
        if signals is not None and key in signals:
            return signals[key]
        raise AttributeError(key)

    @property
    def n_samples(self) -> int:
        """Number of logged samples."""
        return len(self._signals["t"])

    @property
    def completed(self) -> bool:
        """True when the run reached its end time without an error."""
        return self.error is None

    # Export -----------------------------------------------------------------------------
    def to_pandas(self):
        """A pandas DataFrame with one column per signal, indexed by sample."""
        import pandas as pd

        return pd.DataFrame({c: self._signals[c] for c in COLUMNS})

    def to_csv(self, path: str | Path) -> Path:
        """Writes the signals as CSV with exactly the column names of :data:`COLUMNS`."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = np.column_stack([self._signals[c] for c in COLUMNS])
        np.savetxt(path, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")
        return path

    def plot(self, title: str | None = None, axes=None):
        """Position, velocity, torque and stiffness panels, like the paper's Fig. 12."""
        from varistiff.plots import plot_result

        return plot_result(self, title=title, axes=axes)

    def __repr__(self) -> str:
        status = "complete" if self.completed else f"stopped: {self.error}"
        return f"SimulationResult({self.n_samples} samples, {status})"
