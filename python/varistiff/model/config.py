"""Typed configuration objects: frozen dataclasses that mirror the core's spec types
(``varistiff_core::spec``) field for field.

Their defaults are read from the core (``_core.config_defaults``), never written here; an
unknown keyword is an :class:`UnknownFieldError` naming it and the valid ones, and the core
rejects unknown keys in the dicts it receives as well.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import ParameterError

#: The core's defaults by section (tagged sections: a list with one entry per kind).
DEFAULTS: dict[str, Any] = _core.config_defaults()


class UnknownFieldError(ParameterError, TypeError):
    """An unknown keyword or key in a configuration (also a ``TypeError``, like any
    unexpected keyword argument)."""


def defaults(section: str, kind: str | None = None) -> dict[str, Any]:
    """The core's defaults of ``section`` (and ``kind`` for the tagged sections)."""
    d = DEFAULTS[section]
    if kind is None:
        return d.copy()
    d = next(x for x in d if x["kind"] == kind)
    return {k: v for k, v in d.items() if k != "kind"}


def plain(v: Any) -> Any:
    """``v`` as plain Python data for the core: configs as dicts, numpy scalars as
    Python numbers, tuples as lists."""
    if hasattr(v, "to_dict"):
        return v.to_dict()
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v


def check_keys(given, valid, where: str) -> None:
    """Raises :class:`UnknownFieldError` for any key of ``given`` not in ``valid``."""
    unknown = sorted(set(given) - set(valid))
    if unknown:
        raise UnknownFieldError(
            f"{where}: unknown field {unknown[0]!r}; valid are {', '.join(valid)}",
            f"{where}.{unknown[0]}",
        )


def core_config(section: str, kind: str | None = None, required: tuple[str, ...] = ()):
    """Makes ``cls`` a frozen dataclass whose fields default to the core's defaults of
    ``section``/``kind`` (except ``required`` ones) and whose ``to_dict`` is the dict the
    core parses."""

    def wrap(cls):
        core = defaults(section, kind)
        for name in cls.__dict__.get("__annotations__", {}):
            if name not in required and name in core and name not in cls.__dict__:
                setattr(cls, name, core[name])
        dc = dataclasses.dataclass(frozen=True)(cls)
        names = tuple(f.name for f in dataclasses.fields(dc))
        init = dc.__init__

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            check_keys(kwargs, names, cls.__name__)
            init(self, *args, **kwargs)

        dc.__init__ = __init__
        dc.core_section, dc.core_kind = section, kind
        if "to_dict" not in cls.__dict__:

            def to_dict(self) -> dict[str, Any]:
                out = {} if kind is None else {"kind": kind}
                out.update({n: plain(getattr(self, n)) for n in names})
                return out

            dc.to_dict = to_dict
        return dc

    return wrap
