"""The result of a robot simulation: named per-joint signals, like the single joint's
:class:`varistiff.results.SimulationResult`.

Signals (SI units), joint i counted from 1 (the CSV columns, in this order):
``t``; per joint ``theta_i q_i sigma_i phi_i dtheta_i dq_i tau_i k_phi_i tau_m_i q_d_i``
(motor and link angle, adjuster, deflection, velocities, spring torque, stiffness, applied
motor torque, link reference); then ``E_kin E_pot E_diss`` (J; E_pot is the springs plus
gravity, zero gravity potential at q = 0). ``W_in`` (input work, J) is in the result and
its DataFrame but not in the CSV.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import signal_buffer

JOINT_SIGNALS = ("theta", "q", "sigma", "phi", "dtheta", "dq", "tau", "k_phi", "tau_m", "q_d")
CSV_TOTALS = ("E_kin", "E_pot", "E_diss")


def csv_columns(n: int) -> list[str]:
    """The CSV header of an n-joint run."""
    cols = ["t"]
    for i in range(1, n + 1):
        cols += [f"{s}_{i}" for s in JOINT_SIGNALS]
    return cols + list(CSV_TOTALS)


def signal_names(n: int) -> list[str]:
    """Every signal of an n-joint run in the core's order (``csv_columns`` and ``W_in``)."""
    return csv_columns(n) + ["W_in"]


class RobotResult(Mapping[str, np.ndarray]):
    """Named signals of one robot run; ``result["q_2"]``, ``result.joint("q")`` (n x T).

    ``error`` is None for a complete run, else the message of what stopped it (the signals
    hold what was computed until then). ``params`` records every parameter used.
    """

    def __init__(
        self,
        signals: Mapping[str, np.ndarray],
        names: Sequence[str],
        n: int,
        params: dict[str, Any] | None = None,
        error: str | None = None,
        *,
        _from_core: bool = False,
    ) -> None:
        self.names = tuple(names)
        self.n = int(n)
        # one (signals, samples) buffer: the glue's signals are its rows already (no copy);
        # any other mapping is stacked into a new one
        stack = signal_buffer.from_core if _from_core else signal_buffer.as_buffer
        self._buffer, self._signals = stack(signals, self.names)
        self.params: dict[str, Any] = dict(params or {})
        self.error = error
        self.metrics: dict[str, float] = {}

    def __getitem__(self, key: str) -> np.ndarray:
        return self._signals[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __getattr__(self, key: str) -> np.ndarray:
        signals = self.__dict__.get("_signals", {})
        if key in signals:
            return signals[key]
        raise AttributeError(key)

    @property
    def completed(self) -> bool:
        """True when the run reached its end."""
        return self.error is None

    def joint(self, signal: str) -> np.ndarray:
        """One per-joint signal of every joint, shape (n, samples)."""
        if signal not in JOINT_SIGNALS:
            raise KeyError(f"{signal!r} is not a per-joint signal: {', '.join(JOINT_SIGNALS)}")
        return np.vstack([self._signals[f"{signal}_{i}"] for i in range(1, self.n + 1)])

    @property
    def buffer(self) -> np.ndarray:
        """All signals as one float64 array (signals, samples), rows in the order of
        ``names``; every signal is a view of one of its rows."""
        return self._buffer

    def to_pandas(self) -> Any:
        """Every signal as a pandas DataFrame (one column per signal, one float64 block)."""
        return signal_buffer.to_pandas(self._buffer, self.names)

    def to_arrow(self) -> Any:
        """Every signal as a ``pyarrow.Table`` (needs pyarrow, the ``arrow`` extra)."""
        return signal_buffer.arrow_table(self._buffer, self.names)

    def to_polars(self) -> Any:
        """Every signal as a ``polars.DataFrame`` (needs the ``polars`` extra)."""
        return signal_buffer.to_polars(self._buffer, self.names)

    def to_parquet(self, path: str | Path) -> Path:
        """Writes every signal as a Parquet file (exact float64; needs pyarrow)."""
        return signal_buffer.to_parquet(self._buffer, self.names, path)

    def to_csv(self, path: str | Path) -> Path:
        """Writes the documented CSV columns (:func:`csv_columns`) in bulk, every number in
        its shortest exact form, and returns the path."""
        path = Path(path)
        cols = csv_columns(self.n)
        rows = [self.names.index(c) for c in cols]
        signal_buffer.write_csv(path, self._buffer, rows, cols)
        return path

    def plot(self, path: str | Path | None = None) -> Any:
        """Link angles and references, deflections, spring torques and energies."""
        from varistiff.robot_plots import plot_robot_result

        return plot_robot_result(self, path)
