"""One buffer for all the signals of a result, and the bulk exports built on it.

The core's log crosses into numpy as one C-contiguous float64 array of shape
(signals, samples), filled with one memcpy per signal by the glue
(``crates/varistiff-python/src/signal_buffer.rs``); each signal is a row view of it. From
that buffer a DataFrame, an Arrow table, a Polars frame, a Parquet or a CSV file are made
in bulk: one copy of the buffer at most, never a Python object per number.

The exports own their data (one copy of the buffer): changing a DataFrame never changes
the result, and the reverse. ``to_csv`` writes numbers in their shortest exact form, so a
correctly rounding reader (Python ``float``, ``numpy.loadtxt``, ``pandas.read_csv`` of
pandas 3, or with ``float_precision="round_trip"`` before) gets the signals back bit for
bit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import MissingDependencyError

#: The unit of every signal of the core's table (``_core.SIGNALS``:
#: ``crates/varistiff-core/src/signals.rs``), by name.
UNITS: dict[str, str] = {name: unit for name, unit, _ in _core.SIGNALS}
_PER_JOINT = frozenset(_core.ROBOT_JOINT_SIGNALS)


def unit_of(name: str) -> str | None:
    """The unit of signal ``name`` from the core's table: a single joint's column, or a
    robot's per-joint ``<signal>_<i>`` (joint i from 1) or total; None for a column the
    table does not hold (e.g. an observer's)."""
    if name in UNITS:
        return UNITS[name]
    base, _, index = name.rpartition("_")
    return UNITS[base] if base in _PER_JOINT and index.isdigit() else None


def arrow_schema(names: Sequence[str]) -> Any:
    """The pyarrow schema of a signal table: one ``double`` field per name, with the
    core's unit as the field's ``unit`` metadata where it has one (kept in Parquet)."""
    pa = _need("pyarrow", "arrow")
    fields = []
    for c in names:
        unit = unit_of(c)
        fields.append(pa.field(c, pa.float64(), metadata=None if unit is None else {"unit": unit}))
    return pa.schema(fields)


def from_core(
    signals: Mapping[str, Any], names: Sequence[str]
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(buffer, signals) for the signals the glue returns: row views of one C-contiguous
    float64 buffer, keys in the order of ``names`` (the glue's contract), taken without a
    copy after a check costing microseconds. Any other mapping goes to :func:`as_buffer`."""
    first = signals.get(names[0]) if names else None
    base = getattr(first, "base", None)
    row = base.shape[1:] if isinstance(base, np.ndarray) else None
    if (
        isinstance(base, np.ndarray)
        and base.ndim == 2
        and base.shape[0] == len(names)
        and base.dtype == np.float64
        and base.flags.c_contiguous
        and tuple(signals) == tuple(names)
        and all(
            getattr(v, "base", None) is base and v.shape == row and v.strides == (8,)
            for v in signals.values()
        )  # full rows of the buffer (a slice of a result's signal has the same base)
    ):
        return base, dict(signals)
    return as_buffer(signals, names)


def as_buffer(
    signals: Mapping[str, Any], names: Sequence[str]
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(buffer of shape (len(names), samples), {name: row view}): ``signals`` stacked into
    a new buffer (one copy). Raises ValueError when a signal is missing or has another
    length."""
    missing = [c for c in names if c not in signals]
    if missing:
        raise ValueError(f"missing signals: {missing}")
    arrays = [np.asarray(signals[c], dtype=float) for c in names]
    n = len(arrays[0]) if arrays[0].ndim == 1 else -1
    for c, a in zip(names, arrays, strict=True):
        if a.shape != (n,):
            raise ValueError(f"signal {c} has shape {a.shape}, expected ({max(n, 0)},)")
    buffer = np.empty((len(names), n))
    for i, a in enumerate(arrays):
        buffer[i] = a
    return buffer, {c: buffer[i] for i, c in enumerate(names)}


def _need(module: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".")[0]
        raise MissingDependencyError(
            f"this export needs {top}, which is not installed: pip install 'varistiff[{extra}]'",
            top,
        ) from None


def to_pandas(buffer: np.ndarray, names: Sequence[str]) -> Any:
    """A DataFrame of one float64 block (a copy of ``buffer``), one column per name."""
    import pandas as pd

    own = buffer.copy()  # C-contiguous (columns, rows): pandas' own block layout, no 2nd copy
    return pd.DataFrame(own.T, columns=list(names), copy=False)


def arrow_table(buffer: np.ndarray, names: Sequence[str], copy: bool = True) -> Any:
    """A pyarrow Table of the rows of ``buffer`` (schema :func:`arrow_schema`: the units
    as field metadata); ``copy=False`` shares the buffer's memory (for a table that is
    written out at once)."""
    pa = _need("pyarrow", "arrow")
    data = buffer.copy() if copy else buffer
    return pa.Table.from_arrays([pa.array(row) for row in data], schema=arrow_schema(names))


def to_polars(buffer: np.ndarray, names: Sequence[str]) -> Any:
    """A polars DataFrame (from the Arrow table, without a further copy)."""
    pl = _need("polars", "polars")
    _need("pyarrow", "arrow")
    return pl.from_arrow(arrow_table(buffer, names))


def to_parquet(buffer: np.ndarray, names: Sequence[str], path: str | Path) -> Path:
    """Writes a Parquet file (exact float64, one column per name)."""
    pq = _need("pyarrow.parquet", "arrow")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(arrow_table(buffer, names, copy=False), str(path))
    return path


def write_csv(
    path: str | Path,
    buffer: np.ndarray,
    rows: Sequence[int],
    header: Sequence[str] | None,
    append: bool = False,
) -> int:
    """Writes rows ``rows`` of ``buffer`` as the columns of a CSV file (header line
    ``",".join(header)`` unless None), in bulk; returns the samples written."""
    buf = np.ascontiguousarray(buffer, dtype=np.float64)
    head = None if header is None else ",".join(header)
    return int(_core.write_csv(str(path), buf, [int(r) for r in rows], head, append))
