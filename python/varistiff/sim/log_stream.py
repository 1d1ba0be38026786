"""Writers of a streamed log: the core hands over the log in segments as the run goes, and
each segment is appended to a CSV file (the columns and number format of
:meth:`SimulationResult.to_csv`, written in bulk, so a streamed file equals a non-streamed
one on the samples they share) or to a Parquet file (one row group per segment, exact
float64; needs pyarrow, the ``parquet`` extra). Memory stays bounded by one segment for
any duration. The same writers serve a robot's log: ``columns`` are then
:func:`varistiff.results.robot.csv_columns` (CSV) or every signal (Parquet), ``names`` the
robot's signal order, as :meth:`RobotResult.to_csv` / ``to_parquet`` write them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from varistiff.errors import ParameterError
from varistiff.results.joint import COLUMNS
from varistiff.results.robot import csv_columns, signal_names
from varistiff.results.signal_buffer import arrow_schema, arrow_table, from_core, write_csv

FORMATS = ("csv", "parquet")


def format_of(path: str | Path, fmt: str | None = None) -> str:
    """The stream format: ``fmt`` or the file's suffix (``.parquet``/``.pq``, else CSV)."""
    if fmt is None:
        fmt = "parquet" if Path(path).suffix.lower() in (".parquet", ".pq") else "csv"
    if fmt not in FORMATS:
        raise ParameterError(f"format = {fmt!r} is unknown: valid are csv, parquet", "format")
    return fmt


class _SegmentLog:
    """A file that a run's log segments are appended to (``columns`` and ``names``: see
    :class:`CsvLog`)."""

    def __init__(
        self,
        path: str | Path,
        columns: Sequence[str] = COLUMNS,
        names: Sequence[str] | None = None,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._columns = list(columns)
        self._names = list(columns if names is None else names)
        self._rows = [self._names.index(c) for c in columns]
        self.samples = 0
        self._open()

    def write(self, segment: Mapping[str, np.ndarray]) -> None:
        """Appends one segment: a mapping of every signal of ``names`` to equal-length
        arrays (SI units, see docs/results.md); an empty segment writes nothing."""
        buffer, _ = from_core(segment, self._names)  # the glue's segment: no copy
        if buffer.shape[1]:
            self.samples += self._append(buffer)

    def _open(self) -> None:
        raise NotImplementedError

    def _append(self, buffer: np.ndarray) -> int:
        raise NotImplementedError


class CsvLog(_SegmentLog):
    """Appends segments to a CSV file (header written at open), in bulk.

    columns: the columns written, in order (default: the single joint's ``COLUMNS``);
    names: the signals of a segment in the glue's order (default: ``columns``)."""

    def _open(self) -> None:
        write_csv(self.path, np.empty((len(self._columns), 0)), [], self._columns)

    def _append(self, buffer: np.ndarray) -> int:
        return write_csv(self.path, buffer, self._rows, None, append=True)

    def close(self) -> None:
        """Nothing to flush: every segment is written and closed at once."""


class ParquetLog(_SegmentLog):
    """Appends segments to a Parquet file, one row group each; ``columns`` and ``names``
    as for :class:`CsvLog`."""

    def _open(self) -> None:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:  # pragma: no cover - depends on the installed extras
            raise ParameterError(
                "format = 'parquet' needs pyarrow: pip install 'varistiff[parquet]'", "format"
            ) from None
        self._pa = pa
        self._w = pq.ParquetWriter(str(self.path), arrow_schema(self._columns))

    def _append(self, buffer: np.ndarray) -> int:
        if self._columns != self._names:
            buffer = buffer[self._rows]
        self._w.write_table(arrow_table(buffer, self._columns, copy=False))
        return buffer.shape[1]

    def close(self) -> None:
        """Flushes and closes the file."""
        self._w.close()


def open_log(
    path: str | Path,
    fmt: str | None = None,
    columns: Sequence[str] = COLUMNS,
    names: Sequence[str] | None = None,
) -> CsvLog | ParquetLog:
    """A writer for ``path`` in ``fmt`` (or the suffix's format); ``columns`` and ``names``
    as for :class:`CsvLog`."""
    kind = ParquetLog if format_of(path, fmt) == "parquet" else CsvLog
    return kind(path, columns, names)


def open_robot_log(
    path: str | Path, n: int, fmt: str | None = None, extra: Sequence[str] = ()
) -> CsvLog | ParquetLog:
    """A writer of an n-joint robot's log: the columns of ``RobotResult.to_csv`` (CSV) or
    every signal, as ``RobotResult.to_parquet`` (Parquet); ``extra``: the segments' signals
    after the robot's (the observer's, :func:`varistiff.results.robot.observer_columns`),
    written after its columns in both."""
    names = signal_names(n) + list(extra)
    if format_of(path, fmt) == "parquet":
        return ParquetLog(path, names, names)
    return CsvLog(path, csv_columns(n) + list(extra), names)
