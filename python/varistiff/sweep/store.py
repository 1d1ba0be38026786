"""The output directory of a sweep, written so that an interrupt loses nothing done.

    DIR/study.toml                 the study as given (for the record)
    DIR/sweep.json                 the study's digest and case count (checked by --resume)
    DIR/parts/part-A-B.parquet     the rows of one finished chunk (cases A..B)
    DIR/trajectories/case-I.parquet  a case's trajectory (when the study asks for them)
    DIR/cases.parquet              all rows, one per case, sorted by case id
    DIR/summary.png                the summary plot

Every file is written to a temporary name and renamed, so a killed process leaves either
the whole file or none; a part exists only once its trajectories do. cases.parquet is a
pure function of the parts: no timestamps, rows sorted by case id.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from varistiff.sweep import fields as F
from varistiff.sweep.study import Study, StudyError

# pyarrow (an optional dependency, ``varistiff[sweep]``) is imported on first use


def _type(pa, kind: str):
    types = {
        "float": pa.float64(),
        "int": pa.int64(),
        "str": pa.string(),
        "bool": pa.bool_(),
        "pair": pa.list_(pa.float64()),
        "quad": pa.list_(pa.float64()),
    }
    return types[kind]


def schema(study: Study):
    """The columns of cases.parquet (a ``pyarrow.Schema``): case_id, the swept fields,
    seed, the metrics, completed, error, error_class."""
    import pyarrow as pa

    cols = [pa.field("case_id", pa.int64(), nullable=False)]
    if study.kind == "robustness":
        cols += [pa.field("controller", pa.string()), pa.field("draw", pa.int64())]
    else:
        for path in study.swept:
            f = F.lookup(path, study.joint_tables)
            cols.append(pa.field(path, _type(pa, f.kind if f is not None else "float")))
    cols.append(pa.field("seed", pa.int64()))
    cols += [pa.field(m, pa.float64()) for m in study.metrics]
    cols += [
        pa.field("completed", pa.bool_()),
        pa.field("error", pa.string()),
        pa.field("error_class", pa.string()),
    ]
    return pa.schema(cols)


def write_cases(path: str | Path, rows: list[dict[str, Any]], study: Study):
    """Writes ``rows`` (one per case) sorted by case id as a Parquet file of the
    cases.parquet columns (:func:`schema`), atomically; returns the (pyarrow) table."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(sorted(rows, key=lambda r: r["case_id"]), schema=schema(study))
    _atomic_write(Path(path), lambda p: pq.write_table(table, p))
    return table


def _atomic_write(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    write(tmp)
    os.replace(tmp, path)


class Store:
    """DIR of one study. ``resume``: continue the sweep in DIR (it must be the same
    study); without it, DIR must not hold another sweep."""

    def __init__(self, out: str | Path, study: Study, resume: bool = False) -> None:
        self.dir = Path(out)
        self.study = study
        self.schema = schema(study)
        self.parts = self.dir / "parts"
        self.trajectories = self.dir / "trajectories"
        meta = self.dir / "sweep.json"
        record = {"name": study.name, "digest": study.digest(), "cases": study.n_cases}
        if meta.exists() and any(self.parts.glob("part-*.parquet")):  # else nothing to keep
            try:
                old = json.loads(meta.read_text())
            except (OSError, ValueError):
                old = {}
            if not resume:
                raise StudyError(
                    f"--out {self.dir} holds a sweep already: add --resume to complete it, "
                    "or choose another directory",
                    "--out",
                )
            if old.get("digest") != record["digest"]:
                raise StudyError(
                    f"--resume: {self.dir} holds a sweep of a different study "
                    f"({old.get('name')!r}); its cases would not match",
                    "--resume",
                )
        self.parts.mkdir(parents=True, exist_ok=True)
        if study.trajectories:
            self.trajectories.mkdir(exist_ok=True)
        for stale in self.dir.rglob(".*.tmp"):  # left by a killed run
            stale.unlink(missing_ok=True)
        if study.text:
            _atomic_write(self.dir / "study.toml", lambda p: p.write_text(study.text))
        _atomic_write(meta, lambda p: p.write_text(json.dumps(record, indent=2) + "\n"))

    def _part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def done_ids(self) -> set[int]:
        """The case ids of the finished chunks."""
        import pyarrow.parquet as pq

        done: set[int] = set()
        for p in self._part_files():
            done.update(pq.read_table(p, columns=["case_id"])["case_id"].to_pylist())
        return done

    def write_chunk(self, rows: list[dict[str, Any]], trajectories: dict[int, bytes]) -> None:
        """Writes a finished chunk (its trajectories first, then its part)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        for case_id, data in trajectories.items():
            _atomic_write(
                self.trajectories / f"case-{case_id:08d}.parquet",
                lambda p, data=data: p.write_bytes(data),
            )
        ids = [r["case_id"] for r in rows]
        table = pa.Table.from_pylist(rows, schema=self.schema)
        name = f"part-{min(ids):08d}-{max(ids):08d}.parquet"
        _atomic_write(self.parts / name, lambda p: pq.write_table(table, p))

    def merge(self):
        """All finished rows, one per case id, sorted, written to cases.parquet (a
        pyarrow table)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        tables = [pq.read_table(p, schema=self.schema) for p in self._part_files()]
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        table = table.sort_by("case_id")
        ids = table["case_id"].to_numpy()
        if len(ids) > 1 and (ids[1:] == ids[:-1]).any():  # a chunk finished twice
            keep = [0] + [i for i in range(1, len(ids)) if ids[i] != ids[i - 1]]
            table = table.take(keep)
        _atomic_write(self.dir / "cases.parquet", lambda p: pq.write_table(table, p))
        return table
