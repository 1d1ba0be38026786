"""Elastic elements: the torque-deflection law of a joint and its stiffness adjuster.

All evaluations are vectorised: ``phi`` (rad) and ``sigma`` (the adjuster position, unit per
element) broadcast against each other like numpy arrays. Points outside the valid ranges
raise :class:`~varistiff.errors.ParameterError`.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from varistiff import _core
from varistiff.errors import ParameterError
from varistiff.model.config import UnknownFieldError

_FIELDS = (
    "potential",
    "tau",
    "k_phi",
    "dk_dphi",
    "dtau_dsigma",
    "dv_dsigma",
    "j_r",
    "dj_r_dphi",
)

#: The core's element kinds and cam profiles (``_core.element_kinds()``): each kind's
#: parameters with unit, valid range, doc and shape, and each kind's default spec (the
#: built-in joint's element). The one list every front end reads.
_LISTING: dict[str, Any] = _core.element_kinds()
#: Element kinds, in the core's order.
KINDS: tuple[str, ...] = tuple(k["kind"] for k in _LISTING["kinds"])
#: Cam-roller profiles.
PROFILES: tuple[str, ...] = tuple(k["kind"] for k in _LISTING["profiles"])
#: Parameter names of each kind (the cam-roller's include ``profile``) and of each profile.
PARAMS: dict[str, tuple[str, ...]] = {
    k["kind"]: tuple(p["name"] for p in k["params"]) for k in _LISTING["kinds"]
}
PROFILE_PARAMS: dict[str, tuple[str, ...]] = {
    k["kind"]: tuple(p["name"] for p in k["params"]) for k in _LISTING["profiles"]
}
#: The torque-scale parameters of each kind: torque, stiffness and potential are
#: proportional to them (what a scaled stiffness map multiplies).
TORQUE_SCALES: dict[str, tuple[str, ...]] = {
    k["kind"]: tuple(p["name"] for p in k["params"] if p["torque_scale"])
    for k in _LISTING["kinds"]
}
_SHAPES: dict[str, dict[str, str]] = {
    k["kind"]: {p["name"]: p["shape"] for p in k["params"]}
    for k in _LISTING["kinds"] + _LISTING["profiles"]
}
#: Per-kind info of :func:`element_kinds` by name.
_INFO: dict[str, dict[str, Any]] = {k["kind"]: k for k in _LISTING["kinds"] + _LISTING["profiles"]}

#: ``fail(key, message, value, unknown)`` -> the exception to raise (see :func:`check_spec`).
Fail = Callable[[str, str, Any, bool], Exception]


def element_kinds() -> dict[str, Any]:
    """The core's element kinds and cam profiles with their parameters (name, unit, valid
    range, doc, shape) and each kind's default spec: ``{"kinds": [...], "profiles":
    [...], "defaults": {kind: spec}}``."""
    return copy.deepcopy(_LISTING)


def default_spec(kind: str) -> dict[str, Any]:
    """The default spec of ``kind``: the element of the built-in joint of that kind."""
    if kind not in KINDS:
        raise ParameterError(
            f"kind = {kind!r} is unknown: valid kinds are {', '.join(KINDS)}", "kind"
        )
    return _plain(_LISTING["defaults"][kind])


def kinds_table() -> str:
    """The Markdown table of every element kind and cam profile with its parameters (unit,
    valid range, meaning) and the default (the built-in joint's value), from the core's
    listing: docs/elements.md holds it, and ``tests/test_element_spec.py`` checks that it
    is current."""
    rows = ["| kind | parameter | unit | valid | meaning | default |", "|---|---|---|---|---|---|"]
    vs_profile = _LISTING["defaults"]["cam_roller"]["profile"]
    for group in ("kinds", "profiles"):
        for info in _LISTING[group]:
            if group == "kinds":
                cell, default = f"`{info['kind']}`", _LISTING["defaults"][info["kind"]]
            else:
                cell = f"profile `{info['kind']}`"
                default = vs_profile if vs_profile["kind"] == info["kind"] else {}
            for p in info["params"]:
                d = default.get(p["name"], "")
                d = "" if isinstance(d, dict) else _plain(d)
                rows.append(
                    f"| {cell} | `{p['name']}` | {p['unit']} | {p['valid']} | {p['doc']} | {d} |"
                )
    return "\n".join(rows) + "\n"


def _default_fail(key: str, msg: str, value: Any, unknown: bool) -> Exception:
    v = value if isinstance(value, (int, float)) and not isinstance(value, bool) else None
    cls = UnknownFieldError if unknown else ParameterError
    return cls(f"{key} {msg}", key, v)


def _number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


def _table(kind_of: str, data: Mapping, valid: tuple[str, ...], where: str, fail: Fail):
    """The numbers and arrays of one table (an element's or a profile's), checked against
    the core's listing of ``kind_of``: unknown, missing and mistyped keys."""
    for k in data:
        if k != "kind" and k not in valid:
            msg = f"is an unknown key: valid keys are {', '.join(('kind', *valid))}"
            raise fail(f"{where}{k}", msg, None, True)
    out: dict[str, Any] = {"kind": kind_of}
    for k in valid:
        shape = _SHAPES[kind_of][k]
        if shape == "table":
            continue
        full = f"{where}{k}"
        if k not in data:
            what = "a number" if shape == "number" else "an array of numbers"
            raise fail(full, f"is missing ({what} is required)", None, False)
        v = data[k]
        if shape == "number":
            if not _number(v):
                raise fail(full, f"= {v!r} has the wrong type: a number is required", v, False)
            out[k] = float(v)
            continue
        seq = np.ravel(v) if isinstance(v, np.ndarray) else v
        if isinstance(seq, (str, bytes)) or not hasattr(seq, "__len__"):
            msg = f"= {v!r} has the wrong type: an array of numbers is required"
            raise fail(full, msg, None, False)
        if not all(_number(x) for x in seq):
            msg = f"= {v!r} has the wrong type: an array of numbers is required"
            raise fail(full, msg, None, False)
        if shape.startswith("array[") and len(seq) != int(shape[6:-1]):
            doc = _INFO[kind_of]["params"][list(valid).index(k)]["doc"]
            raise fail(full, f"has {len(seq)} entries: exactly {shape[6:-1]} {doc}", None, False)
        out[k] = [float(x) for x in seq]
    return out


def check_spec(spec: Mapping, where: str = "element.", fail: Fail = _default_fail) -> dict:
    """``spec`` as the plain dict the core parses, its keys and types checked against the
    core's listing (the core checks them again, and the values' ranges): an unknown key is
    an :class:`~varistiff.model.config.UnknownFieldError`, a missing or mistyped one or an
    unknown kind a :class:`~varistiff.errors.ParameterError`, each naming the key
    (``where`` + key, e.g. ``element.profile.rho``). ``fail`` makes the exception (a file
    reader's adds the file and line)."""
    if not isinstance(spec, Mapping):
        raise fail(where.rstrip("."), "must be a table (a dict with a kind)", None, False)
    kind = spec.get("kind")
    if kind not in KINDS:
        msg = f"= {kind!r} is unknown: valid kinds are {', '.join(KINDS)}"
        raise fail(f"{where}kind", msg, None, False)
    out = _table(kind, spec, PARAMS[kind], where, fail)
    if "profile" in PARAMS[kind]:
        pw = f"{where}profile."
        prof = spec.get("profile")
        if not isinstance(prof, Mapping):
            msg = f"is missing (a table [{pw.rstrip('.')}] is required)"
            raise fail(pw.rstrip("."), msg, None, False)
        pk = prof.get("kind")
        if pk not in PROFILES:
            msg = f"= {pk!r} is unknown: valid kinds are {', '.join(PROFILES)}"
            raise fail(f"{pw}kind", msg, None, False)
        out["profile"] = _table(pk, prof, PROFILE_PARAMS[pk], pw, fail)
    return out


def _plain(v: Any) -> Any:
    """A spec from the core as plain dicts, lists and floats (tuples as lists)."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _documented(kind: str, profile: str | None = None):
    """Appends the core's parameter list of ``kind`` (and ``profile``) to a constructor's
    docstring: names, units and ranges are the core's, never repeated here."""

    def deco(fn):
        lines = []
        for info in [_INFO[kind]] + ([_INFO[profile]] if profile else []):
            for p in info["params"]:
                if p["shape"] == "table":
                    continue
                unit = f"{p['unit']}, " if p["unit"] else ""
                lines.append(f"    {p['name']}: {p['doc']} ({unit}{p['valid']})")
        fn.__doc__ = (fn.__doc__ or "") + "\n\n    Parameters (the core's):\n" + "\n".join(lines)
        return fn

    return deco


#: Spec keys that are ranges of the element rather than its law (left out of ``params()``).
_RANGES = ("sigma_min", "sigma_max", "phi_max")


class ElasticElement:
    """An immutable, validated elastic element; build it from a spec dict
    (:meth:`from_spec`) or with the per-kind constructors below, which build through it."""

    def __init__(self, core: Any) -> None:
        self._core = core

    # Constructors ------------------------------------------------------------------------
    @classmethod
    def from_spec(cls, spec: Mapping) -> ElasticElement:
        """The element of a spec dict: ``kind`` (one of :data:`KINDS`) and that kind's
        parameters (:func:`element_kinds`); a cam roller's ``profile`` is a dict with its
        own ``kind`` (one of :data:`PROFILES`). The core validates; errors name the key
        (an unknown one is an :class:`~varistiff.model.config.UnknownFieldError`)."""
        return cls(_core.Element.from_spec(check_spec(spec)))

    @classmethod
    def _of(cls, kind: str, args: dict[str, Any], profile: Mapping | None = None):
        spec = {"kind": kind, **{k: args[k] for k in PARAMS[kind] if k != "profile"}}
        if profile is not None:
            spec["profile"] = profile
        return cls.from_spec(spec)

    @classmethod
    @_documented("cam_roller", "circular_groove")
    def cam_roller_circular(
        cls, k: float, rho: float, radius: float, sigma_min: float, sigma_max: float, phi_max: float
    ) -> ElasticElement:
        """VS-Joint cam-roller-spring with a circular-groove cam (paper eqs. (3), (7), (10))."""
        prof = {"kind": "circular_groove", "rho": rho, "radius": radius}
        return cls._of("cam_roller", locals(), prof)

    @classmethod
    @_documented("cam_roller", "polynomial")
    def cam_roller_polynomial(
        cls,
        k: float,
        coeffs: tuple[float, float, float, float],
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
    ) -> ElasticElement:
        """Cam-roller-spring with the even polynomial lift f = c2 phi^2 + c4 phi^4 + c6 phi^6
        + c8 phi^8 (m)."""
        return cls._of("cam_roller", locals(), {"kind": "polynomial", "coeffs": coeffs})

    @classmethod
    @_documented("cam_roller", "spline")
    def cam_roller_spline(
        cls,
        k: float,
        phi_samples: Any,
        f_samples: Any,
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
    ) -> ElasticElement:
        """Cam-roller-spring with a smooth (C2 cubic) spline through samples of the cam lift
        f(phi) (m) at phi >= 0 (rad); the profile is extended evenly to phi < 0."""
        prof = {"kind": "spline", "phi_samples": phi_samples, "f_samples": f_samples}
        return cls._of("cam_roller", locals(), prof)

    @classmethod
    def cam_roller_from_function(
        cls,
        k: float,
        lift,
        sigma_min: float,
        sigma_max: float,
        phi_max: float,
        n_samples: int = 65,
    ) -> ElasticElement:
        """Cam-roller-spring whose lift is a Python callable ``lift(phi) -> f`` (m): the
        callable is sampled once on [0, phi_max] and a spline is laid through the samples,
        so the simulation never calls back into Python."""
        phi = np.linspace(0.0, float(phi_max), int(n_samples))
        f = np.array([float(lift(x)) for x in phi])
        return cls.cam_roller_spline(k, phi, f, sigma_min, sigma_max, phi_max)

    @classmethod
    @_documented("sinh_antagonistic")
    def sinh_antagonistic(
        cls, k: float, a: float, sigma_max: float, deflection_limit: float
    ) -> ElasticElement:
        """Antagonistic sinh springs (qbmove): tau = 2 k sinh(a phi) cosh(a sigma), the
        co-contraction sigma in [0, sigma_max] (rad)."""
        return cls._of("sinh_antagonistic", locals())

    @classmethod
    @_documented("bavs")
    def bavs(
        cls, ka: float, kb: float, ke: float, sigma_max: float, deflection_limit: float
    ) -> ElasticElement:
        """Bidirectional antagonistic with cams (BAVS), sigma in [0, sigma_max] (rad)."""
        return cls._of("bavs", locals())

    @classmethod
    @_documented("quasi_antagonistic")
    def quasi_antagonistic(
        cls, a: float, b: float, sigma_min: float, sigma_max: float, phi_max: float
    ) -> ElasticElement:
        """QA-Joint law tau = 2 a e^{-b sigma} sinh(b phi) (paper eqs. (19)-(20)); larger
        sigma is softer."""
        return cls._of("quasi_antagonistic", locals())

    @classmethod
    @_documented("linear")
    def linear(cls, k: float, phi_max: float) -> ElasticElement:
        """Linear spring (SEA)."""
        return cls._of("linear", locals())

    # Properties --------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        """Element kind, e.g. ``"cam_roller"``."""
        return self._core.kind

    @property
    def sigma_range(self) -> tuple[float, float]:
        """Valid adjuster interval (sigma_min, sigma_max)."""
        return tuple(self._core.sigma_range)

    @property
    def sigma_stiffest(self) -> float:
        """Adjuster position of the stiffest preset (the paper's 100 % preset)."""
        return self._core.sigma_stiffest

    @property
    def phi_max(self) -> float:
        """Largest deflection limit over the sigma range (rad)."""
        return self._core.phi_max_overall

    def phi_limit(self, sigma: float) -> float:
        """Deflection limit |phi| <= phi_limit(sigma) (rad) at preset sigma."""
        return self._core.phi_max(float(sigma))

    def sigma_from_fraction(self, fraction: float) -> float:
        """Adjuster position of a preset fraction in [0, 1] (1 = stiffest)."""
        return self._core.sigma_from_fraction(float(fraction))

    def spec(self) -> dict[str, Any]:
        """The element's spec (plain dicts, lists, floats): ``from_spec(spec())`` is this
        element, bit for bit."""
        return _plain(self._core.spec())

    def params(self) -> dict[str, Any]:
        """The element's own parameters under their names: the spec without its ranges
        (``sigma_min``, ``sigma_max``, ``phi_max``; see :attr:`sigma_range` and
        :attr:`phi_max`), a cam roller's profile flattened (``profile`` is its kind)."""
        spec = self.spec()
        out = {k: v for k, v in spec.items() if k not in _RANGES}
        prof = out.pop("profile", None)
        if prof is not None:
            out["profile"] = prof.pop("kind")
            out.update(prof)
        return out

    def cam_spline(self) -> tuple[list[float], list[float], list[float]] | None:
        """A spline cam's pieces, as the core holds them: the knots phi_i (rad), the lift
        values f_i (m) and the knot curvatures f''(phi_i) (m/rad^2), which define the
        cubic on each interval (docs/elements.md); None for any other element."""
        return self._core.cam_spline()

    # Evaluation --------------------------------------------------------------------------
    def evaluate(self, phi: Any, sigma: Any) -> dict[str, np.ndarray]:
        """Potential and derivatives at (phi, sigma): keys potential (J), tau (N m),
        k_phi (N m/rad), dk_dphi, dtau_dsigma, dv_dsigma, j_r, dj_r_dphi."""
        p, s = np.broadcast_arrays(np.asarray(phi, dtype=float), np.asarray(sigma, dtype=float))
        shape = p.shape
        out = self._core.evaluate(np.ascontiguousarray(p).ravel(), np.ascontiguousarray(s).ravel())
        return {k: np.asarray(out[k]).reshape(shape) for k in _FIELDS}

    def torque(self, phi: Any, sigma: Any) -> np.ndarray:
        """Joint torque tau = dV/dphi (N m) at deflections ``phi`` (rad, |phi| <=
        ``phi_limit(sigma)``) and presets ``sigma`` (the element's unit, inside
        ``sigma_range``); vectorised, broadcasting ``phi`` against ``sigma``."""
        return self.evaluate(phi, sigma)["tau"]

    def stiffness(self, phi: Any, sigma: Any) -> np.ndarray:
        """Instantaneous stiffness k_phi = dtau/dphi (N m/rad) at ``phi`` (rad) and
        ``sigma``, as :meth:`torque`."""
        return self.evaluate(phi, sigma)["k_phi"]

    def potential(self, phi: Any, sigma: Any) -> np.ndarray:
        """Potential energy V (J) at ``phi`` (rad) and ``sigma``, as :meth:`torque`."""
        return self.evaluate(phi, sigma)["potential"]

    def __repr__(self) -> str:
        return f"ElasticElement({self.kind}, {self.params()})"
