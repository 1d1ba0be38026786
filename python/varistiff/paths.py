"""File names as users type them."""

from __future__ import annotations

from pathlib import Path


def user_path(text: str | Path) -> Path:
    """``text`` as a path with a leading ``~`` or ``~user`` expanded; when no home directory
    can be determined (``~nosuchuser``, no ``HOME``), the path as typed, so that the error
    is the file's own (not found), never a ``RuntimeError``."""
    try:
        return Path(text).expanduser()
    except RuntimeError:
        return Path(text)
