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

from varistiff import _core, signal_buffer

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
        *,
        _from_core: bool = False,
    ) -> None:
        # one (signals, samples) buffer: the glue's signals are its rows already (no copy);
        # any other mapping is stacked into a new one
        stack = signal_buffer.from_core if _from_core else signal_buffer.as_buffer
        self._buffer, self._signals = stack(signals, COLUMNS)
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
    @property
    def buffer(self) -> np.ndarray:
        """All signals as one float64 array of shape (signals, samples), rows in the order
        of :data:`COLUMNS`; every signal is a view of one of its rows (no copy)."""
        return self._buffer

    def to_pandas(self):
        """A pandas DataFrame with one column per signal, indexed by sample (one copy of
        the buffer, a single float64 block)."""
        return signal_buffer.to_pandas(self._buffer, COLUMNS)

    def to_arrow(self):
        """A ``pyarrow.Table``, one float64 column per signal (needs pyarrow, the ``arrow``
        extra; :class:`~varistiff.errors.MissingDependencyError` otherwise)."""
        return signal_buffer.arrow_table(self._buffer, COLUMNS)

    def to_polars(self):
        """A ``polars.DataFrame``, one Float64 column per signal (needs polars and pyarrow,
        the ``polars`` extra; :class:`~varistiff.errors.MissingDependencyError` otherwise)."""
        return signal_buffer.to_polars(self._buffer, COLUMNS)

    def to_parquet(self, path: str | Path) -> Path:
        """Writes the signals as a Parquet file, columns :data:`COLUMNS`, exact float64
        (needs pyarrow)."""
        return signal_buffer.to_parquet(self._buffer, COLUMNS, path)

    def to_csv(self, path: str | Path) -> Path:
        """Writes the signals as CSV with exactly the column names of :data:`COLUMNS`, in
        bulk; every number in its shortest exact form (reads back bit for bit)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        signal_buffer.write_csv(path, self._buffer, range(len(COLUMNS)), COLUMNS)
        return path

    def plot(self, title: str | None = None, axes=None):
        """Position, velocity, torque and stiffness panels, like the paper's Fig. 12."""
        from varistiff.plots import plot_result

        return plot_result(self, title=title, axes=axes)

    def __repr__(self) -> str:
        status = "complete" if self.completed else f"stopped: {self.error}"
        return f"SimulationResult({self.n_samples} samples, {status})"
