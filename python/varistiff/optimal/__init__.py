"""Optimal control of explosive motions (throws, kicks) on the core's joint models.

:mod:`varistiff.optimal.throw` holds the problem (docs/optimal-control.md), solved by
CasADi with IPOPT (the optional extra ``optimal``); :mod:`varistiff.optimal.commands`
writes and replays the optimal command table through the core's simulator.
"""

from __future__ import annotations

from typing import Any

from varistiff.errors import MissingDependencyError


def require_casadi() -> Any:
    """The ``casadi`` module, or a :class:`MissingDependencyError` naming the extra."""
    try:
        import casadi
    except ImportError as exc:  # pragma: no cover - casadi is in the dev extra
        raise MissingDependencyError(
            "optimal control needs CasADi: pip install 'varistiff[optimal]'", "casadi"
        ) from exc
    return casadi
