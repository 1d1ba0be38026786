"""Line numbers of keys in a TOML text, for error messages of joint and robot files.

``tomllib`` gives positions only for syntax errors; a file that parses but holds a bad
value is reported by key. This finds the line where a dotted key (``element.profile.rho``)
is set, or the closest enclosing table header (``[element.profile]``) when the key is
missing. A line scan, not a parser: it knows table headers and ``key = value`` lines,
which is all the files of :mod:`varistiff.files.joint_file` and
:mod:`varistiff.files.robot_file` use.
"""

from __future__ import annotations

import re

_HEADER = re.compile(r"^\s*\[\[?\s*([^\[\]]+?)\s*\]\]?\s*(?:#.*)?$")
_BARE = r"(?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*')"  # a bare or quoted key
_KEY = re.compile(rf"^\s*({_BARE}(?:\s*\.\s*{_BARE})*)\s*=")
_PART = re.compile(r"\"([^\"]*)\"|'([^']*)'|([A-Za-z0-9_-]+)")


def _dotted(text: str) -> str:
    return ".".join(next(g for g in m.groups() if g is not None) for m in _PART.finditer(text))


def key_lines(text: str) -> dict[str, int]:
    """{dotted key or table: line number (from 1) where it first appears}."""
    out: dict[str, int] = {}
    table = ""
    for n, line in enumerate(text.splitlines(), start=1):
        m = _HEADER.match(line)
        if m:
            table = _dotted(m.group(1))
            out.setdefault(table, n)
            continue
        m = _KEY.match(line)
        if m:
            key = _dotted(m.group(1))
            out.setdefault(f"{table}.{key}" if table else key, n)
    return out


def line_of(text: str | None, key: str) -> int | None:
    """The line of ``key`` or of its closest enclosing table in ``text``; None if neither
    appears (or there is no text)."""
    if not text:
        return None
    lines = key_lines(text)
    parts = key.split(".")
    while parts:
        found = lines.get(".".join(parts))
        if found is not None:
            return found
        parts.pop()
    return None
