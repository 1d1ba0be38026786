"""The configuration fields a study may set or sweep, with their type and valid range.

A field is named by its path in the study: ``scenario.preset``, ``controller.damping``,
``dissipation.d_phi``, ``controller.bounds.max`` or, for a joint parameter, a numeric leaf
of the joint-file tables (``joint.inertias.J_q``, ``joint.element.a``, see
:mod:`varistiff.files.joint_file`). Ranges here are the study's static checks; what depends on
the joint (a feasible preset, a stable gain) is checked by the core when a case runs, and
a failure there is that case's error, not the study's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from varistiff.model.config import defaults
from varistiff.model.scenario import Dissipation
from varistiff.sim.joint import CONTROLLERS

INF = math.inf


@dataclass(frozen=True)
class Field:
    """One field: ``kind`` is "float", "int", "str", "bool", "pair" (two floats) or
    "quad" (four floats); floats and ints lie in [lo, hi] (``open_lo``: lo excluded);
    strings are one of ``choices``; ``optional``: None (key absent) is allowed."""

    kind: str
    lo: float = -INF
    hi: float = INF
    choices: tuple[str, ...] = ()
    open_lo: bool = False

    def range_text(self) -> str:
        """The field's valid values in words, for error messages."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        lo = "(" if self.open_lo else "["
        what = {"int": "an integer", "pair": "two numbers", "quad": "four numbers"}
        head = what.get(self.kind, "a number")
        if self.lo == -INF and self.hi == INF:
            return f"{head} (finite)"
        return f"{head} in {lo}{self.lo:g}, {self.hi:g}]"


def _pos(hi: float = INF) -> Field:
    return Field("float", 0.0, hi, open_lo=True)


def _nonneg(hi: float = INF) -> Field:
    return Field("float", 0.0, hi)


REFERENCES = ("hold", "step", "ramp")

#: [scenario]: the run (single joint and robot alike).
SCENARIO: dict[str, Field] = {
    "preset": Field("float", 0.0, 1.0),
    "reference": Field("str", choices=REFERENCES),
    "amplitude": Field("float", -10.0, 10.0),
    "t0": _nonneg(3600.0),
    "move_duration": _pos(3600.0),
    "duration": _pos(3600.0),
    "model": Field("str", choices=("full", "reduced")),
    "control_rate": _pos(1e6),
    "physics_rate": _pos(1e7),
    "integrator": Field("str", choices=("rk4", "semi-implicit", "euler")),
}
SCENARIO_DEFAULTS: dict[str, Any] = {
    "preset": 1.0,
    "reference": "step",
    "amplitude": 0.3,
    "t0": defaults("reference", "step")["t0"],
    "move_duration": defaults("reference", "step")["duration"],
    "duration": 2.0,
    "model": defaults("plant")["model"],
    "control_rate": 1.0 / defaults("config")["control_dt"],
    "physics_rate": 1.0 / defaults("config")["physics_dt"],
    "integrator": defaults("config")["integrator"],
}

#: [controller]: the fields of :class:`varistiff.ControllerSpec` (``sigma`` is the
#: scenario's preset; ``extra`` is not a study field).
CONTROLLER: dict[str, Field] = {
    "kind": Field("str", choices=(*CONTROLLERS, "modal")),
    "xi": Field("pair", 0.0, 10.0),
    "ratios": Field("pair", 0.0, 1e3, open_lo=True),
    "k_tot": _pos(),
    "mech_ratio": _pos(),
    "kp": _nonneg(),
    "kd": _nonneg(),
    "tau": Field("float"),
    "feed_forward": Field("str", choices=("full", "none")),
    "gravity_compensation": Field("str", choices=("desired", "online", "auto")),
    "schedule_on": Field("str", choices=("measured", "nominal")),
    "design_preset": Field("float", 0.0, 1.0),
    "damping": _nonneg(),
    "delay_steps": Field("int", 0, 16),
    "mgl": Field("float"),
    "max_iter": Field("int", 1, 10_000),
    "design": Field("str", choices=("robust", "paper")),
    "integral_ratio": Field("float", 0.0, 100.0),
    "sampling_aware": Field("bool"),
}
BOUNDS: dict[str, Field] = {"min": Field("quad"), "max": Field("quad")}

#: [dissipation]: the fields of :class:`varistiff.Dissipation` (all >= 0, v_s > 0).
DISSIPATION: dict[str, Field] = {
    k: (_pos() if k == "v_s" else _nonneg()) for k in Dissipation.__dataclass_fields__
}

#: Numeric leaves of a joint file (``joint.<table>.<key>``): finite; the joint's own
#: constructor checks the range when a case builds it.
JOINT_LEAF = Field("float")

SECTIONS = {"scenario": SCENARIO, "controller": CONTROLLER, "dissipation": DISSIPATION}


def lookup(path: str, joint_tables: dict[str, Any] | None) -> Field | None:
    """The field at ``path`` (None if there is none)."""
    parts = path.split(".")
    if parts[0] in SECTIONS and len(parts) == 2:
        return SECTIONS[parts[0]].get(parts[1])
    if parts[:2] == ["controller", "bounds"] and len(parts) == 3:
        return BOUNDS.get(parts[2])
    if parts[0] == "joint" and joint_tables is not None and len(parts) >= 2:
        node: Any = joint_tables
        for p in parts[1:]:
            if not isinstance(node, dict) or p not in node:
                return None
            node = node[p]
        if isinstance(node, (int, float)) and not isinstance(node, bool):
            return JOINT_LEAF
    return None


def valid_paths(joint_tables: dict[str, Any] | None) -> list[str]:
    """Every field path (for error messages)."""
    out = [f"{s}.{k}" for s, fs in SECTIONS.items() for k in fs]
    out += [f"controller.bounds.{k}" for k in BOUNDS]

    def walk(node: Any, prefix: str) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, f"{prefix}.{k}")
        elif isinstance(node, (int, float)) and not isinstance(node, bool):
            out.append(prefix)

    if joint_tables is not None:
        walk(joint_tables, "joint")
    return out


def check_value(f: Field, value: Any) -> str | None:
    """Why ``value`` is not valid for ``f`` (None if it is)."""

    def number_ok(x: Any) -> bool:
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)

    if f.kind == "str":
        if not isinstance(value, str):
            return "has the wrong type: a string is required"
        return None if value in f.choices else "is not valid"
    if f.kind == "bool":
        return None if isinstance(value, bool) else "has the wrong type: true or false"
    if f.kind in ("pair", "quad"):
        n = 2 if f.kind == "pair" else 4
        if not isinstance(value, list) or len(value) != n or not all(map(number_ok, value)):
            return f"has the wrong type: an array of {n} numbers is required"
        xs = value
    elif f.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            return "has the wrong type: an integer is required"
        xs = [value]
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return "has the wrong type: a number is required"
        if not math.isfinite(value):
            return "is not finite"
        xs = [value]
    for x in xs:
        if x < f.lo or x > f.hi or (f.open_lo and x == f.lo):
            return "is outside the valid range"
    return None
