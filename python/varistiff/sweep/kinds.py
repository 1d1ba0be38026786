"""The study kinds of the sweep engine beyond its own ``"simulate"``, and their physics.

The engine (:mod:`.study`, :mod:`.run`, :mod:`.store`, :mod:`.in_process`,
:mod:`.engine`) knows a kind only by its name and through the options object a kind's
parser puts in :attr:`Study.robustness <varistiff.sweep.study.Study.robustness>`; it
imports no kind. A kind module depends on the engine and registers itself here
(:func:`register_kind`); the physics of a kind's cases on one system (a single joint, a
robot) register themselves as well (:func:`register_physics`). The built-in ones are
named in :data:`BUILTIN` and imported on first use, so that a study file of a built-in
kind loads without its module imported first.

A kind's parser is ``parse(ctx, data, system) -> options``: ``ctx`` is the study file's
context (``ctx.fail(key, msg, value, field)`` makes its :class:`StudyError`), ``data`` the
file's tables, ``system`` ``"joint"`` or ``"robot"``. The options object provides what
the engine asks of a case of the kind (see :class:`KindOptions`).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any, Protocol

#: Module of each built-in kind, and of the physics of each (kind, system).
BUILTIN: dict[str, str] = {"robustness": "varistiff.sweep.robustness_kind"}
BUILTIN_PHYSICS: dict[tuple[str, str], str] = {
    ("robustness", "joint"): "varistiff.studies.robustness",
    ("robustness", "robot"): "varistiff.studies.robot_robustness",
    ("robustness.collision", "joint"): "varistiff.studies.collision",
    ("robustness.collision", "robot"): "varistiff.studies.collision",
}

_PARSERS: dict[str, Any] = {}
_PHYSICS: dict[tuple[str, str], Any] = {}


class KindOptions(Protocol):
    """What the engine asks of the options of a study of a registered kind."""

    names: list[str]  # the controllers (or other first case axis), in case-id order
    metrics: tuple[str, ...]  # the metric columns of its cases

    def case_seconds(self) -> float:
        """Simulated seconds of one case."""

    def run_order(self, draws: int, ids) -> list[int]:
        """Case ids in the order to run them."""

    def run_chunk(self, study, case_ids, make_row, fail, trajectory, control=None):
        """(rows, trajectories) of cases ``case_ids``; Ctrl-C raises ChunkInterrupted."""

    def to_dict(self) -> dict[str, Any]:
        """The kind's table of a study file."""


def register_kind(name: str, parse) -> None:
    """Registers the study-file parser of kind ``name``."""
    _PARSERS[name] = parse


def parser(name: str):
    """The parser of kind ``name`` (a built-in kind's module is imported on first use)."""
    if name not in _PARSERS and name in BUILTIN:
        import_module(BUILTIN[name])
    return _PARSERS[name]


def register_physics(kind: str, system: str, physics: Any) -> None:
    """Registers how a case of ``kind`` is simulated and measured on ``system``."""
    _PHYSICS[(kind, system)] = physics


def physics(kind: str, system: str) -> Any:
    """The physics of ``kind`` on ``system`` (a built-in one's module imported on first
    use); KeyError if there is none."""
    key = (kind, system)
    if key not in _PHYSICS and key in BUILTIN_PHYSICS:
        import_module(BUILTIN_PHYSICS[key])
    return _PHYSICS[key]


__all__ = ["BUILTIN", "KindOptions", "parser", "physics", "register_kind", "register_physics"]
