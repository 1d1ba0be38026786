"""The part every result object shares: named signals over time held as one
``(signals, samples)`` float64 buffer, with the Mapping protocol (``result["q"]``),
attribute access (``result.q``) and the exports to pandas, Arrow, polars and Parquet.

:class:`varistiff.results.joint.SimulationResult` (the one result type of a joint's and a
robot's run; ``RobotResult`` is the same class) adds the CSV columns and the plots.

One naming rule for both: the per-joint signal ``x`` of joint i (counted from 1) is
``x_i``, and ``result.joint("x")`` stacks them, shape (n, samples). A single joint is the
one-joint case: its ``x`` is also ``x_1`` (the same array, no copy), so code written for a
robot reads a joint's result unchanged. Totals (``t``, ``E_kin``, ``E_pot``, ``E_diss``,
``W_in``) have no index.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from varistiff.results import signal_buffer

#: The signals of the whole run, not of a joint (no index).
TOTALS = frozenset({"t", "E_kin", "E_pot", "E_diss", "W_in"})


def copy_plain(v: Any) -> Any:
    """``v`` (plain data: dicts, lists, scalars) with its dicts and lists copied."""
    if isinstance(v, dict):
        return {k: copy_plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [copy_plain(x) for x in v]
    return v


class RowViews(Mapping[str, np.ndarray]):
    """``{name: row view}`` of a (signals, samples) buffer, each view made on its first
    access and then kept (``result.q is result.q``): a short run's result makes none it is
    not asked for. ``index`` maps each name to its row."""

    __slots__ = ("_buffer", "_index", "_views")

    def __init__(self, buffer: np.ndarray, index: Mapping[str, int]) -> None:
        self._buffer, self._index = buffer, index
        self._views: dict[str, np.ndarray] = {}

    def __getitem__(self, key: str) -> np.ndarray:
        v = self._views.get(key)
        if v is None:
            v = self._views[key] = self._buffer[self._index[key]]
        return v

    def __contains__(self, key: object) -> bool:
        return key in self._index

    def __iter__(self) -> Iterator[str]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)

    def __reduce__(self):
        return (RowViews, (self._buffer, dict(self._index)))


class SignalResult(Mapping[str, np.ndarray]):
    """Named signals of one run, in the order of ``names``.

    ``error`` is None for a complete run, or the message of the error that stopped it
    (the signals then hold what was computed until then). ``params`` records every
    parameter used.
    """

    #: Number of joints (1: a single joint; a robot's result sets its own).
    n: int = 1

    def __init__(
        self,
        signals: Mapping[str, np.ndarray],
        names: Sequence[str],
        params: dict[str, Any] | None = None,
        error: str | None = None,
        *,
        _from_core: bool = False,
        _params_base: dict[str, Any] | None = None,
    ) -> None:
        self.names: tuple[str, ...] = tuple(names)
        if _from_core and isinstance(signals, np.ndarray):
            # the glue's buffer itself (rows in the order of names): views made on access
            self._buffer = signals
            self._signals = RowViews(signals, _row_index(self.names))
        else:
            # one (signals, samples) buffer: the glue's signals are its rows already (no
            # copy); any other mapping is stacked into a new one
            stack = signal_buffer.from_core if _from_core else signal_buffer.as_buffer
            self._buffer, self._signals = stack(signals, self.names)
        if _params_base is None:
            self._params: dict[str, Any] | None = dict(params or {})
        else:  # a run's shared parameters, copied on first access (see `params`)
            self._params, self._params_base = None, _params_base
            self._params_extra = dict(params or {})
        self.error = error

    @property
    def params(self) -> dict[str, Any]:
        """Every parameter used (plain data). A run's shared part (the same for every run
        of the same arguments) is copied into this result's own dict on first access."""
        p = self._params
        if p is None:
            p = copy_plain(self._params_base)
            p.update(self._params_extra)
            self._params, self._params_base, self._params_extra = p, None, None
        return p

    @params.setter
    def params(self, value: dict[str, Any]) -> None:
        """Replaces every parameter with ``value`` (plain data)."""
        self._params = value

    def _set_param(self, key: str, value: Any) -> None:
        """``params[key] = value`` without copying the shared part."""
        if self._params is not None:
            self._params[key] = value
        else:
            self._params_extra[key] = value

    # Mapping protocol -------------------------------------------------------------------
    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return self._signals[key]
        except KeyError:
            # the one-joint case of the naming rule: x_1 is x
            if self.n == 1 and key.endswith("_1") and key[:-2] in self._signals:
                return self._signals[key[:-2]]
            raise

    def joint(self, signal: str) -> np.ndarray:
        """The per-joint signal ``signal`` (e.g. ``"q"``) of every joint, shape
        (n, samples): rows ``signal_1`` .. ``signal_n``."""
        if signal not in self.per_joint_signals:
            raise KeyError(f"{signal!r} is not a per-joint signal: "
                           + ", ".join(self.per_joint_signals))  # fmt: skip
        return np.vstack([self[f"{signal}_{i}"] for i in range(1, self.n + 1)])

    @property
    def per_joint_signals(self) -> tuple[str, ...]:
        """The names ``x`` of the per-joint signals ``x_i``, in storage order."""
        if self.n == 1 and not any(k.endswith("_1") for k in self.names):
            return tuple(k for k in self.names if k not in TOTALS)
        return tuple(k[:-2] for k in self.names if k.endswith("_1"))

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __getattr__(self, key: str) -> np.ndarray:
        if self.__dict__.get("_signals") is not None:
            try:
                return self[key]  # the naming rule too: a joint's ``q_1``
            except KeyError:
                pass
        raise AttributeError(key)

    @property
    def n_samples(self) -> int:
        """Number of logged samples."""
        return len(self["t"])

    @property
    def completed(self) -> bool:
        """True when the run reached its end time without an error."""
        return self.error is None

    # Export -----------------------------------------------------------------------------
    @property
    def buffer(self) -> np.ndarray:
        """All signals as one float64 array of shape (signals, samples), rows in the order
        of ``names``; every signal is a view of one of its rows (no copy)."""
        return self._buffer

    def to_pandas(self) -> Any:
        """A pandas DataFrame with one column per signal, indexed by sample (one copy of
        the buffer, a single float64 block)."""
        return signal_buffer.to_pandas(self._buffer, self.names)

    def to_arrow(self) -> Any:
        """A ``pyarrow.Table``, one float64 column per signal (needs pyarrow, the ``arrow``
        extra; :class:`~varistiff.errors.MissingDependencyError` otherwise)."""
        return signal_buffer.arrow_table(self._buffer, self.names)

    def to_polars(self) -> Any:
        """A ``polars.DataFrame``, one Float64 column per signal (needs polars and pyarrow,
        the ``polars`` extra; :class:`~varistiff.errors.MissingDependencyError` otherwise)."""
        return signal_buffer.to_polars(self._buffer, self.names)

    def to_parquet(self, path: str | Path) -> Path:
        """Writes every signal as a Parquet file, columns ``names``, exact float64 (needs
        pyarrow)."""
        return signal_buffer.to_parquet(self._buffer, self.names, path)

    def _write_csv(self, path: str | Path, columns: Sequence[str]) -> Path:
        """Writes ``columns`` (a subset of ``names``, in this order) as CSV in bulk, every
        number in its shortest exact form (reads back bit for bit)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        rows = [self.names.index(c) for c in columns]
        signal_buffer.write_csv(path, self._buffer, rows, columns)
        return path


_ROW_INDEX: dict[tuple[str, ...], dict[str, int]] = {}
_LAST_INDEX: list = [None]  # (names, index) of the last call: a joint's COLUMNS, mostly


def _row_index(names: tuple[str, ...]) -> dict[str, int]:
    """``{name: row}`` of ``names``, kept per distinct tuple of names."""
    last = _LAST_INDEX[0]
    if last is not None and last[0] is names:
        return last[1]
    index = _ROW_INDEX.get(names)
    if index is None:
        index = {c: i for i, c in enumerate(names)}
        if len(_ROW_INDEX) < 64:
            _ROW_INDEX[names] = index
    _LAST_INDEX[0] = (names, index)
    return index
