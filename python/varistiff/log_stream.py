"""Writers of a streamed log: the core hands over the log in segments as the run goes, and
each segment is appended to a CSV file (the columns and number format of
:meth:`SimulationResult.to_csv`, so a streamed file equals a non-streamed one on the samples
they share) or to a Parquet file (one row group per segment, exact float64; needs pyarrow,
the ``parquet`` extra). Memory stays bounded by one segment for any duration.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from varistiff.errors import ParameterError
from varistiff.results import COLUMNS

FORMATS = ("csv", "parquet")


def format_of(path: str | Path, fmt: str | None = None) -> str:
    """The stream format: ``fmt`` or the file's suffix (``.parquet``/``.pq``, else CSV)."""
    if fmt is None:
        fmt = "parquet" if Path(path).suffix.lower() in (".parquet", ".pq") else "csv"
    if fmt not in FORMATS:
        raise ParameterError(f"format = {fmt!r} is unknown: valid are csv, parquet", "format")
    return fmt


class CsvLog:
    """Appends segments to a CSV file (header written at open)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "w", newline="")  # noqa: SIM115 (closed in close())
        self._f.write(",".join(COLUMNS) + "\n")
        self.samples = 0

    def write(self, segment: Mapping[str, np.ndarray]) -> None:
        """Appends one segment: a mapping of every column of ``COLUMNS`` to equal-length
        arrays (SI units, see docs/results.md); an empty segment writes nothing."""
        n = len(segment["t"])
        if n:
            data = np.column_stack([np.asarray(segment[c], dtype=float) for c in COLUMNS])
            np.savetxt(self._f, data, delimiter=",", fmt="%.10g")
            self.samples += n

    def close(self) -> None:
        """Flushes and closes the file."""
        self._f.close()


class ParquetLog:
    """Appends segments to a Parquet file, one row group each."""

    def __init__(self, path: str | Path) -> None:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:  # pragma: no cover - depends on the installed extras
            raise ParameterError(
                "format = 'parquet' needs pyarrow: pip install 'varistiff[parquet]'", "format"
            ) from None
        self._pa = pa
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        schema = pa.schema([(c, pa.float64()) for c in COLUMNS])
        self._w = pq.ParquetWriter(str(self.path), schema)
        self.samples = 0

    def write(self, segment: Mapping[str, np.ndarray]) -> None:
        """Appends one segment: a mapping of every column of ``COLUMNS`` to equal-length
        arrays (SI units, see docs/results.md); an empty segment writes nothing."""
        n = len(segment["t"])
        if n:
            cols = [self._pa.array(np.asarray(segment[c], dtype=float)) for c in COLUMNS]
            self._w.write_table(self._pa.Table.from_arrays(cols, names=list(COLUMNS)))
            self.samples += n

    def close(self) -> None:
        """Flushes and closes the file."""
        self._w.close()


def open_log(path: str | Path, fmt: str | None = None) -> CsvLog | ParquetLog:
    """A writer for ``path`` in ``fmt`` (or the suffix's format)."""
    return ParquetLog(path) if format_of(path, fmt) == "parquet" else CsvLog(path)
