"""Reading a TOML file of the project (joint, robot, study): the text, then its tables,
each failure a one-line typed error that names the file."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from varistiff.errors import ParameterError
from varistiff.paths import user_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def printable(text: str) -> str:
    """``text`` with control characters escaped: a file name in an error stays on one
    line (``str.splitlines`` also breaks at e.g. \\x1e)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def parse(text: str, source: str, error: type[ParameterError] = ParameterError) -> dict[str, Any]:
    """The tables of ``text``; not TOML: ``error`` naming ``source``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{source}: is not a valid TOML file ({exc})", "file") from None


def read(
    path: str | Path, what: str, error: type[ParameterError] = ParameterError
) -> tuple[str, Path, str]:
    """(text, path, printable name) of the ``what`` file at ``path`` (``~`` expanded); a
    file that cannot be read: ``error`` naming it and the reason."""
    p = user_path(path)
    name = printable(str(p))
    try:
        return p.read_text(encoding="utf-8"), p, name
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise error(f"{name}: cannot read the {what} file ({reason})", "file") from None
