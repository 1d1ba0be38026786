"""The joint-file format behind :mod:`varistiff.files.joint_file` (its layout is there): TOML
tables to a joint and back. The joint class is an argument (``cls``): this module sits
below :mod:`varistiff.model.joints`, whose ``Joint.from_file``, ``to_toml`` and ``save`` use it;
:mod:`varistiff.files.joint_file` sits above both and fills in ``Joint``.

Every error is a :class:`~varistiff.errors.ParameterError` naming the file, the key and
the valid range; unknown keys, a wrong ``schema_version`` and text that is not TOML are
errors too.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, TypeVar

from varistiff.errors import ParameterError, VaristiffError
from varistiff.files import toml_file
from varistiff.files.toml_lines import line_of
from varistiff.model.config import UnknownFieldError
from varistiff.model.elements import PARAMS, PROFILE_PARAMS, ElasticElement, check_spec
from varistiff.model.scenario import Dissipation

#: The joint class built (``varistiff.model.joints.Joint``; not imported: it imports this module).
J = TypeVar("J")

SCHEMA_VERSION = 1

#: Required element keys of each kind (the cam profile is its own table): the core's
#: element spec (``varistiff_core::spec::ElementSpec``), read through ``elements.PARAMS``.
KIND_KEYS: dict[str, tuple[str, ...]] = {
    kind: tuple(k for k in keys if k != "profile") for kind, keys in PARAMS.items()
}
PROFILE_KEYS: dict[str, tuple[str, ...]] = dict(PROFILE_PARAMS)
INERTIA_KEYS = ("J_theta", "J_q", "J_c", "J_r", "J_sigma", "gear_ratio", "tau_theta_max")
#: The speed limits, in the [inertias] table beside tau_theta_max (absent: the core's default).
SPEED_KEYS = ("dtheta_max", "dsigma_max")
_INERTIA_DEFAULTS = {"J_c": 0.0, "J_r": 0.0, "J_sigma": 0.0, "gear_ratio": 100.0}
_DISSIPATION_KEYS = tuple(Dissipation.__dataclass_fields__)
_TOP_KEYS = ("schema_version", "name", "element", "inertias", "dissipation")


class _Ctx:
    """The file being read, for error messages: its name, directory (``base``), text (for
    line numbers) and the key prefix of the tables read (``joints.elbow.`` inside a robot
    file)."""

    def __init__(
        self, source: str, base: Path | None, text: str | None = None, prefix: str = ""
    ) -> None:
        self.source = source
        self.base = base
        self.text = text
        self.prefix = prefix

    def where(self, key: str) -> str:
        """``FILE, line N`` of ``key`` (its table's line when the key is missing)."""
        line = line_of(self.text, key)
        return self.source if line is None else f"{self.source}, line {line}"

    def fail(
        self, key: str, msg: str, value: Any = None, lo=None, hi=None, cls=ParameterError
    ) -> ParameterError:
        v = value if isinstance(value, (int, float)) and not isinstance(value, bool) else None
        full = f"{self.prefix}{key}"
        return cls(f"{self.where(full)}: {full} {msg}", full, v, lo, hi)

    def spec_fail(self, key: str, msg: str, value: Any, unknown: bool) -> ParameterError:
        """:meth:`fail` as :func:`varistiff.model.elements.check_spec` calls it."""
        return self.fail(key, msg, value, cls=UnknownFieldError if unknown else ParameterError)


def _table(ctx: _Ctx, data: dict, key: str, allowed: tuple[str, ...], where: str) -> None:
    for k in data:
        if k not in allowed:
            raise ctx.fail(
                f"{where}{k}" if where else k,
                f"is an unknown key: valid keys are {', '.join(allowed)}",
            )


def _number(ctx: _Ctx, data: dict, key: str, where: str, default: float | None = None) -> float:
    full = f"{where}{key}"
    if key not in data:
        if default is not None:
            return default
        raise ctx.fail(full, "is missing (a number is required)")
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ctx.fail(full, f"= {v!r} has the wrong type: a number is required")
    return float(v)


def _read_samples_csv(ctx: _Ctx, rel: Any) -> tuple[list[float], list[float]]:
    key = "element.profile.csv"
    if not isinstance(rel, str):
        raise ctx.fail(key, f"= {rel!r} has the wrong type: a file path is required")
    path = Path(rel)
    if not path.is_absolute() and ctx.base is not None:
        path = ctx.base / path
    try:
        lines = [ln.strip() for ln in path.read_text().splitlines() if ln.strip()]
    except OSError as exc:
        raise ctx.fail(key, f"= {rel!r}: cannot read the cam samples ({exc.strerror})") from None
    if not lines or [c.strip() for c in lines[0].split(",")] != ["phi", "f"]:
        raise ctx.fail(key, f"= {rel!r}: the CSV header must be exactly 'phi,f'")
    phi, f = [], []
    for n, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        try:
            if len(cells) != 2:
                raise ValueError
            p, v = float(cells[0]), float(cells[1])
        except ValueError:
            raise ctx.fail(
                key, f"= {rel!r}: CSV line {n} is not two numbers 'phi,f': {line!r}"
            ) from None
        if not (math.isfinite(p) and math.isfinite(v)):
            raise ctx.fail(key, f"= {rel!r}: CSV line {n} holds a non-finite number")
        phi.append(p)
        f.append(v)
    return phi, f


def _core_call(ctx: _Ctx, where: str, build):
    """Runs a core constructor, prefixing its (typed) error with the file, line and table."""
    try:
        return build()
    except VaristiffError as exc:
        table = f"{ctx.prefix}{where}".rstrip(".")
        key = f"{ctx.prefix}{where}{exc.parameter}" if exc.parameter else table
        raise type(exc)(
            f"{ctx.where(key)}: [{table}] {exc}",
            key,
            exc.value,
            exc.valid_min,
            exc.valid_max,
        ) from None


def _element(ctx: _Ctx, data: Any) -> ElasticElement:
    """The [element] table: the core's element spec, with a spline profile's ``csv``
    samples read in first (the one key the file format adds)."""
    w = "element."
    if not isinstance(data, dict):
        raise ctx.fail("element", "is missing (a table [element] is required)")
    prof = data.get("profile")
    if isinstance(prof, dict) and prof.get("kind") == "spline" and "csv" in prof:
        _table(ctx, prof, "profile", ("kind", "csv"), "element.profile.")
        phi, f = _read_samples_csv(ctx, prof["csv"])
        data = {**data, "profile": {"kind": "spline", "phi_samples": phi, "f_samples": f}}
    spec = check_spec(data, w, ctx.spec_fail)
    return _core_call(ctx, w, lambda: ElasticElement.from_spec(spec))


def from_dict(
    cls: type[J],
    data: dict,
    source: str = "<joint>",
    base: Path | None = None,
    text: str | None = None,
    prefix: str = "",
) -> J:
    """A ``cls`` (:class:`~varistiff.model.joints.Joint`) from the parsed TOML tables of a joint
    file. ``text``: the file's text (errors then give line numbers); ``prefix``: the key
    path of these tables inside a larger file (``joints.elbow.`` in a robot file)."""
    ctx = _Ctx(source, base, text, prefix)
    _table(ctx, data, "", _TOP_KEYS, "")
    if "schema_version" not in data:
        raise ctx.fail("schema_version", f"is missing (must be {SCHEMA_VERSION})")
    sv = data["schema_version"]
    if isinstance(sv, bool) or not isinstance(sv, int) or sv != SCHEMA_VERSION:
        raise ctx.fail(
            "schema_version",
            f"= {sv!r} is not supported: valid is {SCHEMA_VERSION}",
            sv,
            SCHEMA_VERSION,
            SCHEMA_VERSION,
        )
    name = data.get("name", Path(source).stem if base is not None else "custom")
    if not isinstance(name, str):
        raise ctx.fail("name", f"= {name!r} has the wrong type: a string is required")
    element = _element(ctx, data.get("element"))
    inr = data.get("inertias")
    if not isinstance(inr, dict):
        raise ctx.fail("inertias", "is missing (a table [inertias] is required)")
    _table(ctx, inr, "inertias", INERTIA_KEYS + SPEED_KEYS, "inertias.")
    iv = {
        k: _number(ctx, inr, k, "inertias.", _INERTIA_DEFAULTS.get(k))
        if k != "tau_theta_max"
        else _number(ctx, inr, k, "inertias.", math.inf)
        for k in INERTIA_KEYS
    }
    speed = {k: _number(ctx, inr, k, "inertias.") for k in SPEED_KEYS if k in inr}
    joint = _core_call(
        ctx,
        "inertias.",
        lambda: cls.from_inertias(element, iv, name, **speed),
    )
    diss = data.get("dissipation")
    if diss is not None:
        if not isinstance(diss, dict):
            raise ctx.fail("dissipation", "must be a table [dissipation]")
        _table(ctx, diss, "dissipation", _DISSIPATION_KEYS, "dissipation.")
        dv = {k: _number(ctx, diss, k, "dissipation.") for k in diss}
        for k, x in dv.items():
            lo = 0.0
            if not math.isfinite(x) or x < lo or (k == "v_s" and x == 0.0):
                rng = "> 0" if k == "v_s" else ">= 0"
                msg = f"= {x} is outside the valid range ({rng})"
                raise ctx.fail(f"dissipation.{k}", msg, x, lo)
        joint.dissipation = Dissipation(**dv)
    return joint


def loads(cls: type[J], text: str, source: str = "<string>", base: Path | None = None) -> J:
    """A ``cls`` from the text of a joint file."""
    return from_dict(cls, toml_file.parse(text, source), source, base, text)


def load(cls: type[J], path: str | Path) -> J:
    """A ``cls`` from a joint file at ``path``."""
    text, p, name = toml_file.read(path, "joint")
    return loads(cls, text, name, p.parent)


def to_dict(joint: Any) -> dict[str, Any]:
    """The TOML tables of a joint file for ``joint`` (a Joint; exact round trip)."""
    element = joint.element.spec()
    inr = joint.inertias
    out: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "name": joint.name,
        "element": element,
        "inertias": {k: float(inr[k]) for k in INERTIA_KEYS},
    }
    lim = joint.limits
    out["inertias"].update({k: float(lim[k]) for k in SPEED_KEYS})
    diss = getattr(joint, "dissipation", None)
    if diss is not None:
        d = diss.to_dict()
        out["dissipation"] = {k: float(d[k]) for k in _DISSIPATION_KEYS}
    return out


def dumps(joint: Any) -> str:
    """The joint file text of ``joint``."""
    import tomli_w

    return tomli_w.dumps(to_dict(joint))


def save(joint: Any, path: str | Path) -> None:
    """Writes ``joint`` as a joint file at ``path``."""
    Path(path).write_text(dumps(joint), encoding="utf-8")


def looks_like_path(text: str) -> bool:
    """Whether a ``--joint`` argument names a file rather than a built-in joint."""
    return text.endswith(".toml") or "/" in text or "\\" in text or Path(text).is_file()
